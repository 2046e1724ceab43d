"""The scene stream's publish-only mode and batched states (1000 vehicles at 10 Hz):
a publisher socket with ``?mode=publish`` gets nothing back but errors; ``{type: "states"}``
publishes many states in one message, a bad entry getting an error with its index; the JSBSim
ScenePublisher uses both."""
import json
import threading
import time

import pytest

R = [6378137.0 + 5000.0, 0.0, 1000.0]


def _ws(srv, path, **kw):
    """A client that buffers what it does not read (a full queue would stall its close
    handshake for close_timeout)."""
    from websockets.sync.client import connect
    kw.setdefault("max_queue", None)
    return connect(srv.ws_url + path, max_size=None, compression=None, close_timeout=2, **kw)


@pytest.fixture(scope="module")
def srv(tmp_path_factory):
    from server.testing import LiveServer
    with LiveServer(tmp_path_factory.mktemp("scene")) as s:
        yield s


def _collect(sub, want: dict, timeout=10.0, seq=lambda s: s.get("seq")) -> dict:
    """Read states until each id in ``want`` has reached its seq; returns the last states."""
    last = {}
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline and any(
            seq(last.get(k, {})) != v for k, v in want.items()):
        m = json.loads(sub.recv(timeout=timeout))
        for s in m.get("states", ()):
            last[s["id"]] = s
    return last


def test_publish_only_batches_reach_subscribers_and_nothing_comes_back(srv):
    from websockets.exceptions import ConnectionClosed
    with _ws(srv, "/v1/scene/default") as sub1, _ws(srv, "/v1/scene/default") as sub2:
        assert json.loads(sub1.recv(timeout=10))["type"] == "snapshot"
        assert json.loads(sub2.recv(timeout=10))["type"] == "snapshot"
        with _ws(srv, "/v1/scene/default?mode=publish") as pub:
            for seq in range(20):
                pub.send(json.dumps({"type": "states", "states": [
                    {"id": f"b{i}", "seq": seq, "t": seq * 0.1, "r_ecef_m": R,
                     "v_ecef_m_s": [0, 7600.0, 0], "extra": {"i": i}} for i in range(250)]}))
            want = {f"b{i}": 19 for i in range(250)}
            a, b = _collect(sub1, want), _collect(sub2, want)
            assert a == b and a["b7"]["extra"] == {"i": 7} and a["b7"]["r_ecef_m"] == R
            with pytest.raises(TimeoutError):
                pub.recv(timeout=0.5)            # publish-only: no snapshot, no echo
        gone = set()
        while len(gone) < 250:
            m = json.loads(sub1.recv(timeout=10))
            if m["type"] == "gone":
                gone.add(m["id"])
    with _ws(srv, "/v1/scene/default?mode=sideways") as bad:
        assert json.loads(bad.recv(timeout=10))["error"]["field"] == "mode"
        with pytest.raises(ConnectionClosed) as exc:
            bad.recv(timeout=10)
        assert exc.value.rcvd.code == 4400


def test_a_bad_entry_of_a_batch_gets_its_index(srv):
    with _ws(srv, "/v1/scene/default") as sub:
        json.loads(sub.recv(timeout=10))
        with _ws(srv, "/v1/scene/default?mode=publish") as pub:
            pub.send(json.dumps({"type": "states", "states": [
                {"id": "ok-1", "seq": 1, "t": 0, "r_ecef_m": R},
                {"id": "bad", "seq": 1, "t": 0, "r_ecef_m": [1, 2]},
                {"id": "ok-2", "seq": 1, "t": 0, "r_ecef_m": R},
                "not a state",
                {"id": "ok-3", "seq": 1, "epoch": "2026-12-12T12:00:00Z", "r_ecef_m": R}]}))
            errs = [json.loads(pub.recv(timeout=10))["error"] for _ in range(2)]
            assert [(e["index"], e["field"]) for e in errs] == [(1, "r_ecef_m"), (3, "states")]
            assert errs[0]["detail"].startswith("states[1]: ")
            got = _collect(sub, {"ok-1": 1, "ok-2": 1, "ok-3": 1})
            assert "bad" not in got
            pub.send(json.dumps({"type": "states", "states": {"id": "x"}}))
            assert json.loads(pub.recv(timeout=10))["error"]["field"] == "states"


def test_subscribe_only_sockets_do_not_publish(srv):
    with _ws(srv, "/v1/scene/default?mode=subscribe") as sub:
        assert json.loads(sub.recv(timeout=10))["type"] == "snapshot"
        sub.send(json.dumps({"type": "state", "id": "s", "t": 0, "r_ecef_m": R}))
        assert json.loads(sub.recv(timeout=10))["error"]["field"] == "mode"


def test_jsbsim_scene_publisher_sends_batches_on_a_publish_only_socket(srv):
    from envclient.jsbsim import ScenePublisher
    got, ready = {}, threading.Event()

    def subscribe():
        with _ws(srv, "/v1/scene/default") as sub:
            json.loads(sub.recv(timeout=10))
            ready.set()
            got.update(_collect(sub, {f"p{i}": 299 for i in range(3)}, timeout=20,
                                seq=lambda s: s.get("extra", {}).get("seq")))
    th = threading.Thread(target=subscribe, daemon=True)
    th.start()
    assert ready.wait(10)
    pub = ScenePublisher(srv.url, "default", warn=False)
    assert pub.ws_url.endswith("?mode=publish")
    for seq in range(300):                   # faster than one message each: batched
        for i in range(3):
            pub.publish(f"p{i}", seq * 0.1, R, [0.0, 1.0, 0.0], extra={"seq": seq})
    pub.flush(10)
    th.join(20)
    assert pub.error is None and pub.sent == 900 and pub.dropped == 0
    assert {k: v["extra"]["seq"] for k, v in got.items()} == {"p0": 299, "p1": 299, "p2": 299}
