"""EGM96 geoid undulation against NGA's check points; grid nodes, poles, wrap, shapes, errors.

Published values: tests/reference/egm96_geoid_points.csv (NGA EGM96 OUTINTPT.DAT check values,
verbatim).
"""
from pathlib import Path

import numpy as np
import pytest

from envcore import InputError, geodesy, geoid

POINTS = Path(__file__).parent / "reference" / "egm96_geoid_points.csv"


def _points():
    rows = [ln.split(",") for ln in POINTS.read_text().splitlines()
            if ln and not ln.startswith("#")]
    assert rows[0] == ["lat_deg", "lon_deg", "undulation_m"]
    return np.array(rows[1:], dtype=float).T


def test_nga_check_points():
    lat, lon, n = _points()
    got = geoid.undulation_m(lat, lon)
    # The check values are spherical-harmonic syntheses to degree 360; the 15' grid samples the
    # same field. The required bound is 0.05 m; bicubic spline interpolation gives 3 mm here
    # (bilinear would be off by up to 5.6 cm at (-23.6, 133.9)).
    np.testing.assert_allclose(got, n, atol=0.05, rtol=0)
    assert np.abs(got - n).max() < 0.005
    np.testing.assert_array_equal(geodesy.geoid_undulation_m(lat, lon), got)


def test_grid_nodes_poles_and_wrap():
    g = geoid.grid_m()
    assert g.shape == (721, 1440)
    # exact at the nodes (the spline interpolates): rows 90 -> -90, columns 0 -> 359.75 E
    for i, j in ((0, 0), (360, 0), (123, 456), (720, 1439), (400, 1439)):
        lat, lon = 90.0 - i / 4.0, j / 4.0
        assert geoid.undulation_m(lat, lon) == pytest.approx(g[i, j], abs=1e-9)
    # longitude wraps; the poles are single points whatever the longitude
    assert geoid.undulation_m(10.3, -170.2) == pytest.approx(geoid.undulation_m(10.3, 189.8),
                                                             abs=1e-9)
    assert geoid.undulation_m(-3.0, 359.99) == pytest.approx(geoid.undulation_m(-3.0, -0.01),
                                                             abs=1e-9)
    poles = geoid.undulation_m(np.array([90.0, 90.0, -90.0, -90.0]),
                               np.array([0.0, 123.0, 0.0, -77.0]))
    np.testing.assert_allclose(poles, [13.606, 13.606, -29.534, -29.534], atol=1e-6)
    # smooth across the 0/360 seam: a fine profile has no step
    lon = np.linspace(-0.5, 0.5, 201)
    prof = geoid.undulation_m(38.0, lon)
    assert np.abs(np.diff(prof)).max() < 0.02


def test_shapes_and_errors():
    assert np.ndim(geoid.undulation_m(1.0, 2.0)) == 0
    assert geoid.undulation_m(np.zeros((2, 3)), 5.0).shape == (2, 3)
    a = geoid.undulation_m(np.array([10.0, -20.0]), np.array([[0.0], [90.0]]))
    assert a.shape == (2, 2)
    assert a[1, 0] == geoid.undulation_m(10.0, 90.0)
    with pytest.raises(InputError, match=r"lat_deg must be within \[-90, 90\] deg; got 90.5"):
        geoid.undulation_m(90.5, 0.0)
    with pytest.raises(InputError, match="lon_deg must be finite; got nan at index 1"):
        geoid.undulation_m(0.0, [0.0, np.nan])
