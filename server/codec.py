"""Request and response bodies: JSON, and msgpack for large batches.

Binary form (``Content-Type: application/msgpack``; answers in msgpack when the request says
``Accept: application/msgpack``): a msgpack map with the same field names as the JSON body,
where any array may be given as a map ``{"dtype": "<f8", "shape": [n, 3], "data": <bin>}``
(little-endian C-order bytes; dtypes ``<f8``, ``<f4``, ``<i8``, ``<i4``) or as plain msgpack
lists. Answers encode every numeric array that way, so a client gets numpy arrays without
parsing text. No pickle, no eval: only these plain types are accepted.
"""
from __future__ import annotations

import dataclasses
import json
import math

import msgpack
import msgspec
import numpy as np

from envcore.errors import InputError
from envcore.results import to_jsonable

from .errors import PayloadTooLarge

MSGPACK = "application/msgpack"
JSON = "application/json"
_MSGPACK_TYPES = ("application/msgpack", "application/x-msgpack", "application/vnd.msgpack")
_DTYPES = {"<f8", "<f4", "<i8", "<i4", "|u1", "<u4", "<u8", "|b1"}


def is_msgpack(content_type: str | None) -> bool:
    ct = (content_type or "").split(";")[0].strip().lower()
    return ct in _MSGPACK_TYPES


def wants_msgpack(accept: str | None) -> bool:
    return any(is_msgpack(part) for part in (accept or "").split(","))


def _decode_array(obj, name: str):
    dtype = obj.get("dtype")
    shape = obj.get("shape")
    data = obj.get("data")
    if dtype not in _DTYPES or not isinstance(data, (bytes, bytearray)) or not (
            isinstance(shape, list) and all(isinstance(s, int) and s >= 0 for s in shape)):
        raise InputError(f"{name}: a binary array is {{dtype: one of {sorted(_DTYPES)}, "
                         "shape: [ints], data: bytes}", field=name)
    dt = np.dtype(dtype)
    n = math.prod(shape)
    if n * dt.itemsize != len(data):
        raise InputError(f"{name}: {len(data)} bytes do not hold shape {shape} of {dtype}",
                         field=name)
    return np.frombuffer(data, dtype=dt).reshape(shape)


def _unpack_hook(obj):
    if isinstance(obj, dict) and set(obj) == {"dtype", "shape", "data"}:
        return _decode_array(obj, "array")
    return obj


def unpack(raw: bytes, max_bytes: int | None = None):
    """msgpack bytes -> Python/numpy objects; InputError on garbage."""
    try:
        return msgpack.unpackb(raw, object_hook=_unpack_hook, raw=False, strict_map_key=True,
                               max_bin_len=max_bytes or len(raw) or 1,
                               max_str_len=max_bytes or len(raw) or 1)
    except InputError:
        raise
    except Exception as exc:  # noqa: BLE001 - any decoding failure is the client's input
        raise InputError(f"body is not valid msgpack: {type(exc).__name__}: {exc}",
                         field="body") from None


def loads_json(raw: bytes):
    try:
        return json.loads(raw)
    except (ValueError, UnicodeDecodeError) as exc:
        raise InputError(f"body is not valid JSON: {exc}", field="body") from None
    except RecursionError:
        raise InputError("body is nested too deeply", field="body") from None


def _binary(value):
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        if hasattr(value, "to_dict") and not any(
                isinstance(getattr(value, f.name), np.ndarray)
                for f in dataclasses.fields(value)):
            return _binary(value.to_dict())
        return {f.name: _binary(getattr(value, f.name)) for f in dataclasses.fields(value)}
    if isinstance(value, dict):
        return {k: _binary(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_binary(v) for v in value]
    if isinstance(value, np.ndarray):
        if value.ndim == 0:
            return value.item()
        if value.dtype.kind in "fiub":
            a = np.ascontiguousarray(value, dtype=value.dtype.newbyteorder("<")
                                     if value.dtype.kind in "fiu" else value.dtype)
            return {"dtype": a.dtype.str, "shape": list(a.shape), "data": a.tobytes()}
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    return value


def flat_dict(result) -> dict:
    """A result dataclass as a JSON-able dict, fast for flat results (arrays and scalars);
    fields that are None (not provided by the model) are left out."""
    out = {}
    for k, v in vars(result).items():
        if v is None:
            continue
        if isinstance(v, np.ndarray):
            out[k] = v.tolist()
        elif isinstance(v, np.generic):
            out[k] = v.item()
        elif isinstance(v, (float, int, str, bool)):
            out[k] = v
        else:
            out[k] = to_jsonable(v)
    return out


def pack(value) -> bytes:
    return msgpack.packb(_binary(value), use_bin_type=True)


def encode_array(a: np.ndarray) -> dict:
    return _binary(np.asarray(a))


def _json_safe(value):
    """Replace non-finite floats by None (JSON has no NaN)."""
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, dict):
        return {k: _json_safe(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_json_safe(v) for v in value]
    return value


def _enc_hook(value):
    """What msgspec cannot encode itself: numpy arrays and scalars (as ``to_jsonable``)."""
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    raise TypeError(f"cannot encode {type(value).__name__} as JSON")


def dumps_json(value) -> bytes:
    """Compact JSON (msgspec: shortest round-trip floats, as Python's repr; NaN/inf -> null).

    The same text as ``msgspec.json.encode(to_jsonable(value))``: msgspec walks dicts, lists,
    tuples and dataclasses itself (a dataclass as an object of all its fields, in order) and
    asks ``_enc_hook`` only for numpy values, so a batch's lists of floats are encoded in C
    instead of being copied element by element first (~40x faster at 15,000 numbers)."""
    try:
        return _encoder.encode(value)
    except (TypeError, ValueError, OverflowError):
        return _plain_encoder.encode(to_jsonable(value))   # anything else: the general path


_encoder = msgspec.json.Encoder(enc_hook=_enc_hook)
_plain_encoder = msgspec.json.Encoder()


def check_points(n: int, limit: int, field: str) -> None:
    if n > limit:
        raise PayloadTooLarge(f"{field}: {n} points exceed the limit of {limit} per request "
                              "(ENVCORE_MAX_POINTS); split the batch", field=field, limit=limit)
