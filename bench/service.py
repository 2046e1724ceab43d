"""Service benchmark: the envcore service against a minimal FastAPI "hello" endpoint on the same
uvicorn, in the same run.

- single-point GET latency p50/p99 and requests/s (hello, atmosphere us76, gravity j2), one
  keep-alive client, sequential requests;
- a batch of 1e5 points as JSON and as msgpack (binary arrays), POST round trip;
- WebSocket vehicle stream: round trips/s for one client, default environment (one state per
  message, full sample), sequential (JSON and msgpack) and pipelined (32 in flight), beside a
  WebSocket echo of the same size on the same server (the transport floor) and the lightest
  sample.
Targets: GET p50 within 2x of hello; binary >= 5x faster than JSON at 1e5 points;
WebSocket >= 2000 samples/s. The machine has 2 cores shared with others: figures provisional.
"""
from __future__ import annotations

import json
import tempfile
import time

import numpy as np

from ._table import print_table

N_GET = 2000
N_WS = 3000
N_BATCH = 100_000


def _latencies(http, url, params, n):
    for _ in range(50):
        http.get(url, params=params)
    lat = []
    t0 = time.perf_counter()
    for _ in range(n):
        t = time.perf_counter()
        r = http.get(url, params=params)
        lat.append(time.perf_counter() - t)
        if r.status_code != 200:
            raise RuntimeError(f"{url}: {r.status_code} {r.text[:200]}")
    total = time.perf_counter() - t0
    lat.sort()
    return lat[len(lat) // 2], lat[int(len(lat) * 0.99)], n / total


def _batch(http, url, body, binary, repeat=3):
    import msgpack
    best = float("inf")
    for _ in range(repeat):
        t = time.perf_counter()
        if binary:
            enc = {k: ({"dtype": "<f8", "shape": list(v.shape), "data": v.tobytes()}
                       if isinstance(v, np.ndarray) else v) for k, v in body.items()}
            r = http.post(url, content=msgpack.packb(enc, use_bin_type=True), headers={
                "content-type": "application/msgpack", "accept": "application/msgpack"})
            out = msgpack.unpackb(r.content)
        else:
            plain = {k: (v.tolist() if isinstance(v, np.ndarray) else v) for k, v in body.items()}
            r = http.post(url, content=json.dumps(plain), headers={
                "content-type": "application/json"})
            out = r.json()
        if r.status_code != 200:
            raise RuntimeError(f"{url}: {r.status_code} {r.text[:200]}")
        best = min(best, time.perf_counter() - t)
        del out
    return best


def _ws_rate(ws_url, n, pipeline, include=None, binary=False, path="/v1/stream/default",
             echo_bytes=None):
    """Round trips/s of one client (websockets' sync client), ``pipeline`` messages in flight.
    ``echo_bytes``: send that many bytes to an echo endpoint instead (the transport floor)."""
    import msgpack
    from websockets.sync.client import connect
    r = [6378137.0 + 10e3, 0.0, 0.0]
    v = [0.0, 300.0, 100.0]

    def message(i):
        if echo_bytes is not None:
            return "x" * echo_bytes
        m = {"seq": i, "t": i * 0.01, "r_ecef_m": r, "v_ecef_m_s": v}
        if include is not None:
            m["include"] = include
        return msgpack.packb(m) if binary else json.dumps(m)

    def check(raw):
        if echo_bytes is not None:
            return
        m = msgpack.unpackb(raw) if binary else json.loads(raw)
        if m["type"] != "sample":
            raise RuntimeError(m)

    with connect(ws_url + path, compression=None, max_size=None) as ws:
        for i in range(50):
            ws.send(message(i))
            check(ws.recv())
        t0 = time.perf_counter()
        sent = got = 0
        while got < n:
            while sent < n and sent - got < pipeline:
                ws.send(message(sent))
                sent += 1
            check(ws.recv())
            got += 1
        return n / (time.perf_counter() - t0)


def _ws_batched(ws_url, n_states, per_message):
    """States sent as (n, 3) arrays, per_message states in each message (msgpack)."""
    import msgpack
    from websockets.sync.client import connect
    r = np.tile([6378137.0 + 10e3, 0.0, 0.0], (per_message, 1))
    v = np.tile([0.0, 300.0, 100.0], (per_message, 1))
    enc = lambda a: {"dtype": "<f8", "shape": list(a.shape), "data": a.tobytes()}  # noqa
    with connect(ws_url + "/v1/stream/default", compression=None, max_size=None) as ws:
        t0 = time.perf_counter()
        done = 0
        k = 0
        while done < n_states:
            t = (k * per_message + np.arange(per_message)) * 0.01
            ws.send(msgpack.packb({"seq": k, "t": enc(t), "r_ecef_m": enc(r),
                                   "v_ecef_m_s": enc(v)}, use_bin_type=True))
            m = msgpack.unpackb(ws.recv())
            if m["type"] != "sample":
                raise RuntimeError(m)
            done += per_message
            k += 1
        return done / (time.perf_counter() - t0)


def _sample() -> dict:
    """The default environment's sample at the benchmark's state (its JSON size)."""
    from envcore import Environment
    return Environment().at(0.5, [6378137.0 + 10e3, 0.0, 0.0], [0.0, 300.0, 100.0]).to_dict()


def _profile_at():
    """Environment.at for one point, by field (in process): where a step's time goes."""
    from envcore import Environment
    env = Environment()
    r, v = [6378137.0 + 10e3, 0.0, 0.0], [0.0, 300.0, 100.0]
    rows = []
    for inc in (None, ("atmosphere", "wind", "gravity"), ("geodetic",), ("atmosphere",),
                ("wind",), ("gravity",), ("magnetic",), ("ephemeris",), ("shadow",)):
        k = [0]

        def call():
            k[0] += 1
            env.at(k[0] * 0.01, r, v, include=inc)
        for _ in range(50):
            call()
        n = 500
        best = float("inf")
        for _ in range(3):                      # best of 3: the cores are shared
            t0 = time.perf_counter()
            for _ in range(n):
                call()
            best = min(best, (time.perf_counter() - t0) / n)
        rows.append(["all fields" if inc is None else "+".join(inc), best * 1e6])
    s = env.at(1.0, r, v)
    best = float("inf")
    for _ in range(3):
        t0 = time.perf_counter()
        for _ in range(500):
            s.to_dict()
        best = min(best, (time.perf_counter() - t0) / 500)
    rows.append(["sample.to_dict()", best * 1e6])
    print_table("Environment.at, one point (fast path), in process", ["fields", "us per call"],
                rows, "geodetic is always included; fields other than it are the domains' own "
                "cost for one point (best of 3 runs of 500 calls).")


def main() -> None:
    import httpx

    from server.testing import LiveServer
    with tempfile.TemporaryDirectory() as tmp, LiveServer(
            tmp, app="bench._service_app:create_app") as srv, httpx.Client(
            base_url=srv.url, timeout=120) as http:
        rows = []
        hello = _latencies(http, "/hello", None, N_GET)
        rows.append(["hello (FastAPI floor)", hello[0] * 1e6, hello[1] * 1e6, hello[2], 1.0])
        cases = [("GET /healthz", "/healthz", None)]
        cases.append(("GET /v1/atmosphere us76", "/v1/atmosphere",
                      {"model": "us76", "alt_m": 11000}))
        cases.append(("GET /v1/gravity j2", "/v1/gravity",
                      {"model": "j2", "r_ecef_m": "7000000,0,0"}))
        cases.append(("GET /v1/geodesy/ecef-to-geodetic", "/v1/geodesy/ecef-to-geodetic",
                      {"r_ecef_m": "7000000,0,0"}))
        for name, url, params in cases:
            p50, p99, rps = _latencies(http, url, params, N_GET)
            rows.append([name, p50 * 1e6, p99 * 1e6, rps, p50 / hello[0]])
        print_table("single-point GET, one keep-alive client", [
            "endpoint", "p50 us", "p99 us", "req/s", "p50 / hello"], rows,
            f"{N_GET} sequential requests each; target: p50 within 2x of hello.")

        rows = []
        rng = np.random.default_rng(0)
        batches = [("POST /v1/atmosphere us76", "/v1/atmosphere", {
            "model": "us76", "alt_m": rng.uniform(0, 80e3, N_BATCH)})]
        r = rng.normal(size=(N_BATCH, 3))
        r *= (7e6 / np.linalg.norm(r, axis=1))[:, None]
        batches.append(("POST /v1/gravity j2", "/v1/gravity", {"model": "j2", "r_ecef_m": r}))
        r = rng.normal(size=(N_BATCH, 3)) * 7e6
        batches.append(("POST /v1/geodesy/ecef-to-geodetic", "/v1/geodesy/ecef-to-geodetic",
                        {"r_ecef_m": r}))
        for name, url, body in batches:
            tj = _batch(http, url, body, False)
            tb = _batch(http, url, body, True)
            rows.append([name, tj * 1e3, tb * 1e3, N_BATCH / tb, tj / tb])
        print_table(f"batch of {N_BATCH:,} points, POST round trip (best of 3)", [
            "endpoint", "JSON ms", "msgpack ms", "msgpack points/s", "JSON / msgpack"], rows,
            "target: binary at least 5x faster than JSON.")

        sample = json.loads(json.dumps(_sample()))
        size = len(json.dumps({"type": "sample", "seq": 1, "id": None, "sample": sample}))
        rows = []
        for name, kw in (
                (f"echo of {size} B (transport floor: uvicorn + FastAPI, no work)",
                 {"path": "/echo", "echo_bytes": size}),
                ("lightest sample (include=['geodetic'])", {"include": ["geodetic"]}),
                ("sequential round trips (1 state per message)", {}),
                ("sequential round trips, msgpack frames", {"binary": True})):
            best = max(_ws_rate(srv.ws_url, N_WS, 1, **kw) for _ in range(2))
            rows.append([name, best, best / 2000])
        pipe = _ws_rate(srv.ws_url, N_WS, 32)
        batched = _ws_batched(srv.ws_url, 20 * N_WS, 100)
        rows += [["pipelined (32 messages in flight)", pipe, pipe / 2000],
                 ["100 states per message (msgpack arrays)", batched, batched / 2000]]
        print_table("WebSocket vehicle stream, one client, default environment", [
            "mode", "samples/s", "vs target 2000"], rows,
            f"full sample (every field the build has) per state but the first two rows; "
            f"{N_WS} messages per row (best of 2 runs for the sequential rows); the target "
            "is the third row. A round trip is the floor (row 1) plus the service's "
            "work; the machine's 2 cores are shared by client and server.")
    _profile_at()


if __name__ == "__main__":
    main()
