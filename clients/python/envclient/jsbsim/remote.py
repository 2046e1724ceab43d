"""The remote source: the service's vehicle stream ``/v1/stream/{environment}``.

Requests are msgpack messages ``{seq, t, r_ecef_m, v_ecef_m_s, id, include, publish: false}``
(one point: vectors; a batch: ``t`` of n values and (n, 3) arrays, one vectorised sample on the
server). Several requests may be in flight (the runner's ``lead``); the service answers in order,
and each answer is matched to its request by ``seq``.

**Fault policy** (never fly on stale values): a step is flown only with the answer to its own
request; the steps already answered when the service goes (the rest of the current batch) are
flown, the next one waits. Every answer is awaited at most ``timeout_s``.
When the connection drops or an answer is late, the source reconnects and re-sends every
unanswered request, retrying for at most ``retry_s`` in all (from the first failure, attempts
every ``retry_interval_s``; the budget starts again after a successful recovery). If the
service is not back by then, :class:`ServiceLostError` stops the flight, naming the service,
the time of the last answered request and how long it tried; the runner keeps the partial
log. An error answer of the service (e.g. a position outside a model's domain) is not retried:
it raises :class:`SourceError` with the service's message at once. The answer to a re-sent
request is the same as the lost one for every deterministic model; turbulence (a history per
vehicle on the server) restarts after a reconnect, under a new stream id ``<vehicle>~<n>``,
since a re-sent request would go back in that history.
"""
from __future__ import annotations

import time
from collections import deque
from collections.abc import Sequence
from typing import Any

from .sources import Batch, ServiceLostError, Source, SourceError, SourceInfo

INCLUDE = ("atmosphere", "wind", "gravity")    # the fields asked of the service


def _ws_url(base: str, path: str, api_key: str | None) -> str:
    url = base.replace("https://", "wss://").replace("http://", "ws://").rstrip("/") + path
    return url + (f"?api_key={api_key}" if api_key else "")


class RemoteSource(Source):
    """Environment values from the service at ``url`` (``http://host:port``)."""

    kind = "remote"
    # 16 steps per message (one vectorised sample on the service), none ahead (on two cores a
    # message in flight does not pay: measured); the runner's refresh keeps the prediction error
    # of the longer horizons below 1 mm at acceleration jumps
    schedule = (16, 0)

    def __init__(self, url: str = "http://127.0.0.1:8000", environment: str = "default", *,
                 config: dict | None = None, api_key: str | None = None,
                 vehicle_id: str = "J246", timeout_s: float = 5.0, retry_s: float = 10.0,
                 retry_interval_s: float = 0.25):
        self.url = url.rstrip("/")
        self.environment = environment
        self.config = config
        self.api_key = api_key
        self.vehicle_id = vehicle_id
        self.timeout_s = float(timeout_s)
        self.retry_s = float(retry_s)
        self.retry_interval_s = float(retry_interval_s)
        self._ws: Any = None          # the stream's connection (_connect)
        self._seq = 0
        self._sent: deque = deque()       # (seq, payload, t of the first point) unanswered
        self._last_ok = (None, None)      # (seq, t) of the last answered request
        self.reconnects = 0

    # ------------------------------------------------------------------ set-up
    def _http(self):
        from envclient import Client
        return Client(self.url, api_key=self.api_key)

    def open(self) -> SourceInfo:
        from envclient import ServiceError
        try:
            with self._http() as c:
                if self.config is not None:
                    cfg = dict(self.config)
                    cfg.setdefault("name", self.environment)
                    c.create_environment(cfg)
                try:
                    cfg = c.environment(self.environment)
                except ServiceError as exc:
                    raise SourceError(f"environment {self.environment!r} on {self.url}: "
                                      f"{exc}") from None
                cfg = cfg.get("config", cfg) if isinstance(cfg, dict) else {}
                epoch: Any = cfg.get("epoch")
                era = c.time(epoch, environment=self.environment).get("era_rad")
        except SourceError:
            raise
        except Exception as exc:  # noqa: BLE001 - connection refused, DNS, ...
            raise ServiceLostError(f"the environment service at {self.url} is not reachable: "
                                   f"{type(exc).__name__}: {exc}") from None
        self._connect()
        return SourceInfo(environment=self.environment, epoch=epoch,
                          rotation=cfg.get("rotation", ""),
                          earth_rotation_angle_rad=None if era is None else float(era),
                          description=cfg.get("description", ""), config=cfg)

    def _connect(self) -> None:
        from websockets.sync.client import connect
        url = _ws_url(self.url, f"/v1/stream/{self.environment}", self.api_key)
        self._ws = connect(url, max_size=None, compression=None,
                           open_timeout=self.timeout_s, close_timeout=0.5)

    def close(self) -> None:
        if self._ws is not None:
            try:
                self._ws.close()
            except Exception:  # noqa: BLE001 - already gone
                pass
            self._ws = None

    # ------------------------------------------------------------------ requests
    def _stream_id(self) -> str:
        """The vehicle's name on the stream; a new one after each reconnect, because a
        service's turbulence history of a vehicle cannot go back in time (re-sent requests)."""
        return self.vehicle_id if not self.reconnects else f"{self.vehicle_id}~{self.reconnects}"

    def submit(self, t_s: Sequence[float], r_ecef_m: Sequence[Sequence[float]],
               v_ecef_m_s: Sequence[Sequence[float]]) -> None:
        import msgpack
        seq = self._seq
        self._seq += 1
        t: float | list[float]                  # one point: t and vectors; a batch: lists
        r: list[float] | list[list[float]]
        v: list[float] | list[list[float]]
        if len(t_s) == 1:
            t, r, v = t_s[0], list(r_ecef_m[0]), list(v_ecef_m_s[0])
        else:
            t, r, v = list(t_s), [list(p) for p in r_ecef_m], [list(p) for p in v_ecef_m_s]
        msg = {"seq": seq, "t": t, "r_ecef_m": r, "v_ecef_m_s": v, "id": self._stream_id(),
               "include": list(INCLUDE), "publish": False}
        self._sent.append((seq, msg, t_s[0], len(t_s)))
        try:
            self._ws.send(msgpack.packb(msg, use_bin_type=True))
        except Exception:  # noqa: BLE001 - the answer wait in receive() recovers or gives up
            pass

    def receive(self) -> Batch:
        from envclient._codec import unpack
        if not self._sent:
            raise SourceError("receive() without an outstanding request")
        seq, _, t0, n = self._sent[0]
        deadline = None
        while True:
            try:
                raw = self._ws.recv(timeout=self.timeout_s)
                msg = unpack(raw) if isinstance(raw, (bytes, bytearray)) else _json(raw)
            except Exception as exc:  # noqa: BLE001 - closed, timeout, reset
                deadline = self._recover(exc, deadline)
                continue
            if msg.get("seq") != seq:
                if isinstance(msg.get("seq"), int) and msg["seq"] < seq:
                    continue              # a duplicate answer after a re-send
                raise SourceError(f"the service answered seq {msg.get('seq')} while "
                                  f"seq {seq} was expected")
            if msg.get("type") == "error":
                err = msg.get("error") or {}
                raise SourceError(f"the service refused the state at t = {t0:.3f} s: "
                                  f"{err.get('type')}: {err.get('detail')}")
            self._sent.popleft()
            self._last_ok = (seq, t0)
            sample = msg["sample"]
            if n == 1:
                return _batch_one(sample)
            return batch_from_sample(sample, n)

    def _recover(self, exc, deadline):
        """Reconnect and re-send the unanswered requests; ServiceLostError past the budget."""
        now = time.monotonic()
        if deadline is None:
            deadline = now + self.retry_s
            self._first_error = f"{type(exc).__name__}: {exc}"
        self.close()
        while True:
            if time.monotonic() >= deadline:
                seq, t = self._last_ok
                last = ("no request was answered" if seq is None
                        else f"last answer for t = {t:.3f} s")
                raise ServiceLostError(
                    f"the environment service at {self.url} stopped answering "
                    f"({self._first_error}); retried for {self.retry_s:g} s without success; "
                    f"{last}; the flight was stopped before the next step (no step is flown "
                    "with stale values)")
            try:
                self._connect()
                self.reconnects += 1
                import msgpack
                for _, msg, _, _ in self._sent:
                    msg["id"] = self._stream_id()
                    self._ws.send(msgpack.packb(msg, use_bin_type=True))
                return deadline
            except Exception:  # noqa: BLE001 - still down
                self.close()
                time.sleep(min(self.retry_interval_s, max(0.0, deadline - time.monotonic())))


def _json(raw):
    import json
    return json.loads(raw)


def batch_from_sample(s: Any, n: int) -> Batch:
    """A :class:`Batch` from a vectorised ``EnvironmentSample`` (or its dict form)."""
    import numpy as np
    get = (lambda k: s.get(k)) if isinstance(s, dict) else (lambda k: getattr(s, k))
    atm = get("atmosphere")
    aget = (lambda k: atm[k]) if isinstance(atm, dict) else (lambda k: getattr(atm, k))
    wind = np.zeros((n, 3))
    for key in ("wind_ned_m_s", "turbulence_ned_m_s"):
        w = get(key)
        if w is not None:
            wind = wind + np.asarray(w, float).reshape(n, 3)
    g = np.asarray(get("gravity_ecef_m_s2"), float).reshape(n, 3)

    def col(k: str) -> list:
        return np.broadcast_to(np.asarray(aget(k), float), (n,)).tolist()
    return Batch(col("temperature_K"), col("pressure_Pa"), col("density_kg_m3"),
                 col("speed_of_sound_m_s"), wind.tolist(), g.tolist())


def _batch_one(s: dict) -> Batch:
    atm = s["atmosphere"]
    wind = [0.0, 0.0, 0.0]
    for key in ("wind_ned_m_s", "turbulence_ned_m_s"):
        w = s.get(key)
        if w is not None:
            wind = [wind[i] + float(w[i]) for i in range(3)]
    g = s["gravity_ecef_m_s2"]
    return Batch([float(atm["temperature_K"])], [float(atm["pressure_Pa"])],
                 [float(atm["density_kg_m3"])], [float(atm["speed_of_sound_m_s"])], [wind],
                 [[float(g[0]), float(g[1]), float(g[2])]])
