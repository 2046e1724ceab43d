"""envcore._pointpath: the plain-float kernels of Environment.at for one point equal the
vectorised models (to 1e-15 relative: numpy's exp/log/pow may differ from the C library's by
an ulp) over their domains, and the single-point Environment.at equals the array one."""
from __future__ import annotations

import numpy as np
import pytest

from envcore import Environment, _pointpath, atmosphere, gravity

RNG = np.random.default_rng(20261212)
US76_EDGES = [-5000.0, 0.0, 11000.0, 20000.0, 32000.0, 47000.0, 51000.0, 71000.0, 79999.9,
              80000.0, 80000.1, 84852.0, 85999.0, 86000.0, 86000.1, 91000.0, 110000.0,
              120000.0, 150000.0, 500000.0, 999999.0, 1e6]


def _same(a, b, rtol=1e-15):
    a, b = np.asarray(a, float), np.asarray(b, float)
    scale = np.maximum(np.abs(a), np.abs(b))
    ok = (a == b) | (np.abs(a - b) <= rtol * scale)
    return bool(ok.all())


def test_us76_kernel_equals_the_vectorised_model():
    z = np.concatenate([RNG.uniform(-5000.0, 1e6, 2000), US76_EDGES,
                        RNG.uniform(79000.0, 87000.0, 300)])
    kernel = _pointpath.atmosphere_kernel("us76", {})
    ref = atmosphere.evaluate("us76", z)
    states = [kernel(h) for h in z]
    for name in ("temperature_K", "pressure_Pa", "density_kg_m3", "speed_of_sound_m_s",
                 "dynamic_viscosity_Pa_s", "kinematic_viscosity_m2_s",
                 "mean_molar_mass_kg_kmol", "number_density_m3", "number_density_N2_m3",
                 "number_density_O2_m3", "number_density_O_m3", "number_density_Ar_m3",
                 "number_density_He_m3", "number_density_H_m3", "exospheric_temperature_K"):
        assert _same([getattr(s, name) for s in states], getattr(ref, name), 1e-15), name
    assert kernel(-5000.1) is None and kernel(1e6 + 1) is None   # outside: the full path


@pytest.mark.parametrize("model", ["isa2", "isa3", "constant"])
def test_simple_models_one_point(model):
    kernel = _pointpath.atmosphere_kernel(model, {})
    lo, hi = atmosphere.MODELS[model].validity.get("alt_m", (None, None))[:2]
    z = RNG.uniform(-5000.0 if lo is None else lo, 1e5 if hi is None else hi, 50)
    ref = atmosphere.evaluate(model, z)
    for i, h in enumerate(z):
        s = kernel(h)
        assert s.temperature_K == ref.temperature_K[i]
        assert s.pressure_Pa == ref.pressure_Pa[i] and s.density_kg_m3 == ref.density_kg_m3[i]


@pytest.mark.parametrize("model,opts", [
    ("point", {}), ("j2", {}), ("zonal6", {}), ("zonal6", {"centrifugal": True}),
    ("j2", {"gm_m3_s2": 3.986004418e14, "j2": 1.08262982e-3, "radius_m": 6378137.0})])
def test_gravity_kernels_equal_the_vectorised_models(model, opts):
    kernel = _pointpath.gravity_kernel(model, opts)
    d = RNG.normal(size=(1000, 3))
    r = d / np.linalg.norm(d, axis=1)[:, None] * RNG.uniform(6.378e6, 4.3e7, 1000)[:, None]
    ref = gravity.acceleration(model, r, **opts)
    got = np.array([kernel(p) for p in r])
    assert np.abs(got - ref).max() <= 1e-15 * np.abs(ref).max()
    if model != "point":
        assert kernel([1e6, 0.0, 0.0]) is None          # inside the Earth: the full path raises


def test_not_covered_is_none():
    assert _pointpath.gravity_kernel("j2", {"third_bodies": ("sun",)}) is None
    assert _pointpath.gravity_kernel("spherical_harmonics", {"degree": 4}) is None
    assert _pointpath.atmosphere_kernel("us76", {"geoid": True}) is None
    assert _pointpath.atmosphere_kernel("nrlmsise00", {}) is None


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
    from envcore import geodesy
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
    """flight_values(env, t, r, v) = the atmosphere, wind (+ turbulence) and gravity of
    env.at(t, r, v) for one point, exactly (the same kernels, or env.at itself)."""
    from envcore import geodesy
    cfg = dict(config, name="flightvalues")
    env_a, env_b = Environment(cfg), Environment(cfg)     # turbulence: one history each
    for i, alt in enumerate((10.0, 5000.0, 15000.0, 80500.0, 150e3, 400e3)):
        if "isa3" in str(config) and alt > 25000:
            continue
        r = list(geodesy.geodetic_to_ecef(28.6, -80.6 + i, alt))
        v = [10.0 * i, 200.0, -50.0]
        got = _pointpath.flight_values(env_a, float(i), r, v, "J246")
        s = env_b.at(float(i), r, v, vehicle="J246", include=("atmosphere", "wind", "gravity"))
        atm = s.atmosphere
        assert got[:4] == (atm.temperature_K, atm.pressure_Pa, atm.density_kg_m3,
                           atm.speed_of_sound_m_s)
        wind = np.asarray(s.wind_ned_m_s) + (0.0 if s.turbulence_ned_m_s is None
                                             else np.asarray(s.turbulence_ned_m_s))
        assert np.array_equal(got[4], wind) and np.array_equal(got[5], s.gravity_ecef_m_s2)
