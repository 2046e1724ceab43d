"""Publishing the flight to the service's scene stream ``/v1/scene/{environment}``.

The runner calls :meth:`ScenePublisher.publish` at ``rate_hz`` of simulated time (default 10 Hz);
a background thread sends the states as ``{type: "state", id, t, r_ecef_m, v_ecef_m_s, extra}``
(what has queued up meanwhile goes in one ``{type: "states", states: [...]}`` message) on a
publish-only socket (``?mode=publish``: the service sends nothing back but errors), so the
flight never waits for the dashboard. The queue is bounded: when the scene socket cannot
keep up, the oldest states are dropped and counted (the scene shows the newest state anyway);
a scene that cannot be reached is reported once on stderr and in :attr:`error`, and the flight
goes on (the scene is a display; the environment values never come from it).
"""
from __future__ import annotations

import json
import queue
import sys
import threading
from collections.abc import Iterable
from typing import Any


class ScenePublisher:
    def __init__(self, url: str, environment: str = "default", *, api_key: str | None = None,
                 rate_hz: float = 10.0, max_queue: int = 10000, warn: bool = True):
        from .remote import _ws_url
        ws_url = _ws_url(url, f"/v1/scene/{environment}", api_key)
        self.ws_url = ws_url + ("&" if "?" in ws_url else "?") + "mode=publish"
        self.rate_hz = rate_hz
        self.sent = 0
        self.dropped = 0
        self.error: str | None = None
        self._warn = warn
        self._q: queue.Queue = queue.Queue(maxsize=max_queue)
        self._thread = threading.Thread(target=self._run, name="scene-publisher", daemon=True)
        self._started = False

    def publish(self, vehicle_id: str, t: float, r_ecef_m: Iterable[float],
                v_ecef_m_s: Iterable[float], extra: dict[str, Any] | None = None) -> None:
        if not self._started:
            self._started = True
            self._thread.start()
        msg = {"type": "state", "id": vehicle_id, "t": t, "r_ecef_m": list(r_ecef_m),
               "v_ecef_m_s": list(v_ecef_m_s)}
        if extra:
            msg["extra"] = extra
        while True:
            try:
                self._q.put_nowait(msg)
                return
            except queue.Full:
                try:
                    self._q.get_nowait()
                    self.dropped += 1
                except queue.Empty:
                    pass

    def _run(self) -> None:
        from websockets.sync.client import connect
        try:
            ws = connect(self.ws_url, max_size=None, compression=None, open_timeout=5.0)
        except Exception as exc:  # noqa: BLE001
            self._fail(exc)
            return
        # A publish-only socket gets nothing back but error messages: read and drop them, or
        # the client's receive queue could fill, stop reading the socket (pongs included) and
        # let the connection die of a keepalive timeout.
        threading.Thread(target=self._drain, args=(ws,), name="scene-drain",
                         daemon=True).start()
        try:
            done = False
            while not done:
                batch = [self._q.get()]
                while len(batch) < 1000:          # what queued up meanwhile: one message
                    try:
                        batch.append(self._q.get_nowait())
                    except queue.Empty:
                        break
                if None in batch:
                    done = True
                    batch = batch[:batch.index(None)]
                if len(batch) == 1:
                    ws.send(json.dumps(batch[0]))
                elif batch:
                    ws.send(json.dumps({"type": "states", "states": batch}))
                self.sent += len(batch)
        except Exception as exc:  # noqa: BLE001
            self._fail(exc)
        finally:
            try:
                ws.close()
            except Exception:  # noqa: BLE001
                pass

    @staticmethod
    def _drain(ws) -> None:
        try:
            for _ in ws:
                pass
        except Exception:  # noqa: BLE001 - closed: the sender reports errors
            pass

    def _fail(self, exc) -> None:
        self.error = f"{type(exc).__name__}: {exc}"
        if self._warn:
            print(f"scene stream {self.ws_url}: {self.error}; the flight goes on without the "
                  "live scene", file=sys.stderr)
        while True:   # drain: nothing will be sent
            try:
                if self._q.get_nowait() is None:
                    break
                self.dropped += 1
            except queue.Empty:
                break

    def flush(self, timeout: float = 5.0) -> None:
        """Send what is queued (at most ``timeout`` s) and close the socket."""
        if not self._started:
            return
        try:
            self._q.put(None, timeout=timeout)
        except queue.Full:
            pass
        self._thread.join(timeout)
