"""Wind in the environment: mean wind from envcore.wind, Dryden turbulence per vehicle."""
from __future__ import annotations

import numpy as np
import pytest

from envcore import Environment, InputError, geodesy, wind

CFG = {"wind": {"mean": "log-profile", "speed_ref_m_s": 8.0, "turbulence": "dryden",
                "seed": 7, "intensity": "moderate", "dt_s": 0.01}}
R = [6378137.0 + 500.0, 0.0, 0.0]
V = [0.0, 50.0, 0.0]                       # ECEF; at (0, 0): NED (0, 50, 0)... east


def test_mean_wind_equals_envcore_wind():
    env = Environment(CFG)
    s = env.at(0.0, R, V, include=["wind"])
    direct = wind.evaluate("log-profile", s.alt_msl_m, 0.0, 0.0, speed_ref_m_s=8.0)
    np.testing.assert_array_equal(s.wind_ned_m_s, direct.wind_ned_m_s)
    assert s.turbulence_ned_m_s is None          # no vehicle named: no turbulence history


def test_turbulence_equals_dryden_stepped_directly():
    env = Environment(CFG)
    lat, lon, alt = geodesy.ecef_to_geodetic(np.array(R))
    w = wind.evaluate("log-profile", alt, speed_ref_m_s=8.0).wind_ned_m_s
    v_air = geodesy.ecef_to_ned(np.array(V), lat, lon) - w
    import zlib
    turb = wind.DrydenTurbulence(1, seed=7 * 2 ** 32 + zlib.crc32(b"J246"), intensity="moderate",
                                 dt_s=0.01)
    for k in range(5):
        got = env.at(k * 0.01, R, V, vehicle="J246").turbulence_ned_m_s
        want = turb.step(float(alt), float(np.linalg.norm(v_air)), 0).ned_m_s(v_air)
        np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-12)


def test_vehicles_are_independent_and_reproducible():
    a = Environment(CFG)
    b = Environment(CFG)
    ga = [a.at(k * 0.01, R, V, vehicle="one").turbulence_ned_m_s for k in range(3)]
    # another vehicle in between does not disturb "one"
    gb = []
    for k in range(3):
        b.at(k * 0.01, R, V, vehicle="two")
        gb.append(b.at(k * 0.01, R, V, vehicle="one").turbulence_ned_m_s)
    np.testing.assert_array_equal(ga, gb)
    assert not np.allclose(ga[1], b.at(0.01, R, V, vehicle="three").turbulence_ned_m_s)


def test_batch_of_one_vehicle_equals_its_steps():
    a, b = Environment(CFG), Environment(CFG)
    ts = np.arange(4) * 0.01
    batch = a.at(ts, np.tile(R, (4, 1)), np.tile(V, (4, 1)), vehicle="v").turbulence_ned_m_s
    one = [b.at(float(t), R, V, vehicle="v").turbulence_ned_m_s for t in ts]
    np.testing.assert_allclose(batch, one, rtol=1e-12, atol=1e-12)


def test_time_policy():
    env = Environment(CFG)
    g0 = env.at(0.0, R, V, vehicle="v").turbulence_ned_m_s
    np.testing.assert_array_equal(env.at(0.004, R, V, vehicle="v").turbulence_ned_m_s, g0)
    with pytest.raises(InputError) as exc:
        env.at(-1.0, R, V, vehicle="v")
    assert exc.value.field == "t"


def test_wind_options_are_checked():
    with pytest.raises(InputError) as exc:
        Environment({"wind": {"mean": "log-profile", "colour": 1}})
    assert exc.value.field == "wind.colour" and "speed_ref_m_s" in exc.value.valid_range
    with pytest.raises(InputError) as exc:
        Environment({"wind": {"turbulence": "karman"}})
    assert exc.value.field == "wind.turbulence"
