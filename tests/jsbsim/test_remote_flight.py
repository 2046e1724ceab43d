"""Flights against a live service (uvicorn in a subprocess): the remote source gives the local
source's trajectory, and the fault policy holds when the service is killed mid-flight."""
from __future__ import annotations

import threading
import time

import numpy as np
import pytest

from envclient.jsbsim import LocalSource, RemoteSource, ServiceLostError, fly

pytest.importorskip("server")
from envcore import Environment  # noqa: E402
from server.testing import LiveServer  # noqa: E402

CONFIG = {"name": "jsbsim-remote", "epoch": "2026-12-12T12:00:00Z",
          "gravity": {"model": "zonal6"}, "atmosphere": {"model": "us76"}}


@pytest.mark.parametrize("batch,lead", [(1, 0), (4, 2)])
def test_remote_equals_local(live, batch, lead):
    """Same environment configuration on the service and in-process, same request schedule:
    the same trajectory to 1e-9 relative (in fact bit for bit: the same envcore code evaluates
    the same points, and msgpack carries float64 exactly)."""
    end = 15.0 if batch == 1 else 30.0           # one request per step is slower: shorter
    remote = fly(RemoteSource(live.url, CONFIG["name"], config=CONFIG), end_time_s=end,
                 batch=batch, lead=lead)
    local = fly(LocalSource(Environment(CONFIG)), end_time_s=end, batch=batch, lead=lead)
    assert remote.completed and local.completed and remote.steps == local.steps == end * 120
    assert remote.info.epoch == "2026-12-12T12:00:00Z" and remote.epa0_rad == local.epa0_rad
    r_remote, r_local = remote.log.vector("r_ecef_"), local.log.vector("r_ecef_")
    rel = np.linalg.norm(r_remote - r_local, axis=1) / np.linalg.norm(r_local, axis=1)
    assert rel.max() < 1e-9
    for col in ("env_pressure_Pa", "env_gravity_x_m_s2", "mach", "qbar_Pa"):
        np.testing.assert_allclose(remote.log[col], local.log[col], rtol=1e-9, atol=1e-12)


def test_unknown_environment_is_a_clear_error(live):
    from envclient.jsbsim import SourceError
    with pytest.raises(SourceError, match="no-such-world"):
        fly(RemoteSource(live.url, "no-such-world"), end_time_s=1.0)


def test_service_killed_mid_flight_stops_the_flight(tmp_path):
    """Policy: each answer is awaited timeout_s; then reconnect and re-send, for retry_s in all;
    then ServiceLostError, with the partial log; never a step with stale values."""
    srv = LiveServer(tmp_path / "store").start()
    killed = {}

    def kill_at_20s(fl):
        if not killed and fl.fdm.get_sim_time() >= 20.0:
            srv.kill()
            killed["t"] = fl.fdm.get_sim_time()
            killed["wall"] = time.monotonic()
    try:
        with pytest.raises(ServiceLostError) as err:
            fly(RemoteSource(srv.url, "default", timeout_s=1.0, retry_s=1.5,
                             retry_interval_s=0.1), end_time_s=60.0, on_step=kill_at_20s)
    finally:
        srv.stop()
    waited = time.monotonic() - killed["wall"]
    assert 1.4 < waited < 5.0                      # the retry budget, then a clear stop
    msg = str(err.value)
    assert "stopped answering" in msg and srv.url in msg and "retried for 1.5 s" in msg
    partial = err.value.result
    assert not partial.completed and partial.error
    t = partial.log["t_s"]
    # every flown step had its own answer: after the kill only the steps already answered (the
    # rest of the current 16-step batch, < 16 dt) are flown, then the flight stops
    assert killed["t"] <= t[-1] < killed["t"] + 16 / 120
    assert np.isfinite(partial.log["env_pressure_Pa"]).all()


def test_service_restarted_within_the_budget_is_recovered(tmp_path):
    """Killed at 10 s and back (same port and store) within the retry budget: the flight
    reconnects, re-sends the unanswered requests and finishes on the same trajectory."""
    srv = LiveServer(tmp_path / "store").start()
    state = {}

    def bounce(fl):
        if not state and fl.fdm.get_sim_time() >= 10.0:
            srv.kill()
            state["thread"] = threading.Thread(target=srv.start)
            state["thread"].start()
    src = RemoteSource(srv.url, "default", timeout_s=2.0, retry_s=30.0, retry_interval_s=0.1)
    try:
        res = fly(src, end_time_s=15.0, on_step=bounce, batch=2, lead=2)
        state["thread"].join()
    finally:
        srv.stop()
    assert res.completed and src.reconnects >= 1
    ref = fly(LocalSource(Environment()), end_time_s=15.0, batch=2, lead=2)
    np.testing.assert_allclose(res.log.vector("r_ecef_"), ref.log.vector("r_ecef_"), rtol=1e-12)


def test_flight_is_published_on_the_scene_stream(live):
    """States at 10 Hz of flight time reach a scene subscriber (the dashboard's stream) with the
    vehicle's id, its flight time and its ECEF state, and the vehicle is 'gone' at the end."""
    import envclient
    from envclient.jsbsim import ScenePublisher
    got, ready = [], threading.Event()

    def subscribe():
        with envclient.Client(live.url).scene("default") as scene:
            ready.set()
            for msg in scene:
                got.append(msg)
                if msg.get("type") == "gone":
                    return
    th = threading.Thread(target=subscribe, daemon=True)
    th.start()
    assert ready.wait(10)
    pub = ScenePublisher(live.url, "default", rate_hz=10.0)
    res = fly(RemoteSource(live.url, "default"), end_time_s=5.0, publisher=pub,
              vehicle_id="J246-scene-test")
    th.join(10)
    assert pub.error is None and pub.sent == 51     # t = 0, 0.1, ..., 5.0 s
    states = [s for m in got if m.get("type") == "states" for s in m["states"]]
    assert states and all(s["id"] == "J246-scene-test" for s in states)
    last = states[-1]
    i = int(np.argmin(np.abs(res.log["t_s"] - last["t"])))
    np.testing.assert_allclose(last["r_ecef_m"], res.log.vector("r_ecef_")[i], rtol=1e-12)
    assert "alt_m" in last["extra"] and got[-1] == {"type": "gone", "id": "J246-scene-test"}
