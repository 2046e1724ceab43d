"""Earth rotation: ERA, the Vallado GCRS/ITRS example, interpolated IAU 2006 vs direct ERFA.

Published values: tests/reference/frames_examples.md (IERS Conventions 2010 eq. 5.15; Vallado,
4th ed., Example 3-14/3-15).
"""
import re
from pathlib import Path

import erfa
import numpy as np
import pytest

from envcore import Epoch, InputError, UnknownModelError, rotation
from envcore.constants import ARCSEC_RAD, EARTH_ROTATION_RATE_RAD_S

REFERENCE = (Path(__file__).parents[1] / "reference" / "frames_examples.md").read_text()
MAS = ARCSEC_RAD / 1000.0


def _numbers(pattern):
    m = re.search(pattern, REFERENCE)
    assert m, pattern
    return [float(x) for x in re.findall(r"-?\d+\.?\d*", m.group(1))]


def _vallado_epoch():
    # "UTC 2004-04-06 07:51:28.386009, dUT1 = -0.4399619 s, TAI-UTC = 32 s,
    #  xp = -0.140682", yp = 0.333309""
    line = re.search(r"- UTC (\S+) (\S+), dUT1 = (\S+) s, TAI-UTC = (\S+) s, xp = (\S+)\", "
                     r"yp = (\S+)\"", REFERENCE)
    date, time, dut1, dat, xp, yp = line.groups()
    return Epoch(f"{date}T{time}Z", dut1_s=float(dut1), tai_utc_s=float(dat),
                 polar_motion_rad=(float(xp) * ARCSEC_RAD, float(yp) * ARCSEC_RAD))


def test_era_at_j2000():
    # "ERA(UT1 = J2000.0, JD 2451545.0) = 280.46061837504 deg exactly"
    (deg,) = _numbers(r"= (\d+\.\d+) deg exactly")
    era = rotation.era_rad(Epoch.from_jd(2451545.0, scale="ut1"))
    # 1e-9 deg (3.6 uas): the rounding of 2 pi x (a fraction) in double precision.
    assert np.degrees(era) == pytest.approx(deg, abs=1e-9)


def test_era_follows_eq_5_15():
    # ERA = 2 pi (0.7790572732640 + 1.00273781191135448 Tu), evaluated with Tu split in whole
    # days (whose fractional rate part is exact) and the rest; 1e-12 rad = 0.2 uas.
    rng = np.random.default_rng(3)
    days = np.floor(rng.uniform(-9000, 9000, 100))
    frac = rng.uniform(0, 1, 100)
    era = rotation.era_rad(Epoch.from_jd(2451545.0 + days, frac, scale="ut1"))
    turns = 0.7790572732640 + 0.00273781191135448 * (days + frac) + frac
    expected = 2 * np.pi * np.mod(turns, 1.0)
    np.testing.assert_allclose(np.angle(np.exp(1j * (era - expected))), 0.0, atol=1e-12)


def test_vallado_gcrs_itrs_example_full_model():
    r_itrf = np.array(_numbers(r"r_ITRF = \(([^)]*)\) km")) * 1e3
    r_gcrf = np.array(_numbers(r"r_GCRF = \(([^)]*)\) km")) * 1e3
    t = _vallado_epoch()
    # 5 cm: the tolerance stated with the example (it covers the omitted dX, dY offsets;
    # ERFA's c2t06a with these inputs reproduces r_GCRF to 9 mm).
    assert np.linalg.norm(rotation.itrs_to_gcrs(r_itrf, t) - r_gcrf) < 0.05
    assert np.linalg.norm(rotation.gcrs_to_itrs(r_gcrf, t) - r_itrf) < 0.05
    # The simple rotation misses precession-nutation. The reference says "tens of km"; about
    # the CIO (which does not move in right ascension) only the pole offset X, Y remains:
    # X = 2004"/century x 4.26 yr = 85" -> 2.6 km at 6380 km, 3.4 km in all here.
    assert 1e3 < np.linalg.norm(rotation.itrs_to_gcrs(r_itrf, t, model="era") - r_gcrf) < 10e3


def _rotation_angle_rad(m, d):
    """Angle of the small rotation M D^T from its antisymmetric part (accurate to ~1e-16 rad;
    arccos of the trace would floor at ~4 mas)."""
    e = m @ np.swapaxes(d, -1, -2)
    a = 0.5 * (e - np.swapaxes(e, -1, -2))
    return np.sqrt(a[..., 0, 1] ** 2 + a[..., 0, 2] ** 2 + a[..., 1, 2] ** 2)


@pytest.mark.parametrize("span_days", [1.0, 365.25])
def test_interpolated_matches_direct_c2t06a(span_days):
    rng = np.random.default_rng(11)
    t = Epoch.from_jd(2460676.5 + rng.uniform(0.0, span_days, 3000), scale="utc")
    m = rotation.gcrs_to_itrs_matrix(t)
    tt1, tt2 = t.jd2("tt")
    u1, u2 = t.jd2("ut1")
    xp, yp = t.polar_motion_rad()
    direct = erfa.c2t06a(tt1, tt2, u1, u2, xp, yp)
    # The required bound: 0.1 mas (3 mm at the surface); the design value is < 0.03 mas.
    assert _rotation_angle_rad(m, direct).max() < 0.1 * MAS
    # Exact mode is ERFA's own chain: equal to rounding (1e-14 rad).
    exact = rotation.gcrs_to_itrs_matrix(t[:200], exact=True)
    assert _rotation_angle_rad(exact, direct[:200]).max() < 1e-14


def test_matrices_are_rotations_and_inverse():
    t = Epoch.from_jd(2460676.5 + np.linspace(0, 30, 50), scale="utc")
    for model in rotation.MODELS:
        m = rotation.gcrs_to_itrs_matrix(t, model)
        np.testing.assert_allclose(m @ np.swapaxes(m, -1, -2), np.broadcast_to(np.eye(3), m.shape),
                                   atol=1e-15)
        np.testing.assert_allclose(np.linalg.det(m), 1.0, atol=1e-15)
        np.testing.assert_allclose(rotation.itrs_to_gcrs_matrix(t, model),
                                   np.swapaxes(m, -1, -2), atol=0)


def test_velocity_transform():
    t = Epoch("2026-12-12T12:00:00Z")
    omega = EARTH_ROTATION_RATE_RAD_S
    # A point at rest on the equator moves at omega a eastward in ECI.
    r_ecef = np.array([6378137.0, 0.0, 0.0])
    r_eci, v_eci = rotation.itrs_to_gcrs(r_ecef, t, v_ecef_m_s=np.zeros(3))
    assert np.linalg.norm(v_eci) == pytest.approx(omega * 6378137.0, rel=1e-9)
    assert np.dot(v_eci, r_eci) == pytest.approx(0.0, abs=1e-6)
    back_r, back_v = rotation.gcrs_to_itrs(r_eci, t, v_eci_m_s=v_eci)
    np.testing.assert_allclose(back_r, r_ecef, atol=1e-8)
    np.testing.assert_allclose(back_v, 0.0, atol=1e-9)
    # The ECEF velocity of a point fixed in ECI equals the time derivative of M(t) r (central
    # difference over +-1 s); 2e-4 m/s bounds the neglected precession-nutation and polar-motion
    # rates (~8e-12 rad/s x 7e6 m = 6e-5 m/s).
    r = np.array([7.0e6, 1.0e5, -2.0e5])
    _, v = rotation.gcrs_to_itrs(r, t, v_eci_m_s=np.zeros(3))
    fd = (rotation.gcrs_to_itrs(r, t + 1.0) - rotation.gcrs_to_itrs(r, t - 1.0)) / 2.0
    np.testing.assert_allclose(v, fd, atol=2e-4)


def test_shapes_broadcast_and_match_per_point():
    t = Epoch.from_jd(2460676.5 + np.array([0.1, 3.7, 200.2]), scale="utc")
    r = np.array([[7e6, 0, 0], [0, 7e6, 1e6], [1e6, -2e6, 6e6]])
    out = rotation.gcrs_to_itrs(r, t)
    assert out.shape == (3, 3)
    for i in range(3):
        np.testing.assert_allclose(out[i], rotation.gcrs_to_itrs(r[i], t[i]), atol=1e-9)
    # One epoch, many points; many epochs, one point; outer product through a new axis.
    assert rotation.gcrs_to_itrs(r, t[0]).shape == (3, 3)
    assert rotation.gcrs_to_itrs(r[0], t).shape == (3, 3)
    assert rotation.gcrs_to_itrs(r[None, :, :], t.reshape(3, 1)).shape == (3, 3, 3)
    assert rotation.gcrs_to_itrs_matrix(t.reshape(3, 1)).shape == (3, 1, 3, 3)
    assert rotation.gcrs_to_itrs(r[0], "2026-12-12T12:00:00Z").shape == (3,)


def test_bad_input():
    t = Epoch.from_jd(2460676.5 + np.arange(4.0), scale="utc")
    with pytest.raises(InputError, match=r"r_eci_m must be finite; got nan at index \(1, 2\)"):
        rotation.gcrs_to_itrs([[7e6, 0, 0], [7e6, 0, np.nan]], t[:2])
    with pytest.raises(InputError, match=r"r_eci_m of shape \(3, 3\) does not broadcast with the "
                                         r"epochs of shape \(4,\)"):
        rotation.gcrs_to_itrs(np.ones((3, 3)), t)
    with pytest.raises(InputError, match=r"r_ecef_m must have shape \(\.\.\., 3\)"):
        rotation.itrs_to_gcrs(np.ones((4, 2)), t)
    with pytest.raises(InputError, match=r"v_ecef_m_s must be finite; got inf at index 1"):
        rotation.itrs_to_gcrs([7e6, 0, 0], t[0], v_ecef_m_s=[0, np.inf, 0])
    with pytest.raises(UnknownModelError, match=r"unknown rotation model 'iau1980'; valid: era, "
                                                r"iau2006"):
        rotation.gcrs_to_itrs_matrix(t, "iau1980")
