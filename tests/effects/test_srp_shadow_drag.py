"""Solar radiation pressure (hand evaluations of the flat-plate and cannonball formulas), shadow
(umbra, sunlight, penumbra, the GEO equinox eclipse), drag (direction, magnitude, torque).
"""
import numpy as np
import pytest

from envcore import Epoch, InputError, UnknownModelError, atmosphere, ephemeris
from envcore.constants import AU_M, EARTH_ROTATION_RATE_RAD_S, R_MOON_M
from envcore.effects import drag, shadow, srp

P = 4.56e-6            # N/m^2 at 1 AU (Montenbruck & Gill sec. 3.4.1)
SUN_X = np.array([AU_M, 0.0, 0.0])   # the Sun 1 AU from the origin along +x


# ----------------------------------------------------------------------------- SRP
def test_cannonball_hand_evaluation():
    # r at the origin, Sun at 1 AU on +x: F = -P Cr A e = -(4.56e-6 * 1.3 * 2) x
    f = srp.cannonball([0.0, 0.0, 0.0], SUN_X, area_m2=2.0, cr=1.3)
    np.testing.assert_allclose(f, [-1.1856e-5, 0.0, 0.0], rtol=1e-12, atol=0)
    # (AU/d)^2 scaling: at 2 AU a quarter
    f2 = srp.cannonball([0.0, 0.0, 0.0], 2 * SUN_X, area_m2=2.0, cr=1.3)
    np.testing.assert_allclose(f2, f / 4.0, rtol=1e-12)


def test_flat_plate_hand_evaluations():
    # F = -P A cos(t) [(1 - xi) e + 2 xi cos(t) n], e = +x, A = 3 m^2, xi = 0.4
    a, xi = 3.0, 0.4
    # face-on (t = 0): -P A (1 + xi) x = -1.9152e-5 x
    f = srp.flat_plate([0.0, 0.0, 0.0], SUN_X, [1.0, 0.0, 0.0], a, xi)
    np.testing.assert_allclose(f, [-1.9152e-5, 0.0, 0.0], rtol=1e-12)
    # t = 60 deg, n = (1/2, sqrt(3)/2, 0): -P A/2 [(0.6, 0, 0) + 0.4 (1/2, sqrt3/2, 0)]
    #   = -6.84e-6 (0.8, 0.3464101615, 0) = (-5.472e-6, -2.369445e-6, 0)
    n = [0.5, np.sqrt(3) / 2, 0.0]
    f = srp.flat_plate([0.0, 0.0, 0.0], SUN_X, n, a, xi)
    np.testing.assert_allclose(f, [-5.472e-6, -6.84e-6 * 0.4 * np.sqrt(3) / 2, 0.0], rtol=1e-12)
    # edge-on: no force; from behind: nothing for a one-sided plate, the mirror for two-sided
    assert np.allclose(srp.flat_plate([0, 0, 0], SUN_X, [0, 1, 0], a, xi), 0.0, atol=1e-20)
    back = [-0.5, -np.sqrt(3) / 2, 0.0]
    assert np.allclose(srp.flat_plate([0, 0, 0], SUN_X, back, a, xi, two_sided=False), 0.0)
    np.testing.assert_allclose(srp.flat_plate([0, 0, 0], SUN_X, back, a, xi), f, rtol=1e-12)
    # a non-unit normal is normalised; a black plate (xi = 0) is pushed along -e only
    f = srp.flat_plate([0, 0, 0], SUN_X, [2.0, 0.0, 0.0], a, 0.0)
    np.testing.assert_allclose(f, [-P * a, 0.0, 0.0], rtol=1e-12)


def test_srp_force_with_ephemeris_and_shadow():
    t = Epoch("2026-06-21T00:00:00Z")
    u = ephemeris.position("sun", t)
    u = u / np.linalg.norm(u)
    lit = srp.force(7e6 * u, t, area_m2=1.0, cr=1.2, mass_kg=10.0)
    assert lit.shadow_factor == 1.0
    np.testing.assert_allclose(lit.acceleration_m_s2, lit.force_N / 10.0)
    assert np.dot(lit.force_N, u) < 0 and np.isclose(np.linalg.norm(lit.force_N),
                                                      lit.pressure_N_m2 * 1.2, rtol=1e-12)
    dark = srp.force(-7e6 * u, t, area_m2=1.0, cr=1.2)
    assert dark.shadow_factor == 0.0 and np.all(dark.force_N == 0.0)
    plate = srp.force(7e6 * u, t, model="flat_plate", normal=u, reflectivity=0.0,
                      cop_offset_m=[0.0, 0.0, 1.0])
    np.testing.assert_allclose(plate.torque_N_m, np.cross([0, 0, 1.0], plate.force_N))
    with pytest.raises(InputError, match="needs the plate normal"):
        srp.force(7e6 * u, t, model="flat_plate")
    with pytest.raises(UnknownModelError, match="unknown srp model 'box'"):
        srp.force(7e6 * u, t, model="box")
    with pytest.raises(InputError, match="reflectivity must be within"):
        srp.flat_plate([0, 0, 0], SUN_X, [1, 0, 0], 1.0, 1.5)
    with pytest.raises(InputError, match="r_eci_m must be finite"):
        srp.force([np.nan, 0.0, 7e6], t)


# ----------------------------------------------------------------------------- shadow
def test_shadow_umbra_sunlight_penumbra():
    sun = np.array([AU_M, 0.0, 0.0])
    for model in ("cylindrical", "conical"):
        assert shadow.factor([-7e6, 0.0, 0.0], model=model, occulters="earth", r_sun_m=sun) == 0
        assert shadow.factor([7e6, 0.0, 0.0], model=model, occulters="earth", r_sun_m=sun) == 1
        assert shadow.factor([0.0, 7e6, 0.0], model=model, occulters="earth", r_sun_m=sun) == 1
    # across the shadow edge at GEO distance: the cylinder switches at R_E; the cone goes
    # through a penumbra (umbra cone narrower, penumbra cone wider than R_E there)
    p = np.linspace(5.9e6, 6.9e6, 201)
    r = np.stack([np.full_like(p, -42164e3), p, np.zeros_like(p)], -1)
    cyl = shadow.factor(r, model="cylindrical", occulters="earth", r_sun_m=sun)
    con = shadow.factor(r, model="conical", occulters="earth", r_sun_m=sun)
    assert np.all(cyl == np.where(p < 6378137.0, 0.0, 1.0))
    assert con[0] == 0.0 and con[-1] == 1.0
    mid = (con > 0) & (con < 1)
    assert mid.sum() > 20 and np.all(np.diff(con) >= 0)


def test_moon_occults_the_sun():
    sun = np.array([AU_M, 0.0, 0.0])
    moon = np.array([3.8e8, 0.0, 0.0])
    # 1000 km behind the Moon the Moon's disk is far larger than the Sun's: umbra
    r = moon - [1.0e6, 0.0, 0.0]
    assert shadow.factor(r, occulters="moon", r_sun_m=sun, r_moon_m=moon) == 0.0
    # far behind (the Moon smaller than the Sun): annular, chi = 1 - b^2/a^2 (small angles)
    r = moon - [3.0e9, 0.0, 0.0]
    a = np.arcsin(6.957e8 / (AU_M + 3.0e9 - 3.8e8))
    b = np.arcsin(R_MOON_M / 3.0e9)
    chi = shadow.factor(r, occulters="moon", r_sun_m=sun, r_moon_m=moon)
    assert abs(chi - (1 - b * b / (a * a))) < 1e-12


def test_geo_eclipse_at_equinox_lasts_about_70_minutes():
    # A geostationary satellite passes the Earth's shadow around local midnight; at the
    # equinox the Sun is in the equator plane and the eclipse is longest: 2 asin(R_E / r) /
    # omega = 69.5 min for the cylinder; the cone adds the penumbra (~2 min either side).
    t0 = Epoch("2026-03-20T14:46:00Z")           # March equinox 2026
    u = ephemeris.position("sun", t0)
    dt = np.arange(-7200.0, 7200.0, 10.0)
    ang = np.arctan2(u[1], u[0]) + np.pi + EARTH_ROTATION_RATE_RAD_S * dt
    r = 42164e3 * np.stack([np.cos(ang), np.sin(ang), np.zeros_like(ang)], -1)
    t = t0 + dt
    minutes = {}
    for model in ("cylindrical", "conical"):
        chi = shadow.factor(r, t, model=model, occulters="earth")
        minutes[model] = ((chi < 1).sum() * 10 / 60, (chi == 0).sum() * 10 / 60)
    assert abs(minutes["cylindrical"][0] - 69.5) < 0.5        # 10 s sampling, Sun 0.2 deg off
    total, umbra = minutes["conical"]
    assert 69.5 < total < 74.0 and 65.0 < umbra < 69.5


def test_shadow_errors():
    with pytest.raises(InputError, match="pass epoch="):
        shadow.factor([7e6, 0, 0])
    with pytest.raises(UnknownModelError, match="unknown shadow model 'cone'"):
        shadow.factor([7e6, 0, 0], model="cone", r_sun_m=SUN_X)
    with pytest.raises(InputError, match="occulters must be among earth, moon"):
        shadow.factor([7e6, 0, 0], occulters="mars", r_sun_m=SUN_X)


# ----------------------------------------------------------------------------- drag
def test_drag_force_direction_magnitude_and_torque():
    rng = np.random.default_rng(3)
    v = rng.normal(size=(50, 3)) * 7000.0
    rho, cd, area = 3e-12, 2.2, 1.7
    f = drag.force_N(v, rho, cd, area)
    speed = np.linalg.norm(v, axis=-1)
    np.testing.assert_allclose(np.linalg.norm(f, axis=-1), 0.5 * rho * speed ** 2 * cd * area,
                               rtol=1e-13)
    np.testing.assert_allclose(f / np.linalg.norm(f, axis=-1, keepdims=True),
                               -v / speed[:, None], atol=1e-14)
    # torque: zero when the centre of pressure is at the centre of mass, r_cp x F otherwise
    assert np.all(drag.torque_N_m(f, [0.0, 0.0, 0.0]) == 0.0)
    tq = drag.torque_N_m(f, [0.1, 0.0, -0.2])
    scale = np.linalg.norm(tq, axis=-1) * np.linalg.norm(f, axis=-1)
    assert np.all(np.abs(np.einsum("ij,ij->i", tq, f)) <= 1e-12 * scale)   # rounding only


def test_drag_relative_velocity_and_density_sources():
    t = Epoch("2026-01-01T00:00:00Z")
    r = np.array([6778e3, 0.0, 0.0])
    v = np.array([0.0, 7668.6, 0.0])
    # ECI with an epoch (exact rotation) vs the simple omega-about-z form: within 4e-4
    exact = drag.relative_velocity(r, v, t)
    simple = drag.relative_velocity(r, v)
    np.testing.assert_allclose(simple, v - np.cross([0, 0, EARTH_ROTATION_RATE_RAD_S], r))
    assert np.linalg.norm(exact - simple) / np.linalg.norm(simple) < 4e-4
    # ECEF: a 10 m/s wind from the west (blowing east) reduces the eastward relative speed
    r_e = np.array([6778e3, 0.0, 0.0])          # on the equator at 0 E: east = +y
    v_e = np.array([0.0, 7000.0, 0.0])
    w = drag.relative_velocity(r_e, v_e, frame="ecef", wind_ned_m_s=[0.0, 10.0, 0.0])
    np.testing.assert_allclose(w, [0.0, 6990.0, 0.0], atol=1e-9)
    # density from any atmosphere model equals that model at the geodetic point
    d = drag.drag(r_e, v_e, frame="ecef", atmosphere="us76", cd=2.0, area_m2=1.0,
                  mass_kg=500.0)
    rho = atmosphere.evaluate("us76", 6778e3 - 6378137.0).density_kg_m3
    assert abs(d.density_kg_m3 / rho - 1) < 1e-12
    np.testing.assert_allclose(d.acceleration_m_s2 * 500.0, d.force_N)
    assert d.torque_N_m is None and d.dynamic_pressure_Pa == pytest.approx(0.5 * rho * 7000**2)
    given = drag.drag(r_e, v_e, frame="ecef", density_kg_m3=1e-12)
    assert given.density_kg_m3 == 1e-12
    with pytest.raises(InputError, match="needs the epoch"):
        drag.drag(r, v)
    with pytest.raises(InputError, match="cd must be within"):
        drag.force_N(v, 1e-12, -1.0, 1.0)
    with pytest.raises(InputError, match="v_m_s must be finite; got nan"):
        drag.relative_velocity(r, [np.nan, 0, 0])
