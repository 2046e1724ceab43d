"""Faults: a service killed (SIGKILL) in the middle of environment writes, clients that vanish
mid-stream, a scene subscriber that stops reading, a vehicle that stops publishing.

(The JSBSim fault policy, the service lost mid-flight, is tested in
tests/jsbsim/test_remote_flight.py::test_service_killed_mid_flight_stops_the_flight.)
"""
import json
import os
import signal
import threading
import time

import httpx
import pytest

from envcore import Environment
from envcore.environment import validate_config

R = [6378137.0 + 5000.0, 0.0, 1000.0]
DELETED = object()


def _ws(srv, path, **kw):
    """A client that buffers what it does not read (a full queue would stall its close
    handshake for close_timeout)."""
    from websockets.sync.client import connect
    kw.setdefault("max_queue", None)
    return connect(srv.ws_url + path, max_size=None, compression=None, close_timeout=2, **kw)


def _config(name: str, k: int) -> dict:
    """Configurations of several shapes (a table of 200 rows makes the file large enough that
    a kill can land inside a write)."""
    alt = [float(i * 500) for i in range(200)]
    return [
        {"name": name, "atmosphere": "isa3", "description": f"write {k}"},
        {"name": name, "epoch": "2026-12-12T12:00:00Z", "gravity": {"model": "zonal6"},
         "description": f"write {k}"},
        {"name": name, "atmosphere": {"model": "table", "table": {
            "alt_m": alt, "temperature_K": [288.15 - 0.001 * a for a in alt]},
            "base_pressure_Pa": 101325.0},
         "description": f"write {k}"},
    ][k % 3]


class Writer(threading.Thread):
    """Creates, replaces and deletes its own environments until stopped; records what the
    service acknowledged (acked) and what was in flight when it stopped (pending)."""

    def __init__(self, url: str, wid: int, stop: threading.Event):
        super().__init__(daemon=True)
        self.url, self.wid, self.stop = url, wid, stop
        self.acked: dict = {}
        self.pending: dict = {}
        self.count = 0

    def run(self):
        with httpx.Client(base_url=self.url, timeout=5) as c:
            k = 0
            while not self.stop.is_set():
                name = f"w{self.wid}-{k % 7}"
                delete = k % 5 == 4 and self.acked.get(name, DELETED) is not DELETED
                cfg = None if delete else _config(name, k)
                self.pending[name] = DELETED if delete else cfg
                try:
                    r = c.delete(f"/v1/environments/{name}") if delete else \
                        c.post("/v1/environments", json=cfg)
                except httpx.HTTPError:
                    return                       # the service died: this one stays pending
                if r.status_code not in (200, 201):
                    raise AssertionError(r.text)
                self.acked[name] = self.pending.pop(name)
                self.count += 1
                k += 1


def _check_store(data_dir, writers) -> int:
    """The store parses, every environment in it is valid and builds, and each name holds what
    was last acknowledged or what was in flight."""
    path = os.path.join(data_dir, "environments.json")
    with open(path, encoding="utf-8") as fh:
        doc = json.load(fh)                      # never half-written
    stored = doc["environments"]
    for name, cfg in stored.items():
        assert validate_config(cfg) == cfg, name
        Environment(cfg)
    for w in writers:
        for name, want in w.acked.items():
            allowed = [want] + ([w.pending[name]] if name in w.pending else [])
            got = stored.get(name, DELETED)
            assert any(got is a if a is DELETED else
                       (got is not DELETED and got["description"] == a["description"])
                       for a in allowed), (name, got, allowed)
    return len(stored)


@pytest.mark.parametrize("workers", [1, 2])
def test_sigkill_during_writes_never_corrupts_the_store(tmp_path, workers, capsys):
    """Three rounds: writers busy, the service SIGKILLed (with two workers: one worker, then
    the whole service) at a random moment, restarted on the same store, checked."""
    import random

    from server.testing import LiveServer
    rng = random.Random(workers)
    data = str(tmp_path / "store")
    kills = writes = 0
    for round_ in range(3):
        args = ("--workers", "2") if workers == 2 else ()
        srv = LiveServer(data, args=args, timeout_s=60).start()
        try:
            stop = threading.Event()
            ws_ = [Writer(srv.url, 10 * round_ + i, stop) for i in range(3)]
            for w in ws_:
                w.start()
            # every writer busy before the random moment (on a loaded machine the first
            # write can take longer than the whole window)
            deadline = time.monotonic() + 30.0
            while not all(w.count > 0 for w in ws_) and time.monotonic() < deadline:
                time.sleep(0.05)
            time.sleep(rng.uniform(0.8, 1.6))
            if workers == 2:
                import psutil
                kids = psutil.Process(srv.proc.pid).children()
                assert kids
                os.kill(kids[0].pid, signal.SIGKILL)     # one worker dies mid-write
                kills += 1
                time.sleep(rng.uniform(0.3, 0.8))
                kids = psutil.Process(srv.proc.pid).children(recursive=True)   # respawned too
            srv.proc.send_signal(signal.SIGKILL)
            srv.proc.wait(10)
            kills += 1
            if workers == 2:                             # the workers it leaves, if any
                for k in kids:
                    try:
                        k.kill()
                    except psutil.NoSuchProcess:
                        pass
            stop.set()
            for w in ws_:
                w.join(10)
            writes += sum(w.count for w in ws_)
            assert all(w.count > 0 for w in ws_)
            n = _check_store(data, ws_)
        finally:
            srv.stop()
        # the restarted service serves every stored environment and left no temporary file
        with LiveServer(data) as again:
            names = [e["name"] for e in httpx.get(again.url + "/v1/environments").json()[
                "environments"]]
            assert len(names) == n + 1
            for name in names[1:4]:
                assert httpx.get(f"{again.url}/v1/environments/{name}/sample",
                                 params={"t": 0, "r_ecef_m": "6379137,0,0"}).status_code == 200
        assert not [f for f in os.listdir(data) if f.endswith(".tmp")]
    with capsys.disabled():
        print(f"\nSIGKILL x{kills} ({workers} worker(s)) during {writes} acknowledged writes: "
              "store intact every time")


def test_abrupt_disconnect_mid_stream_ends_the_vehicle(live_srv):
    """A publisher whose TCP connection vanishes (no close frame) mid-stream: its vehicle is
    'gone' for the scene, the service logs nothing and serves the next client."""
    with _ws(live_srv, "/v1/scene/default") as scene:
        assert json.loads(scene.recv(timeout=10))["type"] == "snapshot"
        veh = _ws(live_srv, "/v1/stream/default")
        for seq in range(30):
            veh.send(json.dumps({"seq": seq, "t": seq, "r_ecef_m": R, "id": "vanishing"}))
        veh.recv(timeout=10)
        veh.socket.close()                      # abrupt
        seen_gone = False
        deadline = time.monotonic() + 10
        while time.monotonic() < deadline and not seen_gone:
            m = json.loads(scene.recv(timeout=10))
            seen_gone = m == {"type": "gone", "id": "vanishing"}
        assert seen_gone
    with _ws(live_srv, "/v1/stream/default") as ws:
        ws.send(json.dumps({"seq": 1, "t": 0, "r_ecef_m": R}))
        assert json.loads(ws.recv(timeout=10))["type"] == "sample"
    time.sleep(0.2)
    assert "Traceback" not in live_srv.log()


def test_stuck_scene_subscriber_is_bounded_and_gets_the_newest(live_srv):
    """A subscriber that stops reading while 100 vehicles publish 20,000 states: publishers are
    not held up, a reading subscriber is unaffected, the service's memory stays bounded (one
    pending state per vehicle), and when the stuck one reads again its last state of each
    vehicle is the newest published."""
    import psutil
    n_veh, rounds = 100, 200
    stuck = _ws(live_srv, "/v1/scene/default", max_queue=1)
    assert json.loads(stuck.recv(timeout=10))["type"] == "snapshot"
    fast = _ws(live_srv, "/v1/scene/default")
    assert json.loads(fast.recv(timeout=10))["type"] == "snapshot"
    fast_last: dict = {}

    def read_fast():
        try:
            while True:
                m = json.loads(fast.recv(timeout=5))
                for s in m.get("states", ()):
                    fast_last[s["id"]] = s["seq"]
        except Exception:  # noqa: BLE001 - closed or quiet: done
            return
    th = threading.Thread(target=read_fast, daemon=True)
    th.start()
    rss0 = psutil.Process(live_srv.proc.pid).memory_info().rss
    pub = _ws(live_srv, "/v1/scene/default?mode=publish")
    pad = "p" * 2000                           # 2 kB per state: 40 MB in all
    t0 = time.perf_counter()
    for seq in range(rounds):
        pub.send(json.dumps({"type": "states", "states": [
            {"id": f"s{i:03d}", "seq": seq, "t": seq, "r_ecef_m": R, "extra": {"pad": pad}}
            for i in range(n_veh)]}))
    pub_s = time.perf_counter() - t0
    time.sleep(1.0)
    rss1 = psutil.Process(live_srv.proc.pid).memory_info().rss
    th.join(15)
    assert pub_s < 30
    assert all(fast_last.get(f"s{i:03d}") == rounds - 1 for i in range(n_veh)), fast_last
    # 40 MB published; the stuck subscriber's mailbox holds one state per vehicle (and the
    # socket buffers what the kernel takes): far below what was published
    assert rss1 - rss0 < 30 * 2 ** 20, (rss1 - rss0) / 2 ** 20
    last: dict = {}
    deadline = time.monotonic() + 20
    while time.monotonic() < deadline and not all(last.get(f"s{i:03d}") == rounds - 1
                                                  for i in range(n_veh)):
        m = json.loads(stuck.recv(timeout=10))
        for s in m.get("states", ()):
            last[s["id"]] = s["seq"]
    assert all(last.get(f"s{i:03d}") == rounds - 1 for i in range(n_veh))
    for ws in (pub, stuck, fast):
        ws.close()


def test_silent_vehicle_is_marked_stale_by_the_service(tmp_path):
    """ENVCORE_SCENE_STALE_S = 0.5: a vehicle that stops publishing (its stream open) is sent
    as 'stale' to subscribers, listed in a new subscriber's snapshot, and live again with its
    next state; the dashboard's feed shows it grey (stale) on the service's word."""
    from server.testing import LiveServer
    from web.feed import VehicleFeed
    with LiveServer(tmp_path, env={"ENVCORE_SCENE_STALE_S": "0.5"}) as srv:
        feed = VehicleFeed(None, stale_after_s=3600.0)    # its own clock would never say so
        with _ws(srv, "/v1/scene/default") as sub, \
                _ws(srv, "/v1/scene/default?mode=publish") as pub:
            feed.handle(json.loads(sub.recv(timeout=10)))
            feed.stale_after_s = 3600.0
            pub.send(json.dumps({"type": "state", "id": "quiet", "t": 0, "r_ecef_m": R}))
            t0 = time.monotonic()
            kinds = []
            while "stale" not in kinds:
                m = json.loads(sub.recv(timeout=5))
                feed.handle(m)
                kinds.append(m["type"])
            assert m == {"type": "stale", "ids": ["quiet"]} and time.monotonic() - t0 >= 0.4
            feed.stale_after_s = 3600.0
            assert feed.status(feed.tracks["quiet"]) == "stale"
            with _ws(srv, "/v1/scene/default") as late:
                snap = json.loads(late.recv(timeout=10))
                assert snap["stale_ids"] == ["quiet"] and snap["states"][0]["id"] == "quiet"
            pub.send(json.dumps({"type": "state", "id": "quiet", "t": 1, "r_ecef_m": R}))
            m = json.loads(sub.recv(timeout=5))
            feed.handle(m)
            assert m["type"] == "states" and feed.status(feed.tracks["quiet"]) == "live"
            m = json.loads(sub.recv(timeout=5))          # and stale again, once
            assert m == {"type": "stale", "ids": ["quiet"]}


@pytest.fixture(scope="module")
def live_srv(tmp_path_factory):
    from server.testing import LiveServer
    with LiveServer(tmp_path_factory.mktemp("faults")) as srv:
        yield srv
