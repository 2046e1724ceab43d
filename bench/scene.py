"""The dashboard under load: scene updates per second and the service's CPU share.

The service with the dashboard (``envcore dashboard --no-demo``, the sample ISS/GEO satellites
and their numerical twin drawn) runs in its own process; N vehicles publish their states at
10 Hz on the scene stream ``/v1/scene/default`` from another process (100 vehicles per
socket); one headless client is connected to the dashboard through the service's
``/dashboard`` proxy, as a browser is, and decodes every viser frame (zstd + msgpack). Measured
over a window after a warm-up:

- scene updates/s: the batched vehicle-marker updates (``/ecef/vehicles/markers``
  ``batched_positions``) the client received per second (the dashboard ticks at 10 Hz);
- states reaching the scene/s: states the dashboard's subscriber got from the service (the
  scene stream sends the newest state per vehicle: a busy service skips intermediate ones);
- scene tick ms: the dashboard's own work per tick (from /dashboard/api/stats);
- vehicle positions/s: those updates times the N vehicles each carries (one batched array;
  tests/web checks that the array holds every vehicle at its published position);
- messages/s and kB/s: everything the client received (orbits, labels, trails, GUI);
- service CPU: user + system time of the service's process (uvicorn, the scene stream, the
  viser server, the scene's tick thread, the proxy) over the window, in % of one core.

Target: 100 vehicles at 10 Hz with the service under 25 % of one core.
Everything runs on this 2-core machine: the publisher and the client take CPU too, and other
work on the machine shows in the figures (provisional when others run).
"""
from __future__ import annotations

import json
import multiprocessing as mp
import os
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

from server.testing import free_port, wait_until_up

from ._table import print_table

RATE_HZ = 10.0
WARMUP_S = 4.0
WINDOW_S = 10.0
COUNTS = (0, 1, 100, 1000)


def _cpu_s(pid: int) -> float:
    parts = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(parts[11]) + int(parts[12])) / os.sysconf("SC_CLK_TCK")


def _publisher(ws_url: str, n: int, rate_hz: float, stop, ready) -> None:
    """n vehicles on ceil(n/100) publish-only sockets (``?mode=publish``: nothing is sent
    back), each state at rate_hz on circular-ish tracks, one ``states`` message per socket and
    tick."""
    import math

    from websockets.sync.client import connect
    per = 100
    socks = []
    for k in range(0, n, per):
        ws = connect(ws_url + "?mode=publish", max_size=None, compression=None)
        threading.Thread(target=lambda w=ws: [None for _ in w], daemon=True).start()
        socks.append((ws, range(k, min(n, k + per))))
    ready.set()
    step = 0
    t_next = time.monotonic()
    while not stop.is_set():
        for ws, ids in socks:
            states = []
            for i in ids:
                # 7.6 km/s at 6900 km: 1.1e-3 rad/s
                a = 1.1e-3 * step / rate_hz + 2 * math.pi * i / max(n, 1)
                r = [6.9e6 * math.cos(a), 6.9e6 * math.sin(a), 1.0e6 * math.sin(3 * a)]
                states.append({"id": f"v{i:04d}", "t": step / rate_hz, "r_ecef_m": r,
                               "v_ecef_m_s": [0.0, 7600.0, 0.0]})
            ws.send(json.dumps({"type": "states", "states": states}))
        step += 1
        t_next += 1.0 / rate_hz
        delay = t_next - time.monotonic()
        if delay > 0:
            time.sleep(delay)
        else:
            t_next = time.monotonic()
    for ws, _ in socks:
        ws.close()


class _Client:
    """One headless viser client through the proxy, counting what it receives."""

    def __init__(self, url: str, proto: str):
        self.url, self.proto = url, proto
        self.messages = self.bytes = self.vehicle_updates = 0
        self.stop = threading.Event()
        self.th = threading.Thread(target=self._run, daemon=True)

    def reset(self) -> None:
        self.messages = self.bytes = self.vehicle_updates = 0

    def _run(self) -> None:
        import zstandard
        from websockets.sync.client import connect

        from web.proxy import viser_messages
        dec = zstandard.ZstdDecompressor()
        with connect(self.url, subprotocols=[self.proto], max_size=None,
                     compression=None) as ws:
            while not self.stop.is_set():
                try:
                    raw = ws.recv(timeout=1.0)
                except TimeoutError:
                    continue
                if not isinstance(raw, bytes):
                    continue
                self.bytes += len(raw)
                for m in viser_messages(raw, dec):
                    self.messages += 1
                    if m.get("name") == "/ecef/vehicles/markers":
                        upd = m.get("updates") or m.get("props") or {}
                        if isinstance(upd, dict) and "batched_positions" in upd:
                            self.vehicle_updates += 1


def main() -> None:
    import httpx

    from web.proxy import viser_subprotocol
    port = free_port()
    data = tempfile.mkdtemp(prefix="bench-scene-")
    env = dict(os.environ, ENVCORE_DATA_DIR=data, ENVCORE_MAX_WS_CONNECTIONS="1024")
    root = Path(__file__).resolve().parents[1]
    env["PYTHONPATH"] = str(root) + os.pathsep + env.get("PYTHONPATH", "")
    proc = subprocess.Popen([sys.executable, "-m", "envcli", "dashboard", "--port",
                             str(port), "--no-demo", "--rate", str(RATE_HZ)], env=env,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    url = f"http://127.0.0.1:{port}"
    try:
        if not wait_until_up(url + "/dashboard/", 60, proc):
            raise RuntimeError("the dashboard did not start")
        client = _Client(f"ws://127.0.0.1:{port}/dashboard", viser_subprotocol())
        client.th.start()
        time.sleep(3.0)
        rows = []
        ctx = mp.get_context("spawn")
        for n in COUNTS:
            stop, ready = ctx.Event(), ctx.Event()
            pub = None
            if n:
                pub = ctx.Process(target=_publisher, args=(
                    f"ws://127.0.0.1:{port}/v1/scene/default", n, RATE_HZ, stop, ready),
                    daemon=True)
                pub.start()
                ready.wait(30)
            time.sleep(WARMUP_S)
            client.reset()
            s0 = httpx.get(url + "/dashboard/api/stats", timeout=60).json()
            c0, w0 = _cpu_s(proc.pid), time.monotonic()
            time.sleep(WINDOW_S)
            c1, w1 = _cpu_s(proc.pid), time.monotonic()
            s1 = httpx.get(url + "/dashboard/api/stats", timeout=60).json()
            dt = w1 - w0
            ticks = max(1, s1["ticks"] - s0["ticks"])
            tick_ms = 1000.0 * (s1["tick_time_s"] - s0["tick_time_s"]) / ticks
            fed = (s1["feed_states"] - s0["feed_states"]) / dt
            cpu = 100.0 * (c1 - c0) / dt
            ups = client.vehicle_updates / dt
            rows.append([n, n * RATE_HZ, fed, tick_ms, ups, ups * n,
                         client.messages / dt, client.bytes / dt / 1000.0, cpu,
                         "yes" if n != 100 or cpu < 25.0 else "NO"
                         if n == 100 else ""])
            stop.set()
            if pub is not None:
                pub.join(10)
                if pub.is_alive():
                    pub.terminate()
            time.sleep(2.0 + 0.002 * n)    # the vehicles' streams close: "gone"
        client.stop.set()
        client.th.join(5)
    finally:
        proc.terminate()
        try:
            proc.wait(10)
        except subprocess.TimeoutExpired:
            proc.kill()
    for r in rows:
        if r[0] != 100:
            r[-1] = ""
    print_table(f"Dashboard scene at {RATE_HZ:g} Hz, one headless client through /dashboard",
                ["vehicles", "states published/s", "states reaching the scene/s",
                 "scene tick ms", "scene updates/s", "vehicle positions/s",
                 "client messages/s", "client kB/s", "service CPU % of one core",
                 "target <25 % (100)"], rows,
                note=f"{WINDOW_S:g} s windows after {WARMUP_S:g} s warm-up; 0 vehicles = the "
                     "scene alone (Earth rotation, Sun/Moon, 2 TLE satellites and 1 numerical "
                     "orbit, GUI). Service CPU includes receiving every published state on "
                     "the scene stream. 2-core machine shared with the publisher and client.")


if __name__ == "__main__":
    main()
