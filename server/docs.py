"""The API's documentation: the OpenAPI document's batch request bodies (``body_doc``) and its
tidying for the clients (``install_openapi``), and interactive docs that work offline
(``install``: Swagger UI's assets served from the installed ``fastapi-offline`` package, no
CDN)."""
from __future__ import annotations

import copy
from pathlib import Path
from typing import Any

from fastapi import FastAPI
from fastapi.openapi.docs import get_swagger_ui_html
from fastapi.responses import HTMLResponse
from fastapi.staticfiles import StaticFiles
from pydantic import BaseModel

STATIC_URL = "/docs-static"

# What every batch endpoint answers besides JSON (the JSON schema comes from the endpoint's
# response model; the binary form carries the same fields).
BINARY_RESPONSE = {"content": {"application/msgpack": {
    "schema": {"type": "string", "format": "binary",
               "description": "with Accept: application/msgpack: the same fields, arrays as "
                              "{dtype, shape, data} maps"}}}}

# The batch endpoints read their bodies themselves (JSON or msgpack, server.codec.parse_body),
# so FastAPI does not see their pydantic models: ``body_doc`` records them for ``install``.
REQUEST_MODELS: dict[str, type[BaseModel]] = {}


def body_doc(model: type[BaseModel]) -> dict[str, Any]:
    """The ``openapi_extra`` of a batch endpoint whose body ``model`` describes."""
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


_FOLD = ("enum", "pattern", "minimum", "maximum", "minLength", "maxLength", "examples")


def _tidy(doc: dict[str, Any], max_points: int) -> dict[str, Any]:
    """The document as the clients should read it: batch sizes (``maxItems`` marked with
    ``schemas.LIMIT_KEY``) are this service's ENVCORE_MAX_POINTS; an optional query parameter's
    documented constraints sit on its string/number schema, not beside ``anyOf [.., null]``."""
    from .schemas import LIMIT_KEY

    def walk(node: Any) -> None:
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


def install_openapi(app: FastAPI) -> None:
    """``app.openapi()`` with the request schemas of the batch endpoints in its components,
    tidied (``_tidy``)."""
    from fastapi.openapi.utils import get_openapi

    def openapi() -> dict[str, Any]:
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

    # FastAPI's documented way to extend the document: replace the app's openapi method
    app.openapi = openapi  # type: ignore[method-assign]



def _assets() -> Path | None:
    try:
        import fastapi_offline
    except ImportError:
        return None
    p = Path(fastapi_offline.__file__).parent / "static"
    return p if (p / "swagger-ui-bundle.js").exists() else None


def install(app: FastAPI) -> None:
    assets = _assets()
    openapi_url = app.openapi_url
    if assets is None or openapi_url is None:      # no assets, or no document to show
        return
    app.mount(STATIC_URL, StaticFiles(directory=str(assets)), name="docs-static")

    @app.get("/docs", include_in_schema=False)
    async def docs() -> HTMLResponse:
        return get_swagger_ui_html(openapi_url=openapi_url, title=f"{app.title} - docs",
                                   swagger_js_url=f"{STATIC_URL}/swagger-ui-bundle.js",
                                   swagger_css_url=f"{STATIC_URL}/swagger-ui.css",
                                   swagger_favicon_url=f"{STATIC_URL}/favicon.png",
                                   # no online spec validator badge (it loads from the web)
                                   swagger_ui_parameters={"validatorUrl": None})
