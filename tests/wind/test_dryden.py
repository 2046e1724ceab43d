"""Dryden turbulence: MIL-F-8785C intensities and scale lengths, variance and spectra of long
seeded records against the analytic MIL spectra, reproducibility and independent streams.

The published values are MIL-F-8785C's formulas and its figure 7 table (transcribed in
envcore/wind/dryden.py and restated here where a number is checked).
"""
import math

import numpy as np
import pytest
from scipy import integrate, signal

from envcore import InputError
from envcore.wind import DrydenTurbulence, dryden_psd, mil_parameters, sigma_p

FT = 0.3048
KT = 1852.0 / 3600.0
NAMES = ("u_m_s", "v_m_s", "w_m_s", "p_rad_s", "q_rad_s", "r_rad_s")


def test_mil_parameters_published_values():
    # medium/high altitude: L = 1750 ft; sigma from figure 7 at the table's own altitudes
    for alt_ft, intensity, sigma_ft_s in ((15000.0, "severe", 22.1), (25000.0, "light", 2.7),
                                          (7500.0, "moderate", 10.1), (45000.0, "moderate", 4.2),
                                          (90000.0, "severe", 5.1)):        # held beyond 80 kft
        p = mil_parameters(alt_ft * FT, intensity)
        for s in (p.sigma_u_m_s, p.sigma_v_m_s, p.sigma_w_m_s):
            assert s == pytest.approx(sigma_ft_s * FT, rel=1e-12)
        for L in (p.length_u_m, p.length_v_m, p.length_w_m):
            assert L == pytest.approx(1750.0 * FT, rel=1e-12)
    # 1e-4 lies between moderate and severe on the table: row 5 at 3750 ft is 16.0 ft/s
    assert mil_parameters(3750 * FT, probability_of_exceedance=1e-4).sigma_w_m_s == \
        pytest.approx(16.0 * FT, rel=1e-12)
    # low altitude, h = 100 ft, moderate: W20 = 30 kt, sigma_w = 0.1 W20,
    # sigma_u = sigma_w / (0.177 + 0.000823 h)^0.4, L_u = h / (0.177 + 0.000823 h)^1.2, L_w = h
    p = mil_parameters(100 * FT, "moderate")
    sw = 0.1 * 30 * KT
    den = 0.177 + 0.000823 * 100
    assert p.sigma_w_m_s == pytest.approx(sw, rel=1e-12)
    assert p.sigma_u_m_s == pytest.approx(sw / den ** 0.4, rel=1e-12)
    assert p.length_u_m == pytest.approx(100 * FT / den ** 1.2, rel=1e-12)
    assert p.length_w_m == pytest.approx(100 * FT, rel=1e-12)
    # given W20 directly; below 10 ft the lengths stop at their 10 ft values
    assert mil_parameters(50 * FT, wind20_m_s=10.0).sigma_w_m_s == pytest.approx(1.0)
    assert mil_parameters(0.0).length_w_m == pytest.approx(10 * FT)
    # continuous through the 1000-2000 ft transition
    h = np.array([999.999, 1000.001, 1999.999, 2000.001]) * FT
    p = mil_parameters(h, "severe")
    for f in ("sigma_u_m_s", "sigma_w_m_s", "length_u_m", "length_w_m"):
        v = getattr(p, f)
        assert abs(v[1] - v[0]) < 1e-4 * v[0] and abs(v[3] - v[2]) < 1e-4 * v[2], f


def _record(alt, v, dt, n, seed, b=10.0, intensity="moderate"):
    t = DrydenTurbulence(1, dt_s=dt, seed=seed, intensity=intensity, wingspan_m=b)
    return t.record(n, alt, v), mil_parameters(alt, intensity)


def _analytic_variance(v, prm, b):
    out = {}
    for k in "uvwpqr":
        out[k] = integrate.quad(lambda w, k=k: dryden_psd(w, v, prm, b)[k], 0, np.inf,
                                limit=400)[0]
    return out


@pytest.fixture(scope="module")
def high_record():
    # 3000 m, 250 m/s, dt 0.04 s, 10^6 samples = 40 000 s; L/V = 2.1 s, so about
    # 40 000 / (2 x 2.1) = 9 500 independent samples: the variance estimate has a 1.5 % standard
    # deviation and the 5 % bound is 3.4 sigma.
    alt, v, dt, b = 3000.0, 250.0, 0.04, 10.0
    rec, prm = _record(alt, v, dt, 1_000_000, seed=2024, b=b)
    return rec, prm, v, dt, b


def test_variance_within_5_percent(high_record):
    rec, prm, v, dt, b = high_record
    an = _analytic_variance(v, prm, b)
    # the analytic integrals of the MIL spectra are the MIL intensities for u, v, w and the
    # closed form sigma_p for p
    assert an["u"] == pytest.approx(prm.sigma_u_m_s ** 2, rel=1e-6)
    assert an["w"] == pytest.approx(prm.sigma_w_m_s ** 2, rel=1e-6)
    assert an["p"] == pytest.approx(sigma_p(prm, b) ** 2, rel=1e-6)
    for k, name in zip("uvwpqr", NAMES, strict=True):
        x = getattr(rec, name)
        assert np.var(x) == pytest.approx(an[k], rel=0.05), k
        assert abs(np.mean(x)) < 0.05 * math.sqrt(an[k]), k


def _band_ratios(x, dt, k, lo, v, prm, b, nperseg):
    f, pxx = signal.welch(x, fs=1.0 / dt, nperseg=nperseg)
    edges = np.geomspace(lo, 10 * lo, 6)
    out = []
    for a, c in zip(edges[:-1], edges[1:], strict=True):
        m = (f >= a) & (f < c)
        assert m.sum() >= 4
        ref = (2 * np.pi * dryden_psd(2 * np.pi * f[m], v, prm, b)[k]).mean()
        out.append(pxx[m].mean() / ref)
    return np.array(out)


def test_psd_within_20_percent_over_a_decade(high_record):
    # Welch estimates (Hann segments) averaged in 5 logarithmic bands over one decade, against
    # 2 pi Phi(2 pi f) (the MIL spectra are one-sided in rad/s); each band averages >= 4 bins
    # of ~100 segments: ~5 % scatter.
    rec, prm, v, dt, b = high_record
    # u, v, w across their knee (1/(2 pi L/V) = 0.075 Hz): 0.01-0.1 Hz, resolution 0.0015 Hz
    for k, name in (("u", "u_m_s"), ("v", "v_m_s"), ("w", "w_m_s")):
        r = _band_ratios(getattr(rec, name), dt, k, 0.01, v, prm, b, 2 ** 14)
        assert np.all(np.abs(r - 1) < 0.20), (k, r)
    # p, q, r vary faster (4b/(pi V) = 0.05 s): a 0.01 s record of 4000 s, 0.1-1 Hz (aliasing
    # from beyond the 50 Hz Nyquist frequency < 1 %)
    rec2, _ = _record(3000.0, v, 0.01, 400_000, seed=7, b=b)
    for k, name in (("p", "p_rad_s"), ("q", "q_rad_s"), ("r", "r_rad_s")):
        r = _band_ratios(getattr(rec2, name), 0.01, k, 0.1, v, prm, b, 2 ** 13)
        assert np.all(np.abs(r - 1) < 0.20), (k, r)


def test_low_altitude_variance():
    # 200 ft (61 m), 70 m/s, moderate: L_w = 61 m, L_u = L_v = 206 m; 10^6 samples of 0.05 s
    # = 50 000 s, L_u / V = 2.9 s: ~8 500 independent samples, 1.5 % scatter
    rec, prm = _record(200 * FT, 70.0, 0.05, 1_000_000, seed=99)
    assert prm.length_w_m == pytest.approx(200 * FT)
    for name, sigma in (("u_m_s", prm.sigma_u_m_s), ("v_m_s", prm.sigma_v_m_s),
                        ("w_m_s", prm.sigma_w_m_s)):
        assert np.var(getattr(rec, name)) == pytest.approx(sigma ** 2, rel=0.05), name


def test_same_seed_same_record_and_steps_match_record():
    a = DrydenTurbulence(3, dt_s=0.01, seed=5).record(5000, 800.0, 90.0, vehicle=1)
    b = DrydenTurbulence(3, dt_s=0.01, seed=5).record(5000, 800.0, 90.0, vehicle=1)
    for name in NAMES:
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name))
    c = DrydenTurbulence(3, dt_s=0.01, seed=6).record(5000, 800.0, 90.0, vehicle=1)
    assert not np.allclose(a.u_m_s, c.u_m_s)
    # step() n times = record(n): the same normals and recursions (lfilter vs numpy: rounding)
    t = DrydenTurbulence(3, dt_s=0.01, seed=5)
    steps = [t.step(800.0, 90.0, vehicles=1) for _ in range(300)]
    for name in NAMES:
        np.testing.assert_allclose([getattr(s, name) for s in steps], getattr(a, name)[:300],
                                   rtol=1e-10, atol=1e-13)
    # ... and the stream continues seamlessly after a record
    t2 = DrydenTurbulence(3, dt_s=0.01, seed=5)
    t2.record(300, 800.0, 90.0, vehicle=1)
    nxt = t2.step(800.0, 90.0, vehicles=1)
    assert nxt.w_m_s == pytest.approx(a.w_m_s[300], rel=1e-10)
    # reset replays
    t2.reset()
    again = t2.record(5000, 800.0, 90.0, vehicle=1)
    np.testing.assert_array_equal(again.q_rad_s, a.q_rad_s)


def test_independent_vehicle_streams():
    # a vehicle's record depends on (seed, index) only: not on how many vehicles exist, nor on
    # the others being stepped, nor on the order
    alone = DrydenTurbulence(2, dt_s=0.02, seed=1)
    ref = [alone.step(1500.0, 120.0, vehicles=1).u_m_s for _ in range(200)]
    many = DrydenTurbulence(10, dt_s=0.02, seed=1)
    got = []
    for k in range(200):
        many.step(np.linspace(100, 9000, 3), 150.0, vehicles=[7, 0, 4])
        if k % 2:
            many.step(300.0, 40.0, vehicles=np.array([9, 2, 3]))
        got.append(many.step(1500.0, 120.0, vehicles=[1]).u_m_s[0])
    np.testing.assert_allclose(got, ref, rtol=1e-12)
    late = DrydenTurbulence(0, dt_s=0.02, seed=1)
    for _ in range(2):
        late.add_vehicle()
    np.testing.assert_allclose([late.step(1500.0, 120.0, vehicles=1).u_m_s for _ in range(50)],
                               ref[:50], rtol=1e-12)
    # streams are uncorrelated
    t = DrydenTurbulence(2, dt_s=0.05, seed=3)
    a = t.record(200_000, 3000.0, 200.0, vehicle=0).w_m_s
    b = t.record(200_000, 3000.0, 200.0, vehicle=1).w_m_s
    assert abs(np.corrcoef(a, b)[0, 1]) < 0.05


def test_stationary_from_the_first_sample_and_vectorised_step():
    # 4000 vehicles, one step each: their first samples have the stationary variance
    # (sqrt(2/4000) = 2.2 % scatter; 8 % bound)
    t = DrydenTurbulence(4000, dt_s=0.01, seed=8, intensity="severe")
    s = t.step(6000.0, 180.0)
    prm = mil_parameters(6000.0, "severe")
    assert s.u_m_s.shape == (4000,)
    assert np.var(s.u_m_s) == pytest.approx(prm.sigma_u_m_s ** 2, rel=0.08)
    assert np.var(s.w_m_s) == pytest.approx(prm.sigma_w_m_s ** 2, rel=0.08)
    # a climbing, accelerating vehicle: finite everywhere, zero airspeed clamped
    t = DrydenTurbulence(1, dt_s=0.01, seed=2)
    for k in range(300):
        g = t.step(k * 50.0, max(0.0, k - 5.0), vehicles=0)
        assert all(np.isfinite(getattr(g, n)) for n in NAMES)


def test_ned_frame():
    t = DrydenTurbulence(1, dt_s=0.01, seed=4)
    g = t.step(1000.0, 100.0, vehicles=0)
    mag = math.sqrt(g.u_m_s ** 2 + g.v_m_s ** 2 + g.w_m_s ** 2)
    for va in ([100.0, 0.0, 0.0], [0.0, 0.0, -100.0], [30.0, -40.0, 5.0]):
        ned = g.ned_m_s(np.array(va))
        assert np.linalg.norm(ned) == pytest.approx(mag, rel=1e-12)
    # flying north level: u north, v east, w down
    np.testing.assert_allclose(g.ned_m_s([100.0, 0.0, 0.0]), [g.u_m_s, g.v_m_s, g.w_m_s],
                               atol=1e-12)


def test_bad_input():
    with pytest.raises(InputError, match="intensity must be one of light, moderate, severe; "
                                         "got 'strong'"):
        DrydenTurbulence(1, intensity="strong")
    with pytest.raises(InputError, match=r"probability_of_exceedance must be within"):
        DrydenTurbulence(1, probability_of_exceedance=0.5)
    with pytest.raises(InputError, match="dt_s must be > 0"):
        DrydenTurbulence(1, dt_s=0.0)
    t = DrydenTurbulence(2)
    with pytest.raises(InputError, match=r"vehicles must be indices in \[0, 1\]; got 2"):
        t.step(100.0, 50.0, vehicles=2)
    with pytest.raises(InputError, match=r"airspeed_m_s must be within \[0, inf\]; got -1"):
        t.step(100.0, -1.0)
    with pytest.raises(InputError, match="alt_m must be finite"):
        t.step(np.nan, 50.0)
    with pytest.raises(InputError, match="one value per stepped vehicle"):
        t.step([1.0, 2.0, 3.0], 50.0)


def test_single_vehicle_fast_path_matches_vectorised_path():
    # step(alt, v, vehicles=i) with scalars runs in plain floats; vehicles=[i] runs the numpy
    # path: the same formulas, so the same record to rounding (math vs numpy exp/expm1 differ
    # in the last bit; q and r are small differences of larger terms: 1e-9 relative)
    a = DrydenTurbulence(2, dt_s=0.01, seed=4, intensity="severe")
    b = DrydenTurbulence(2, dt_s=0.01, seed=4, intensity="severe")
    for alt, v in zip(np.linspace(0.0, 25000.0, 600), np.linspace(0.0, 700.0, 600),
                    strict=True):
        x = a.step(alt, v, vehicles=1)
        y = b.step([alt], [v], vehicles=[1])
        assert isinstance(x.u_m_s, float)
        for name in NAMES:
            assert getattr(x, name) == pytest.approx(getattr(y, name)[0], rel=1e-9, abs=1e-12)
    with pytest.raises(InputError, match="airspeed_m_s must be within"):
        a.step(100.0, -2.0, vehicles=0)
    with pytest.raises(InputError, match="alt_m must be finite"):
        a.step(float("nan"), 2.0, vehicles=0)
    with pytest.raises(InputError, match=r"vehicles must be indices in \[0, 1\]; got 5"):
        a.step(100.0, 2.0, vehicles=5)
