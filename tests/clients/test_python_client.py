"""envclient against a live service: every method equals envcore's direct result."""
from __future__ import annotations

import asyncio

import numpy as np
import pytest

import envclient
from envcore import Environment, Epoch, geodesy, rotation

EPOCH = "2026-12-12T12:00:00Z"


@pytest.fixture
def c(live):
    with envclient.Client(live.url) as client:
        yield client


def test_service_methods(c):
    assert c.health() == {"status": "ok"}
    assert c.ready()["status"] == "ready"
    assert "rotation" in c.models()["domains"]
    assert c.models("rotation", "era")["name"] == "era"


def test_time_and_frames(c):
    t = Epoch(EPOCH)
    assert c.time(EPOCH)["jd"]["tt"] == t.jd("tt")
    many = c.time([EPOCH, "2026-12-13T00:00:00Z"])
    np.testing.assert_array_equal(many["jd"]["tt"], Epoch([EPOCH, "2026-12-13T00:00:00Z"]).jd("tt"))
    out = c.transform("eci", "ecef", [7e6, 0, 0], epoch=EPOCH)
    np.testing.assert_array_equal(out["r_m"], rotation.gcrs_to_itrs([7e6, 0, 0], t))
    rs = np.array([[7e6, 0, 0], [0, 7e6, 1e5]])
    out = c.transform("eci", "ecef", rs, epoch=EPOCH, binary=True)
    np.testing.assert_array_equal(out["r_m"], rotation.gcrs_to_itrs(rs, t))


def test_geodesy_numpy_in_out(c):
    lat = np.linspace(-80, 80, 5000)
    out = c.geodetic_to_ecef(lat, 10.0, 100.0)          # 5000 points: msgpack automatically
    assert isinstance(out["r_ecef_m"], np.ndarray) and out["r_ecef_m"].shape == (5000, 3)
    np.testing.assert_array_equal(out["r_ecef_m"], geodesy.geodetic_to_ecef(lat, 10.0, 100.0))
    back = c.ecef_to_geodetic(out["r_ecef_m"][:10], binary=False)
    np.testing.assert_allclose(back["lat_deg"], lat[:10], atol=1e-9)
    assert c.ecef_to_geodetic([6378137.0, 0, 0])["alt_m"] == pytest.approx(0.0, abs=1e-6)
    np.testing.assert_array_equal(c.ned_basis(10, 20)["ned_basis"], geodesy.ned_basis(10, 20))


def test_environments_and_sample(c):
    cfg = c.create_environment({"name": "client-env", "rotation": "era"})
    assert cfg["rotation"] == "era"
    assert "client-env" in [e["name"] for e in c.environments()["environments"]]
    assert c.environment("client-env") == Environment({"name": "client-env",
                                                       "rotation": "era"}).config
    s = c.sample("client-env", [7e6, 0, 0], [0, 7.5e3, 0], t=10.0)
    direct = Environment(cfg).at(10.0, [7e6, 0, 0], [0, 7.5e3, 0])
    assert s["alt_m"] == direct.alt_m
    rs = np.array([[7e6, 0, 0], [0, 7e6, 0]])
    s = c.sample("client-env", rs, t=[0.0, 1.0], binary=True)
    np.testing.assert_array_equal(s["alt_m"], Environment(cfg).at(np.array([0.0, 1.0]), rs).alt_m)
    assert c.delete_environment("client-env") == {"deleted": "client-env"}


def test_errors_raise_service_error(c):
    with pytest.raises(envclient.ServiceError) as exc:
        c.environment("missing")
    assert exc.value.status == 404 and exc.value.valid_range[0] == "default"
    with pytest.raises(envclient.ServiceError) as exc:
        c.geodetic_to_ecef([10, 95], 0.0)
    assert exc.value.field == "lat_deg" and exc.value.index == 1


def test_stream_iterator(c):
    env = Environment()
    states = [(float(i), [7e6 + i, 0, 0], [0, 7.5e3, 0]) for i in range(20)]
    with c.stream("default") as s:
        got = list(s.samples(states))
    assert [g["alt_m"] for g in got] == [env.at(t, r, v).alt_m for t, r, v in states]
    with c.stream("default", binary=True) as s:
        for i in range(10):
            s.send(float(i), [7e6, 0, i], [0, 0, 0])
        replies = [s.recv() for _ in range(10)]
    assert [m["seq"] for m in replies] == list(range(10))
    with c.stream("default") as s:
        s.send_raw("{}")
        with pytest.raises(envclient.StreamError):
            s.recv()
        assert s.step(0.0, [7e6, 0, 0])["alt_m"] == env.at(0.0, [7e6, 0, 0]).alt_m


def test_async_client_and_stream(live):
    async def main():
        async with envclient.AsyncClient(live.url) as ac:
            h = await ac.health()
            g = await ac.ecef_to_geodetic([7e6, 0, 0])
            async with ac.stream("default") as s:
                sample = await s.step(5.0, [7e6, 0, 0], [0, 1, 0])
                await s.send(6.0, [7e6, 0, 0])
                nxt = await s.__anext__()
            return h, g, sample, nxt
    h, g, sample, nxt = asyncio.run(main())
    assert h == {"status": "ok"} and g["alt_m"] == pytest.approx(7e6 - 6378137.0)
    assert sample["epoch"] == Environment().at(5.0, [7e6, 0, 0]).to_dict()["epoch"]
    assert nxt["seq"] == 1


def test_scene_stream(c):
    with c.scene("default") as sc:
        assert sc.recv(timeout=5)["type"] == "snapshot"
        sc.publish("sat-9", [7e6, 0, 0], [0, 7.5e3, 0], t=1.0)
        m = sc.recv(timeout=5)
        assert m["type"] == "states" and m["states"][0]["id"] == "sat-9"


def test_effects_wind_and_tle_methods(c):
    import importlib
    try:
        tle = importlib.import_module("envcore.orbits.tle")
        wind = importlib.import_module("envcore.wind")
        gg = importlib.import_module("envcore.effects.gravity_gradient")
    except ModuleNotFoundError:
        pytest.skip("needs envcore.orbits.tle, envcore.wind and envcore.effects")
    iss = ("1 25544U 98067A   08264.51782528 -.00002182  00000-0 -11606-4 0  2927",
           "2 25544  51.6416 247.4627 0006703 130.5360 325.0288 15.72125391563537")
    out = c.tle(*iss, epoch="2008-09-20T13:00:00Z")
    st = tle.propagate(tle.parse(*iss), Epoch("2008-09-20T13:00:00Z"))
    np.testing.assert_array_equal(out["r_m"], np.asarray(st.r_m)[0, 0])
    w = c.wind(100.0, model="log-profile", speed_ref_m_s=8.0)
    np.testing.assert_array_equal(
        w["wind_ned_m_s"], wind.evaluate("log-profile", 100.0, speed_ref_m_s=8.0).wind_ned_m_s)
    t = c.gravity_gradient(np.diag([1.0, 2.0, 3.0]), [7e6, 1e6, 0])
    np.testing.assert_array_equal(t["torque_N_m"],
                                  gg.torque(np.diag([1.0, 2.0, 3.0]), [7e6, 1e6, 0]))
    assert 0.0 <= c.shadow([7e6, 0, 0], epoch=EPOCH)["shadow_factor"] <= 1.0
