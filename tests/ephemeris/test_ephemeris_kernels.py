"""The two kernels of each ephemeris (compiled ``envcore._ckernels.vfp_position`` and
``cheb_position``, and their numpy fallbacks) against each other, the angle-addition program
against the term-by-term series, the C kernels' input checks, blocks and GIL release.

The published accuracy (analytic against DE405, DE405 against ERFA and jplephem) is checked on
both kernels by tests/ephemeris/test_ephemeris.py.
"""

import numpy as np
import pytest

from envcore import Epoch, _compiled, ephemeris
from envcore.ephemeris import analytic, jpl

RNG = np.random.default_rng(19790601)


def _need_de405():
    pytest.importorskip("de405", reason="DE405 comparisons need the envcore[de405] extra")


def _term_by_term(plan_terms, args_rad, t_1900):
    """sum c sin/cos(m . a) (+ T tc sin/cos(m . a)): the published series, one sine or cosine
    per term, as the tables print them."""
    out = np.zeros(args_rad.shape[0])
    for coef, tcoef, func, mult in plan_terms:
        trig = (np.sin if func == "sin" else np.cos)(args_rad @ mult)
        out += (coef + tcoef * t_1900) * trig
    return out


@pytest.mark.parametrize("body", ["sun", "moon"])
def test_program_equals_term_by_term_series(body):
    # The angle-addition program (products of exp(i a_j)) against one sine/cosine per term,
    # with V&P's tables: each series agrees to 1e-9 arcsec (distance 1e-12 of its unit);
    # the rounding of ~100 chained complex products is ~1e-14 rad per term, times the largest
    # coefficient (22640") ~ 3e-10".
    plan = analytic._PLANS[body]
    days = np.concatenate([RNG.uniform(-73050.0, 73050.0, 3000), [0.0, -3.6e6, 3.6e6]])
    rev = analytic._A0 + np.multiply.outer(days, analytic._A1)
    rev -= np.floor(rev)
    args = rev * 2.0 * np.pi
    t_1900 = days / 36525.0 + 1.0
    base_rev, sums = plan.evaluate_numpy(days)
    tables = {"moon": (analytic._MOON_LON, analytic._MOON_LAT, analytic._MOON_DIST,
                       analytic._MOON_DIST0),
              "sun": (analytic._SUN_LON, [], analytic._SUN_DIST, analytic._SUN_DIST0)}[body]
    lon, lat, dist, dist0 = tables
    # the program folds the removal of the principal nutation (+17.1996" sin(rm)) into lon
    rm = args[:, analytic._IDX["rm"]]
    want_lon = _term_by_term(lon, args, t_1900) - analytic._DPSI0 * np.sin(rm)
    got_lon = sums[0] + t_1900 * sums[1]
    assert np.abs(got_lon - want_lon).max() < 1e-9
    assert np.abs(sums[2] - _term_by_term(lat, args, t_1900)).max() < 1e-9
    assert np.abs(sums[3] - (dist0 + _term_by_term(dist, args, t_1900))).max() < 1e-12
    base = {"moon": "lm", "sun": "ls"}[body]
    np.testing.assert_array_equal(base_rev, rev[:, analytic._IDX[base]])


@pytest.mark.parametrize("body", ["sun", "moon"])
def test_analytic_c_and_numpy_agree(body, ckernels):
    # The same program; the C kernel takes the few sines and cosines (arguments, longitude,
    # latitude, obliquity, precession) from its own polynomial in revolutions, numpy from libm:
    # each within ~2 ulp, observed <= 2e-15 relative in position; bound 1e-14. Epochs over
    # +-200 centuries and at J2000.0 exactly.
    days = np.concatenate([RNG.uniform(-73050.0, 73050.0, 5000), RNG.uniform(-7.3e5, 7.3e5, 500),
                           [0.0, 1e-9, -0.5, 0.25]])
    r_c = analytic._direct(body, days, "c")
    r_n = analytic._direct(body, days, "numpy")
    rel = np.linalg.norm(r_c - r_n, axis=1) / np.linalg.norm(r_n, axis=1)
    assert rel.max() < 1e-14, (int(np.argmax(rel)), rel.max())


def test_analytic_c_blocks(ckernels):
    # Epochs go in blocks of 16 lanes, the last padded: counts at block edges give the same
    # bits as the whole array.
    days = RNG.uniform(-36525.0, 36525.0, 70)
    whole = analytic._direct("moon", days, "c")
    for k in (0, 1, 15, 16, 17, 33):
        part = analytic._direct("moon", days[:k], "c")
        assert part.shape == (k, 3)
        np.testing.assert_array_equal(part, whole[:k])
    np.testing.assert_array_equal(analytic._direct("moon", days[::2], "c"), whole[::2])


def _tdb_cases(eph):
    lo, hi = float(eph.jalpha), float(eph.jomega)
    b1 = np.floor(RNG.uniform(lo, hi - 1.0, 3000)) + 0.5
    b2 = RNG.uniform(-0.5, 0.5, 3000)
    # granule edges (4 and 16 days), the kernel's first and last instants, dense 1 s steps
    edges = lo + 16.0 * np.arange(1, 40)
    b1 = np.concatenate([b1, edges, edges, [lo, hi, hi - 1e-9], np.full(2000, 2461000.5)])
    b2 = np.concatenate([b2, np.zeros(39), np.full(39, -1e-12), [0.0, 0.0, 0.0],
                         np.arange(2000) / 86400.0])
    return b1, b2


@pytest.mark.parametrize("body", ["sun", "moon"])
def test_chebyshev_c_and_numpy_agree(body, ckernels):
    # The same Chebyshev sums in the same order (the numpy fallback's few-granule path sums by
    # einsum in its own order): observed <= 6e-16 relative; bound 1e-14 of |r| and |v|.
    _need_de405()
    eph = jpl.kernel("de405")
    b1, b2 = _tdb_cases(eph)
    p_c, v_c = jpl.geocentric(body, "de405", b1, b2, velocity=True, backend="c")
    p_n, v_n = jpl.geocentric(body, "de405", b1, b2, velocity=True, backend="numpy")
    assert np.all(np.isfinite(p_c)) and np.all(np.isfinite(v_c))
    assert np.abs(p_c - p_n).max() < 1e-14 * np.abs(p_n).max()
    assert np.abs(v_c - v_n).max() < 1e-14 * np.abs(v_n).max()
    np.testing.assert_array_equal(jpl.geocentric(body, "de405", b1, b2, backend="c"), p_c)


def test_sun_with_separate_sun_and_emb_series(monkeypatch):
    # A kernel whose Sun and EMB granules differ takes the three-series path: the same Sun
    # to the rounding of the combined coefficients (3e-5 m x 13 terms; bound 1 mm).
    _need_de405()
    eph = jpl.kernel("de405")
    combined = jpl.series("de405")
    t0, t1 = float(eph.jalpha), float(eph.jomega)
    separate = {"moon": combined["moon"],
                "sun": jpl.Series(eph.load("sun"), t0, (t1 - t0) / eph.load("sun").shape[0]),
                "emb": jpl.Series(eph.load("earthmoon"), t0,
                                  (t1 - t0) / eph.load("earthmoon").shape[0])}
    b1, b2 = _tdb_cases(eph)
    for backend in jpl.BACKENDS:
        want = jpl.geocentric("sun", "de405", b1, b2, velocity=True, backend=backend)
        monkeypatch.setitem(jpl._CACHE, ("series", "de405"), separate)
        got = jpl.geocentric("sun", "de405", b1, b2, velocity=True, backend=backend)
        monkeypatch.setitem(jpl._CACHE, ("series", "de405"), combined)
        assert np.abs(got[0] - want[0]).max() < 1e-3
        assert np.abs(got[1] - want[1]).max() < 1e-9


def test_memoised_moon_is_not_shared_with_the_caller():
    # The Epoch keeps the Moon's series for the Sun; what position() returns is the caller's
    # to modify.
    _need_de405()
    t = Epoch.from_jd(2451545.0 + RNG.uniform(0.0, 3650.0, 50), scale="tt")
    moon = ephemeris.position("moon", t, source="de405")
    moon0 = moon.copy()
    moon[:] = 0.0
    sun = ephemeris.position("sun", t, source="de405")
    fresh = Epoch.from_jd(t.jd2("tt")[0], t.jd2("tt")[1], scale="tt")
    np.testing.assert_array_equal(sun, ephemeris.position("sun", fresh, source="de405"))
    np.testing.assert_array_equal(ephemeris.position("moon", t, source="de405"), moon0)
    r, v = ephemeris.state("moon", t, source="de405")
    r[:] = 0.0
    v[:] = 0.0
    r2, v2 = ephemeris.state("moon", t, source="de405")
    np.testing.assert_array_equal(r2, moon0)
    assert np.all(v2 != 0.0)


def test_backend_selection(request):
    if _compiled.disabled():
        assert analytic.BACKENDS == ("numpy",) and jpl.BACKENDS == ("numpy",)
    else:
        request.getfixturevalue("ckernels")
        assert analytic.BACKEND == "c" and jpl.BACKEND == "c"
    with pytest.raises(ValueError, match="backend must be one of"):
        analytic._direct("sun", np.zeros(3), "numba")
    _need_de405()
    with pytest.raises(ValueError, match="backend must be one of"):
        jpl.geocentric("sun", "de405", np.full(2, 2451545.0), 0.0, backend="numba")


def test_kernel_input_checks(ckernels):
    ck = ckernels
    plan = analytic._PLANS["sun"]
    days, out = np.zeros(4), np.zeros(12)
    good = (plan.a0, plan.a1, plan.ops, plan.acc, plan.consts, plan.base, plan.unit_m)
    ck.vfp_position(*good, days, out)
    assert np.all(np.isfinite(out))
    with pytest.raises(TypeError, match="days must hold float64"):
        ck.vfp_position(*good, days.astype(np.float32), out)
    with pytest.raises(TypeError, match="out must be a C-contiguous, writable float64"):
        ck.vfp_position(*good, days, np.zeros(24)[::2])
    with pytest.raises(ValueError, match="out must hold 3 n = 12 values; got 9"):
        ck.vfp_position(*good, days, out[:9])
    bad_ops = plan.ops.copy()
    bad_ops[0, 1] = plan.n_args + 5                       # a slot not made yet
    with pytest.raises(ValueError, match=r"ops\[0\] must name two earlier slots"):
        ck.vfp_position(plan.a0, plan.a1, bad_ops, *good[3:], days, out)
    bad_acc = plan.acc.copy()
    bad_acc[2, 1] = 4.0                                   # no series 4
    with pytest.raises(ValueError, match=r"acc\[2\] must name a slot, a series 0..3"):
        ck.vfp_position(*good[:3], bad_acc, *good[4:], days, out)
    with pytest.raises(ValueError, match="0 <= base < nargs"):
        ck.vfp_position(*good[:5], len(plan.a0), plan.unit_m, days, out)
    ck.vfp_position(*good, np.zeros(0), np.zeros(0))      # no epochs

    coef = np.zeros((4, 3, 5))
    tdb = np.full(3, 2451545.0)
    res = np.zeros(9)
    args = (coef, 5, 2451540.0, 4.0)
    ck.cheb_position(*args, tdb, np.zeros(3), 1.0, res, 0.0, None, 0.0, None, None)
    with pytest.raises(ValueError, match=r"coef must hold nsets \* 3 \* ncoef values"):
        ck.cheb_position(coef, 7, 2451540.0, 4.0, tdb, np.zeros(3), 1.0, res, 0.0, None, 0.0,
                         None, None)
    with pytest.raises(ValueError, match="ncoef must be within"):
        ck.cheb_position(coef, 1, 2451540.0, 4.0, tdb, np.zeros(3), 1.0, res, 0.0, None, 0.0,
                         None, None)
    with pytest.raises(ValueError, match="span must be positive"):
        ck.cheb_position(coef, 5, 2451540.0, 0.0, tdb, np.zeros(3), 1.0, res, 0.0, None, 0.0,
                         None, None)
    with pytest.raises(ValueError, match="tdb2 must hold n = 3 values like tdb1; got 2"):
        ck.cheb_position(*args, tdb, np.zeros(2), 1.0, res, 0.0, None, 0.0, None, None)
    with pytest.raises(ValueError, match="add must hold 3 n = 9 values; got 3"):
        ck.cheb_position(*args, tdb, np.zeros(3), 1.0, res, 0.0, None, 0.0, np.zeros(3), None)
    with pytest.raises(ValueError, match="add_v needs vel"):
        ck.cheb_position(*args, tdb, np.zeros(3), 1.0, res, 0.0, None, 0.0, None, np.zeros(9))
    # non-finite dates (which Epoch never gives) read inside the table and give NaN
    ck.cheb_position(*args, np.array([np.nan, np.inf, -np.inf]), np.zeros(3), 1.0, res, 0.0,
                     None, 0.0, None, None)
    assert np.all(np.isnan(res))
    with pytest.raises(TypeError, match="vel must be a C-contiguous, writable float64"):
        ck.cheb_position(*args, tdb, np.zeros(3), 1.0, res, 0.0, b"x" * 72, 0.0, None, None)


def test_kernels_release_the_gil(ckernels):
    # While one long vfp_position call (the Moon at 1.5e6 epochs) runs in a worker thread, the
    # main thread sees its output half written: impossible if the call held the GIL
    # (tests/gil_probe.py). No time is measured.
    from gil_probe import seen_mid_call
    ck = ckernels
    plan = analytic._PLANS["moon"]
    days = RNG.uniform(-36525.0, 36525.0, 1_500_000)
    out = np.empty(3 * days.size)

    def work():
        ck.vfp_position(plan.a0, plan.a1, plan.ops, plan.acc, plan.consts, plan.base,
                        plan.unit_m, days, out)

    assert seen_mid_call(work, out)
    assert np.all(np.isfinite(out))
