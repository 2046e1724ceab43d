"""Sync and async clients (httpx) and the WebSocket streams (websockets)."""
from __future__ import annotations

import json
from collections.abc import Iterable, Iterator, Sequence
from typing import TYPE_CHECKING, Any

import httpx

from . import _codec
from ._api import Api, Call, ServiceError

if TYPE_CHECKING:
    from numpy.typing import ArrayLike

DEFAULT_URL = "http://127.0.0.1:8000"


def _request_kwargs(call: Call) -> dict:
    kw: dict = {"params": call.params}
    headers = {}
    if call.body is not None:
        if call.binary:
            kw["content"] = _codec.pack(call.body)
            headers["content-type"] = _codec.MSGPACK
        else:
            kw["content"] = _codec.dumps(call.body)
            headers["content-type"] = "application/json"
    if call.binary:
        headers["accept"] = _codec.MSGPACK
    kw["headers"] = headers
    return kw


def _decode(resp: httpx.Response) -> Any:
    ct = resp.headers.get("content-type", "")
    if "msgpack" in ct:
        data = _codec.unpack(resp.content)
    else:
        try:
            data = resp.json()
        except ValueError:
            data = {"type": "HTTPError", "detail": resp.text[:500]}
    if resp.status_code >= 400:
        raise ServiceError(resp.status_code, data if isinstance(data, dict) else
                           {"type": "HTTPError", "detail": str(data)})
    return _codec.arrays(data) if "msgpack" not in ct else _arrays_in(data)


def _arrays_in(data):
    """msgpack answers: binary arrays are numpy already; lists of numbers become arrays too."""
    return _codec.arrays(data)


def _ws_url(base: str, path: str, api_key: str | None) -> str:
    url = base.replace("https://", "wss://").replace("http://", "ws://").rstrip("/") + path
    if api_key:
        url += f"?api_key={api_key}"
    return url


class Client(Api):
    """Synchronous client: ``Client("http://127.0.0.1:8000").atmosphere(11000, model="us76")``."""

    def __init__(self, base_url: str = DEFAULT_URL, *, api_key: str | None = None,
                 timeout: float = 30.0, **httpx_kwargs: Any):
        self.base_url = base_url.rstrip("/")
        self.api_key = api_key
        headers = {"x-api-key": api_key} if api_key else {}
        self._http = httpx.Client(base_url=self.base_url, timeout=timeout, headers=headers,
                                  **httpx_kwargs)

    def _call(self, call: Call):
        return _decode(self._http.request(call.method, call.path, **_request_kwargs(call)))

    def close(self) -> None:
        self._http.close()

    def __enter__(self) -> Client:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def stream(self, environment: str = "default", *, binary: bool = False,
               vehicle_id: str | None = None) -> VehicleStream:
        """The vehicle stream: ``with client.stream("ascent") as s: s.step(t, r, v)``."""
        return VehicleStream(_ws_url(self.base_url, f"/v1/stream/{environment}", self.api_key),
                             binary=binary, vehicle_id=vehicle_id)

    def scene(self, environment: str = "default") -> SceneStream:
        return SceneStream(_ws_url(self.base_url, f"/v1/scene/{environment}", self.api_key))


class AsyncClient(Api):
    """Asynchronous client: ``await AsyncClient(url).atmosphere(11000)``."""

    def __init__(self, base_url: str = DEFAULT_URL, *, api_key: str | None = None,
                 timeout: float = 30.0, **httpx_kwargs: Any):
        self.base_url = base_url.rstrip("/")
        self.api_key = api_key
        headers = {"x-api-key": api_key} if api_key else {}
        self._http = httpx.AsyncClient(base_url=self.base_url, timeout=timeout,
                                       headers=headers, **httpx_kwargs)

    async def _call(self, call: Call):
        return _decode(await self._http.request(call.method, call.path,
                                                **_request_kwargs(call)))

    async def aclose(self) -> None:
        await self._http.aclose()

    async def __aenter__(self) -> AsyncClient:
        return self

    async def __aexit__(self, *exc: object) -> None:
        await self.aclose()

    def stream(self, environment: str = "default", *, binary: bool = False,
               vehicle_id: str | None = None) -> AsyncVehicleStream:
        return AsyncVehicleStream(_ws_url(self.base_url, f"/v1/stream/{environment}",
                                          self.api_key), binary=binary, vehicle_id=vehicle_id)

    def scene(self, environment: str = "default") -> AsyncSceneStream:
        return AsyncSceneStream(_ws_url(self.base_url, f"/v1/scene/{environment}",
                                        self.api_key))


# ------------------------------------------------------------------------------ streams
def _message(seq, t, r, v, vehicle_id, include, epoch, extra, publish):
    msg = {"seq": seq, "r_ecef_m": _codec.plain(r)}
    if t is not None:
        msg["t"] = _codec.plain(t)
    if epoch is not None:
        msg["epoch"] = epoch
    if v is not None:
        msg["v_ecef_m_s"] = _codec.plain(v)
    if vehicle_id is not None:
        msg["id"] = vehicle_id
    if include is not None:
        msg["include"] = list(include)
    if extra is not None:
        msg["extra"] = extra
    if publish is not None:
        msg["publish"] = publish
    return msg


class StreamError(ServiceError):
    """An error answer on a stream (the connection stays open)."""

    def __init__(self, seq: int | None, body: dict[str, Any]):
        self.seq = seq
        super().__init__(0, body)


def _reply(raw, binary):
    msg = _codec.unpack(raw) if isinstance(raw, (bytes, bytearray)) else json.loads(raw)
    return msg


class VehicleStream:
    """Synchronous vehicle stream. ``send`` may be called several times before ``recv``
    (pipelining); answers come back in order. ``step`` = send + recv. Iterating yields every
    answer as it arrives."""

    def __init__(self, url: str, *, binary: bool = False, vehicle_id: str | None = None):
        from websockets.sync.client import connect
        self.binary = binary
        self.vehicle_id = vehicle_id
        self._seq = 0
        self._ws = connect(url, max_size=None, compression=None)

    def send(self, t: ArrayLike | None = None, r_ecef_m: ArrayLike | None = None,
             v_ecef_m_s: ArrayLike | None = None, *, epoch: str | Sequence[str] | None = None,
             include: Iterable[str] | None = None, extra: dict[str, Any] | None = None,
             publish: bool | None = None, seq: int | None = None) -> int:
        seq = self._seq if seq is None else seq
        self._seq = seq + 1
        msg = _message(seq, t, r_ecef_m, v_ecef_m_s, self.vehicle_id, include, epoch, extra,
                       publish)
        self._ws.send(_codec.pack(msg) if self.binary else json.dumps(msg))
        return seq

    def send_raw(self, data: str | bytes) -> None:
        self._ws.send(data)

    def recv(self, raise_errors: bool = True) -> dict:
        msg = _reply(self._ws.recv(), self.binary)
        if msg.get("type") == "error" and raise_errors:
            raise StreamError(msg.get("seq"), msg.get("error", {}))
        return msg

    def step(self, t: ArrayLike | None = None, r_ecef_m: ArrayLike | None = None,
             v_ecef_m_s: ArrayLike | None = None, **kw: Any) -> dict:
        """One round trip: the sample (dict) for this state."""
        self.send(t, r_ecef_m, v_ecef_m_s, **kw)
        return self.recv()["sample"]

    def samples(self, states: Iterable) -> Iterator[dict]:
        """For each (t, r, v) state, the sample - one round trip at a time."""
        for t, r, v in states:
            yield self.step(t, r, v)

    def __iter__(self) -> Iterator[dict]:
        while True:
            try:
                yield self.recv(raise_errors=False)
            except Exception:  # noqa: BLE001 - connection closed
                return

    def close(self) -> None:
        self._ws.close()

    def __enter__(self) -> VehicleStream:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


class AsyncVehicleStream:
    """``async with client.stream(env) as s: sample = await s.step(t, r, v)``; ``async for``
    yields answers."""

    def __init__(self, url: str, *, binary: bool = False, vehicle_id: str | None = None):
        self.url, self.binary, self.vehicle_id = url, binary, vehicle_id
        self._seq = 0
        self._ws: Any = None         # the connection, from __aenter__

    async def __aenter__(self) -> AsyncVehicleStream:
        from websockets.asyncio.client import connect
        self._ws = await connect(self.url, max_size=None, compression=None)
        return self

    async def __aexit__(self, *exc: object) -> None:
        await self.close()

    async def send(self, t: ArrayLike | None = None, r_ecef_m: ArrayLike | None = None,
                   v_ecef_m_s: ArrayLike | None = None, *,
                   epoch: str | Sequence[str] | None = None,
                   include: Iterable[str] | None = None, extra: dict[str, Any] | None = None,
                   publish: bool | None = None, seq: int | None = None) -> int:
        seq = self._seq if seq is None else seq
        self._seq = seq + 1
        msg = _message(seq, t, r_ecef_m, v_ecef_m_s, self.vehicle_id, include, epoch, extra,
                       publish)
        await self._ws.send(_codec.pack(msg) if self.binary else json.dumps(msg))
        return seq

    async def recv(self, raise_errors: bool = True) -> dict:
        msg = _reply(await self._ws.recv(), self.binary)
        if msg.get("type") == "error" and raise_errors:
            raise StreamError(msg.get("seq"), msg.get("error", {}))
        return msg

    async def step(self, t: ArrayLike | None = None, r_ecef_m: ArrayLike | None = None,
                   v_ecef_m_s: ArrayLike | None = None, **kw: Any) -> dict:
        await self.send(t, r_ecef_m, v_ecef_m_s, **kw)
        return (await self.recv())["sample"]

    def __aiter__(self) -> AsyncVehicleStream:
        return self

    async def __anext__(self) -> dict:
        try:
            return await self.recv(raise_errors=False)
        except Exception:  # noqa: BLE001
            raise StopAsyncIteration from None

    async def close(self) -> None:
        if self._ws is not None:
            await self._ws.close()


class SceneStream:
    """Scene subscriber (and publisher): iterate to receive snapshot/states/gone messages."""

    def __init__(self, url: str):
        from websockets.sync.client import connect
        self._ws = connect(url, max_size=None, compression=None)

    def publish(self, vehicle_id: str, r_ecef_m: ArrayLike,
                v_ecef_m_s: ArrayLike | None = None, *, t: float | None = None,
                epoch: str | None = None, extra: dict[str, Any] | None = None) -> None:
        msg = {"type": "state", "id": vehicle_id, "r_ecef_m": _codec.plain(r_ecef_m),
               "v_ecef_m_s": _codec.plain(v_ecef_m_s), "t": t, "epoch": epoch}
        if extra is not None:
            msg["extra"] = extra
        self._ws.send(json.dumps({k: v for k, v in msg.items() if v is not None}))

    def recv(self, timeout: float | None = None) -> dict:
        return json.loads(self._ws.recv(timeout=timeout))

    def __iter__(self) -> Iterator[dict]:
        while True:
            try:
                yield self.recv()
            except Exception:  # noqa: BLE001 - closed
                return

    def close(self) -> None:
        self._ws.close()

    def __enter__(self) -> SceneStream:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


class AsyncSceneStream:
    def __init__(self, url: str):
        self.url = url
        self._ws: Any = None         # the connection, from __aenter__

    async def __aenter__(self) -> AsyncSceneStream:
        from websockets.asyncio.client import connect
        self._ws = await connect(self.url, max_size=None, compression=None)
        return self

    async def __aexit__(self, *exc: object) -> None:
        await self._ws.close()

    async def recv(self) -> dict:
        return json.loads(await self._ws.recv())

    def __aiter__(self) -> AsyncSceneStream:
        return self

    async def __anext__(self) -> dict:
        try:
            return await self.recv()
        except Exception:  # noqa: BLE001
            raise StopAsyncIteration from None
