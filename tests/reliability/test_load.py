"""Load (short version of bench/load.py): 50 concurrent clients on 127.0.0.1 mixing single-point
GETs, batch POSTs and WebSocket streams, three rounds against one service process: zero errors,
p99 printed, RSS not growing round after round; and two workers sharing the store under
concurrent writes."""
import os
import threading

import httpx
import pytest

SECONDS = float(os.environ.get("LOAD_SECONDS", "4"))


def test_fifty_clients_zero_errors_no_growth(tmp_path, capsys):
    from bench import load
    from server.testing import LiveServer
    with LiveServer(tmp_path) as srv:
        res = load.run(srv.url, srv.proc.pid, SECONDS, rounds=3)
        log = srv.log()
    with capsys.disabled():
        for i, s in enumerate(res, 1):
            k = s["kinds"]
            print(f"\nload round {i}: {s['clients']} clients {s['seconds']:g} s, "
                  f"{s['requests']} requests, {s['errors']} errors, p99 {s['p99_ms']:.0f} ms "
                  f"(GET {k['get']['n']} p99 {k['get']['p99_ms']:.0f} ms, POST "
                  f"{k['post']['n']} p99 {k['post']['p99_ms']:.0f} ms, stream "
                  f"{k['stream']['n']} p99 {k['stream']['p99_ms']:.0f} ms), "
                  f"RSS {s['rss_mb']:.1f} MB", end="")
        print()
    for s in res:
        assert s["errors"] == 0, s["error_samples"]
        assert all(v["n"] > 0 for v in s["kinds"].values())
        assert s["scene_messages"] > 0
    # the first round warms up (caches, allocator pools); after it, no growth beyond noise
    assert res[2]["rss_mb"] - res[1]["rss_mb"] < 8.0, [s["rss_mb"] for s in res]
    assert "Traceback" not in log


def test_load_generator_refuses_other_addresses():
    from bench.load import _loopback_only
    _loopback_only("http://127.0.0.1:8000")
    _loopback_only("http://localhost:8000")
    _loopback_only("http://[::1]:8000")
    for url in ("http://192.168.1.10:8000", "http://10.0.0.1", "http://8.8.8.8"):
        with pytest.raises(ValueError):
            _loopback_only(url)


def test_two_workers_share_the_store_under_concurrent_writes(tmp_path):
    """`--workers 2`: 4 threads create 15 environments each at once (new connections, so both
    workers write), then every worker serves all 60, and deletes are seen by both."""
    from server.testing import LiveServer
    with LiveServer(tmp_path, args=("--workers", "2"), timeout_s=60) as srv:
        import psutil
        assert len(psutil.Process(srv.proc.pid).children()) >= 2
        errors = []

        def write(t):
            for i in range(15):
                try:
                    r = httpx.post(srv.url + "/v1/environments", timeout=30,
                                   json={"name": f"t{t}-{i}", "atmosphere": "isa2"})
                    if r.status_code != 201:
                        errors.append(r.text)
                except httpx.HTTPError as exc:
                    errors.append(str(exc))
        ths = [threading.Thread(target=write, args=(t,)) for t in range(4)]
        for th in ths:
            th.start()
        for th in ths:
            th.join(60)
        assert not errors, errors[:3]
        want = sorted(f"t{t}-{i}" for t in range(4) for i in range(15))
        for _ in range(6):                   # new connections: both workers answer
            names = httpx.get(srv.url + "/v1/environments", timeout=30).json()["environments"]
            assert sorted(e["name"] for e in names if e["name"] != "default") == want
        for i in range(15):
            assert httpx.delete(f"{srv.url}/v1/environments/t0-{i}", timeout=30).status_code == 200
        for _ in range(6):
            for i in (0, 7, 14):
                assert httpx.get(f"{srv.url}/v1/environments/t0-{i}",
                                 timeout=30).status_code == 404
                assert httpx.get(f"{srv.url}/v1/environments/t1-{i}",
                                 timeout=30).status_code == 200
