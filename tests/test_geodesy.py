"""Geodesy: published conversions (SOFA, Vallado), round trips from -10 km to lunar distance,
local frames, radii, broadcasting and bad input.

Published values: tests/reference/geodesy_examples.csv.
"""
import csv
from pathlib import Path

import erfa
import numpy as np
import pytest

from envcore import InputError, geodesy
from envcore.constants import WGS84_A_M, WGS84_B_M, WGS84_E2

TOL_M = 1e-4      # the required bound: 0.1 mm
EXAMPLES = Path(__file__).parent / "reference" / "geodesy_examples.csv"


def _examples():
    with open(EXAMPLES) as fh:
        rows = [line for line in fh if not line.startswith("#")]
    return list(csv.DictReader(rows))


def _ellipsoid(name):
    if name.startswith("a="):
        a, f = (float(part.split("=")[1]) for part in name.split())
        return {"a_m": a, "f": f}
    return name


@pytest.mark.parametrize("row", _examples(), ids=lambda r: f"{r['source']}-{r['ellipsoid']}")
def test_published_conversions(row):
    ell = _ellipsoid(row["ellipsoid"])
    to_deg = np.degrees if row["angle_unit"] == "rad" else (lambda x: x)
    lat = to_deg(float(row["lat"]))
    lon = to_deg(float(row["lon"]))
    h = float(row["height"])
    scale = 1e3 if row["xyz_unit"] == "km" else 1.0
    xyz = np.array([float(row[k]) for k in "xyz"]) * scale
    if row["given"] == "xyz":
        # SOFA prints 17 digits; 1e-14 rad is 0.06 nm, 1e-8 m its height tolerance.
        got_lat, got_lon, got_h = geodesy.ecef_to_geodetic(xyz, ell)
        assert np.radians(got_lat) == pytest.approx(float(row["lat"]), abs=1e-14)
        assert np.radians(got_lon) == pytest.approx(float(row["lon"]), abs=1e-14)
        assert got_h == pytest.approx(h, abs=1e-8)
    else:
        got = geodesy.geodetic_to_ecef(lat, lon, h, ell)
        # SOFA: 1e-7 m as in its own test; Vallado prints 0.1 m (4 decimals of km): 0.06 m.
        tol = 1e-7 if scale == 1.0 else 0.06
        np.testing.assert_allclose(got, xyz, rtol=0, atol=tol)


def test_known_points():
    # The poles, the equator at lon 0 and 90, the centre (documented convention).
    pts = np.array([[0, 0, WGS84_B_M], [0, 0, -WGS84_B_M], [WGS84_A_M, 0, 0], [0, WGS84_A_M, 0],
                    [0, 0, 0.0]])
    lat, lon, h = geodesy.ecef_to_geodetic(pts)
    np.testing.assert_allclose(lat, [90, -90, 0, 0, 90], atol=1e-12)
    np.testing.assert_allclose(lon[2:4], [0, 90], atol=1e-12)
    np.testing.assert_allclose(h, [0, 0, 0, 0, -WGS84_B_M], atol=TOL_M)
    np.testing.assert_allclose(geodesy.geodetic_to_ecef(0, 90, 0), [0, WGS84_A_M, 0], atol=1e-9)
    np.testing.assert_allclose(geodesy.geodetic_to_ecef(90, 0, 1000.0), [0, 0, WGS84_B_M + 1000],
                               atol=1e-9)
    np.testing.assert_allclose(geodesy.geodetic_to_ecef(90, 0, -WGS84_B_M), [0, 0, 0], atol=1e-8)


def _random_geodetic(rng, n):
    lat = rng.uniform(-90, 90, n)
    lon = rng.uniform(-180, 180, n)
    h = np.concatenate([rng.uniform(-10e3, 10e3, n // 4), rng.uniform(-10e3, 1e6, n // 4),
                        10 ** rng.uniform(3, np.log10(4e8), n - n // 2)])
    k = n // 10
    lat[:k] = 90.0
    lat[k:2 * k] = -90.0
    lat[2 * k:3 * k] = 0.0
    h[3 * k:4 * k] = -10e3
    h[4 * k:5 * k] = 4e8              # 400 000 km: beyond the Moon
    return lat, lon, h


def test_round_trip_geodetic_ecef_geodetic():
    lat, lon, h = _random_geodetic(np.random.default_rng(42), 20000)
    r = geodesy.geodetic_to_ecef(lat, lon, h)
    lat2, lon2, h2 = geodesy.ecef_to_geodetic(r)
    np.testing.assert_allclose(h2, h, rtol=0, atol=TOL_M)
    # Horizontal errors in metres along the meridian and the parallel.
    _, n = geodesy.radii_of_curvature_m(lat)
    north_m = np.radians(lat2 - lat) * (n + h)
    dlon = (lon2 - lon + 180.0) % 360.0 - 180.0
    east_m = np.radians(dlon) * (n + h) * np.cos(np.radians(lat))
    assert np.abs(north_m).max() < TOL_M
    assert np.abs(east_m).max() < TOL_M


def test_round_trip_ecef_geodetic_ecef_everywhere():
    # Points at any distance from 1 mm to 400 000 km, also deep inside (exact interior solution),
    # near the equatorial plane and on the axis.
    rng = np.random.default_rng(7)
    n = 20000
    dist = 10 ** rng.uniform(-3, np.log10(4e8), n)
    u = rng.normal(size=(n, 3))
    u[:1000, 2] *= 1e-12
    u[1000:2000, :2] = 0.0
    r = dist[:, None] * u / np.linalg.norm(u, axis=1)[:, None]
    back = geodesy.geodetic_to_ecef(*geodesy.ecef_to_geodetic(r))
    assert np.linalg.norm(back - r, axis=1).max() < TOL_M
    lat, _, _ = geodesy.ecef_to_geodetic(r)
    assert np.abs(lat).max() <= 90.0


def test_agrees_with_erfa_gc2gd():
    lat, lon, h = _random_geodetic(np.random.default_rng(5), 5000)
    r = geodesy.geodetic_to_ecef(lat, lon, h)
    e, p, hh = erfa.gc2gd(1, r)               # ERFA's own WGS84 solution (Fukushima 2006)
    got_lat, got_lon, got_h = geodesy.ecef_to_geodetic(r)
    ok = np.abs(lat) < 90                      # longitude undefined on the axis
    np.testing.assert_allclose(got_h, hh, atol=TOL_M)
    np.testing.assert_allclose(np.radians(got_lat), p, atol=1e-11)   # 1e-11 rad = 0.06 mm
    np.testing.assert_allclose(np.radians(got_lon)[ok], e[ok], atol=1e-12)


def test_ellipsoids():
    assert geodesy.ellipsoid("GRS80").f == pytest.approx(1 / 298.257222101, rel=1e-15)
    custom = geodesy.ellipsoid({"a_m": 6378136.0, "f": 0.0033528})
    assert custom.a_m == 6378136.0 and custom.name == "custom"
    with pytest.raises(InputError, match=r"unknown ellipsoid 'wgs72'; valid: wgs84, grs80"):
        geodesy.geodetic_to_ecef(0, 0, 0, "wgs72")
    with pytest.raises(InputError, match=r"a_m > 0 and 0 <= f < 1"):
        geodesy.ellipsoid({"a_m": -1.0, "f": 0.0})


def test_radii_and_geocentric_latitude():
    assert geodesy.local_radius_m(0.0) == pytest.approx(WGS84_A_M, abs=1e-9)
    assert geodesy.local_radius_m(90.0) == pytest.approx(WGS84_B_M, abs=1e-9)
    m, n = geodesy.radii_of_curvature_m(np.array([0.0, 90.0]))
    # Textbook values: M(0) = a (1 - e^2), N(0) = a, M(90) = N(90) = a^2 / b.
    np.testing.assert_allclose(m, [WGS84_A_M * (1 - WGS84_E2), WGS84_A_M ** 2 / WGS84_B_M],
                               rtol=1e-14)
    np.testing.assert_allclose(n, [WGS84_A_M, WGS84_A_M ** 2 / WGS84_B_M], rtol=1e-14)
    # On the surface tan(geocentric) = (1 - e^2) tan(geodetic).
    lat = np.array([-60.0, 10.0, 45.0])
    expected = np.degrees(np.arctan((1 - WGS84_E2) * np.tan(np.radians(lat))))
    np.testing.assert_allclose(geodesy.geocentric_latitude_deg(lat), expected, atol=1e-12)


def test_local_frames():
    rng = np.random.default_rng(9)
    lat = rng.uniform(-90, 90, 200)
    lon = rng.uniform(-180, 180, 200)
    ned = geodesy.ned_basis(lat, lon)
    np.testing.assert_allclose(ned @ np.swapaxes(ned, -1, -2),
                               np.broadcast_to(np.eye(3), ned.shape), atol=1e-15)
    np.testing.assert_allclose(np.linalg.det(ned), 1.0, atol=1e-15)
    # Down is the negative ellipsoid normal: the direction from (lat, lon, 1 km) to (lat, lon, 0).
    down = geodesy.geodetic_to_ecef(lat, lon, 0.0) - geodesy.geodetic_to_ecef(lat, lon, 1000.0)
    np.testing.assert_allclose(ned[:, 2, :], down / 1000.0, atol=1e-12)
    # North points along increasing latitude (finite difference of 1e-6 deg).
    dn = geodesy.geodetic_to_ecef(np.clip(lat + 1e-6, -90, 90), lon, 0.0) - \
        geodesy.geodetic_to_ecef(lat, lon, 0.0)
    ok = lat < 89.0
    cosang = np.einsum("ij,ij->i", dn, ned[:, 0, :]) / np.linalg.norm(dn, axis=1)
    assert np.all(cosang[ok] > 1 - 1e-9)
    enu = geodesy.enu_basis(lat, lon)
    np.testing.assert_array_equal(enu[:, 0], ned[:, 1])
    np.testing.assert_array_equal(enu[:, 2], -ned[:, 2])
    v = rng.normal(size=(200, 3))
    np.testing.assert_allclose(geodesy.ned_to_ecef(geodesy.ecef_to_ned(v, lat, lon), lat, lon), v,
                               atol=1e-14)
    np.testing.assert_allclose(geodesy.enu_to_ecef(geodesy.ecef_to_enu(v, lat, lon), lat, lon), v,
                               atol=1e-14)
    # A point 50 m above its origin is at (0, 0, -50) in the origin's NED frame.
    p = geodesy.ecef_to_local_ned_position(geodesy.geodetic_to_ecef(45.0, 7.0, 350.0), 45.0, 7.0,
                                           300.0)
    np.testing.assert_allclose(p, [0, 0, -50.0], atol=1e-8)


def test_broadcasting_and_per_point():
    lat = np.array([[10.0], [-45.0], [89.9]])
    lon = np.array([0.0, 120.0, -170.0, 33.3])
    r = geodesy.geodetic_to_ecef(lat, lon, 500.0)
    assert r.shape == (3, 4, 3)
    for i in range(3):
        for j in range(4):
            np.testing.assert_array_equal(r[i, j], geodesy.geodetic_to_ecef(lat[i, 0], lon[j],
                                                                            500.0))
    lat2, lon2, h2 = geodesy.ecef_to_geodetic(r)
    assert lat2.shape == lon2.shape == h2.shape == (3, 4)
    one = geodesy.ecef_to_geodetic(r[1, 2])
    assert all(np.ndim(v) == 0 for v in one)
    np.testing.assert_array_equal([lat2[1, 2], lon2[1, 2], h2[1, 2]], one)
    # Large arrays run in chunks: identical to the unchunked kernel, point by point.
    big_lat, big_lon, big_h = _random_geodetic(np.random.default_rng(1), 40000)
    big = geodesy.geodetic_to_ecef(big_lat, big_lon, big_h)
    np.testing.assert_array_equal(big[-5:], geodesy.geodetic_to_ecef(big_lat[-5:], big_lon[-5:],
                                                                     big_h[-5:]))
    np.testing.assert_array_equal(geodesy.ecef_to_geodetic(big)[2][-5:],
                                  geodesy.ecef_to_geodetic(big[-5:])[2])


def test_bad_input_names_argument_and_index():
    with pytest.raises(InputError, match=r"lat_deg must be within \[-90, 90\] deg; got 91 at "
                                         r"index 2") as info:
        geodesy.geodetic_to_ecef([0, 10, 91], 0, 0)
    assert info.value.field == "lat_deg" and info.value.index == 2
    with pytest.raises(InputError, match=r"alt_m must be finite; got nan at index 1"):
        geodesy.geodetic_to_ecef([0, 1], 0, [0, np.nan])
    with pytest.raises(InputError, match=r"lon_deg must be finite; got inf"):
        geodesy.geodetic_to_ecef(0, np.inf, 0)
    with pytest.raises(InputError, match=r"r_ecef_m must be finite; got nan at index \(0, 1\)"):
        geodesy.ecef_to_geodetic([[1e7, np.nan, 0]])
    with pytest.raises(InputError, match=r"r_ecef_m must have shape \(\.\.\., 3\).*\(4, 2\)"):
        geodesy.ecef_to_geodetic(np.ones((4, 2)))
    with pytest.raises(InputError, match=r"shapes do not broadcast together: lat_deg \(3,\), "
                                         r"lon_deg \(4,\), alt_m \(\)"):
        geodesy.geodetic_to_ecef(np.zeros(3), np.zeros(4), 0.0)
    with pytest.raises(InputError, match=r"lat_deg must be within \[-90, 90\] deg; got -90.5"):
        geodesy.ned_basis(-90.5, 0.0)
    with pytest.raises(InputError, match=r"lat_deg must be numeric; got 'north'"):
        geodesy.geodetic_to_ecef("north", 0, 0)
