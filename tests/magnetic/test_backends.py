"""Both WMM synthesis paths (compiled ``envcore._ckernels`` and the numpy fallback) against NOAA's
test values, against each other, at the poles and against a dipole; the C kernel's input checks.

Published values: tests/reference/wmm2025_test_values.csv and wmm2015_test_values.csv (NOAA/NCEI
WMM reports' test-value tables, verbatim with their provenance lines).
"""
import importlib
from pathlib import Path

import numpy as np
import pytest

from envcore import _compiled, magnetic
from envcore.constants import WGS84_A_M, WGS84_E2

synth = importlib.import_module("envcore.magnetic._synthesis")
REF = Path(__file__).parents[1] / "reference"
NT_TOL = 0.1          # the published rounding of the components (0.1 nT) ...
DEG_TOL = 0.01        # ... and of the angles (0.01 deg), as in test_wmm.py


@pytest.fixture(params=["c", "numpy"])
def backend(request, monkeypatch):
    if request.param == "c":
        request.getfixturevalue("ckernels")
    monkeypatch.setattr(synth, "BACKEND", request.param)
    return request.param


def _table(name):
    lines = [ln for ln in (REF / name).read_text().splitlines() if ln and not ln.startswith("#")]
    header = lines[0].split(",")
    data = np.array([[float(x) for x in ln.split(",")] for ln in lines[1:]])
    return {k: data[:, i] for i, k in enumerate(header)}


@pytest.mark.parametrize("model, rows, check_gv", [("wmm2025", slice(None), False),
                                                   ("wmm2015", slice(0, 12), True)])
def test_noaa_test_values(backend, model, rows, check_gv):
    # Which rows and columns, and why, as in test_wmm.py: WMM2025's table has no grid variation;
    # WMM2015's 13th row is not reproduced by the WMM2015 coefficients.
    d = {k: v[rows] for k, v in _table(f"{model}_test_values.csv").items()}
    f = magnetic.field(model, d["lat"], d["lon"], d["alt"] * 1000.0, decimal_year=d["date"])
    for attr, col in (("north_nT", "x"), ("east_nT", "y"), ("down_nT", "z"),
                      ("horizontal_nT", "h"), ("total_nT", "f")):
        err = np.abs(getattr(f, attr) - d[col])
        assert err.max() < NT_TOL, (backend, model, attr, int(np.argmax(err)), err.max())
    cols = [("inclination_deg", "incl"), ("declination_deg", "decl")]
    if check_gv:
        cols.append(("grid_variation_deg", "gv"))
    for attr, col in cols:
        err = np.abs((getattr(f, attr) - d[col] + 180.0) % 360.0 - 180.0)
        assert err.max() < DEG_TOL, (backend, model, attr, int(np.argmax(err)), err.max())


_NT = ("north_nT", "east_nT", "down_nT", "horizontal_nT", "total_nT", "north_rate_nT_yr",
       "east_rate_nT_yr", "down_rate_nT_yr", "horizontal_rate_nT_yr", "total_rate_nT_yr",
       "b_ned_nT", "b_ecef_nT", "b_eci_nT")
_DEG = ("inclination_deg", "declination_deg", "grid_variation_deg", "inclination_rate_deg_yr",
        "declination_rate_deg_yr")


def test_c_and_numpy_agree(monkeypatch, ckernels):
    # Two float64 evaluations of the same sums in different orders, and the same element
    # formulas (C's atan2 vs numpy's, the ECI rotation as einsum vs in C): they agree to
    # ~1e-10 nT (1e-15 of a 6e4 nT field); 1e-7 nT, 1e-7 nT/yr and 1e-9 deg (deg/yr) leave
    # room for the rounding. Every output, on one epoch, per-point epochs and the model chosen
    # per point ("wmm": several models gathered by index).
    rng = np.random.default_rng(11)
    n = 20_000
    lat, lon = rng.uniform(-90, 90, n), rng.uniform(-180, 180, n)
    lat[:4] = [90.0, -90.0, 89.9999999, -89.9999999]
    lat[4:8], lon[4:8] = [55.0, -55.0, 54.999, -54.999], [180.0, -180.0, 3.0, -177.0]
    alt, year = rng.uniform(-1000, 850e3, n), rng.uniform(2025.0, 2029.99, n)
    t = 2015.0 + (np.arange(n) % 30) * 0.5                    # WMM2015, 2020 and 2025
    out = {}
    for b in ("c", "numpy"):
        monkeypatch.setattr(synth, "BACKEND", b)
        out[b] = (magnetic.field("wmm2025", lat, lon, alt, decimal_year=year, rotation=None),
                  magnetic.field("wmm2025", lat, lon, alt, decimal_year=2027.25),
                  magnetic.field("wmm2025", lat, lon, alt, decimal_year=2027.25,
                                 secular_variation=False, rotation="era"),
                  magnetic.field("wmm", lat, lon, alt, decimal_year=t, rotation=None),
                  magnetic.field("wmm", lat[:50], lon[:50], alt[:50], decimal_year=2021.5))
    for fc, fn in zip(out["c"], out["numpy"], strict=True):
        for name in _NT + _DEG:
            vc, vn = getattr(fc, name), getattr(fn, name)
            if vn is None:
                assert vc is None, name
                continue
            assert np.shape(vc) == np.shape(vn), name
            tol = 1e-7 if name in _NT else 1e-9
            if name.startswith(("declination", "grid")):   # angles: compare modulo 360 deg
                vc = (np.asarray(vc) - vn + 180.0) % 360.0 - 180.0 + vn
            np.testing.assert_allclose(vc, vn, rtol=0, atol=tol, err_msg=name)
        assert np.all(np.asarray(fc.model) == np.asarray(fn.model))


def test_elements_kernel_input_checks(ckernels):
    ck = ckernels
    m, n = 4, 6
    pts = [np.full(m, 0.5)] * 6
    b1, b2 = np.ones((1, 3, m)), np.ones((2, 3, m))
    outs = (np.empty((8, n)), np.empty((n, 3)), np.empty((n, 3)))
    ck.wmm_elements(b1, None, *pts, WGS84_E2, False, 2, *outs, None, None)
    np.testing.assert_array_equal(outs[1][2:], 1.0)            # NED = the field, at 2..5
    np.testing.assert_allclose(outs[0][3, 2:], np.sqrt(2.0))   # H
    with pytest.raises(ValueError, match=r"b must hold 3 m .* needed with dt or rates"):
        ck.wmm_elements(b1, np.zeros(m), *pts, WGS84_E2, False, 0, *outs, None, None)
    with pytest.raises(ValueError, match=r"scal must hold 15 x n = 90 values \(with rates\)"):
        ck.wmm_elements(b2, None, *pts, WGS84_E2, True, 0, *outs, None, None)
    with pytest.raises(ValueError, match=r"points first\.\.first\+m-1 = 3\.\.6 are outside"):
        ck.wmm_elements(b1, None, *pts, WGS84_E2, False, 3, *outs, None, None)
    with pytest.raises(ValueError, match="lon_deg has 3 values, sphi has 4"):
        ck.wmm_elements(b1, None, *pts[:5], np.zeros(3), WGS84_E2, False, 0, *outs, None, None)
    with pytest.raises(ValueError, match="give both rot and eci, or neither"):
        ck.wmm_elements(b1, None, *pts, WGS84_E2, False, 0, *outs, np.eye(3), None)
    with pytest.raises(ValueError, match="rot must hold 9 values"):
        ck.wmm_elements(b1, None, *pts, WGS84_E2, False, 0, *outs, np.eye(2), np.empty((n, 3)))
    with pytest.raises(TypeError, match="ned must be a C-contiguous, writable float64"):
        ck.wmm_elements(b1, None, *pts, WGS84_E2, False, 0, outs[0], np.empty((n, 6))[:, ::2],
                        outs[2], None, None)


def _kernel_at(ck, g, h, lat_deg, lon_deg, alt_m, *, nmax=12, a_ref=6371200.0,
               ell=(WGS84_A_M, WGS84_E2), exact_pole=False):
    lat, lon = np.radians(np.atleast_1d(lat_deg)), np.radians(np.atleast_1d(lon_deg))
    sphi, cphi = np.sin(lat), np.cos(lat)
    if exact_pole:
        sphi, cphi = np.sign(lat_deg) * np.ones_like(lat), np.zeros_like(lat)
    hgt = np.broadcast_to(np.asarray(alt_m, dtype=float), lat.shape).copy()
    g = np.ascontiguousarray(np.reshape(g, (-1, nmax + 1, nmax + 1)), dtype=float)
    h = np.ascontiguousarray(np.reshape(h, (-1, nmax + 1, nmax + 1)), dtype=float)
    out = np.empty((g.shape[0], 3, lat.size))
    ck.wmm_synthesis(g, h, nmax, a_ref, *ell, sphi, cphi, np.sin(lon), np.cos(lon), hgt, out)
    return out


def test_exact_poles_take_the_limit(ckernels):
    # cos(phi') = 0 exactly: the east component is the 0/0 limit, computed as NOAA's
    # MAG_SummationSpecial does. It equals the field 1e-6 deg away (the field changes there
    # by ~1e-3 nT; 0.01 nT bound) and the numpy path's limit at the same points.
    ck = ckernels
    c = magnetic.coefficients("wmm2025")
    for lat in (90.0, -90.0):
        lon = np.array([0.0, 30.0, -120.0, 179.0])
        pole = _kernel_at(ck, c.g, c.h, np.full(4, lat), lon, 5e3, exact_pole=True)[0]
        near = _kernel_at(ck, c.g, c.h, np.full(4, lat - np.sign(lat) * 1e-6), lon, 5e3)[0]
        assert np.all(np.isfinite(pole))
        np.testing.assert_allclose(pole, near, rtol=0, atol=0.01)
        ref = synth.NumpySynthesis([(c.g, c.h)]).evaluate(
            np.full(4, np.sign(lat)), np.zeros(4), np.sin(np.radians(lon)),
            np.cos(np.radians(lon)), np.full(4, 5e3))[0]
        np.testing.assert_allclose(pole, ref, rtol=0, atol=1e-8)


def test_dipole_closed_form(ckernels):
    # Degree 1 on a sphere (e^2 = 0, ellipsoid radius = a): with P10 = sin(phi), P11 = cos(phi),
    # the WMM report's eqs. 10-12 give X = (a/r)^3 (-g10 cos(phi) + (g11 cos(l) + h11 sin(l))
    # sin(phi)), Y = (a/r)^3 (g11 sin(l) - h11 cos(l)), Z = -2 (a/r)^3 (g10 sin(phi) + (g11
    # cos(l) + h11 sin(l)) cos(phi)). Exact formulas: agreement to float64 rounding (1e-9 nT).
    ck = ckernels
    g, h = np.zeros((2, 2)), np.zeros((2, 2))
    g[1, 0], g[1, 1], h[1, 1] = -29351.8, -1410.8, 4545.4
    a = 6371200.0
    lat = np.array([-90.0, -45.0, 0.0, 12.5, 60.0, 90.0])
    lon = np.array([0.0, 37.0, -100.0, 180.0, 250.0, 45.0])
    hgt = 1.5e6
    got = _kernel_at(ck, g, h, lat, lon, hgt, nmax=1, a_ref=a, ell=(a, 0.0))[0]
    ph, la, q3 = np.radians(lat), np.radians(lon), (a / (a + hgt)) ** 3
    c1 = g[1, 1] * np.cos(la) + h[1, 1] * np.sin(la)
    want = q3 * np.array([-g[1, 0] * np.cos(ph) + c1 * np.sin(ph),
                          g[1, 1] * np.sin(la) - h[1, 1] * np.cos(la) + 0 * ph,
                          -2.0 * (g[1, 0] * np.sin(ph) + c1 * np.cos(ph))])
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-9)
    # and at the exact poles, through the special sum
    pole = _kernel_at(ck, g, h, lat[[0, -1]], lon[[0, -1]], hgt, nmax=1, a_ref=a, ell=(a, 0.0),
                      exact_pole=True)[0]
    np.testing.assert_allclose(pole, want[:, [0, -1]], rtol=0, atol=1e-9)


def test_kernel_input_checks(ckernels):
    ck = ckernels
    z = np.zeros((1, 13, 13))
    pts = [np.zeros(3)] * 5
    args = (12, 6371200.0, WGS84_A_M, WGS84_E2)
    with pytest.raises(TypeError, match="g must hold float64"):
        ck.wmm_synthesis(z.astype(np.float32), z, *args, *pts, np.zeros(9))
    with pytest.raises(TypeError, match="out must be a C-contiguous, writable float64"):
        ck.wmm_synthesis(z, z, *args, *pts, np.zeros(18)[::2])
    with pytest.raises(ValueError, match="h_m has 4 values, sphi has 3"):
        ck.wmm_synthesis(z, z, *args, *pts[:4], np.zeros(4), np.zeros(9))
    with pytest.raises(ValueError, match="out must hold nsets \\* 3 \\* n = 9 values; got 8"):
        ck.wmm_synthesis(z, z, *args, *pts, np.zeros(8))
    with pytest.raises(ValueError, match="nmax must be within \\[1, 16\\]"):
        ck.wmm_synthesis(z, z, 17, *args[1:], *pts, np.zeros(9))
    with pytest.raises(ValueError, match="g and h must each hold nsets"):
        ck.wmm_synthesis(z, np.zeros((2, 13, 13)), *args, *pts, np.zeros(9))
    ck.wmm_synthesis(z, z, *args, *[np.zeros(0)] * 5, np.zeros(0))    # no points: no work


def test_backend_selection(request):
    # The compiled path is the default whenever the extension imports (and is not disabled).
    if _compiled.disabled():
        assert synth.BACKEND == "numpy" and "c" not in synth.BACKENDS
    else:
        request.getfixturevalue("ckernels")
        assert synth.BACKEND == "c" and synth.Synthesis is synth.CSynthesis
    assert synth.BACKENDS["numpy"] is synth.NumpySynthesis


def test_kernel_releases_the_gil(ckernels):
    # While one long wmm_synthesis call (8 sets x 3e5 points, ~0.2-1 s) runs in a worker
    # thread, the main thread sees its output half written: impossible if the call held the
    # GIL (tests/gil_probe.py). No time is measured.
    from gil_probe import seen_mid_call
    ck = ckernels
    c = magnetic.coefficients("wmm2025")
    n = 300_000
    rng = np.random.default_rng(2)
    lat, lon = np.radians(rng.uniform(-90, 90, n)), np.radians(rng.uniform(-180, 180, n))
    pts = [np.sin(lat), np.cos(lat), np.sin(lon), np.cos(lon), rng.uniform(0, 8e5, n)]
    g, h = np.repeat(c.g[None], 8, axis=0), np.repeat(c.h[None], 8, axis=0)
    out = np.empty((8, 3, n))

    def work():
        ck.wmm_synthesis(g, h, 12, 6371200.0, WGS84_A_M, WGS84_E2, *pts, out)

    assert seen_mid_call(work, out)
    assert np.all(np.isfinite(out))
