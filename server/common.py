"""Helpers shared by the routers: environments, epochs, query vectors, bodies, answers."""
from __future__ import annotations

import copy
import hmac
from typing import Any

import erfa
import numpy as np
from fastapi import Query, Request
from fastapi.responses import Response

from envcore.errors import InputError
from envcore.timescales import SCALES, Epoch

from . import codec
from .errors import ServiceError

# What every batch endpoint accepts as its request body (the JSON schema comes from the
# endpoint's pydantic model; the binary form carries the same fields).
BINARY_RESPONSE = {"content": {"application/msgpack": {
    "schema": {"type": "string", "format": "binary",
               "description": "with Accept: application/msgpack: the same fields, arrays as "
                              "{dtype, shape, data} maps"}}}}


REQUEST_MODELS: dict = {}


def body_doc(model) -> dict:
    REQUEST_MODELS[model.__name__] = model
    ref = {"$ref": f"#/components/schemas/{model.__name__}"}
    # Required only when the model has a required field: an empty body means "all defaults".
    required = any(f.is_required() for f in model.model_fields.values())
    return {"requestBody": {"required": required, "content": {
        "application/json": {"schema": ref},
        "application/msgpack": {"schema": {"type": "string", "format": "binary",
                                           "description": "the same fields in msgpack; arrays "
                                           "may be {dtype, shape, data} maps (see README)"}},
    }}, "responses": {"200": copy.deepcopy(BINARY_RESPONSE)}}


# Documented (not enforced: the service's own message names the field) format of vector query
# parameters, so that generated requests (schemathesis) reach the models.
_NUM = r"[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?"
VECTOR_PATTERN = rf"^\s*{_NUM}\s*,\s*{_NUM}\s*,\s*{_NUM}\s*$"
VECTOR_DOC = {"pattern": VECTOR_PATTERN, "examples": ["7000000,0,0"]}
MATRIX_PATTERN = rf"^\s*{_NUM}(\s*,\s*{_NUM}){{8}}\s*$"
MATRIX_DOC = {"pattern": MATRIX_PATTERN, "examples": ["100,0,0,0,200,0,0,0,300"]}



def q(default=None, *, description: str | None = None, alias: str | None = None, **schema):
    """A query parameter whose schema documents ``schema`` (enum, minimum, maximum, pattern,
    examples: see server/schemas.py on what is enforced where)."""
    return Query(default, description=description, alias=alias,
                 json_schema_extra=schema or None)


def scale_q():
    return q("utc", description="time scale of numeric epochs", enum=list(SCALES))


def env_q(description: str | None = None):
    from .schemas import ENV_NAME_PATTERN
    return q(None, alias="environment", description=description, pattern=ENV_NAME_PATTERN,
             examples=["default"])


def epoch_q(description: str | None = None):
    from .schemas import EPOCH_DOC, EPOCH_EXAMPLE
    return q(None, description=description or EPOCH_DOC, examples=[EPOCH_EXAMPLE])


def lat_q(default=...):
    return q(default, description="geodetic latitude, deg", minimum=-90.0, maximum=90.0)


def check_names(values, where: str = "") -> None:
    """The environment name and the time scale of a request, checked even where the request
    does not use them (an explicit ellipsoid needs no environment, seconds ``t`` no scale): a
    malformed one is an error, never silently ignored."""
    from envcore.environment import NAME_RE
    name = values.get("environment")
    if name is not None and (not isinstance(name, str) or not NAME_RE.match(name)):
        raise InputError(f"environment must be 1-64 characters of letters, digits, '.', '_' "
                         f"or '-', starting with a letter or digit{where}; got {name!r:.80}",
                         field="environment")
    scale = values.get("scale")
    if scale is not None and (not isinstance(scale, str) or scale.lower() not in SCALES):
        raise InputError(f"scale must be one of {', '.join(SCALES)}{where}; got {scale!r:.80}",
                         field="scale", valid_range=list(SCALES))


async def check_query(request: Request) -> None:
    """Every HTTP route's query (a router dependency): no empty parameter (``?source=`` is
    no value; leave it out for the default), and check_names. Async: FastAPI runs a plain
    function dependency in a worker thread, ~50 us per request."""
    for key, value in request.query_params.multi_items():
        if not value.strip():
            raise InputError(f"query parameter {key} is empty: give a value, or leave it out "
                             "for its default", field=key)
    check_names(request.query_params)


def settings(request: Request):
    return request.app.state.settings


def store(request: Request):
    return request.app.state.store


def environment(request: Request, name: str | None):
    return request.app.state.store.get(name)


def require_key(request: Request) -> None:
    """Writes need ``X-API-Key`` when ENVCORE_API_KEY is set (constant-time comparison)."""
    key = request.app.state.settings.api_key
    if key is None:
        return
    given = request.headers.get("x-api-key", "")
    if not hmac.compare_digest(given.encode(), key.encode()):
        raise ServiceError(401, "Unauthorized", "this write needs the service's API key in the "
                           "X-API-Key header", field="X-API-Key",
                           headers={"WWW-Authenticate": "ApiKey"})


def parse_epoch(value, scale: str = "utc", env=None, field: str = "epoch") -> Epoch:
    """An Epoch from an ISO string, a Julian date (number, in ``scale``), arrays of these, or
    None (the environment's epoch)."""
    if not isinstance(scale, str) or scale.lower() not in SCALES:
        raise InputError(f"scale must be one of {', '.join(SCALES)}; got {scale!r}",
                         field="scale", valid_range=list(SCALES))
    if value is None:
        return env.epoch if env is not None else Epoch.now()
    try:
        if isinstance(value, (int, float)) and not isinstance(value, bool):
            return Epoch.from_jd(float(value), scale=scale)
        if isinstance(value, np.ndarray) and value.dtype.kind in "fiu":
            return Epoch.from_jd(value.astype(float), scale=scale)
        if isinstance(value, list) and value and all(
                isinstance(v, (int, float)) and not isinstance(v, bool) for v in value):
            return Epoch.from_jd(np.asarray(value, float), scale=scale)
        if isinstance(value, str):
            text = value.strip()
            try:
                return Epoch.from_jd(float(text), scale=scale)
            except ValueError:
                return Epoch(text)
        if isinstance(value, list):
            if not all(isinstance(v, str) for v in value):
                raise InputError(f"{field} must be ISO-8601 strings or Julian dates (not mixed)",
                                 field=field)
            return Epoch(np.array(value, dtype=str))
        return Epoch(value)
    except InputError as exc:
        raise InputError(exc.message, field=field, index=exc.index,
                         valid_range=exc.valid_range) from None
    except erfa.ErfaError as exc:      # a Julian date outside ERFA's calendar
        raise InputError(f"{field} is outside the range of dates the time scales accept "
                         f"({exc})", field=field) from None


def query_vector(text: str | None, field: str, required: bool = True):
    """'x,y,z' -> array (3,); None stays None unless required."""
    if text is None:
        if required:
            raise InputError(f"{field} is required (three comma-separated numbers x,y,z)",
                             field=field)
        return None
    parts = [p for p in text.replace(";", ",").split(",") if p.strip()]
    try:
        vals = [float(p) for p in parts]
    except ValueError:
        raise InputError(f"{field} must be three comma-separated numbers x,y,z; got {text!r}",
                         field=field) from None
    if len(vals) != 3:
        raise InputError(f"{field} must have 3 components (x,y,z); got {len(vals)}",
                         field=field, valid_range=[3, 3])
    from envcore._validate import as_float_array
    return check_bounds(field, as_float_array(field, np.array(vals)))


def query_list(text: str | None) -> list | None:
    if text is None:
        return None
    return [p.strip() for p in text.split(",") if p.strip()]


async def read_body(request: Request, model, array_fields: tuple = ()) -> dict:
    """The request body as a dict: JSON validated by ``model`` (pydantic), or msgpack (arrays
    as numpy), with the same fields. The point limit is checked on the array fields."""
    return parse_body(request, await request.body(), model, array_fields)


async def batch(request: Request, model, array_fields: tuple, compute,
                status_code: int = 200) -> Response:
    """A POST endpoint's whole answer: read the body (on the loop), then decode and validate it
    (``parse_body``), ``compute(body_dict)`` and encode the answer (``answer``) - in a compute
    thread when the body is large (server/offload.py), right here when it is small."""
    raw = await request.body()
    from .offload import OFFLOAD_BYTES, of

    def work() -> Response:
        return answer(request, compute(parse_body(request, raw, model, array_fields)),
                      status_code)
    return await of(request.app).run(work, heavy=len(raw) >= OFFLOAD_BYTES)


def parse_body(request: Request, raw: bytes, model, array_fields: tuple = ()) -> dict:
    """``read_body`` on the bytes already read (synchronous: runs in a compute thread for a
    large body)."""
    ct = request.headers.get("content-type")
    if codec.is_msgpack(ct):
        data = codec.unpack(raw, request.app.state.settings.max_body_bytes)
        if not isinstance(data, dict):
            raise InputError("the msgpack body must be a map of the request's fields",
                             field="body")
        arrays = {k: v for k, v in data.items() if isinstance(v, np.ndarray)}
        unknown = [k for k in arrays if k not in model.model_fields]
        if unknown:
            raise InputError(f"unknown field {unknown[0]!r}; valid: "
                             f"{', '.join(model.model_fields)}", field=unknown[0])
        bad = [k for k in arrays if k not in array_fields]
        if bad:
            raise InputError(f"{bad[0]} cannot be a binary array", field=bad[0])
        from pydantic import ValidationError
        try:
            obj = _binary_model(model, array_fields).model_validate(data)
        except ValidationError as exc:
            from .errors import from_validation
            b = from_validation(list(exc.errors()))
            raise InputError(b["detail"], field=b["field"], index=b["index"]) from None
        out = obj.model_dump(exclude_unset=True)
        out.update(arrays)
    else:
        if ct and "json" not in ct.lower():
            raise ServiceError(415, "UnsupportedMediaType", f"content type {ct!r} is not "
                               "accepted; send application/json or application/msgpack",
                               field="content-type",
                               valid_range=["application/json", "application/msgpack"])
        from pydantic import ValidationError
        try:
            obj = model.model_validate_json(raw or b"{}")
        except ValidationError as exc:
            from .errors import from_validation
            errs = list(exc.errors())
            if errs and errs[0].get("type") == "json_invalid":
                raise InputError(f"body is not valid JSON: {errs[0].get('msg')}",
                                 field="body") from None
            b = from_validation(errs)
            raise InputError(b["detail"], field=b["field"], index=b["index"]) from None
        out = obj.model_dump(exclude_unset=True)
    check_names(out)
    if isinstance(out.get("options"), dict):
        check_table_sizes(out["options"], request.app.state.settings.max_table_rows, "options")
    limit = request.app.state.settings.max_points
    for k in array_fields:
        v = out.get(k)
        if v is None:
            continue
        n = _points(v, k)
        codec.check_points(n, limit, k)
    return out


def check_table_sizes(value, limit: int, field: str = "body") -> None:
    """413 when any list inside ``value`` (a configuration, model options) has more than
    ``limit`` entries (ENVCORE_MAX_TABLE_ROWS)."""
    stack = [(value, field)]
    while stack:
        v, where = stack.pop()
        if isinstance(v, dict):
            stack.extend((x, f"{where}.{k}" if where != "body" else str(k))
                         for k, x in v.items())
        elif isinstance(v, (list, tuple)):
            if len(v) > limit:
                from .errors import PayloadTooLarge
                raise PayloadTooLarge(f"{where} has {len(v)} entries; at most {limit} "
                                      "(ENVCORE_MAX_TABLE_ROWS)", field=where, limit=limit)
            stack.extend((x, where) for x in v if isinstance(x, (list, tuple, dict)))


def _points(v, name) -> int:
    if isinstance(v, np.ndarray):
        return int(v.size // 3) if name.startswith(("r_", "v_")) and v.ndim >= 1 else int(v.size)
    if isinstance(v, list):
        return len(v)
    return 1


_BINARY_MODELS: dict = {}


def _binary_model(model, array_fields):
    """``model`` with its array fields typed Any (they arrive as numpy arrays)."""
    key = (model, array_fields)
    if key not in _BINARY_MODELS:
        from pydantic import create_model
        fields = {k: (Any, model.model_fields[k].default if not
                      model.model_fields[k].is_required() else ...)
                  for k in array_fields if k in model.model_fields}
        _BINARY_MODELS[key] = create_model(model.__name__ + "Binary", __base__=model, **fields)
    return _BINARY_MODELS[key]


def answer(request: Request, value: Any, status_code: int = 200) -> Response:
    """JSON, or msgpack when the client asked for it with Accept."""
    if codec.wants_msgpack(request.headers.get("accept")):
        return Response(codec.pack(value), status_code=status_code,
                         media_type=codec.MSGPACK)
    return Response(codec.dumps_json(value), status_code=status_code,
                    media_type=codec.JSON)


# Sanity bounds of the service on vectors (beyond them the models overflow into NaN):
# positions within 1e13 m of the Earth (67 AU), speeds below the speed of light; time offsets
# from an environment's epoch within 1e11 s (3169 years: ERFA's calendar ends not far beyond).
POSITION_LIMIT_M = 1e13
SPEED_LIMIT_M_S = 299792458.0
TIME_OFFSET_LIMIT_S = 1e11


def check_bounds(name: str, arr):
    """InputError when a position, velocity or time offset is beyond the service's bounds."""
    lim = (POSITION_LIMIT_M if name.startswith("r_") else
           SPEED_LIMIT_M_S if name.startswith("v_") else
           TIME_OFFSET_LIMIT_S if name == "t" else None)
    if lim is None or np.size(arr) == 0:
        return arr
    a = np.abs(np.asarray(arr, dtype=float))
    if a.max() > lim:
        from envcore._validate import first_index
        idx = first_index(a > lim)
        raise InputError(f"{name} components must be within [-{lim:g}, {lim:g}]; got "
                         f"{float(np.asarray(arr)[idx] if idx is not None else arr):g}"
                         + (f" at index {idx}" if idx is not None else ""), field=name,
                         index=list(idx) if isinstance(idx, tuple) else idx,
                         valid_range=[-lim, lim])
    return arr


def as_array(name: str, value):
    from envcore._validate import as_float_array
    if isinstance(value, list) and value and isinstance(value[0], list):
        lens = {len(x) if isinstance(x, list) else -1 for x in value}
        if len(lens) != 1:
            bad = next(i for i, x in enumerate(value)
                       if not isinstance(x, list) or len(x) != len(value[0]))
            raise InputError(f"{name} rows must all have the same length; row {bad} differs",
                             field=name, index=bad)
    return check_bounds(name, as_float_array(name, value))


def match_length(**named) -> int | None:
    """Check that 1-d batch arrays have equal lengths (scalars broadcast)."""
    n = None
    first = None
    for k, v in named.items():
        if v is None:
            continue
        a = np.asarray(v) if not isinstance(v, Epoch) else v
        if a.shape == ():
            continue
        m = a.shape[0]
        if n is None:
            n, first = m, k
        elif m != n:
            raise InputError(f"shape mismatch: {k} has {m} points but {first} has {n}; give "
                             "arrays of equal length or scalars", field=k,
                             valid_range=[n, n])
    return n
