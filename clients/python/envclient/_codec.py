"""Wire formats shared with the service: JSON, and msgpack with binary arrays
``{dtype, shape, data}`` (see the service's README)."""
from __future__ import annotations

import json
import math
from typing import Any

import msgpack
import numpy as np

MSGPACK = "application/msgpack"


def _enc(value):
    if isinstance(value, np.ndarray):
        if value.dtype.kind in "fiu":
            a = np.ascontiguousarray(value, dtype=value.dtype.newbyteorder("<"))
            return {"dtype": a.dtype.str, "shape": list(a.shape), "data": a.tobytes()}
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, dict):
        return {k: _enc(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_enc(v) for v in value]
    return value


def _hook(obj):
    if set(obj) == {"dtype", "shape", "data"}:
        return np.frombuffer(obj["data"], dtype=np.dtype(obj["dtype"])).reshape(obj["shape"])
    return obj


def pack(value) -> bytes:
    return msgpack.packb(_enc(value), use_bin_type=True)


def unpack(raw: bytes | bytearray) -> Any:
    return msgpack.unpackb(raw, object_hook=_hook, raw=False)


def plain(value):
    """numpy -> JSON-able lists/floats."""
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, dict):
        return {k: plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [plain(v) for v in value]
    return value


def dumps(value) -> bytes:
    return json.dumps(plain(value), separators=(",", ":"), allow_nan=True).encode()


def arrays(value):
    """Numeric lists in a decoded JSON answer -> numpy arrays (recursively)."""
    if isinstance(value, dict):
        return {k: arrays(v) for k, v in value.items()}
    if isinstance(value, list) and value and _numeric(value):
        return np.asarray(value, dtype=float)
    if isinstance(value, list):
        return [arrays(v) for v in value]
    return value


def _numeric(v) -> bool:
    first = v
    while isinstance(first, list) and first:
        first = first[0]
    return isinstance(first, (int, float)) and not isinstance(first, bool)


def is_batch(*values) -> bool:
    """True when any input is an array (more than one point)."""
    for v in values:
        if v is None or isinstance(v, str):
            continue
        a = np.asarray(v)
        if a.dtype.kind in "US":
            if a.ndim > 0:
                return True
            continue
        if a.ndim > 0 and not (a.ndim == 1 and a.size == 3 and v is values[0] and False):
            return True
    return False


def vec(v) -> str:
    a = np.asarray(v, dtype=float).ravel()
    if a.size != 3:
        raise ValueError("a vector has three components")
    return ",".join(repr(float(x)) for x in a)


def finite(x) -> bool:
    return isinstance(x, float) and math.isfinite(x)
