"""Attitude: DCM / quaternion / Euler 3-2-1 in every direction, composition, the frame chain,
aerodynamic angles and flight-path quantities.

There are no tables to compare with here: the checks are the defining properties (orthonormal
DCMs, C(p q) = C(q) C(p), inverses), closed-form cases that follow from the definitions
(Stevens & Lewis sec. 1.3), and consistency with geodesy.ned_basis and rotation matrices.
Tolerances: double-precision rounding of a few operations, 1e-12 (rad or unit vectors)."""
import numpy as np
import pytest

from envcore import Epoch, InputError, geodesy, rotation
from envcore import attitude as att

TOL = 1e-12
RNG = np.random.default_rng(2026)
N = 2000


def _random_quats(n=N):
    q = RNG.normal(size=(n, 4))
    return q / np.linalg.norm(q, axis=1)[:, None]


def _random_euler(n=N):
    return (RNG.uniform(-np.pi, np.pi, n), RNG.uniform(-np.pi / 2, np.pi / 2, n),
            RNG.uniform(-np.pi, np.pi, n))


def _same_attitude(p, q, tol=TOL):
    assert np.max(att.quat_angle_rad(p, q)) < tol


def test_closed_form_cases():
    d = np.radians(90.0)
    # Yaw 90 deg (nose east): north is on the body's left (-y), east is ahead (+x).
    c = att.euler321_to_dcm(d, 0.0, 0.0)
    np.testing.assert_allclose(c @ [1, 0, 0], [0, -1, 0], atol=TOL)
    np.testing.assert_allclose(c @ [0, 1, 0], [1, 0, 0], atol=TOL)
    # Pitch 90 deg: the nose points up (-down).
    np.testing.assert_allclose(att.euler321_to_dcm(0.0, d, 0.0) @ [0, 0, -1], [1, 0, 0], atol=TOL)
    # Roll 90 deg (right wing down): down is along the body's +y (the right wing).
    np.testing.assert_allclose(att.euler321_to_dcm(0.0, 0.0, d) @ [0, 0, 1], [0, 1, 0], atol=TOL)
    # The quaternion of a frame rotation by a about z is (cos a/2, 0, 0, sin a/2).
    np.testing.assert_allclose(att.euler321_to_quat(0.6, 0, 0), [np.cos(0.3), 0, 0, np.sin(0.3)],
                               atol=TOL)
    np.testing.assert_allclose(att.quat_to_dcm([np.cos(0.3), 0, 0, np.sin(0.3)]),
                               [[np.cos(0.6), np.sin(0.6), 0], [-np.sin(0.6), np.cos(0.6), 0],
                                [0, 0, 1]], atol=TOL)
    # Hamilton algebra: i j = k.
    np.testing.assert_array_equal(att.quat_multiply([0, 1, 0, 0], [0, 0, 1, 0]), [0, 0, 0, 1])


def test_round_trips_all_directions():
    yaw, pitch, roll = _random_euler()
    c = att.euler321_to_dcm(yaw, pitch, roll)
    q = att.euler321_to_quat(yaw, pitch, roll)
    np.testing.assert_allclose(att.quat_to_dcm(q), c, atol=TOL)
    _same_attitude(att.dcm_to_quat(c), q)
    for back in (att.dcm_to_euler321(c), att.quat_to_euler321(q)):
        np.testing.assert_allclose(back[0], yaw, atol=1e-9)     # pitch up to +-89.99..: 1e-9
        np.testing.assert_allclose(back[1], pitch, atol=1e-9)
        np.testing.assert_allclose(back[2], roll, atol=1e-9)
    qr = _random_quats()
    np.testing.assert_allclose(att.dcm_to_quat(att.quat_to_dcm(qr)), att.quat_normalize(qr),
                               atol=TOL)
    np.testing.assert_allclose(att.euler321_to_quat(*att.quat_to_euler321(qr)),
                               att.quat_normalize(qr), atol=TOL)
    assert np.all(att.dcm_to_quat(c)[:, 0] >= 0) and np.all(q[:, 0] >= 0)
    # Output ranges.
    y, p, r = att.quat_to_euler321(qr)
    assert np.all(np.abs(y) <= np.pi) and np.all(np.abs(p) <= np.pi / 2)
    assert np.all(np.abs(r) <= np.pi)


def test_gimbal_lock():
    yaw = np.array([0.3, -2.0, 1.0, 3.0])
    roll = np.array([0.1, 0.5, -1.2, 2.9])
    for pitch, combined in ((np.pi / 2, yaw - roll), (-np.pi / 2, yaw + roll)):
        c = att.euler321_to_dcm(yaw, pitch, roll)
        y, p, r = att.dcm_to_euler321(c)
        np.testing.assert_array_equal(r, 0.0)         # documented convention
        np.testing.assert_allclose(p, pitch, atol=TOL)
        np.testing.assert_allclose(np.angle(np.exp(1j * (y - combined))), 0.0, atol=TOL)
        np.testing.assert_allclose(att.euler321_to_dcm(y, p, r), c, atol=TOL)
    # Near the lock the angles are ill-conditioned but the rotation comes back exactly.
    for eps in (1e-6, 1e-9, 1e-12, 1e-15):
        c = att.euler321_to_dcm(yaw, np.pi / 2 - eps, roll)
        np.testing.assert_allclose(att.euler321_to_dcm(*att.dcm_to_euler321(c)), c, atol=TOL)


def test_composition_properties():
    p, q, r = _random_quats(), _random_quats(), _random_quats()
    pq = att.quat_multiply(p, q)
    # q_a_to_c = q_a_to_b (x) q_b_to_c  <=>  C_a_to_c = C_b_to_c C_a_to_b.
    np.testing.assert_allclose(att.quat_to_dcm(pq), att.quat_to_dcm(q) @ att.quat_to_dcm(p),
                               atol=TOL)
    np.testing.assert_allclose(att.quat_multiply(pq, r), att.quat_multiply(p, att.quat_multiply(
        q, r)), atol=TOL)
    ident = att.quat_multiply(p, att.quat_conjugate(p))
    np.testing.assert_allclose(ident, np.broadcast_to([1.0, 0, 0, 0], ident.shape), atol=TOL)
    c = att.quat_to_dcm(p)
    np.testing.assert_allclose(c @ np.swapaxes(c, 1, 2), np.broadcast_to(np.eye(3), c.shape),
                               atol=TOL)
    np.testing.assert_allclose(np.linalg.det(c), 1.0, atol=TOL)
    # Rotations about one axis add their angles.
    axis = RNG.normal(size=(N, 3))
    a, b = RNG.uniform(-3, 3, N), RNG.uniform(-3, 3, N)
    _same_attitude(att.quat_multiply(att.quat_from_axis_angle(axis, a),
                                     att.quat_from_axis_angle(axis, b)),
                   att.quat_from_axis_angle(axis, a + b))
    ax, ang = att.quat_to_axis_angle(att.quat_from_axis_angle(axis, a))
    np.testing.assert_allclose(ang, np.abs(np.angle(np.exp(1j * a))), atol=1e-9)
    np.testing.assert_allclose(ax * np.sign(np.angle(np.exp(1j * a)))[:, None],
                               axis / np.linalg.norm(axis, axis=1)[:, None], atol=1e-9)
    # Sign and norm do not matter.
    np.testing.assert_allclose(att.quat_to_dcm(-3.0 * p), c, atol=TOL)
    assert np.max(att.quat_angle_rad(p, -p)) < 1e-7


def test_vector_transforms():
    q = _random_quats()
    v = RNG.normal(size=(N, 3))
    vb = att.quat_transform(q, v)
    np.testing.assert_allclose(vb, np.einsum("nij,nj->ni", att.quat_to_dcm(q), v), atol=TOL)
    # ... which is q* v q in Hamilton algebra.
    vq = np.concatenate([np.zeros((N, 1)), v], axis=1)
    sandwich = att.quat_multiply(att.quat_multiply(att.quat_conjugate(q), vq), q)
    np.testing.assert_allclose(sandwich[:, 1:], vb, atol=TOL)
    np.testing.assert_allclose(att.body_to_ned(att.ned_to_body(v, q), q), v, atol=TOL)


def test_frame_chain():
    lat = RNG.uniform(-90, 90, 300)
    lon = RNG.uniform(-180, 180, 300)
    q_en = att.quat_ecef_to_ned(lat, lon)
    np.testing.assert_allclose(att.quat_to_dcm(q_en), geodesy.ned_basis(lat, lon), atol=TOL)
    np.testing.assert_allclose(att.dcm_ecef_to_ned(lat, lon), geodesy.ned_basis(lat, lon))
    t = Epoch.from_jd(2460676.5 + RNG.uniform(0, 10, 300), scale="utc")
    np.testing.assert_allclose(att.quat_to_dcm(att.quat_eci_to_ecef(t)),
                               rotation.gcrs_to_itrs_matrix(t), atol=TOL)
    q_nb = _random_quats(300)
    v_body = RNG.normal(size=(300, 3))
    # Body -> NED -> ECEF -> ECI with vectors, versus one quaternion eci_to_body.
    v_ned = att.body_to_ned(v_body, q_nb)
    v_ecef = geodesy.ned_to_ecef(v_ned, lat, lon)
    v_eci = rotation.itrs_to_gcrs(v_ecef, t)
    q_eb = att.attitude_ned_to_ecef(q_nb, lat, lon)
    q_ib = att.attitude_ned_to_eci(q_nb, lat, lon, t)
    np.testing.assert_allclose(att.quat_transform(q_eb, v_ecef), v_body, atol=1e-11)
    np.testing.assert_allclose(att.quat_transform(q_ib, v_eci), v_body, atol=1e-11)
    _same_attitude(att.attitude_ecef_to_eci(q_eb, t), q_ib)
    _same_attitude(att.attitude_eci_to_ecef(q_ib, t), q_eb)
    _same_attitude(att.attitude_ecef_to_ned(q_eb, lat, lon), q_nb)
    _same_attitude(att.attitude_eci_to_ned(q_ib, lat, lon, t), q_nb)
    np.testing.assert_allclose(att.dcm_eci_to_ned(lat, lon, t), att.quat_to_dcm(
        att.quat_eci_to_ned(lat, lon, t)), atol=TOL)
    # The "era" model threads through too.
    assert att.attitude_ned_to_eci(q_nb[0], 10.0, 20.0, t[0], model="era").shape == (4,)


def test_aero_angles():
    # Level flight north at 100 m/s, pitched up 5 deg: alpha = 5 deg, no sideslip.
    q = att.euler321_to_quat(0.0, np.radians(5.0), 0.0)
    a = att.aero_angles([100.0, 0.0, 0.0], q)
    assert a.airspeed_m_s == pytest.approx(100.0, abs=1e-12)
    assert a.alpha_rad == pytest.approx(np.radians(5.0), abs=TOL)
    assert a.beta_rad == pytest.approx(0.0, abs=TOL)
    # A wind from the east (air moving west, -10 m/s east) blows on the right side: beta > 0.
    a = att.aero_angles([100.0, 0.0, 0.0], att.euler321_to_quat(0, 0, 0), [0.0, -10.0, 0.0])
    assert a.airspeed_m_s == pytest.approx(np.hypot(100.0, 10.0), rel=1e-15)
    assert a.beta_rad == pytest.approx(np.arctan2(10.0, 100.0), abs=TOL)
    # Flying with the wind: the airspeed is the difference.
    assert att.aero_angles([50.0, 0, 0], [1, 0, 0, 0], [20.0, 0, 0]).airspeed_m_s == 30.0
    # Round trip and zero airspeed.
    va, al, be = RNG.uniform(0, 300, N), RNG.uniform(-1.5, 1.5, N), RNG.uniform(-1.5, 1.5, N)
    back = att.aero_angles_from_body(att.velocity_from_aero_angles(va, al, be))
    np.testing.assert_allclose(back.airspeed_m_s, va, rtol=1e-14)
    np.testing.assert_allclose(back.alpha_rad, al, atol=1e-11)
    np.testing.assert_allclose(back.beta_rad, be, atol=1e-11)
    still = att.aero_angles_from_body([0.0, 0.0, 0.0])
    assert (still.airspeed_m_s, still.alpha_rad, still.beta_rad) == (0.0, 0.0, 0.0)
    assert set(still.to_dict()) == {"airspeed_m_s", "alpha_rad", "beta_rad", "v_air_body_m_s"}


def test_flight_path():
    f = att.flight_path([[0.0, 10.0, -10.0], [-1.0, -1.0, 0.0], [0.0, 0.0, 5.0]])
    np.testing.assert_allclose(np.degrees(f.heading_rad), [90.0, 225.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(np.degrees(f.flight_path_angle_rad), [45.0, 0.0, -90.0],
                               atol=1e-12)
    np.testing.assert_allclose(f.ground_speed_m_s, [10.0, np.sqrt(2), 0.0], rtol=1e-15)
    np.testing.assert_allclose(f.climb_rate_m_s, [10.0, 0.0, -5.0])
    np.testing.assert_allclose(f.speed_m_s, [np.sqrt(200), np.sqrt(2), 5.0], rtol=1e-15)
    s, g, h = RNG.uniform(1, 8000, N), RNG.uniform(-1.5, 1.5, N), RNG.uniform(0, 2 * np.pi, N)
    back = att.flight_path(att.velocity_from_flight_path(s, g, h))
    np.testing.assert_allclose(back.speed_m_s, s, rtol=1e-14)
    np.testing.assert_allclose(back.flight_path_angle_rad, g, atol=1e-12)
    np.testing.assert_allclose(np.angle(np.exp(1j * (back.heading_rad - h))), 0, atol=1e-12)


def test_arrays_equal_per_point_and_broadcast():
    yaw, pitch, roll = _random_euler(7)
    q = att.euler321_to_quat(yaw, pitch, roll)
    c = att.euler321_to_dcm(yaw, pitch, roll)
    v = RNG.normal(size=(7, 3))
    angles = att.aero_angles(v * 50, q, [1.0, 2.0, 0.0])
    for i in range(7):
        np.testing.assert_array_equal(q[i], att.euler321_to_quat(yaw[i], pitch[i], roll[i]))
        np.testing.assert_array_equal(c[i], att.euler321_to_dcm(yaw[i], pitch[i], roll[i]))
        np.testing.assert_array_equal(att.dcm_to_quat(c)[i], att.dcm_to_quat(c[i]))
        one = att.aero_angles(v[i] * 50, q[i], [1.0, 2.0, 0.0])
        assert one.alpha_rad == angles.alpha_rad[i] and np.ndim(one.alpha_rad) == 0
        assert angles[i].beta_rad == one.beta_rad
    y, p, r = att.quat_to_euler321(q[0])
    assert np.ndim(y) == np.ndim(p) == np.ndim(r) == 0
    # One attitude for many vectors; an outer product through new axes; Euler broadcasting.
    assert att.quat_transform(q[0], v).shape == (7, 3)
    assert att.quat_transform(q[:, None, :], v[None, :, :]).shape == (7, 7, 3)
    assert att.quat_multiply(q[:, None], q[None, :]).shape == (7, 7, 4)
    assert att.euler321_to_dcm(yaw[:, None], 0.1, roll[None, :]).shape == (7, 7, 3, 3)
    assert att.quat_ecef_to_ned(10.0, np.zeros(5)).shape == (5, 4)


def test_bad_input_names_argument_and_index():
    with pytest.raises(InputError, match=r"q must be a non-zero quaternion; got \(0, 0, 0, 0\) "
                                         r"at index 1") as info:
        att.quat_to_dcm([[1, 0, 0, 0], [0, 0, 0, 0]])
    assert info.value.field == "q" and info.value.index == 1
    with pytest.raises(InputError, match=r"q must have shape \(\.\.\., 4\) \(w, x, y, z\); got "
                                         r"shape \(3,\)"):
        att.quat_to_euler321([1.0, 0.0, 0.0])
    with pytest.raises(InputError, match=r"v_ned_m_s must be finite; got nan at index \(1, 0\)"):
        att.aero_angles([[1.0, 0, 0], [np.nan, 0, 0]], [1, 0, 0, 0])
    with pytest.raises(InputError, match=r"pitch_rad must be finite; got inf at index 2"):
        att.euler321_to_quat(0.0, [0.0, 0.1, np.inf], 0.0)
    with pytest.raises(InputError, match=r"c must be a rotation matrix.*not so at index 1"):
        att.dcm_to_quat(np.stack([np.eye(3), 2.0 * np.eye(3)]))
    with pytest.raises(InputError, match=r"c must be a rotation matrix"):
        att.dcm_to_euler321(np.diag([1.0, 1.0, -1.0]))      # a reflection
    with pytest.raises(InputError, match=r"shapes do not broadcast together: q_a_to_b \(5, 4\), "
                                         r"v_a \(3, 3\)"):
        att.quat_transform(_random_quats(5), np.ones((3, 3)))
    with pytest.raises(InputError, match=r"shapes do not broadcast together: yaw_rad \(2,\), "
                                         r"pitch_rad \(3,\)"):
        att.euler321_to_dcm([0, 1], [0, 1, 2], 0)
    with pytest.raises(InputError, match=r"lat_deg must be within \[-90, 90\] deg; got 95 at "
                                         r"index 1"):
        att.attitude_ned_to_ecef([1, 0, 0, 0], [0, 95], 0)
    with pytest.raises(InputError, match=r"wind_ned_m_s must have shape \(\.\.\., 3\)"):
        att.aero_angles([1.0, 0, 0], [1, 0, 0, 0], 5.0)
