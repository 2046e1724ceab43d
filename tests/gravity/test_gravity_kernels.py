"""The two spherical-harmonic gravity kernels (compiled ``envcore._ckernels.sh_gravity`` and
the numpy fallback in ``envcore.gravity._harmonics``) against each other, on the axis and at
the poles, and the C kernel's input checks, GIL release and selection.

The published values (J2, zonal6, Somigliana normal gravity, gradient of the potential) are
checked on both kernels by tests/gravity/test_gravity.py.
"""
import importlib

import numpy as np
import pytest

from envcore import _compiled, gravity

harmonics = importlib.import_module("envcore.gravity._harmonics")
RNG = np.random.default_rng(20261213)


def _points(n, r_lo=6.36e6, r_hi=4.3e7):
    v = RNG.normal(size=(n, 3))
    v /= np.linalg.norm(v, axis=1)[:, None]
    return v * RNG.uniform(r_lo, r_hi, n)[:, None]


def _axis_and_poles():
    """On the axis, 1e-9 m and 1e-300 m off it, 1 mm off it, and 1e-6 deg from the poles at
    the surface and in orbit."""
    b = 6356752.3142
    pts = [[0.0, 0.0, b], [0.0, 0.0, -b], [0.0, 0.0, 4.2e7], [0.0, 0.0, -7e6],
           [1e-9, 0.0, 7e6], [1e-300, 0.0, b], [0.0, -1e-9, -b], [1e-3, 1e-3, 6.6e6]]
    for r in (b, 7e6, 4.2e7):
        for lon in np.radians([0.0, 45.0, 135.0, -100.0]):
            e = np.radians(1e-6)
            for zs in (1.0, -1.0):
                pts.append([r * np.sin(e) * np.cos(lon), r * np.sin(e) * np.sin(lon),
                            zs * r * np.cos(e)])
    return np.array(pts)


@pytest.mark.parametrize("coefficients,n,m", [
    ("egm2008", 0, 0), ("egm2008", 1, 1), ("egm2008", 2, 0), ("egm2008", 9, 4),
    ("egm2008", 8, 8), ("egm2008", 70, 70), ("egm2008", 120, 120), ("egm96", 180, 30),
    ("egm96", 360, 360)])
def test_c_and_numpy_agree_to_1e13(coefficients, n, m, ckernels):
    # The same sums of the same coefficients in a different order (the numpy kernel sums over
    # degree by BLAS products): they agree to a few ulp of |a| and |U|, observed <= 1e-15
    # relative; 1e-13 leaves room for the summation order at degree 360.
    field = gravity.get_field(coefficients)
    r = np.concatenate([_points(300 if n > 200 else 1000), _axis_and_poles()])
    a_c, u_c = harmonics.evaluate(field, r, n, m, potential=True, backend="c")
    a_n, u_n = harmonics.evaluate(field, r, n, m, potential=True, backend="numpy")
    assert np.all(np.isfinite(a_c)) and np.all(np.isfinite(u_c))
    rel_a = np.linalg.norm(a_c - a_n, axis=1) / np.linalg.norm(a_n, axis=1)
    assert rel_a.max() < 1e-13, (int(np.argmax(rel_a)), rel_a.max())
    assert np.max(np.abs(u_c / u_n - 1.0)) < 1e-13
    # without the potential the C kernel runs its 6-sum version: the same acceleration
    np.testing.assert_array_equal(harmonics.evaluate(field, r, n, m, backend="c"), a_c)


def test_c_kernel_blocks_and_shapes(ckernels):
    # Points go in blocks of 8 or 16 lanes, the last one padded: every count near a block
    # boundary gives the per-point results, and shapes are kept.
    field = gravity.get_field("egm2008")
    r = _points(70)
    whole = harmonics.evaluate(field, r, 12, 12, backend="c")
    for k in (0, 1, 7, 8, 9, 15, 16, 17, 33):
        part = harmonics.evaluate(field, r[:k], 12, 12, backend="c")
        assert part.shape == (k, 3)
        np.testing.assert_array_equal(part, whole[:k])
    grid = harmonics.evaluate(field, r[:12].reshape(3, 4, 3), 12, 12, potential=True,
                              backend="c")
    assert grid[0].shape == (3, 4, 3) and grid[1].shape == (3, 4)
    one = harmonics.evaluate(field, r[5], 12, 12, backend="c")
    assert one.shape == (3,)
    np.testing.assert_array_equal(one, whole[5])
    # a non-contiguous input (every other point) is copied, not misread
    np.testing.assert_array_equal(harmonics.evaluate(field, r[::2], 12, 12, backend="c"),
                                  whole[::2])


def test_kernel_input_checks(ckernels):
    ck = ckernels
    field = gravity.get_field("egm2008")
    table, sect, jrows, kcols = harmonics._ctable(field, 4, 4, False)
    r, acc = np.zeros(6) + 7e6, np.zeros(6)
    args = (jrows, kcols, field.radius_m, field.gm_m3_s2)
    ck.sh_gravity(table, sect, *args, r, acc, None)
    assert np.all(np.isfinite(acc))
    with pytest.raises(TypeError, match="table must hold float64"):
        ck.sh_gravity(table.astype(np.float32), sect, *args, r, acc, None)
    with pytest.raises(TypeError, match="acc must be a C-contiguous, writable float64"):
        ck.sh_gravity(table, sect, *args, r, np.zeros(12)[::2], None)
    with pytest.raises(ValueError, match=r"table must hold 21 rows of 10 values .*with pot"):
        ck.sh_gravity(table, sect, *args, r, acc, np.zeros(2))
    with pytest.raises(ValueError, match="sect must hold kcols = 6 values; got 5"):
        ck.sh_gravity(table, sect[:5], *args, r, acc, None)
    with pytest.raises(ValueError, match="r_m must hold 3 n values; got 5"):
        ck.sh_gravity(table, sect, *args, r[:5], acc, None)
    with pytest.raises(ValueError, match="acc must hold 3 n = 6 values; got 3"):
        ck.sh_gravity(table, sect, *args, r, acc[:3], None)
    with pytest.raises(ValueError, match="pot must hold n = 2 values; got 3"):
        t8 = harmonics._ctable(field, 4, 4, True)[0]
        ck.sh_gravity(t8, sect, *args, r, acc, np.zeros(3))
    with pytest.raises(ValueError, match="need 1 <= kcols <= jrows"):
        ck.sh_gravity(table, sect, 3, kcols, *args[2:], r, acc, None)
    with pytest.raises(ValueError, match="radius_m must be positive"):
        ck.sh_gravity(table, sect, jrows, kcols, 0.0, field.gm_m3_s2, r, acc, None)
    ck.sh_gravity(table, sect, *args, np.zeros(0), np.zeros(0), None)     # no points


def test_backend_selection(request):
    # The compiled kernel is the default whenever the extension imports (and is not
    # disabled); asking for it when it is missing names the reason.
    if _compiled.disabled():
        assert harmonics.BACKEND == "numpy" and harmonics.BACKENDS == ("numpy",)
        with pytest.raises(ValueError, match="not built or is disabled"):
            harmonics.evaluate(gravity.get_field("egm2008"), np.ones((1, 3)) * 7e6, 2, 2,
                               backend="c")
    else:
        request.getfixturevalue("ckernels")
        assert harmonics.BACKEND == "c" and harmonics.BACKENDS == ("c", "numpy")
    with pytest.raises(ValueError, match="backend must be one of"):
        harmonics.evaluate(gravity.get_field("egm2008"), np.ones((1, 3)) * 7e6, 2, 2,
                           backend="numba")


def test_kernel_releases_the_gil(ckernels):
    # While one long sh_gravity call (degree 120 at 3e4 points, ~0.1-0.5 s) runs in a worker
    # thread, the main thread sees its output half written: impossible if the call held the
    # GIL (tests/gil_probe.py). No time is measured.
    from gil_probe import seen_mid_call
    ck = ckernels
    field = gravity.get_field("egm2008")
    table, sect, jrows, kcols = harmonics._ctable(field, 120, 120, False)
    r = _points(30_000).ravel()
    acc = np.empty_like(r)

    def work():
        ck.sh_gravity(table, sect, jrows, kcols, field.radius_m, field.gm_m3_s2, r, acc, None)

    assert seen_mid_call(work, acc)
    assert np.all(np.isfinite(acc))
