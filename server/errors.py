"""One error body for every failure: ``{type, detail, field, index, valid_range}``.

envcore's errors carry these parts (``EnvcoreError.to_dict()``); pydantic/FastAPI validation
errors, unknown routes, oversized bodies and unexpected exceptions are reshaped into the same
body. No stack trace ever reaches a client: unexpected exceptions are logged server-side and
answered with a 500 naming only an error id.
"""
from __future__ import annotations

import json
import logging
import uuid
from collections.abc import Mapping, Sequence
from typing import Any

from fastapi import FastAPI, Request
from fastapi.exceptions import RequestValidationError
from fastapi.responses import JSONResponse, Response
from starlette.exceptions import HTTPException as StarletteHTTPException
from starlette.routing import BaseRoute

from envcore.errors import DataUnavailableError, EnvcoreError, UnknownModelError

log = logging.getLogger("envcore.server")


class ServiceError(Exception):
    """An error of the service itself (not of envcore): status code plus the error body."""

    def __init__(self, status: int, type_: str, detail: str, *, field: str | None = None,
                 index: int | list[int] | None = None, valid_range: list[Any] | None = None,
                 headers: Mapping[str, str] | None = None) -> None:
        super().__init__(detail)
        self.status = status
        self.body: dict[str, Any] = {"type": type_, "detail": detail, "field": field,
                                     "index": index, "valid_range": valid_range}
        self.headers = headers


class NotFound(ServiceError):
    def __init__(self, detail: str, *, field: str | None = None,
                 valid: list[Any] | None = None) -> None:
        super().__init__(404, "NotFound", detail, field=field, valid_range=valid)


class PayloadTooLarge(ServiceError):
    def __init__(self, detail: str, *, field: str | None = None,
                 limit: int | None = None) -> None:
        super().__init__(413, "PayloadTooLarge", detail, field=field,
                         valid_range=[0, limit] if limit is not None else None)


def body(type_: str, detail: str, field: str | None = None,
         index: int | list[int] | None = None, valid_range: list[Any] | None = None
         ) -> dict[str, Any]:
    return {"type": type_, "detail": detail, "field": field, "index": index,
            "valid_range": valid_range}


def body_413(limit: int) -> bytes:
    """The 413 error body of a request body above ``limit`` bytes (the body limit's and the
    server's own 413 alike)."""
    return json.dumps(body("PayloadTooLarge", f"request body exceeds {limit} bytes "
                           "(ENVCORE_MAX_BODY_BYTES); split the batch or use the binary "
                           "(msgpack) form", field="body", valid_range=[0, limit])).encode()


def status_of(exc: EnvcoreError) -> int:
    if isinstance(exc, UnknownModelError):
        return 404
    if isinstance(exc, DataUnavailableError):
        return 422
    return 422  # InputError, OutOfDomainError


def envcore_body(exc: EnvcoreError) -> dict[str, Any]:
    d = exc.to_dict()
    return {k: _plain(d.get(k)) for k in ("type", "detail", "field", "index", "valid_range")}


def _plain(v: Any) -> Any:
    """Make a value JSON-safe (valid_range may hold None, numbers, strings; inf -> None)."""
    import math
    if isinstance(v, (list, tuple)):
        return [_plain(x) for x in v]
    if isinstance(v, float) and not math.isfinite(v):
        return None
    if hasattr(v, "item"):
        return _plain(v.item())
    return v


def from_validation(errors: Sequence[Mapping[str, Any]]) -> dict[str, Any]:
    """Reshape a pydantic error list into the error body (first error; the count in detail)."""
    if not errors:
        return body("InputError", "invalid request")
    e = errors[0]
    loc = [p for p in e.get("loc", ()) if p not in ("body", "query", "path", "header")]
    names = [str(p) for p in loc if not isinstance(p, int)]
    # pydantic puts union member names ("float", "list[float]") into loc; drop those.
    names = [n for n in names if not _is_type_name(n)]
    idx = [p for p in loc if isinstance(p, int)]
    field = ".".join(names) if names else None
    msg = e.get("msg", "invalid value")
    where = f" at index {idx[0] if len(idx) == 1 else idx}" if idx else ""
    more = f" ({len(errors) - 1} more problem(s))" if len(errors) > 1 else ""
    detail = f"{field or 'request'}: {msg}{where}{more}"
    index = None if not idx else (idx[0] if len(idx) == 1 else idx)
    valid: list[int | None] | None = None
    ctx = e.get("ctx") or {}
    if e.get("type") in ("too_short", "too_long") and 3 in (ctx.get("min_length"),
                                                            ctx.get("max_length")):
        # a 3-vector (or a matrix row) of another length (server/schemas.py vectors)
        got = ctx.get("actual_length")
        detail = (f"{field or 'request'} must have 3 components (x, y, z); got {got}{where}"
                  f"{more}")
        valid = [3, 3]
    elif e.get("type") == "too_short" and ctx.get("min_length") == 1:
        detail = f"{field or 'request'}: give at least one point{where}{more}"
        valid = [1, None]
    return body("InputError", detail, field, index, valid)


# union members pydantic puts into ``loc``: type names, and the tags of server/schemas.py's
# one-value-or-a-batch unions
_TAGS = frozenset(("one", "many"))


def _is_type_name(n: str) -> bool:
    return (n in ("float", "int", "str", "bool", "none", "list", "dict") or n in _TAGS
            or n.startswith(("list[", "dict[", "function-", "tuple[", "constrained-"))
            or "[" in n)


def internal_error(exc: Exception, where: str = "a stream message") -> ServiceError:
    """An unexpected exception while answering (one stream message): logged with an id,
    answered as an InternalError naming only the id (as the HTTP handler below does)."""
    err_id = uuid.uuid4().hex[:12]
    log.error("unexpected error %s on %s", err_id, where, exc_info=exc)
    return ServiceError(500, "InternalError", f"internal error {err_id}; the details are in "
                        "the server log")


def error_body(exc: Exception) -> dict[str, Any]:
    """The error body of any exception (a stream's error message carries it)."""
    if isinstance(exc, EnvcoreError):
        return envcore_body(exc)
    if isinstance(exc, ServiceError):
        return exc.body
    return {"type": "InternalError", "detail": "internal error; see the server log",
            "field": None, "index": None, "valid_range": None}


def _allowed_methods(request: Request) -> list[str]:
    """Every method of every route on this path (FastAPI makes one route per method, and
    Starlette's own Allow header names only the first route's)."""
    methods: set[str] = set()

    def walk(routes: Sequence[BaseRoute]) -> None:
        for route in routes:
            inner = getattr(route, "original_router", None)    # an included router
            if inner is not None:
                walk(inner.routes)
                continue
            regex = getattr(route, "path_regex", None)
            route_methods = getattr(route, "methods", None)
            if regex is not None and route_methods and regex.match(request.url.path):
                methods.update(route_methods)
    walk(request.app.routes)
    return sorted(methods)


def install(app: FastAPI) -> None:
    @app.exception_handler(EnvcoreError)
    async def _envcore(request: Request, exc: EnvcoreError) -> JSONResponse:
        return JSONResponse(envcore_body(exc), status_code=status_of(exc))

    @app.exception_handler(ServiceError)
    async def _service(request: Request, exc: ServiceError) -> JSONResponse:
        return JSONResponse(exc.body, status_code=exc.status, headers=exc.headers)

    @app.exception_handler(RequestValidationError)
    async def _validation(request: Request, exc: RequestValidationError) -> JSONResponse:
        return JSONResponse(from_validation(list(exc.errors())), status_code=422)

    @app.exception_handler(StarletteHTTPException)
    async def _http(request: Request, exc: StarletteHTTPException) -> Response:
        if exc.status_code == 404:
            b = body("NotFound", f"no such path {request.url.path}; the API is under /v1 "
                     "(see /docs or /openapi.json)", field="path")
        elif exc.status_code == 413:
            return Response(body_413(request.app.state.settings.max_body_bytes),
                            status_code=413, media_type="application/json")
        elif exc.status_code == 405:
            allowed = _allowed_methods(request)
            b = body("MethodNotAllowed", f"{request.method} is not allowed on "
                     f"{request.url.path}; allowed: {', '.join(allowed)}", field="method",
                     valid_range=allowed)
            return JSONResponse(b, status_code=405, headers={"Allow": ", ".join(allowed)})
        else:
            b = body("HTTPError", str(exc.detail))
        return JSONResponse(b, status_code=exc.status_code, headers=getattr(exc, "headers", None))

    try:
        from erfa import ErfaError
    except ImportError:  # pragma: no cover - pyerfa is a dependency of envcore
        ErfaError = None
    if ErfaError is not None:
        @app.exception_handler(ErfaError)
        async def _erfa(request: Request, exc: Exception) -> JSONResponse:
            # ERFA refuses dates outside its calendar: input out of range, never a 500
            return JSONResponse(body("OutOfDomainError", f"the epoch is outside the range the "
                                     f"time-scale library accepts ({exc})", field="epoch"),
                                status_code=422)

    @app.exception_handler(Exception)
    async def _unexpected(request: Request, exc: Exception) -> JSONResponse:
        err = internal_error(exc, f"{request.method} {request.url.path}")
        return JSONResponse(err.body, status_code=err.status)
