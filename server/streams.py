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
``{"type": "snapshot", "environment", "epoch", "stale_after_s", "server_unix_s", "states": [...],
"stale_ids": [...]}`` then ``{"type": "states", "states": [...]}`` batches, ``{"type": "gone",
"id"}`` when a vehicle's stream closes and ``{"type": "stale", "ids": [...]}`` when vehicles
have been silent longer than ENVCORE_SCENE_STALE_S (a new state makes a vehicle live again).
Each subscriber has a bounded mailbox holding the newest state per vehicle: a slow subscriber
skips intermediate states (newest wins) and never slows the publishers. A client may also
publish on this socket: ``{"type": "state", "id", "t" | "epoch", "r_ecef_m", "v_ecef_m_s",
"extra"}``, or many at once: ``{"type": "states", "states": [{id, t, r_ecef_m, ...}, ...]}``
(a bad entry gets an error naming its ``index``; the others are published). With
``?mode=publish`` the socket only publishes: no snapshot, no states sent back (the server then
sends nothing but errors), which is what a publisher of many vehicles wants. Every state is
serialised once, however many subscribers receive it.

The scene hub lives in the process: with several workers (``envcore serve --workers N``) a
scene subscriber sees the vehicles published to its own worker only; run one worker for a
shared scene (the environment store itself is shared safely).

Writes (publishing) need the API key when one is set: header ``X-API-Key`` or query parameter
``api_key`` (browsers cannot set WebSocket headers). Close codes: 4404 (unknown environment),
4400 (unknown ``mode``), 1013 (too many connections: ENVCORE_MAX_WS_CONNECTIONS per process),
1009 (message above the transport limit, 4 x ENVCORE_MAX_WS_MESSAGE_BYTES); a message above
ENVCORE_MAX_WS_MESSAGE_BYTES itself, malformed JSON or msgpack, wrong types and a missing key
get an error message and the socket stays open.
"""
from __future__ import annotations

import asyncio
import hmac
import json
import math
import time

import msgpack
import msgspec
import numpy as np
from fastapi import APIRouter, WebSocket, WebSocketDisconnect

from envcore.errors import EnvcoreError, InputError

from . import codec
from .common import POSITION_LIMIT_M, SPEED_LIMIT_M_S, TIME_OFFSET_LIMIT_S
from .errors import ServiceError, envcore_body
from .offload import OFFLOAD_BYTES, OFFLOAD_POINTS, Offloader, of

router = APIRouter()
_msgspec_json = msgspec.json.Encoder()
MAX_VEHICLES_PER_ENVIRONMENT = 10000


# ------------------------------------------------------------------------ the scene hub
class Subscriber:
    """One scene subscriber's mailbox: the newest serialised state per vehicle (bounded by the
    number of vehicles), the vehicles gone, and those reported stale."""

    def __init__(self, ws: WebSocket):
        self.ws = ws
        self.pending: dict[str, bytes] = {}
        self.gone: dict[str, None] = {}      # ordered set: sent after the pending states
        self.stale: set[str] = set()
        self.event = asyncio.Event()
        self.dropped = 0

    def offer(self, vid: str, frag: bytes) -> None:
        if vid in self.pending:
            self.dropped += 1          # newest wins
        self.pending[vid] = frag
        self.gone.pop(vid, None)       # back again (a new flight under the same id)
        self.stale.discard(vid)
        self.event.set()

    def offer_gone(self, vid: str) -> None:
        # the vehicle's last state (if still pending) goes out first, then "gone"
        self.stale.discard(vid)
        self.gone[vid] = None
        if len(self.gone) > MAX_VEHICLES_PER_ENVIRONMENT:
            self.gone.pop(next(iter(self.gone)))
        self.event.set()


class SceneHub:
    """Latest state of every vehicle per environment, fanned out to subscribers. Each state is
    kept with its JSON serialisation, made once at publication."""

    def __init__(self):
        self.vehicles: dict[str, dict[str, tuple[dict, bytes]]] = {}
        self.subscribers: dict[str, set[Subscriber]] = {}

    def publish(self, env: str, state: dict, frag: bytes | None = None) -> None:
        """Publish one state (``frag``: its serialisation, when already made)."""
        vehicles = self.vehicles.setdefault(env, {})
        vid = state["id"]
        if vid not in vehicles and len(vehicles) >= MAX_VEHICLES_PER_ENVIRONMENT:
            raise InputError(f"environment {env!r} already has {len(vehicles)} vehicles on "
                             "its scene (the limit)", field="id",
                             valid_range=[0, MAX_VEHICLES_PER_ENVIRONMENT])
        if frag is None:
            frag = _encode_state(state)
        vehicles[vid] = (state, frag)
        for sub in self.subscribers.get(env, ()):
            sub.offer(vid, frag)

    def remove(self, env: str, vid: str) -> None:
        if self.vehicles.get(env, {}).pop(vid, None) is not None:
            for sub in self.subscribers.get(env, ()):
                sub.offer_gone(vid)

    def snapshot(self, env: str) -> list[dict]:
        return [st for st, _ in self.vehicles.get(env, {}).values()]

    def snapshot_fragments(self, env: str) -> list[bytes]:
        return [frag for _, frag in self.vehicles.get(env, {}).values()]

    def stale_ids(self, env: str, stale_after_s: float, now: float | None = None) -> list[str]:
        """Vehicles whose newest state is older than ``stale_after_s`` (still connected)."""
        now = time.time() if now is None else now
        limit = now - stale_after_s
        return [vid for vid, (st, _) in self.vehicles.get(env, {}).items()
                if st["received_unix_s"] < limit]

    def subscribe(self, env: str, sub: Subscriber) -> None:
        self.subscribers.setdefault(env, set()).add(sub)

    def unsubscribe(self, env: str, sub: Subscriber) -> None:
        self.subscribers.get(env, set()).discard(sub)


def _encode_state(state: dict) -> bytes:
    """A scene state as JSON (its values are plain: validated numbers, strings, ``extra``)."""
    try:
        return _msgspec_json.encode(state)
    except (TypeError, ValueError, OverflowError):  # an odd ``extra``: the general path
        return codec.dumps_json(state)


def _states_message(frags) -> bytes:
    return b'{"type":"states","states":[' + b",".join(frags) + b"]}"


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


def _internal(exc: Exception) -> ServiceError:
    """An unexpected exception while answering one message: logged with an id, answered as an
    InternalError naming only the id (as the HTTP side does); the socket stays open."""
    import logging
    import uuid
    err_id = uuid.uuid4().hex[:12]
    logging.getLogger("envcore.server").error("unexpected error %s on a stream message", err_id,
                                              exc_info=exc)
    return ServiceError(500, "InternalError", f"internal error {err_id}; the details are in "
                        "the server log")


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
        except RecursionError:
            raise InputError("message nested too deeply", field="message") from None
    if not isinstance(msg, dict):
        raise InputError("a message must be an object {seq, t|epoch, r_ecef_m, v_ecef_m_s, "
                         "id}", field="message")
    return msg


def _short(x) -> str:
    """A value for an error message, cut short (messages may be up to 1 MiB)."""
    text = repr(x)
    return text if len(text) <= 80 else text[:77] + "..."


def _seq(msg):
    seq = msg.get("seq")
    if seq is None or (isinstance(seq, int) and not isinstance(seq, bool)):
        return seq
    raise InputError(f"seq must be an integer; got {_short(seq)}", field="seq")


def _vec(name: str, value, required: bool):
    if value is None:
        if required:
            raise InputError(f"{name} is required", field=name)
        return None
    if isinstance(value, np.ndarray):
        arr = value.astype(float, copy=False)
    elif (isinstance(value, list) and len(value) == 3
          and all(type(c) is float or (isinstance(c, (int, float)) and not isinstance(c, bool))
                  for c in value)):
        # one vector of plain numbers (every step of a flight): checked in plain Python
        lim = POSITION_LIMIT_M if name.startswith("r_") else SPEED_LIMIT_M_S
        for c in value:
            if not math.isfinite(c):
                raise InputError(f"{name} must be finite; got {value}", field=name)
            if not -lim <= c <= lim:
                from .common import check_bounds
                check_bounds(name, value)           # raises, naming the index
        return value
    else:
        from .common import as_array
        arr = as_array(name, value)
    if arr.ndim not in (1, 2) or arr.shape[-1] != 3 or arr.size == 0:
        raise InputError(f"{name} must have shape (3,) or (n, 3) with n >= 1; got {arr.shape}",
                         field=name)
    from .common import check_bounds
    return check_bounds(name, arr)


def _when(env, msg: dict):
    t, epoch = msg.get("t"), msg.get("epoch")
    if t is not None and epoch is not None:
        raise InputError("give t or epoch, not both", field="t")
    if t is None and epoch is None:
        raise InputError("t (seconds since the environment's epoch) or epoch is required",
                         field="t")
    if t is not None:
        if isinstance(t, bool) or not isinstance(t, (int, float, list, np.ndarray)):
            raise InputError(f"t must be a number of seconds; got {_short(t)}", field="t")
        if isinstance(t, (int, float)):
            if not math.isfinite(t):
                raise InputError(f"t must be finite; got {t}", field="t")
            if abs(t) > TIME_OFFSET_LIMIT_S:
                from .common import check_bounds
                check_bounds("t", t)
            return env.epoch_at(float(t))
        from .common import as_array
        arr = as_array("t", t)
        if arr.size == 0:
            raise InputError("t must hold at least one time", field="t")
        return env.epoch_at(arr)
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
MAX_BATCH = 256          # queued messages evaluated together in one vectorised call
MIN_BATCH = 20           # ... when at least this many: below, the one-point path is faster
QUEUE = 1024             # messages read ahead; beyond that the socket is not read (backpressure)


class _Job:
    __slots__ = ("seq", "vid", "msg", "r", "v", "when", "t", "include", "publish", "binary",
                 "error")

    def __init__(self, seq=None, vid=None, msg=None, r=None, v=None, when=None, t=None,
                 include=None, publish=None, binary=None, error=None):
        self.seq, self.vid, self.msg, self.r, self.v = seq, vid, msg, r, v
        self.when, self.t, self.include, self.publish = when, t, include, publish
        self.binary, self.error = binary, error


def _ndim(x) -> int:
    return 1 if isinstance(x, list) else np.ndim(x)    # _vec's lists are one vector


def _points(r) -> int:
    """Points of a prepared position: 1 for a vector, n for an (n, 3) array."""
    return 1 if isinstance(r, list) or np.ndim(r) < 2 else int(np.shape(r)[0])


def _prepare(ws, env, payload, binary, key_ok) -> _Job:
    """Decode and check one message (no evaluation); errors become error jobs."""
    seq = None
    try:
        msg = _decode(ws, payload, binary)
        seq = _seq(msg)
        vid = msg.get("id")
        _check_id(vid)
        r = _vec("r_ecef_m", msg.get("r_ecef_m"), True)
        v = _vec("v_ecef_m_s", msg.get("v_ecef_m_s"), False)
        if v is not None and _ndim(r) != _ndim(v):
            raise InputError("v_ecef_m_s must have the shape of r_ecef_m", field="v_ecef_m_s")
        when = _when(env, msg)
        include = msg.get("include")
        if include is not None and not (isinstance(include, list)
                                        and all(isinstance(i, str) for i in include)):
            raise InputError("include must be a list of field names", field="include")
        env._include(include)   # unknown names raise here, before any evaluation
        publish = msg.get("publish", vid is not None)
        if publish:
            if vid is None:
                raise InputError("publishing needs an id", field="id")
            if not key_ok:
                raise ServiceError(401, "Unauthorized", "publishing to the scene needs the API "
                                   "key (X-API-Key header or api_key query parameter)",
                                   field="api_key")
        t = msg.get("t")
        one = _ndim(r) == 1
        return _Job(seq=seq, vid=vid, msg=msg, r=r, v=v, when=when, include=include,
                    publish=bool(publish) and one, binary=binary,
                    t=float(t) if isinstance(t, (int, float)) and one else None)
    except (EnvcoreError, ServiceError) as exc:
        return _Job(seq=seq, binary=binary, error=exc)
    except RecursionError:
        return _Job(seq=seq, binary=binary, error=InputError(
            "message nested too deeply", field="message"))
    except Exception as exc:  # noqa: BLE001 - a bug: answer, log, keep the socket
        return _Job(seq=seq, binary=binary, error=_internal(exc))


def _batchable(env, job) -> bool:
    return (job.error is None and job.t is not None
            and env.config["wind"]["turbulence"] == "none")


def _index(value, i, n):
    """Element i of a to_dict() value of a batch of n points."""
    if isinstance(value, dict):
        return {k: _index(v, i, n) for k, v in value.items()}
    if isinstance(value, list) and len(value) == n:
        return value[i]
    return value


def _evaluate(env, jobs: list) -> list:
    """Sample bodies for consecutive batchable jobs (one vectorised call), or None entries where
    the batch failed (then each is evaluated alone to attribute its own error)."""
    n = len(jobs)
    ts = np.array([j.t for j in jobs])
    r = np.array([j.r for j in jobs], dtype=float)
    v = np.array([j.v if j.v is not None else (0.0, 0.0, 0.0) for j in jobs], dtype=float)
    try:
        d = env.at(ts, r, v, include=jobs[0].include).to_dict()
    except EnvcoreError:
        return [None] * n
    return [_index(d, i, n) for i in range(n)]


def _body(env, job):
    sample = env.at(job.when, job.r, job.v, vehicle=job.vid, include=job.include)
    if job.binary and np.ndim(job.r) == 2:
        import dataclasses
        body = {f.name: getattr(sample, f.name) for f in dataclasses.fields(sample)}
        body["epoch"] = sample.to_dict()["epoch"]
        for k in ("atmosphere", "magnetic"):
            val = body[k]
            if val is not None:
                body[k] = {f.name: getattr(val, f.name) for f in dataclasses.fields(val)}
        return body
    return sample.to_dict()


def _encode_reply(msg: dict, binary: bool):
    """A reply as msgpack bytes or JSON text. A one-point sample is plain already (floats,
    lists, strings, None: ``EnvironmentSample.to_dict``) and is encoded as it is; anything
    else (numpy values, arrays) goes through the general encoders."""
    try:
        if binary:
            return msgpack.packb(msg, use_bin_type=True)
        return _msgspec_json.encode(msg).decode()
    except (TypeError, ValueError, OverflowError):
        return codec.pack(msg) if binary else _dumps(msg)


async def _reply(ws, job, body) -> None:
    out = _encode_reply({"type": "sample", "seq": job.seq, "id": job.vid, "sample": body},
                        job.binary)
    await (ws.send_bytes(out) if job.binary else ws.send_text(out))


async def _reader(ws, queue: asyncio.Queue) -> None:
    try:
        while True:
            await queue.put(await _receive(ws))
    except (WebSocketDisconnect, RuntimeError, OSError):
        pass
    finally:
        await queue.put(None)


@router.websocket("/v1/stream/{environment}")
async def vehicle_stream(ws: WebSocket, environment: str):
    env = await _open(ws, environment)
    if env is None:
        return
    hub: SceneHub = ws.app.state.scene
    published: set[str] = set()
    key_ok = _key_ok(ws)
    offload = of(ws.app)
    queue: asyncio.Queue = asyncio.Queue(QUEUE)
    reader = asyncio.create_task(_reader(ws, queue))
    with _Conn(ws.app):
        try:
            closed = False
            while not closed:
                item = await queue.get()
                if item is None:
                    break
                items = [item]
                while len(items) < MAX_BATCH and not queue.empty():
                    nxt = queue.get_nowait()
                    if nxt is None:
                        closed = True
                        break
                    items.append(nxt)
                # large messages are decoded in a compute thread
                jobs = await offload.run(
                    lambda: [_prepare(ws, env, p, b, key_ok) for p, b in items],
                    heavy=any(len(p) >= OFFLOAD_BYTES for p, _ in items))
                await _run(ws, env, jobs, hub, published, offload)
        except (WebSocketDisconnect, RuntimeError, OSError):
            pass
        finally:
            reader.cancel()
            for vid in published:
                hub.remove(env.name, vid)


async def _run(ws, env, jobs, hub, published, offload: Offloader) -> None:
    """Evaluate and answer ``jobs`` in order; runs of at least MIN_BATCH batchable jobs with
    the same ``include`` go through one vectorised Environment.at (its fixed cost, ~1 ms for
    the default environment, is ~15 one-point calls: measured, bench/service.py), shorter
    runs through the one-point path, state by state. A run of OFFLOAD_POINTS states, and a
    message of as many points (with its encoding), are evaluated in a compute thread
    (server/offload.py); one-point messages, the stream's every step, stay on the loop."""
    i = 0
    while i < len(jobs):
        job = jobs[i]
        if job.error is not None:
            await _send_error(ws, job.seq, job.error, job.binary)
            i += 1
            continue
        group = [job]
        if _batchable(env, job):
            while (i + len(group) < len(jobs) and _batchable(env, jobs[i + len(group)])
                   and jobs[i + len(group)].include == job.include):
                group.append(jobs[i + len(group)])
        if len(group) >= OFFLOAD_POINTS:
            bodies = await offload.run(lambda: _evaluate(env, group))
        elif len(group) >= MIN_BATCH:
            bodies = _evaluate(env, group)
        else:
            bodies = [None] * len(group)
        for j, body in zip(group, bodies):
            if body is None and _points(j.r) >= OFFLOAD_POINTS:   # one large array message
                out = await _guarded(ws, j, lambda: _encode_reply(
                    {"type": "sample", "seq": j.seq, "id": j.vid, "sample": _body(env, j)},
                    j.binary), offload)
                if out is not None:
                    await (ws.send_bytes(out) if j.binary else ws.send_text(out))
                continue      # (array messages are never published: publish needs one point)
            if body is None:
                body = await _guarded(ws, j, lambda: _body(env, j))
                if body is None:
                    continue
            if j.publish:
                try:
                    hub.publish(env.name, _state(env, j.msg, j.seq, j.r, j.v))
                    published.add(j.vid)
                except (EnvcoreError, ServiceError) as exc:
                    await _send_error(ws, j.seq, exc, j.binary)
                    continue
            await _reply(ws, j, body)
        i += len(group)


async def _guarded(ws, job, func, offload=None):
    """``func()`` (in a compute thread with ``offload``); an error answers ``job``'s seq with
    an error message instead, and gives None."""
    try:
        return await offload.run(func) if offload is not None else func()
    except (EnvcoreError, ServiceError) as exc:
        await _send_error(ws, job.seq, exc, job.binary)
    except Exception as exc:  # noqa: BLE001 - a bug: answer, log, keep the socket
        await _send_error(ws, job.seq, _internal(exc), job.binary)
    return None


# -------------------------------------------------------------------------- scene stream
SCENE_MODES = ("both", "publish", "subscribe")
MAX_STATES_PER_MESSAGE = 10000


def _finite_number(name: str, x) -> float:
    if isinstance(x, bool) or not isinstance(x, (int, float)) or not math.isfinite(x):
        raise InputError(f"{name} must be a finite number; got {str(x)[:80]}", field=name)
    if abs(x) > TIME_OFFSET_LIMIT_S:
        from .common import check_bounds
        check_bounds(name, x)
    return x


def _scene_vec(name: str, value, required: bool):
    """A plain 3-vector (list of three finite numbers within the service's bounds)."""
    if value is None:
        if required:
            raise InputError(f"{name} is required", field=name)
        return None
    if isinstance(value, np.ndarray):
        value = value.tolist()
    if not (isinstance(value, list) and len(value) == 3):
        raise InputError(f"{name} must be one vector of 3 numbers; got {str(value)[:80]}",
                         field=name, valid_range=[3, 3])
    lim = POSITION_LIMIT_M if name.startswith("r_") else SPEED_LIMIT_M_S
    for i, c in enumerate(value):
        if isinstance(c, bool) or not isinstance(c, (int, float)) or not math.isfinite(c):
            raise InputError(f"{name} must hold 3 finite numbers; got {_short(c)} at index {i}",
                             field=name, index=i)
        if abs(c) > lim:
            raise InputError(f"{name} components must be within [-{lim:g}, {lim:g}]; got "
                             f"{c:g} at index {i}", field=name, index=i,
                             valid_range=[-lim, lim])
    return value


def _scene_state(env, msg) -> dict:
    """Check one published state (cheap: plain Python on plain values) and build it."""
    if not isinstance(msg, dict):
        raise InputError("a state is an object {id, t|epoch, r_ecef_m, v_ecef_m_s, extra}",
                         field="states")
    seq = _seq(msg)
    vid = msg.get("id")
    if vid is None:
        raise InputError("id is required", field="id")
    _check_id(vid)
    r = _scene_vec("r_ecef_m", msg.get("r_ecef_m"), True)
    v = _scene_vec("v_ecef_m_s", msg.get("v_ecef_m_s"), False)
    t, epoch = msg.get("t"), msg.get("epoch")
    if t is not None and epoch is not None:
        raise InputError("give t or epoch, not both", field="t")
    if t is None and epoch is None:
        raise InputError("t (seconds since the environment's epoch) or epoch is required",
                         field="t")
    if t is not None:
        _finite_number("t", t)
    else:
        if not isinstance(epoch, str) or len(epoch) > 64:
            raise InputError("epoch must be an ISO-8601 UTC string", field="epoch")
        _when(env, msg)
    return _state(env, msg, seq, r, v)


def _check_states(env, msg) -> tuple[list, bool]:
    """Check and serialise the state(s) of one scene message, publishing nothing (it may run
    in a compute thread): ([(index, state, fragment, error)], batch?)."""
    kind = msg.get("type", "state")
    if kind == "state":
        items, batch = [msg], False
    elif kind == "states":
        items, batch = msg.get("states"), True
        if not isinstance(items, list):
            raise InputError("states must be a list of states", field="states")
        if len(items) > MAX_STATES_PER_MESSAGE:
            raise InputError(f"at most {MAX_STATES_PER_MESSAGE} states per message; got "
                             f"{len(items)}", field="states",
                             valid_range=[0, MAX_STATES_PER_MESSAGE])
    else:
        raise InputError("scene messages are {type: 'state', id, t|epoch, r_ecef_m, "
                         "v_ecef_m_s, extra} or {type: 'states', states: [...]}",
                         field="type", valid_range=["state", "states"])
    out = []
    for i, item in enumerate(items):
        try:
            state = _scene_state(env, item)
            out.append((i, state, _encode_state(state), None))
        except (EnvcoreError, ServiceError) as exc:
            if not batch:
                raise
            out.append((i, None, None, exc))
    return out, batch


def _publish_checked(env, hub, checked, batch, published) -> list:
    """Publish checked states on the hub (on the loop); the error bodies, by index."""
    errors = []
    for i, state, frag, exc in checked:
        if exc is None:
            try:
                hub.publish(env.name, state, frag)
                published.add(state["id"])
                continue
            except (EnvcoreError, ServiceError) as err:
                if not batch:
                    raise
                exc = err
        body = _error_body(exc)
        body["detail"] = f"states[{i}]: {body['detail']}"
        body["index"] = i
        errors.append(body)
    return errors


def _scene_message(ws, env, payload, binary, mode, key_ok) -> tuple[list, bool]:
    """Decode and check one message of a scene socket (``_check_states``)."""
    msg = _decode(ws, payload, binary)
    if mode == "subscribe":
        raise InputError("this socket was opened with mode=subscribe: it does not publish",
                         field="mode")
    if not key_ok:
        raise ServiceError(401, "Unauthorized", "publishing to the scene needs the API key",
                           field="api_key")
    return _check_states(env, msg)


@router.websocket("/v1/scene/{environment}")
async def scene_stream(ws: WebSocket, environment: str):
    mode = ws.query_params.get("mode", "both")
    env = await _open(ws, environment)
    if env is None:
        return
    if mode not in SCENE_MODES:
        await _send_error(ws, None, InputError(
            f"mode must be one of {', '.join(SCENE_MODES)}; got {mode[:40]!r}", field="mode",
            valid_range=list(SCENE_MODES)), False)
        await ws.close(code=4400)
        return
    hub: SceneHub = ws.app.state.scene
    settings = ws.app.state.settings
    sub = Subscriber(ws) if mode != "publish" else None
    published: set[str] = set()
    key_ok = _key_ok(ws)
    offload = of(ws.app)
    sender = None
    with _Conn(ws.app):
        try:
            if sub is not None:
                hub.subscribe(env.name, sub)
                stale = hub.stale_ids(env.name, settings.scene_stale_s)
                sub.stale.update(stale)
                head = _dumps({"type": "snapshot", "environment": env.name,
                               "epoch": env.config["epoch"],
                               "stale_after_s": settings.scene_stale_s,
                               "server_unix_s": time.time(), "stale_ids": stale})
                frags = b",".join(hub.snapshot_fragments(env.name)).decode()
                await ws.send_text(head[:-1] + ',"states":[' + frags + "]}")
                sender = asyncio.create_task(_drain(ws, sub, hub, env.name,
                                                    settings.scene_stale_s))
            while True:
                payload, binary = await _receive(ws)
                try:
                    # a large batch is decoded, checked and serialised in a compute thread;
                    # the hub (and every socket) is touched on the loop only
                    checked, batch = await offload.run(
                        lambda: _scene_message(ws, env, payload, binary, mode, key_ok),
                        heavy=len(payload) >= OFFLOAD_BYTES)
                    for body in _publish_checked(env, hub, checked, batch, published):
                        await _send(ws, {"type": "error", "seq": None, "error": body}, binary)
                except (EnvcoreError, ServiceError) as exc:
                    await _send_error(ws, None, exc, binary)
                except Exception as exc:  # noqa: BLE001 - a bug: answer, log, keep the socket
                    await _send_error(ws, None, _internal(exc), binary)
        except (WebSocketDisconnect, RuntimeError, OSError):
            pass
        finally:
            if sub is not None:
                hub.unsubscribe(env.name, sub)
            if sender is not None:
                sender.cancel()
            for vid in published:
                hub.remove(env.name, vid)


async def _drain(ws: WebSocket, sub: Subscriber, hub: SceneHub, env_name: str,
                 stale_after_s: float) -> None:
    """Send a subscriber's mailbox whenever it fills, and the vehicles turned stale (checked
    every quarter of the stale time, at most once a second)."""
    check_s = max(0.05, min(1.0, stale_after_s / 4))
    try:
        while True:
            try:
                await asyncio.wait_for(sub.event.wait(), timeout=check_s)
            except asyncio.TimeoutError:
                pass
            sub.event.clear()
            frags, sub.pending = list(sub.pending.values()), {}
            gone, sub.gone = list(sub.gone), {}
            if frags:
                await ws.send_text(_states_message(frags).decode())
            for vid in gone:
                await ws.send_text(_dumps({"type": "gone", "id": vid}))
            stale = [vid for vid in hub.stale_ids(env_name, stale_after_s)
                     if vid not in sub.stale]
            if stale:
                sub.stale.update(stale)
                await ws.send_text(_dumps({"type": "stale", "ids": stale}))
    except (asyncio.CancelledError, WebSocketDisconnect, RuntimeError):
        return
    except Exception:  # noqa: BLE001 - a broken subscriber must not take the hub down
        return
