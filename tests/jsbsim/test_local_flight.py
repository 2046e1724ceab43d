"""Flights with an in-process envcore Environment: identity with vanilla JSBSim, felt gravity,
atmosphere as JSBSim reports it. Shortened flights (60-120 s of the J246 ascent, 30 s of the
ball in orbit) keep the file fast."""
from __future__ import annotations

import numpy as np
import pytest
from jsbsim_probes import ecef_to_eci, felt_gravity_eci, state_ecef_m

from envclient.jsbsim import LocalSource, fly
from envclient.jsbsim.reference import identity_config

envcore = pytest.importorskip("envcore")
from envcore import Environment  # noqa: E402

# An environment whose gravity differs from JSBSim's (EGM2008 to degree 8 against JSBSim's
# WGS84 J2: differences up to ~1e-4 relative), so that the correction force is exercised.
REAL = {"name": "jsbsim-test", "epoch": "2026-12-12T12:00:00Z",
        "gravity": {"model": "spherical_harmonics", "degree": 8},
        "atmosphere": {"model": "us76"}}


@pytest.fixture(scope="module")
def identity_env():
    return Environment(identity_config())


@pytest.fixture(scope="module")
def real_env():
    return Environment(REAL)


def test_identity_with_vanilla_jsbsim(identity_env):
    """JSBSim's own standard atmosphere (a table sampled from JSBSim) and its WGS84-J2 gravity
    (JSBSim's GM, J2, a) from the environment: the whole J2461 ascent flies as vanilla JSBSim
    does. Tolerance 0.05 m in position to 120 s (altitude 50 km) and 0.15 m at 420 s: JSBSim
    looks its atmosphere up at h-sl, 0.2 m from the geodetic height at 50 km (3e-5 in p and
    rho), and the table is interpolated; measured 7.5 mm at 120 s, 6 cm at 420 s. The Earth
    angle is aligned to the environment's ERA (1.75 rad here), which must not change the ECEF
    trajectory either."""
    vanilla = fly(None)
    res = fly(LocalSource(identity_env))
    assert res.completed and res.steps == vanilla.steps == 50401
    assert abs(res.epa0_rad - 1.75) < 0.01
    t = res.log["t_s"]
    dr = np.linalg.norm(res.log.vector("r_ecef_") - vanilla.log.vector("r_ecef_"), axis=1)
    assert dr[t <= 120.0].max() < 0.05 and dr.max() < 0.15
    i120 = int(np.argmin(np.abs(t - 120.0)))
    assert abs(res.log["alt_m"][i120] - vanilla.log["alt_m"][i120]) < 0.05
    assert 49e3 < res.log["alt_m"][i120] < 51e3
    # JSBSim's own atmosphere values, as the overrides reproduce them (to 120 s: T to the
    # table's 2e-6, p and rho to the h-sl/geodetic offset, 3e-5; speed of sound to 1e-6)
    first = t <= 120.0
    first[0] = False
    for name, tol in (("temperature_K", 1e-5), ("speed_of_sound_m_s", 1e-5),
                      ("pressure_Pa", 5e-5), ("density_kg_m3", 5e-5)):
        ratio = res.log[f"jsb_{name}"][first] / vanilla.log[f"jsb_{name}"][first]
        assert np.abs(ratio - 1).max() < tol, name


def test_felt_gravity_and_atmosphere_in_the_powered_ascent(real_env):
    """Felt gravity (inertial acceleration minus non-gravitational forces per unit mass) equals
    the environment's gravity at the vehicle's actual position to 1e-9 relative, and JSBSim's
    reported pressure, density and speed of sound equal the environment's at the actual state
    to 1e-6 relative, every step of the powered ascent to 60 s (Mach 1.2), with the local
    source's default schedule (one step per call)."""
    errs = []

    def check(fl):
        if fl._k % 24 or fl.fdm["forces/hold-down"]:
            return
        r, v = state_ecef_m(fl)
        g = real_env.at(fl.fdm.get_sim_time(), r, v, include=("gravity",)).gravity_ecef_m_s2
        g_eci = ecef_to_eci(np.asarray(g), fl.fdm["position/epa-rad"])
        errs.append(np.linalg.norm(felt_gravity_eci(fl) - g_eci) / np.linalg.norm(g))
    res = fly(LocalSource(real_env), end_time_s=60.0, on_step=check)
    assert res.completed and len(errs) > 200
    assert max(errs) < 1e-9
    log = res.log
    assert np.abs(log.vector("env_gravity_") - log.vector("jsb_gravity_")).max() > 1e-4
    s = real_env.at(log["t_s"], log.vector("r_ecef_"), log.vector("v_ecef_"),
                    include=("atmosphere",)).atmosphere
    for name in ("pressure_Pa", "density_kg_m3", "speed_of_sound_m_s"):
        rel = np.abs(log[f"jsb_{name}"] / np.asarray(getattr(s, name)) - 1.0)
        assert rel.max() < 1e-6, (name, rel.max())
    # the temperature JSBSim holds is a^2 / (1.4 R_jsbsim): the environment's times R_us76/R_jsb
    np.testing.assert_allclose(log["jsb_temperature_K"], log["env_temperature_K"], rtol=1e-5)
    assert log["mach"][-1] > 1.0 and 10e3 < log["qbar_Pa"].max() < 40e3


def test_felt_gravity_in_a_coast(real_env):
    """The ball in orbit (JSBSim's ball_orbit script, 244 km, engine and parachute off)."""
    errs = []

    def check(fl):
        if fl._k % 100:
            return
        r, v = state_ecef_m(fl)
        g = real_env.at(fl.fdm.get_sim_time(), r, v, include=("gravity",)).gravity_ecef_m_s2
        g_eci = ecef_to_eci(np.asarray(g), fl.fdm["position/epa-rad"])
        errs.append(np.linalg.norm(felt_gravity_eci(fl) - g_eci) / np.linalg.norm(g))
    res = fly(LocalSource(real_env), script="ball_orbit", end_time_s=30.0, on_step=check,
              vehicle_id="ball")
    assert res.completed and res.steps == 6000 and len(errs) == 60
    assert max(errs) < 1e-9
    assert 230e3 < res.log["alt_m"].min() and res.log["alt_m"].max() < 260e3
    # the ball starts with body rates: the Earth angle is left at 0, and the run says so
    assert res.epa0_rad == 0.0 and res.notes


def test_environment_errors_stop_the_flight_clearly():
    """A model outside its domain (the identity table ends at 300 km; ask for 1 km only) is an
    error of the flight, never a silent value."""
    from envclient.jsbsim import SourceError
    cfg = identity_config(table={"alt_m": [-500.0, 1000.0], "temperature_K": [291.4, 281.65],
                                 "pressure_Pa": [107478.0, 89874.6]})
    with pytest.raises(SourceError) as err:
        fly(LocalSource(Environment(cfg)), end_time_s=60.0, batch=8)
    assert "alt_m" in str(err.value)


def test_long_horizons_are_refreshed_at_acceleration_jumps(real_env):
    """16 steps per request with one more in flight (horizons 17-32 steps): at the hold-down
    release the prediction would miss by centimetres; the refresh drops and re-asks, keeping
    every step within ~1.5 mm of its evaluation point and p, rho within 1e-6 of the
    environment at the flown state."""
    res = fly(LocalSource(real_env), end_time_s=40.0, batch=16, lead=1, refresh_m=1e-3)
    log = res.log
    assert res.completed and res.refreshes > 0
    assert np.nanmax(log["prediction_error_m"]) < 2.5e-3
    s = real_env.at(log["t_s"], log.vector("r_ecef_"), log.vector("v_ecef_"),
                    include=("atmosphere",)).atmosphere
    assert np.abs(log["jsb_pressure_Pa"] / np.asarray(s.pressure_Pa) - 1).max() < 1e-6
    unrefreshed = fly(LocalSource(real_env), end_time_s=40.0, batch=16, lead=1, refresh_m=None)
    assert np.nanmax(unrefreshed.log["prediction_error_m"]) > 0.01


class _BatchesOnly(LocalSource):
    """The local source without its point function: the runner takes the batch feed."""

    def point_function(self):
        return None


def test_point_feed_equals_the_batch_feed(real_env):
    """The local source's one call per step (its point function) flies exactly as the batch
    feed with one step per request (submit/receive)."""
    from envclient.jsbsim.feeds import BatchFeed, PointFeed
    feeds: dict[str, set] = {"fast": set(), "general": set()}
    fast = fly(LocalSource(real_env), end_time_s=20.0,
               on_step=lambda fl: feeds["fast"].add(type(fl._feed)))
    general = fly(_BatchesOnly(real_env), end_time_s=20.0,
                  on_step=lambda fl: feeds["general"].add(type(fl._feed)))
    # each flight took the feed it is meant to compare
    assert feeds == {"fast": {PointFeed}, "general": {BatchFeed}}
    assert fast.steps == general.steps == 2400
    np.testing.assert_array_equal(fast.log.array, general.log.array)


def test_point_values_are_envcores_flight_values():
    """The local source hands envcore's FlightValues to the runner as they are: the fields
    must be the runner's PointValues, in order."""
    from envclient.jsbsim.sources import PointValues
    from envcore.environment import FlightValues
    assert FlightValues._fields == PointValues._fields
