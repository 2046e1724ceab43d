"""Kepler elements <-> state and the anomalies: Vallado's and Curtis's worked examples, round
trips over random batches (ellipses, hyperbolas, circular and equatorial cases), bad input.

Published values: tests/reference/kepler_examples.csv.
"""
import csv
from pathlib import Path

import numpy as np
import pytest

from envcore import InputError, OutOfDomainError
from envcore.orbits import KeplerElements, elements_to_state, kepler, state_to_elements

EXAMPLES = Path(__file__).parents[1] / "reference" / "kepler_examples.csv"
GM = 3.986004418e14
RNG = np.random.default_rng(77)


def _load():
    with open(EXAMPLES) as fh:
        rows = list(csv.DictReader(line for line in fh if not line.startswith("#")))
    out = {}
    for row in rows:
        out.setdefault(row["example"], {})[row["quantity"]] = (row["value"], row["unit"])
    return out


REF = _load()
_SI = {"km": 1e3, "km/s": 1e3, "km3/s2": 1e9, "km2/s": 1e6, "deg": np.pi / 180, "rad": 1.0,
       "1": 1.0}


def _value(example, quantity):
    text, unit = REF[example][quantity]
    vals = np.array([float(x) for x in text.split()]) * _SI[unit]
    return vals if vals.size > 1 else vals[0]


def _tolerance(example, quantity):
    """Two units in the last printed digit (the books round their intermediate values), and no
    less than 1e-6 relative (Vallado carries 7 significant figures)."""
    text, unit = REF[example][quantity]
    digits = [len(x.split(".")[1]) if "." in x else 0 for x in text.split()]
    value = np.abs(np.array([float(x) for x in text.split()]))
    tol = np.maximum(2.0 * 10.0 ** -np.array(digits, float), 1e-6 * value) * _SI[unit]
    return tol if tol.size > 1 else tol[0]


def _check(example, quantity, got):
    want, tol = _value(example, quantity), _tolerance(example, quantity)
    assert np.all(np.abs(np.asarray(got) - want) <= tol), (example, quantity, got, want, tol)


@pytest.mark.parametrize("example", ["vallado_2_5", "curtis_4_3"])
def test_state_to_elements_published(example):
    gm = _value(example, "mu")
    el = state_to_elements(_value(example, "r"), _value(example, "v"), gm)
    for name, got in (("a", el.a_m), ("e", el.e), ("i", el.i_rad), ("raan", el.raan_rad),
                      ("argp", el.argp_rad), ("nu", el.nu_rad),
                      ("p", el.a_m * (1 - el.e ** 2)),
                      ("h", np.sqrt(gm * el.a_m * (1 - el.e ** 2)))):
        if name in REF[example]:
            _check(example, name, got)


@pytest.mark.parametrize("example", ["vallado_2_6", "curtis_4_7"])
def test_elements_to_state_published(example):
    gm = _value(example, "mu")
    e = _value(example, "e")
    p = _value(example, "p") if "p" in REF[example] else _value(example, "h") ** 2 / gm
    r, v = elements_to_state(p / (1 - e * e), e, _value(example, "i"), _value(example, "raan"),
                             _value(example, "argp"), _value(example, "nu"), gm)
    _check(example, "r", r)
    _check(example, "v", v)


def test_kepler_equation_published():
    for example in ("vallado_2_1", "vallado_2_3"):
        m, e = _value(example, "mean_anomaly"), _value(example, "e")
        big = kepler.mean_to_eccentric_anomaly(m, e)
        # Vallado prints 15 (E, deg) and 11 (H, rad) digits: 2 units of the last one.
        _check(example, "ecc_anomaly", big)
        assert kepler.eccentric_to_mean_anomaly(big, e) == pytest.approx(m, abs=1e-13)


def _state_error(r, v, r2, v2):
    return (np.linalg.norm(r2 - r, axis=-1) / np.linalg.norm(r, axis=-1),
            np.linalg.norm(v2 - v, axis=-1) / np.linalg.norm(v, axis=-1))


def _random_elements(n, hyperbolic=False):
    if hyperbolic:
        e = RNG.uniform(1.01, 5.0, n)
        a = -RNG.uniform(7e6, 1e8, n)
        nu_max = np.arccos(-1 / e)
        nu = RNG.uniform(-0.95, 0.95, n) * nu_max
    else:
        e = RNG.uniform(0.0, 0.95, n)
        a = RNG.uniform(6.6e6, 4e8, n)
        nu = RNG.uniform(0, 2 * np.pi, n)
    return (a, e, RNG.uniform(0, np.pi, n), RNG.uniform(0, 2 * np.pi, n),
            RNG.uniform(0, 2 * np.pi, n), np.mod(nu, 2 * np.pi))


@pytest.mark.parametrize("hyperbolic", [False, True])
def test_round_trips(hyperbolic):
    els = _random_elements(3000, hyperbolic)
    r, v = elements_to_state(*els, gm_m3_s2=GM)
    back = state_to_elements(r, v, GM)
    # Elements back to 1e-9 (relative for a; rad for the angles, e near 0 makes argp and nu
    # individually ill-conditioned, so their sum is compared); the state to 1e-10 relative:
    # double rounding through ~20 operations.
    np.testing.assert_allclose(back.a_m, els[0], rtol=1e-9)
    np.testing.assert_allclose(back.e, els[1], atol=1e-9)
    np.testing.assert_allclose(back.i_rad, els[2], atol=1e-9)
    u = np.angle(np.exp(1j * (back.argp_rad + back.nu_rad - els[4] - els[5])))
    np.testing.assert_allclose(u, 0, atol=1e-8)
    dr, dv = _state_error(r, v, *back.to_state(GM))
    assert dr.max() < 1e-10 and dv.max() < 1e-10


def test_circular_and_equatorial_conventions():
    a = 7.0e6
    # Circular inclined: argp = 0, nu = argument of latitude.
    r, v = elements_to_state(a, 0.0, 0.9, 1.2, 0.0, 2.0, GM)
    el = state_to_elements(r, v, GM)
    assert el.argp_rad == 0.0 and el.e < 1e-14
    assert el.raan_rad == pytest.approx(1.2, abs=1e-12)
    assert el.nu_rad == pytest.approx(2.0, abs=1e-12)
    # Equatorial elliptic: raan = 0, argp = longitude of periapsis.
    r, v = elements_to_state(a, 0.1, 0.0, 1.0, 0.5, 0.3, GM)
    el = state_to_elements(r, v, GM)
    assert el.raan_rad == 0.0 and el.i_rad == 0.0
    assert el.argp_rad == pytest.approx(1.5, abs=1e-12)
    assert el.nu_rad == pytest.approx(0.3, abs=1e-12)
    # Circular equatorial: raan = argp = 0, nu = true longitude, the angle of r from x.
    r, v = elements_to_state(a, 0.0, 0.0, 0.0, 0.0, 4.0, GM)
    el = state_to_elements(r, v, GM)
    assert (el.raan_rad, el.argp_rad) == (0.0, 0.0)
    assert el.nu_rad == pytest.approx(np.mod(np.arctan2(r[1], r[0]), 2 * np.pi), abs=1e-12)
    # Retrograde equatorial: angles counted in the orbit's sense, the state comes back.
    r, v = elements_to_state(a, 0.2, np.pi, 0.0, 1.0, 2.0, GM)
    el = state_to_elements(r, v, GM)
    assert el.i_rad == pytest.approx(np.pi, abs=1e-12) and el.raan_rad == 0.0
    assert el.argp_rad == pytest.approx(1.0, abs=1e-12)
    # All of these, mixed in one batch with slightly perturbed ones, round-trip.
    n = 400
    e = np.where(RNG.random(n) < 0.5, 0.0, RNG.uniform(0, 1e-10, n))
    inc = np.choose(RNG.integers(0, 3, n), [np.zeros(n), np.full(n, np.pi),
                                             RNG.uniform(0, 1e-10, n)])
    els = (RNG.uniform(6.6e6, 5e7, n), e, inc, RNG.uniform(0, 6, n), RNG.uniform(0, 6, n),
           RNG.uniform(0, 6, n))
    r, v = elements_to_state(*els, gm_m3_s2=GM)
    dr, dv = _state_error(r, v, *state_to_elements(r, v, GM).to_state(GM))
    assert dr.max() < 1e-9 and dv.max() < 1e-9


def test_anomaly_round_trips():
    e = RNG.uniform(0, 0.999, 5000)
    m = RNG.uniform(-20, 20, 5000)
    big = kepler.mean_to_eccentric_anomaly(m, e)
    np.testing.assert_allclose(kepler.eccentric_to_mean_anomaly(big, e), m, atol=1e-12)
    nu = kepler.mean_to_true_anomaly(m, e)
    assert np.all((nu >= 0) & (nu < 2 * np.pi))
    m_back = kepler.true_to_mean_anomaly(nu, e)
    np.testing.assert_allclose(np.angle(np.exp(1j * (m_back - m))), 0.0, atol=1e-9)
    eh = RNG.uniform(1.0001, 10, 5000)
    mh = RNG.uniform(-50, 50, 5000)
    h = kepler.mean_to_eccentric_anomaly(mh, eh)
    np.testing.assert_allclose(kepler.eccentric_to_mean_anomaly(h, eh), mh, atol=1e-10)
    nu_h = kepler.eccentric_to_true_anomaly(h, eh)
    np.testing.assert_allclose(kepler.true_to_eccentric_anomaly(nu_h, eh), h, rtol=1e-9,
                               atol=1e-9)
    # Circular: all anomalies coincide.
    assert kepler.mean_to_true_anomaly(1.0, 0.0) == pytest.approx(1.0, abs=1e-15)


def test_arrays_equal_per_point_and_broadcast():
    els = _random_elements(5)
    r, v = elements_to_state(*els, gm_m3_s2=GM)
    batch = state_to_elements(r, v, GM)
    for i in range(5):
        ri, vi = elements_to_state(*(x[i] for x in els), gm_m3_s2=GM)
        np.testing.assert_array_equal(ri, r[i])
        one = state_to_elements(r[i], v[i], GM)
        assert isinstance(one, KeplerElements) and np.ndim(one.a_m) == 0
        assert one.nu_rad == batch.nu_rad[i] and batch[i].e == one.e
    # Broadcasting: one orbit, many anomalies; a grid of inclinations x nodes.
    r, v = elements_to_state(7e6, 0.01, 0.5, 0.2, 0.1, np.linspace(0, 6, 11), GM)
    assert r.shape == v.shape == (11, 3)
    r, v = elements_to_state(7e6, 0.01, np.linspace(0, 3, 4)[:, None], np.linspace(0, 6, 5),
                             0.1, 0.0, GM)
    assert r.shape == (4, 5, 3)
    assert state_to_elements(r, v[0, 0], GM).a_m.shape == (4, 5)
    assert set(batch.to_dict()) == {"a_m", "e", "i_rad", "raan_rad", "argp_rad", "nu_rad"}


def test_bad_input():
    with pytest.raises(OutOfDomainError, match=r"e = 1 \(parabola\).*at index 1") as info:
        elements_to_state(7e6, [0.5, 1.0], 0.1, 0, 0, 0, GM)
    assert info.value.field == "e" and info.value.index == 1
    with pytest.raises(OutOfDomainError, match=r"a_m must be > 0 for e < 1 and < 0 for e > 1 at "
                                               r"index 2"):
        elements_to_state([7e6, -7e6, -7e6], [0.1, 1.5, 0.5], 0.1, 0, 0, 0, GM)
    with pytest.raises(OutOfDomainError, match=r"e must be within \[0, inf\]; got -0.1"):
        elements_to_state(7e6, -0.1, 0, 0, 0, 0, GM)
    with pytest.raises(OutOfDomainError, match=r"nu_rad is beyond the asymptote"):
        elements_to_state(-7e6, 2.0, 0, 0, 0, np.radians(150.0), GM)
    with pytest.raises(InputError, match=r"nu_rad must be finite; got nan at index 0"):
        elements_to_state(7e6, 0.1, 0, 0, 0, [np.nan], GM)
    with pytest.raises(InputError, match=r"shapes do not broadcast together: a_m \(2,\), e \(3,\)"):
        elements_to_state([7e6, 8e6], [0.1, 0.2, 0.3], 0, 0, 0, 0, GM)
    with pytest.raises(InputError, match=r"r_m and v_m_s must not be parallel.*at index 1"):
        state_to_elements([[7e6, 0, 0], [7e6, 0, 0]], [[0, 7e3, 0], [1e3, 0, 0]], GM)
    with pytest.raises(InputError, match=r"r_m must be non-zero"):
        state_to_elements([0.0, 0, 0], [0, 7e3, 0], GM)
    with pytest.raises(InputError, match=r"v_m_s must have shape \(\.\.\., 3\)"):
        state_to_elements([7e6, 0, 0], [0, 7e3], GM)
    with pytest.raises(InputError, match=r"gm_m3_s2 must be positive"):
        state_to_elements([7e6, 0, 0], [0, 7e3, 0], -1.0)
