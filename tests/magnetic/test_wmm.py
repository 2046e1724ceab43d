"""WMM against NOAA's official test values, plus frames, rates, shapes, model choice, errors.

Published values: tests/reference/wmm2025_test_values.csv and wmm2015_test_values.csv (NOAA/NCEI
WMM reports' test-value tables, verbatim with their provenance lines).
"""
from pathlib import Path

import numpy as np
import pytest

from envcore import (
    DataUnavailableError,
    Epoch,
    InputError,
    OutOfDomainError,
    UnknownModelError,
    magnetic,
)
from envcore.geodesy import ned_basis
from envcore.rotation import itrs_to_gcrs

REF = Path(__file__).parents[1] / "reference"

# The required bounds, which are the published rounding: components to 0.1 nT and angles to
# 0.01 deg (a correct synthesis differs from the table by at most half of that).
NT_TOL = 0.1
DEG_TOL = 0.01


def _table(name):
    lines = [ln for ln in (REF / name).read_text().splitlines() if ln and not ln.startswith("#")]
    header = lines[0].split(",")
    data = np.array([[float(x) for x in ln.split(",")] for ln in lines[1:]])
    return {k: data[:, i] for i, k in enumerate(header)}


def _angle_diff(a, b):
    return (np.asarray(a) - b + 180.0) % 360.0 - 180.0


def _check_table(model, d, check_gv):
    f = magnetic.field(model, d["lat"], d["lon"], d["alt"] * 1000.0, decimal_year=d["date"])
    for attr, col in (("north_nT", "x"), ("east_nT", "y"), ("down_nT", "z"),
                      ("horizontal_nT", "h"), ("total_nT", "f")):
        err = np.abs(getattr(f, attr) - d[col])
        assert err.max() < NT_TOL, (model, attr, int(np.argmax(err)), err.max())
    cols = [("inclination_deg", "incl"), ("declination_deg", "decl")]
    if check_gv:
        cols.append(("grid_variation_deg", "gv"))
    for attr, col in cols:
        err = np.abs(_angle_diff(getattr(f, attr), d[col]))
        assert err.max() < DEG_TOL, (model, attr, int(np.argmax(err)), err.max())


def test_wmm2025_official_test_values():
    # 100 points 2025.0-2029.5, 0-98 km, pole to pole. The table's grid-variation column is 0
    # throughout (not published for WMM2025), so it is not compared.
    _check_table("wmm2025", _table("wmm2025_test_values.csv"), check_gv=False)


def test_official_test_values_through_the_threaded_split():
    # a batch above magnetic._SPLIT_MIN_POINTS is shared between threads (when the compiled
    # kernels are built and the machine has two cores): NOAA's 100 points repeated 500 times,
    # each copy to the same published rounding, and every copy identical to the first
    d = _table("wmm2025_test_values.csv")
    reps = magnetic._SPLIT_MIN_POINTS // len(d["lat"]) + 100
    big = {k: np.tile(v, reps) for k, v in d.items()}
    _check_table("wmm2025", big, check_gv=False)
    f = magnetic.field("wmm2025", big["lat"], big["lon"], big["alt"] * 1000.0,
                       decimal_year=big["date"])
    n = len(d["lat"])
    np.testing.assert_array_equal(f.total_rate_nT_yr.reshape(reps, n),
                                  np.tile(f.total_rate_nT_yr[:n], (reps, 1)))


def test_wmm2015_official_test_values():
    d = _table("wmm2015_test_values.csv")
    # The first 12 rows are the WMM2015 report's test-value table (2015.0 and 2017.5, 0 and
    # 100 km), grid variation included. The 13th row (2015.21096, 44.5364 N 109.0461 W) is not
    # reproduced by the WMM2015 coefficients (nor by the 2019 WMM2015v2 ones): pygeomag, a port
    # of NOAA's own C code, gives the same X, Y, Z as envcore, 1.5, -0.5 and -1.8 nT away from
    # that row. It comes from a different computation and is left out.
    rows = {k: v[:12] for k, v in d.items()}
    _check_table("wmm2015", rows, check_gv=True)


def test_wmm2010_and_wmm2020_agree_with_pygeomag():
    # No published table for these two here; pygeomag (a port of NOAA's legacy WMM C code, used
    # per point) is an independent implementation. Both work in float64 from the same file:
    # they agree to ~1e-9 relative, so 1e-4 nT is a generous bound.
    pygeomag = pytest.importorskip("pygeomag")
    rng = np.random.default_rng(5)
    for model, y0 in (("wmm2010", 2010.0), ("wmm2020", 2020.0)):
        geo = pygeomag.GeoMag(coefficients_file=f"wmm/WMM_{int(y0)}.COF")
        lat = rng.uniform(-89.9, 89.9, 8)
        lon = rng.uniform(-180, 180, 8)
        alt_km = rng.uniform(-1, 850, 8)
        year = y0 + rng.uniform(0, 4.99, 8)
        f = magnetic.field(model, lat, lon, alt_km * 1000.0, decimal_year=year)
        for i in range(8):
            r = geo.calculate(glat=lat[i], glon=lon[i], alt=alt_km[i], time=year[i],
                              allow_date_outside_lifespan=True)
            assert abs(f.north_nT[i] - r.x) < 1e-4
            assert abs(f.east_nT[i] - r.y) < 1e-4
            assert abs(f.down_nT[i] - r.z) < 1e-4


def test_secular_variation_is_the_time_derivative():
    # The WMM is linear in time, so a central difference of the field over +-0.1 yr equals the
    # rates to rounding; the derived rates (H, F, I, D) are first-order: their difference over
    # +-0.001 yr matches to ~1e-6 of the rate (curvature), well inside 1e-3 nT/yr, 1e-5 deg/yr.
    lat, lon, alt = np.array([45.0, -70.0, 10.0]), np.array([10.0, 150.0, -60.0]), 1e5
    f = magnetic.field("wmm2025", lat, lon, alt, decimal_year=2027.0)
    d = 0.1
    hi = magnetic.field("wmm2025", lat, lon, alt, decimal_year=2027.0 + d)
    lo = magnetic.field("wmm2025", lat, lon, alt, decimal_year=2027.0 - d)
    for comp in ("north", "east", "down"):
        fd = (getattr(hi, comp + "_nT") - getattr(lo, comp + "_nT")) / (2 * d)
        np.testing.assert_allclose(getattr(f, comp + "_rate_nT_yr"), fd, atol=1e-8)
    d = 0.001
    hi = magnetic.field("wmm2025", lat, lon, alt, decimal_year=2027.0 + d)
    lo = magnetic.field("wmm2025", lat, lon, alt, decimal_year=2027.0 - d)
    for name, tol in (("horizontal", 1e-3), ("total", 1e-3)):
        fd = (getattr(hi, name + "_nT") - getattr(lo, name + "_nT")) / (2 * d)
        np.testing.assert_allclose(getattr(f, name + "_rate_nT_yr"), fd, atol=tol)
    for name in ("inclination", "declination"):
        fd = (getattr(hi, name + "_deg") - getattr(lo, name + "_deg")) / (2 * d)
        np.testing.assert_allclose(getattr(f, name + "_rate_deg_yr"), fd, atol=1e-5)


def test_per_point_epochs_equal_scalar_epochs_and_array_equals_points():
    rng = np.random.default_rng(1)
    lat, lon = rng.uniform(-90, 90, 5000), rng.uniform(-180, 360, 5000)
    alt, year = rng.uniform(-1000, 850000, 5000), rng.uniform(2025.0, 2029.99, 5000)
    f = magnetic.field("wmm2025", lat, lon, alt, decimal_year=year)
    for i in (0, 1234, 4999):
        p = magnetic.field("wmm2025", lat[i], lon[i], alt[i], decimal_year=year[i])
        assert np.ndim(p.total_nT) == 0 and p.b_ecef_nT.shape == (3,)
        for name in ("north_nT", "east_nT", "down_nT", "declination_deg",
                     "down_rate_nT_yr"):
            assert abs(getattr(p, name) - getattr(f, name)[i]) < 1e-7, name
    # one epoch for all points, without rates: the same field
    g = magnetic.field("wmm2025", lat[:100], lon[:100], alt[:100], decimal_year=2026.0,
                       secular_variation=False)
    h = magnetic.field("wmm2025", lat[:100], lon[:100], alt[:100],
                       decimal_year=np.full(100, 2026.0))
    assert g.north_rate_nT_yr is None
    np.testing.assert_allclose(g.b_ned_nT, h.b_ned_nT, atol=1e-7)


def test_broadcasting_shapes():
    f = magnetic.field("wmm2020", np.array([[10.0], [20.0]]), np.array([0.0, 30.0, 60.0]),
                       1000.0, "2022-03-01T00:00:00Z")
    assert f.north_nT.shape == (2, 3)
    assert f.b_ned_nT.shape == f.b_ecef_nT.shape == f.b_eci_nT.shape == (2, 3, 3)
    assert f[1, 2].total_nT == f.total_nT[1, 2]


def test_frames():
    lat, lon, alt = np.array([52.0, -33.0, 89.0]), np.array([13.0, 151.0, -40.0]), 400e3
    t = Epoch("2026-03-20T12:00:00Z")
    f = magnetic.field("wmm2025", lat, lon, alt, t)
    # ECEF = M^T b_ned with the geodesy module's NED basis; |B| is frame-free
    want = np.einsum("...ji,...j->...i", ned_basis(lat, lon), f.b_ned_nT)
    np.testing.assert_allclose(f.b_ecef_nT, want, atol=1e-8)
    np.testing.assert_allclose(np.linalg.norm(f.b_eci_nT, axis=-1), f.total_nT, rtol=1e-12)
    np.testing.assert_allclose(f.b_eci_nT, itrs_to_gcrs(f.b_ecef_nT, t), atol=1e-8)


def test_poles_are_finite_and_continuous():
    # At the geographic poles the east component needs P_nm / cos(phi'), a 0/0 limit: the
    # synthesis keeps it exact. 1e-5 deg from the pole the field changes by < 0.01 nT.
    for lat in (90.0, -90.0):
        f = magnetic.field("wmm2025", lat, 30.0, 0.0, decimal_year=2026.0)
        g = magnetic.field("wmm2025", lat - np.sign(lat) * 1e-5, 30.0, 0.0,
                           decimal_year=2026.0)
        assert np.all(np.isfinite(f.b_ned_nT))
        np.testing.assert_allclose(f.b_ned_nT, g.b_ned_nT, atol=0.01)


def test_grid_variation_polar_definition():
    f = magnetic.field("wmm2025", [70.0, -70.0], [100.0, 100.0], 0.0, decimal_year=2026.0)
    assert abs(_angle_diff(f.grid_variation_deg[0], f.declination_deg[0] - 100.0)) < 1e-9
    assert abs(_angle_diff(f.grid_variation_deg[1], f.declination_deg[1] + 100.0)) < 1e-9
    # on a UTM central meridian (here 3 E) the grid and true north coincide
    g = magnetic.field("wmm2025", 40.0, 3.0, 0.0, decimal_year=2026.0)
    assert abs(g.grid_variation_deg - g.declination_deg) < 1e-9


def test_automatic_model_by_epoch():
    years = np.array([2012.0, 2016.5, 2024.999, 2025.0, 2029.9])
    f = magnetic.field("wmm", 40.0, -105.0, 1600.0, decimal_year=years)
    assert list(f.model) == ["wmm2010", "wmm2015", "wmm2020", "wmm2025", "wmm2025"]
    for i, name in enumerate(f.model):
        one = magnetic.field(name, 40.0, -105.0, 1600.0, decimal_year=years[i])
        assert abs(one.down_nT - f.down_nT[i]) < 1e-7
    assert magnetic.field("wmm", 0.0, 0.0, 0.0, "2027-01-01").model == "wmm2025"


def test_errors_name_the_fix():
    with pytest.raises(UnknownModelError, match="unknown magnetic model 'igrf'.*wmm2025"):
        magnetic.field("igrf", 0.0, 0.0, 0.0, decimal_year=2026.0)
    with pytest.raises(OutOfDomainError, match=r"2031\.0000.*\[2025, 2030\) of wmm2025 at index "
                                                r"1.*allow_extrapolation=True") as e:
        magnetic.field("wmm2025", 0.0, 0.0, 0.0, decimal_year=[2026.0, 2031.0])
    assert e.value.field == "epoch" and e.value.index == 1
    with pytest.raises(OutOfDomainError, match="wmm"):
        magnetic.field("wmm", 0.0, 0.0, 0.0, decimal_year=2009.5)
    with pytest.raises(OutOfDomainError, match="alt_m must be within .*850000"):
        magnetic.field("wmm2025", 0.0, 0.0, 9e5, decimal_year=2026.0)
    with pytest.raises(InputError, match="lat_deg must be finite; got nan at index 2"):
        magnetic.field("wmm2025", [0.0, 1.0, np.nan], 0.0, 0.0, decimal_year=2026.0)
    with pytest.raises(InputError, match="lat_deg must be within"):
        magnetic.field("wmm2025", 91.0, 0.0, 0.0, decimal_year=2026.0)
    with pytest.raises(InputError, match="needs an epoch"):
        magnetic.field("wmm2025", 0.0, 0.0, 0.0)
    # extrapolation on request: linear secular variation continued, GEO height allowed
    f = magnetic.field("wmm2025", 0.0, 0.0, 35786e3, decimal_year=2031.0,
                       allow_extrapolation=True)
    assert 50.0 < f.total_nT < 300.0           # the dipole at 6.6 Earth radii: ~100 nT


def test_eci_needs_earth_orientation_or_rotation_none():
    # beyond the IERS predictions the ECI vector cannot be formed; the error says how to skip it
    late = Epoch("2029-06-01T00:00:00Z")
    try:
        magnetic.field("wmm2025", 0.0, 0.0, 0.0, late)
    except DataUnavailableError as exc:
        assert "rotation=None" in str(exc)
    f = magnetic.field("wmm2025", 0.0, 0.0, 0.0, late, rotation=None)
    assert f.b_eci_nT is None and np.isfinite(f.total_nT)


def test_registry():
    assert set(magnetic.MODELS) == {"wmm2010", "wmm2015", "wmm2020", "wmm2025", "wmm"}
    info = magnetic.MODELS["wmm2015"]
    assert info.validity["decimal_year"][:2] == (2015.0, 2020.0)
    f = info.function(10.0, 20.0, 0.0, decimal_year=2016.0)
    assert f.model == "wmm2015"
    assert "total_nT" in info.to_dict()["outputs"]
