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
        app.openapi_schema = doc
        return doc

    app.openapi = openapi


def create_app(settings: Settings | None = None) -> FastAPI:
    settings = settings or Settings.from_env()
    app = FastAPI(title="envcore environment service", version=envcore.__version__,
                  description=DESCRIPTION, docs_url=None, redoc_url=None)
    app.state.settings = settings
    app.state.store = EnvironmentStore(settings.data_dir, settings.max_environments)
    app.state.scene = SceneHub()
    app.state.ws_open = 0
    errors.install(app)
    from .routers import basics, catalogue, domains, effects, environments
    from . import streams
    for r in (basics.router, catalogue.router, domains.router, effects.router,
              environments.router, streams.router):
        app.include_router(r)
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
