"""Environment.at for one point: the single-point path (the domains' one-point kernels) equals
the array one, Environment.flight_values equals the samples, and vehicle sessions keep their
turbulence apart (the domain kernels themselves: tests/atmosphere/test_point_kernel.py,
tests/gravity/test_gravity_point.py)."""
from __future__ import annotations

import numpy as np
import pytest

from envcore import Environment, InputError, geodesy

RNG = np.random.default_rng(20261212)


def _same(a, b, rtol=1e-15):
    a, b = np.asarray(a, float), np.asarray(b, float)
    scale = np.maximum(np.abs(a), np.abs(b))
    ok = (a == b) | (np.abs(a - b) <= rtol * scale)
    return bool(ok.all())


@pytest.mark.parametrize("config", [
    {},
    {"atmosphere": "isa3", "gravity": "zonal6"},
    {"atmosphere": {"model": "table", "above_top": "error",
                    "table": {"alt_m": [0.0, 50e3, 300e3], "temperature_K": [288.0, 270.0, 900.0],
                              "pressure_Pa": [101325.0, 80.0, 1e-5]}},
     "gravity": {"model": "j2", "gm_m3_s2": 3.986004418e14}},
])
def test_environment_single_point_equals_array(config):
    """Through Environment.at the one-point and array paths also differ by their geodesy
    (plain-float vs vectorised ECEF -> geodetic, ~1e-9 m in height), hence 1e-12."""
    env = Environment(dict(config, name="pointpath"))
    lat = RNG.uniform(-89.0, 89.0, 40)
    lon = RNG.uniform(-180.0, 180.0, 40)
    alt = RNG.uniform(0.0, 19000.0 if config.get("atmosphere") == "isa3" else 250e3, 40)
    r = geodesy.geodetic_to_ecef(lat, lon, alt)
    v = RNG.normal(size=(40, 3)) * 100.0
    t = RNG.uniform(0.0, 3600.0, 40)
    many = env.at(t, r, v, include=("atmosphere", "wind", "gravity"))
    for i in range(40):
        one = env.at(float(t[i]), r[i], v[i], include=("atmosphere", "wind", "gravity"))
        assert one.epoch.jd2("tt") == tuple(x[i] for x in many.epoch.jd2("tt"))
        assert (env.epoch + float(t[i])).jd2("tt") == one.epoch.jd2("tt")
        for name in ("temperature_K", "pressure_Pa", "density_kg_m3", "speed_of_sound_m_s"):
            assert _same(getattr(one.atmosphere, name), getattr(many.atmosphere, name)[i],
                         1e-12), name
        assert _same(one.gravity_ecef_m_s2, many.gravity_ecef_m_s2[i], 1e-15)
        g = np.linalg.norm(one.gravity_ecef_m_s2)
        assert np.abs(one.gravity_ned_m_s2 - many.gravity_ned_m_s2[i]).max() < 1e-14 * g


@pytest.mark.parametrize("config", [
    {}, {"gravity": "zonal6", "atmosphere": "isa3"},
    {"wind": {"mean": "log-profile", "turbulence": "dryden", "seed": 3}},     # the full path
    {"atmosphere": {"model": "us76", "geoid": True}, "gravity": {"model": "egm2008",
                                                                 "degree": 4}},
])
def test_flight_values_are_the_samples(config):
    """env.flight_values(t, r, v) = the atmosphere, wind (+ turbulence) and gravity of
    env.at(t, r, v) for one point, exactly (the same kernels, or env.at itself)."""
    cfg = dict(config, name="flightvalues")
    env_a, env_b = Environment(cfg), Environment(cfg)     # turbulence: one history each
    for i, alt in enumerate((10.0, 5000.0, 15000.0, 80500.0, 150e3, 400e3)):
        if "isa3" in str(config) and alt > 25000:
            continue
        r = list(geodesy.geodetic_to_ecef(28.6, -80.6 + i, alt))
        v = [10.0 * i, 200.0, -50.0]
        got = env_a.flight_values(float(i), r, v, vehicle="J246")
        s = env_b.at(float(i), r, v, vehicle="J246", include=("atmosphere", "wind", "gravity"))
        atm = s.atmosphere
        assert got[:4] == (atm.temperature_K, atm.pressure_Pa, atm.density_kg_m3,
                           atm.speed_of_sound_m_s)
        wind = np.asarray(s.wind_ned_m_s) + (0.0 if s.turbulence_ned_m_s is None
                                             else np.asarray(s.turbulence_ned_m_s))
        assert np.array_equal(got[4], wind) and np.array_equal(got[5], s.gravity_ecef_m_s2)


TURBULENT = {"name": "sessions", "wind": {"mean": "none", "turbulence": "dryden", "seed": 5}}
R = [6378137.0 + 800.0, 0.0, 0.0]
V = [0.0, 60.0, 5.0]


def test_sessions_keep_their_turbulence_apart():
    """Two sessions of one environment have independent turbulence: stepping one does not
    move the other, whose record is that of a fresh environment's vehicle of its id; a session
    is independent of the environment's own table (at(..., vehicle=))."""
    env = Environment(TURBULENT)
    a, b = env.session("a"), env.session("b")
    for k in range(50):
        a.at(k * 0.01, R, V)
        env.at(k * 0.01, R, V, vehicle="b")               # the table's "b", not session b
    fresh = Environment(TURBULENT)
    for k in range(5):
        got = b.at(k * 0.01, R, V).turbulence_ned_m_s
        want = fresh.at(k * 0.01, R, V, vehicle="b").turbulence_ned_m_s
        np.testing.assert_array_equal(got, want)
    # two sessions of the same id are two histories of the same stream
    c = env.session("a")
    np.testing.assert_array_equal(c.at(0.0, R, V).turbulence_ned_m_s,
                                  Environment(TURBULENT).at(0.0, R, V, vehicle="a")
                                  .turbulence_ned_m_s)


def test_flight_values_take_the_kernels_for_calm_air(monkeypatch):
    """In calm air (the default environment: US76, J2, no wind) flight_values never builds a
    sample: the plain-float kernels answer, equal to the sample (previous test)."""
    env = Environment()

    def no_sample(*args, **kwargs):
        raise AssertionError("the sample path was taken")
    monkeypatch.setattr(env, "_sample", no_sample)
    r = list(geodesy.geodetic_to_ecef(28.6, -80.6, 10_000.0))
    fv = env.flight_values(1.0, r, [0.0, 200.0, 0.0])
    assert fv.temperature_K == Environment().at(1.0, r).atmosphere.temperature_K


@pytest.mark.parametrize("t, r, v, field", [
    ("not a time", [7e6, 0.0, 0.0], None, "epoch"),
    (float("nan"), [7e6, 0.0, 0.0], None, "t"),
    (1.0, ["7e6", 0.0, 0.0], None, "r_ecef_m"),
    (1.0, [7e6, 0.0, 0.0, 1.0], None, "r_ecef_m"),
    (1.0, [7e6, 0.0, 0.0], [0.0, float("inf"), 0.0], "v_ecef_m_s"),
])
def test_flight_values_check_their_inputs_as_at_does(t, r, v, field):
    """The calm-air kernels use neither the time nor the velocity, yet a bad one is the same
    InputError as from at(): never silently ignored."""
    env = Environment()
    with pytest.raises(InputError) as err:
        env.flight_values(t, r, v)
    assert err.value.field == field
    with pytest.raises(InputError):
        env.at(t, r, v, include=("atmosphere", "wind", "gravity"))
