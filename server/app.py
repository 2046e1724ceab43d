"""The FastAPI application: ``create_app(settings)``."""
from __future__ import annotations

import logging

from fastapi import FastAPI

import envcore

from . import docs, errors
from .limits import BodyLimitMiddleware
from .settings import Settings
from .store import EnvironmentStore
from .streams import SceneHub

log = logging.getLogger("envcore.server")

DESCRIPTION = """One consistent aerospace environment for every vehicle of a simulation.

Every model has a GET for one point (query parameters) and a POST for batches (JSON, or
msgpack with `Content-Type: application/msgpack`; answers in msgpack with
`Accept: application/msgpack`). Field names carry their units. Errors are
`{type, detail, field, index, valid_range}`. WebSocket streams: `/v1/stream/{environment}`
(vehicle state in, environment sample out) and `/v1/scene/{environment}` (vehicle states to
subscribers); see the README.
"""


_FOLD = ("enum", "pattern", "minimum", "maximum", "minLength", "maxLength", "examples")


def _tidy(doc: dict, max_points: int) -> dict:
    """The document as the clients should read it: batch sizes (``maxItems`` marked with
    ``schemas.LIMIT_KEY``) are this service's ENVCORE_MAX_POINTS; an optional query parameter's
    documented constraints sit on its string/number schema, not beside ``anyOf [.., null]``."""
    from .schemas import LIMIT_KEY

    def walk(node):
        if isinstance(node, dict):
            if LIMIT_KEY in node and "maxItems" in node:
                node["maxItems"] = max_points
            for v in node.values():
                walk(v)
        elif isinstance(node, list):
            for v in node:
                walk(v)
    walk(doc)
    for ops in doc.get("paths", {}).values():
        for op in ops.values():
            for par in op.get("parameters", ()):
                sch = par.get("schema", {})
                alts = sch.get("anyOf")
                moved = {k: sch[k] for k in _FOLD if k in sch}
                if not moved or not alts or len(alts) != 2 or {"type": "null"} not in alts:
                    continue
                value = next(a for a in alts if a != {"type": "null"})
                for k in moved:
                    sch.pop(k)
                value.update(moved)
    return doc


def _request_schemas_in_openapi(app: FastAPI) -> None:
    """The batch endpoints read their bodies themselves (JSON or msgpack), so FastAPI does not
    see their pydantic models: add those schemas to the document's components."""
    from fastapi.openapi.utils import get_openapi

    from .common import REQUEST_MODELS

    def openapi():
        if app.openapi_schema:
            return app.openapi_schema
        doc = get_openapi(title=app.title, version=app.version, description=app.description,
                          routes=app.routes)
        schemas = doc.setdefault("components", {}).setdefault("schemas", {})
        for name, model in sorted(REQUEST_MODELS.items()):
            js = model.model_json_schema(ref_template="#/components/schemas/{model}")
            for dname, dschema in js.pop("$defs", {}).items():
                schemas.setdefault(dname, dschema)
            schemas.setdefault(name, js)
        app.openapi_schema = _tidy(doc, app.state.settings.max_points)
        return app.openapi_schema

    app.openapi = openapi


def create_app(settings: Settings | None = None) -> FastAPI:
    settings = settings or Settings.from_env()
    app = FastAPI(title="envcore environment service", version=envcore.__version__,
                  description=DESCRIPTION, docs_url=None, redoc_url=None)
    app.state.settings = settings
    app.state.store = EnvironmentStore(settings.data_dir, settings.max_environments)
    app.state.scene = SceneHub()
    app.state.ws_open = 0
    from .offload import Offloader, default_threads
    app.state.offload = Offloader(settings.compute_threads or default_threads())
    errors.install(app)
    from .routers import basics, catalogue, domains, effects, environments
    from . import streams
    from fastapi import Depends
    from .common import check_query
    for r in (basics.router, catalogue.router, domains.router, effects.router,
              environments.router):
        app.include_router(r, dependencies=[Depends(check_query)])
    app.include_router(streams.router)
    docs.install(app)
    _request_schemas_in_openapi(app)
    app.add_middleware(BodyLimitMiddleware, max_body_bytes=settings.max_body_bytes)
    if settings.cors_origins:
        from fastapi.middleware.cors import CORSMiddleware
        app.add_middleware(CORSMiddleware, allow_origins=list(settings.cors_origins),
                           allow_methods=["GET", "POST", "DELETE"],
                           allow_headers=["content-type", "accept", "x-api-key"])
    warning = exposure_warning(settings)
    if warning:
        log.warning("%s", warning)
    return app


def exposure_warning(settings: Settings) -> str | None:
    """The start-up warning of a service bound beyond loopback without an API key."""
    if settings.is_loopback or settings.api_key is not None:
        return None
    return (f"WARNING: envcore service bound to {settings.host} without ENVCORE_API_KEY: "
            "anyone who reaches it can create and delete environments and publish vehicles. "
            "Set ENVCORE_API_KEY (writes then need X-API-Key), or bind 127.0.0.1.")
