"""WebSocket streams.

``/v1/stream/{environment}`` - the vehicle stream. The client sends its state each step::

    {"seq": 17, "t": 12.5, "r_ecef_m": [x, y, z], "v_ecef_m_s": [vx, vy, vz], "id": "J246"}

(``t`` = seconds since the environment's epoch, or ``"epoch": "2026-...Z"``; optional
``include`` = list of sample fields; optional ``publish`` (default: true when ``id`` is given)
puts the state on the scene stream; optional ``extra`` = small JSON object published with it).
Positions may also be (n, 3) arrays with ``t`` of n values: one vectorised sample.
The server answers each message, in order, with ``{"type": "sample", "seq", "id", "sample"}`` or
``{"type": "error", "seq", "error": {type, detail, field, index, valid_range}}`` - a malformed
message gets an error answer and the connection stays open. Text frames are JSON, binary frames
msgpack (arrays as {dtype, shape, data} maps or lists); the answer uses the same encoding.

``/v1/scene/{environment}`` - the scene stream. A subscriber first receives
``{"type": "snapshot", "environment", "epoch", "stale_after_s", "states": [...]}`` then
``{"type": "states", "states": [...]}`` batches and ``{"type": "gone", "id"}`` when a vehicle's
stream closes. Each subscriber has a bounded mailbox holding the newest state per vehicle: a
slow subscriber skips intermediate states (newest wins) and never slows the publishers. A client
may also publish on this socket: ``{"type": "state", "id", "t" | "epoch", "r_ecef_m",
"v_ecef_m_s", "extra"}``.

Writes (publishing) need the API key when one is set: header ``X-API-Key`` or query parameter
``api_key`` (browsers cannot set WebSocket headers). Close codes: 4401 (bad key), 4404 (unknown
environment), 1013 (too many connections), 1009 (message above the transport limit).
"""
from __future__ import annotations

import asyncio
import hmac
import json
import math
import time
from typing import Any

import numpy as np
from fastapi import APIRouter, WebSocket, WebSocketDisconnect

from envcore.errors import EnvcoreError, InputError

from . import codec
from .errors import ServiceError, envcore_body

router = APIRouter()
MAX_VEHICLES_PER_ENVIRONMENT = 10000


# ------------------------------------------------------------------------ the scene hub
class Subscriber:
    def __init__(self, ws: WebSocket):
        self.ws = ws
        self.pending: dict[str, dict] = {}
        self.gone: list[str] = []
        self.event = asyncio.Event()
        self.dropped = 0

    def offer(self, state: dict) -> None:
        if state["id"] in self.pending:
            self.dropped += 1          # newest wins
        self.pending[state["id"]] = state
        self.event.set()

    def offer_gone(self, vid: str) -> None:
        self.pending.pop(vid, None)
        self.gone.append(vid)
        if len(self.gone) > MAX_VEHICLES_PER_ENVIRONMENT:
            del self.gone[: len(self.gone) - MAX_VEHICLES_PER_ENVIRONMENT]
        self.event.set()


class SceneHub:
    """Latest state of every vehicle per environment, fanned out to subscribers."""

    def __init__(self):
        self.vehicles: dict[str, dict[str, dict]] = {}
        self.subscribers: dict[str, set[Subscriber]] = {}

    def publish(self, env: str, state: dict) -> None:
        vehicles = self.vehicles.setdefault(env, {})
        if state["id"] not in vehicles and len(vehicles) >= MAX_VEHICLES_PER_ENVIRONMENT:
            raise InputError(f"environment {env!r} already has {len(vehicles)} vehicles on "
                             "its scene (the limit)", field="id")
        vehicles[state["id"]] = state
        for sub in self.subscribers.get(env, ()):
            sub.offer(state)

    def remove(self, env: str, vid: str) -> None:
        if self.vehicles.get(env, {}).pop(vid, None) is not None:
            for sub in self.subscribers.get(env, ()):
                sub.offer_gone(vid)

    def snapshot(self, env: str) -> list[dict]:
        return list(self.vehicles.get(env, {}).values())

    def subscribe(self, env: str, sub: Subscriber) -> None:
        self.subscribers.setdefault(env, set()).add(sub)

    def unsubscribe(self, env: str, sub: Subscriber) -> None:
        self.subscribers.get(env, set()).discard(sub)


# ------------------------------------------------------------------------------ helpers
class _Conn:
    """Counts open sockets against ENVCORE_MAX_WS_CONNECTIONS."""

    def __init__(self, app):
        self.app = app

    def __enter__(self):
        self.app.state.ws_open += 1
        return self

    def __exit__(self, *exc):
        self.app.state.ws_open -= 1


def _key_ok(ws: WebSocket) -> bool:
    key = ws.app.state.settings.api_key
    if key is None:
        return True
    given = ws.headers.get("x-api-key") or ws.query_params.get("api_key") or ""
    return hmac.compare_digest(given.encode(), key.encode())


async def _open(ws: WebSocket, name: str):
    """Accept, check limits and the environment; returns the Environment or None (closed)."""
    await ws.accept()
    app = ws.app
    if app.state.ws_open >= app.state.settings.max_ws_connections:
        await _send_error(ws, None, ServiceError(
            503, "TooManyConnections", "too many WebSocket connections "
            f"({app.state.settings.max_ws_connections}, ENVCORE_MAX_WS_CONNECTIONS)"), False)
        await ws.close(code=1013)
        return None
    try:
        return app.state.store.get(name)
    except ServiceError as exc:
        await _send_error(ws, None, exc, False)
        await ws.close(code=4404)
        return None


def _error_body(exc) -> dict:
    if isinstance(exc, EnvcoreError):
        return envcore_body(exc)
    if isinstance(exc, ServiceError):
        return exc.body
    return {"type": "InternalError", "detail": "internal error; see the server log",
            "field": None, "index": None, "valid_range": None}


async def _send(ws: WebSocket, msg: dict, binary: bool) -> None:
    if binary:
        await ws.send_bytes(codec.pack(msg))
    else:
        await ws.send_text(_dumps(msg))


def _dumps(msg) -> str:
    try:
        return json.dumps(msg, allow_nan=False, separators=(",", ":"))
    except (TypeError, ValueError):
        return codec.dumps_json(msg).decode()


async def _send_error(ws, seq, exc, binary) -> None:
    await _send(ws, {"type": "error", "seq": seq, "error": _error_body(exc)}, binary)


async def _receive(ws: WebSocket):
    """(payload, binary) or raises WebSocketDisconnect."""
    msg = await ws.receive()
    if msg["type"] == "websocket.disconnect":
        raise WebSocketDisconnect(msg.get("code", 1000))
    if msg.get("text") is not None:
        return msg["text"], False
    return msg.get("bytes") or b"", True


def _decode(ws: WebSocket, payload, binary: bool) -> dict:
    limit = ws.app.state.settings.max_ws_message_bytes
    if len(payload) > limit:
        raise ServiceError(413, "PayloadTooLarge", f"message of {len(payload)} bytes exceeds "
                           f"{limit} (ENVCORE_MAX_WS_MESSAGE_BYTES)", field="message",
                           valid_range=[0, limit])
    if binary:
        msg = codec.unpack(payload, limit)
    else:
        try:
            msg = json.loads(payload)
        except ValueError as exc:
            raise InputError(f"message is not valid JSON: {exc}", field="message") from None
    if not isinstance(msg, dict):
        raise InputError("a message must be an object {seq, t|epoch, r_ecef_m, v_ecef_m_s, "
                         "id}", field="message")
    return msg


def _seq(msg):
    seq = msg.get("seq")
    if seq is None or (isinstance(seq, int) and not isinstance(seq, bool)):
        return seq
    raise InputError(f"seq must be an integer; got {seq!r}", field="seq")


def _vec(name: str, value, required: bool):
    if value is None:
        if required:
            raise InputError(f"{name} is required", field=name)
        return None
    if isinstance(value, np.ndarray):
        arr = value.astype(float, copy=False)
    elif (isinstance(value, list) and len(value) == 3
          and all(isinstance(c, (int, float)) and not isinstance(c, bool) for c in value)):
        if not all(math.isfinite(c) for c in value):
            raise InputError(f"{name} must be finite; got {value}", field=name)
        return value
    else:
        from .common import as_array
        arr = as_array(name, value)
    if arr.ndim not in (1, 2) or arr.shape[-1] != 3:
        raise InputError(f"{name} must have shape (3,) or (n, 3); got {arr.shape}", field=name)
    return arr


def _when(env, msg: dict):
    t, epoch = msg.get("t"), msg.get("epoch")
    if t is not None and epoch is not None:
        raise InputError("give t or epoch, not both", field="t")
    if t is None and epoch is None:
        raise InputError("t (seconds since the environment's epoch) or epoch is required",
                         field="t")
    if t is not None:
        if isinstance(t, bool) or not isinstance(t, (int, float, list, np.ndarray)):
            raise InputError(f"t must be a number of seconds; got {t!r}", field="t")
        if isinstance(t, (int, float)) and not math.isfinite(t):
            raise InputError(f"t must be finite; got {t}", field="t")
        return env.epoch_at(float(t) if isinstance(t, (int, float)) else t)
    from .common import parse_epoch
    return parse_epoch(epoch, msg.get("scale", "utc"), env)


def _state(env, msg: dict, seq, r, v) -> dict:
    vid = msg.get("id")
    state = {"id": vid, "seq": seq, "r_ecef_m": _plain_vec(r), "v_ecef_m_s": _plain_vec(v),
             "received_unix_s": time.time()}
    if msg.get("t") is not None:
        state["t"] = msg["t"]
    else:
        state["epoch"] = msg.get("epoch")
    extra = msg.get("extra")
    if extra is not None:
        if not isinstance(extra, dict) or len(_dumps(extra)) > 4096:
            raise InputError("extra must be a JSON object of at most 4096 bytes", field="extra")
        state["extra"] = extra
    return state


def _plain_vec(v):
    if v is None:
        return None
    return v.tolist() if isinstance(v, np.ndarray) else list(v)


def _check_id(vid):
    if vid is not None and (not isinstance(vid, str) or not 0 < len(vid) <= 128):
        raise InputError("id must be a string of 1-128 characters", field="id")


# ------------------------------------------------------------------------ vehicle stream
@router.websocket("/v1/stream/{environment}")
async def vehicle_stream(ws: WebSocket, environment: str):
    env = await _open(ws, environment)
    if env is None:
        return
    hub: SceneHub = ws.app.state.scene
    published: set[str] = set()
    key_ok = _key_ok(ws)
    with _Conn(ws.app):
        try:
            while True:
                payload, binary = await _receive(ws)
                seq = None
                try:
                    msg = _decode(ws, payload, binary)
                    seq = _seq(msg)
                    reply = _step(ws, env, msg, seq, hub, published, key_ok, binary)
                except (EnvcoreError, ServiceError) as exc:
                    await _send_error(ws, seq, exc, binary)
                    continue
                await (ws.send_bytes(codec.pack(reply)) if binary
                       else ws.send_text(_dumps(reply)))
        except WebSocketDisconnect:
            pass
        finally:
            for vid in published:
                hub.remove(env.name, vid)


def _step(ws, env, msg, seq, hub, published, key_ok, binary):
    vid = msg.get("id")
    _check_id(vid)
    r = _vec("r_ecef_m", msg.get("r_ecef_m"), True)
    v = _vec("v_ecef_m_s", msg.get("v_ecef_m_s"), False)
    when = _when(env, msg)
    include = msg.get("include")
    if include is not None and not (isinstance(include, list)
                                    and all(isinstance(i, str) for i in include)):
        raise InputError("include must be a list of field names", field="include")
    sample = env.at(when, r, v, vehicle=vid, include=include)
    publish = msg.get("publish", vid is not None)
    if publish:
        if vid is None:
            raise InputError("publishing needs an id", field="id")
        if not key_ok:
            raise ServiceError(401, "Unauthorized", "publishing to the scene needs the API key "
                               "(X-API-Key header or api_key query parameter)", field="api_key")
        if np.ndim(r) == 1:
            hub.publish(env.name, _state(env, msg, seq, r, v))
            published.add(vid)
    if binary and np.ndim(r) == 2:
        import dataclasses
        body = {f.name: getattr(sample, f.name) for f in dataclasses.fields(sample)}
        body["epoch"] = sample.to_dict()["epoch"]
        for k in ("atmosphere", "magnetic"):
            val = body[k]
            if val is not None:
                body[k] = {f.name: getattr(val, f.name) for f in dataclasses.fields(val)}
    else:
        body = sample.to_dict()
    return {"type": "sample", "seq": seq, "id": vid, "sample": body}


# -------------------------------------------------------------------------- scene stream
@router.websocket("/v1/scene/{environment}")
async def scene_stream(ws: WebSocket, environment: str):
    env = await _open(ws, environment)
    if env is None:
        return
    hub: SceneHub = ws.app.state.scene
    sub = Subscriber(ws)
    published: set[str] = set()
    key_ok = _key_ok(ws)
    with _Conn(ws.app):
        hub.subscribe(env.name, sub)
        sender = asyncio.create_task(_drain(ws, sub))
        try:
            await _send(ws, {"type": "snapshot", "environment": env.name,
                             "epoch": env.config["epoch"],
                             "stale_after_s": ws.app.state.settings.scene_stale_s,
                             "server_unix_s": time.time(), "states": hub.snapshot(env.name)},
                        False)
            while True:
                payload, binary = await _receive(ws)
                try:
                    msg = _decode(ws, payload, binary)
                    if msg.get("type", "state") != "state":
                        raise InputError("scene messages are {type: 'state', id, t|epoch, "
                                         "r_ecef_m, v_ecef_m_s, extra}", field="type")
                    if not key_ok:
                        raise ServiceError(401, "Unauthorized", "publishing to the scene needs "
                                           "the API key", field="api_key")
                    seq = _seq(msg)
                    vid = msg.get("id")
                    if vid is None:
                        raise InputError("id is required", field="id")
                    _check_id(vid)
                    r = _vec("r_ecef_m", msg.get("r_ecef_m"), True)
                    v = _vec("v_ecef_m_s", msg.get("v_ecef_m_s"), False)
                    if np.ndim(r) != 1:
                        raise InputError("r_ecef_m must be one vector", field="r_ecef_m")
                    _when(env, msg)
                    hub.publish(env.name, _state(env, msg, seq, r, v))
                    published.add(vid)
                except (EnvcoreError, ServiceError) as exc:
                    await _send_error(ws, None, exc, binary)
        except WebSocketDisconnect:
            pass
        finally:
            hub.unsubscribe(env.name, sub)
            sender.cancel()
            for vid in published:
                hub.remove(env.name, vid)


async def _drain(ws: WebSocket, sub: Subscriber) -> None:
    try:
        while True:
            await sub.event.wait()
            sub.event.clear()
            states, sub.pending = list(sub.pending.values()), {}
            gone, sub.gone = sub.gone, []
            for vid in gone:
                await ws.send_text(_dumps({"type": "gone", "id": vid}))
            if states:
                await ws.send_text(_dumps({"type": "states", "states": states}))
    except (asyncio.CancelledError, WebSocketDisconnect, RuntimeError):
        return
    except Exception:  # noqa: BLE001 - a broken subscriber must not take the hub down
        return
