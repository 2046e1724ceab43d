"""Load: 50 concurrent clients against the service on 127.0.0.1, mixing single-point GETs,
batch POSTs and WebSocket streams; zero errors, latency percentiles, the service's memory.

``python -m bench load`` (in ``make bench``): 50 clients for 60 s, three times in a row against
one service process, then 20 s against two workers (``--workers 2``, one shared store).
tests/reliability/test_load.py runs the short version (a few seconds per round) in CI.

The clients (asyncio, httpx and websockets, each a closed loop: the next request when the
answer is in):
- ``get``: single-point GETs, in turn us76 atmosphere, j2 gravity, WMM2025 field, a sample of
  the default environment and of a stored one;
- ``post``: batch POSTs of 1000 points, JSON and msgpack (atmosphere, gravity);
- ``stream``: a vehicle on ``/v1/stream/default`` (one state, one sample, ``seq`` checked),
  publishing to the scene; one more client subscribes to ``/v1/scene/default``.
An error is any transport failure, a status other than 200, an answer without its expected
field, a sample out of order, or a scene subscriber that stops receiving. Latency is the time
from sending a request (or a stream message) to its complete answer.

Memory: the resident set size (RSS) of the service after each round; a leak shows as RSS
growing round after round under the same load (the first round includes warm-up: caches,
allocator pools). Everything runs on this 2-core machine: the load generator takes CPU too,
so throughput and latency are provisional figures of this machine, not of the service alone.
"""
from __future__ import annotations

import asyncio
import json
import os
import tempfile
import time
from ipaddress import ip_address
from urllib.parse import urlsplit

import numpy as np

MIX = {"get": 25, "post": 10, "stream": 14, "scene": 1}   # 50 clients
GETS = ("/v1/atmosphere?model=us76&alt_m={alt}",
        "/v1/gravity?model=j2&r_ecef_m=7000000,{alt},0",
        "/v1/magnetic?model=wmm2025&lat_deg=48&lon_deg=11&alt_m={alt}&epoch=2026-06-01T00:00:00Z",
        "/v1/environments/default/sample?t=60&lat_deg=28.5&lon_deg=-80.6&alt_m={alt}",
        "/v1/environments/load-test/sample?t=10&lat_deg=5&lon_deg=7&alt_m={alt}")
BATCH = 1000


def _loopback_only(url: str) -> None:
    host = urlsplit(url).hostname or ""
    if host != "localhost" and not ip_address(host).is_loopback:
        raise ValueError(f"the load generator only targets loopback addresses; got {host}")


class Stats:
    def __init__(self):
        self.lat = {k: [] for k in ("get", "post", "stream")}
        self.errors: list[str] = []
        self.scene_messages = 0

    def error(self, text: str) -> None:
        if len(self.errors) < 50:
            self.errors.append(text)
        else:
            self.errors[-1] = f"... and more ({text})"


async def _get_client(http, stats, deadline, k):
    i = k
    while time.monotonic() < deadline:
        path = GETS[i % len(GETS)].format(alt=1000 + (i * 37) % 30000)
        i += 1
        t0 = time.perf_counter()
        try:
            r = await http.get(path)
            dt = time.perf_counter() - t0
            if r.status_code != 200 or not r.content.startswith(b"{"):
                stats.error(f"GET {path}: {r.status_code} {r.text[:120]}")
                continue
            stats.lat["get"].append(dt)
        except Exception as exc:  # noqa: BLE001
            stats.error(f"GET {path}: {type(exc).__name__}: {exc}")


async def _post_client(http, stats, deadline, k):
    import msgpack
    rng = np.random.default_rng(k)
    i = k
    while time.monotonic() < deadline:
        i += 1
        t0 = time.perf_counter()
        try:
            if i % 2:
                alt = rng.uniform(0, 80000, BATCH).tolist()
                r = await http.post("/v1/atmosphere", json={"model": "us76", "alt_m": alt})
                ok = r.status_code == 200 and len(r.json()["density_kg_m3"]) == BATCH
            else:
                rr = np.ascontiguousarray(rng.uniform(6.5e6, 7.5e6, (BATCH, 3)), "<f8")
                body = msgpack.packb({"model": "j2", "r_ecef_m": {
                    "dtype": "<f8", "shape": [BATCH, 3], "data": rr.tobytes()}})
                r = await http.post("/v1/gravity", content=body, headers={
                    "content-type": "application/msgpack", "accept": "application/msgpack"})
                ok = r.status_code == 200 and b"acceleration_m_s2" in r.content
            dt = time.perf_counter() - t0
            if not ok:
                stats.error(f"POST batch: {r.status_code} {r.text[:120]}")
                continue
            stats.lat["post"].append(dt)
        except Exception as exc:  # noqa: BLE001
            stats.error(f"POST batch: {type(exc).__name__}: {exc}")


async def _stream_client(ws_url, stats, deadline, k):
    from websockets.asyncio.client import connect
    try:
        async with connect(ws_url + "/v1/stream/default", max_size=None,
                           compression=None) as ws:
            seq = 0
            while time.monotonic() < deadline:
                msg = json.dumps({"seq": seq, "t": seq * 0.1, "id": f"load-{k}",
                                  "r_ecef_m": [6378137.0 + 1000.0 * (seq % 500), 0.0, 0.0],
                                  "v_ecef_m_s": [0.0, 100.0, 0.0]})
                t0 = time.perf_counter()
                await ws.send(msg)
                m = json.loads(await asyncio.wait_for(ws.recv(), 30))
                dt = time.perf_counter() - t0
                if m.get("type") != "sample" or m.get("seq") != seq:
                    stats.error(f"stream {k}: {str(m)[:160]}")
                    return
                stats.lat["stream"].append(dt)
                seq += 1
    except Exception as exc:  # noqa: BLE001
        stats.error(f"stream {k}: {type(exc).__name__}: {exc}")


async def _scene_client(ws_url, stats, deadline):
    from websockets.asyncio.client import connect
    try:
        # an unbounded receive queue: a full one would stop the client reading the socket,
        # and its close handshake would then wait for its close_timeout
        async with connect(ws_url + "/v1/scene/default", max_size=None, compression=None,
                           max_queue=None) as ws:
            last = time.monotonic()
            while time.monotonic() < deadline:
                try:
                    json.loads(await asyncio.wait_for(ws.recv(), 1.0))
                    stats.scene_messages += 1
                    last = time.monotonic()
                except TimeoutError:
                    if time.monotonic() - last > 10:
                        stats.error("scene subscriber: nothing for 10 s")
                        return
    except Exception as exc:  # noqa: BLE001
        stats.error(f"scene: {type(exc).__name__}: {exc}")


async def _round(url: str, seconds: float, mix: dict) -> Stats:
    import httpx
    _loopback_only(url)
    ws_url = url.replace("http://", "ws://", 1)
    stats = Stats()
    limits = httpx.Limits(max_connections=mix["get"] + mix["post"] + 5)
    async with httpx.AsyncClient(base_url=url, timeout=60, limits=limits) as http:
        deadline = time.monotonic() + seconds
        tasks = [_get_client(http, stats, deadline, k) for k in range(mix["get"])]
        tasks += [_post_client(http, stats, deadline, k) for k in range(mix["post"])]
        tasks += [_stream_client(ws_url, stats, deadline, k) for k in range(mix["stream"])]
        tasks += [_scene_client(ws_url, stats, deadline) for _ in range(mix["scene"])]
        await asyncio.gather(*tasks)
    return stats


def rss_bytes(pid: int) -> int:
    """RSS of a process and its children (uvicorn workers)."""
    import psutil
    p = psutil.Process(pid)
    return p.memory_info().rss + sum(c.memory_info().rss for c in p.children(recursive=True))


def summary(stats: Stats, seconds: float) -> dict:
    out = {"errors": len(stats.errors), "error_samples": stats.errors[:5],
           "scene_messages": stats.scene_messages, "kinds": {}}
    for k, lat in stats.lat.items():
        a = np.sort(np.asarray(lat)) * 1000.0
        out["kinds"][k] = {"n": int(a.size), "per_s": a.size / seconds,
                           "p50_ms": float(np.percentile(a, 50)) if a.size else float("nan"),
                           "p99_ms": float(np.percentile(a, 99)) if a.size else float("nan"),
                           "max_ms": float(a[-1]) if a.size else float("nan")}
    allv = np.concatenate([np.asarray(v) for v in stats.lat.values()]) * 1000.0
    out["requests"] = int(allv.size)
    out["p99_ms"] = float(np.percentile(allv, 99)) if allv.size else float("nan")
    return out


def run(url: str, pid: int | None, seconds: float, rounds: int = 1,
        mix: dict | None = None) -> list:
    """``rounds`` rounds of ``seconds`` each against ``url``; one summary per round (with the
    service's RSS after it when ``pid`` is given)."""
    import httpx
    mix = dict(MIX if mix is None else mix)
    httpx.post(url + "/v1/environments", json={"name": "load-test", "atmosphere": "isa3",
                                               "epoch": "2026-12-12T12:00:00Z"}, timeout=30)
    out = []
    for _ in range(rounds):
        st = asyncio.run(_round(url, seconds, mix))
        s = summary(st, seconds)
        s["clients"] = sum(mix.values())
        s["seconds"] = seconds
        if pid is not None:
            time.sleep(0.5)
            s["rss_mb"] = rss_bytes(pid) / 2 ** 20
        out.append(s)
    return out


def _rows(label, results):
    rows = []
    for i, s in enumerate(results):
        for k, v in s["kinds"].items():
            rows.append([label, i + 1, k, v["n"], f"{v['per_s']:.0f}", f"{v['p50_ms']:.1f}",
                         f"{v['p99_ms']:.1f}", f"{v['max_ms']:.0f}", s["errors"],
                         f"{s.get('rss_mb', float('nan')):.1f}"])
    return rows


def main(seconds: float = 60.0, rounds: int = 3, multi_seconds: float = 20.0) -> None:
    from server.testing import LiveServer

    from ._table import print_table
    rows = []
    with tempfile.TemporaryDirectory(prefix="bench-load-") as tmp:
        with LiveServer(os.path.join(tmp, "one")) as srv:
            res = run(srv.url, srv.proc.pid, seconds, rounds)
            rows += _rows("1 worker", res)
        with LiveServer(os.path.join(tmp, "two"), args=("--workers", "2")) as srv:
            res2 = run(srv.url, srv.proc.pid, multi_seconds, 1)
            rows += _rows("2 workers", res2)
    growth = res[-1]["rss_mb"] - res[0]["rss_mb"]
    print_table(f"Load: {sum(MIX.values())} concurrent clients on 127.0.0.1 "
                f"({MIX['get']} GET, {MIX['post']} batch POST of {BATCH} points, "
                f"{MIX['stream']} vehicle streams, {MIX['scene']} scene subscriber)",
                ["service", "round", "kind", "requests", "per s", "p50 ms", "p99 ms",
                 "max ms", "errors", "service RSS MB"], rows,
                note=f"{seconds:g} s rounds (2 workers: {multi_seconds:g} s); RSS growth from "
                     f"round 1 to {rounds}: {growth:+.1f} MB; overall p99 "
                     f"{max(s['p99_ms'] for s in res):.1f} ms. Closed-loop clients on the same "
                     "2-core machine as the service: provisional figures.")


if __name__ == "__main__":
    main()
