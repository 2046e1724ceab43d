"""The model catalogue, built from envcore's registries (``MODELS`` of each domain)."""
from __future__ import annotations

from envcore import rotation
from envcore.environment import domain

from .errors import NotFound, ServiceError

DOMAINS = ("atmosphere", "gravity", "magnetic", "ephemeris", "wind", "effects", "orbits",
           "geoid")


def domains_available() -> dict[str, bool]:
    return {d: domain(d) is not None for d in DOMAINS}


def require_domain(name: str):
    """The domain module, or a 503 saying this build does not have it yet."""
    mod = domain(name)
    if mod is None:
        raise ServiceError(503, "DataUnavailableError", f"envcore.{name} is not part of this "
                           "build of the service; see /v1/models for what is available",
                           field="model")
    return mod


def registry(name: str) -> dict:
    mod = require_domain(name)
    models = getattr(mod, "MODELS", None)
    if not isinstance(models, dict):
        raise ServiceError(503, "DataUnavailableError", f"envcore.{name} has no model "
                           "registry", field="model")
    return models


def _entry(info) -> dict:
    if hasattr(info, "to_dict"):
        return info.to_dict()
    return {"name": info.get("name", ""), "description": info.get("description", ""),
            "reference": info.get("reference", ""), "validity": {}, "parameters": [],
            "outputs": []}


def catalogue() -> dict:
    domains = {"rotation": {n: _entry(m) for n, m in rotation.MODELS.items()}}
    unavailable = {}
    for d in DOMAINS:
        mod = domain(d)
        if mod is None:
            unavailable[d] = f"envcore.{d} is not part of this build"
            continue
        models = getattr(mod, "MODELS", None)
        if isinstance(models, dict):
            domains[d] = {n: _entry(info) for n, info in models.items()}
    # registries that live one level down: turbulence beside the mean wind, effects' models
    import importlib
    for name, module, attr in (("turbulence", "envcore.wind", "TURBULENCE"),
                               ("srp", "envcore.effects.srp", "MODELS"),
                               ("shadow", "envcore.effects.shadow", "MODELS")):
        try:
            reg = getattr(importlib.import_module(module), attr, None)
        except ModuleNotFoundError:
            reg = None
        if isinstance(reg, dict):
            domains[name] = {n: _entry(info) for n, info in reg.items()}
    return {"domains": domains, "unavailable": unavailable}


def domain_catalogue(name: str) -> dict:
    cat = catalogue()
    if name not in cat["domains"]:
        valid = sorted(cat["domains"])
        raise NotFound(f"unknown or unavailable domain {name!r}; valid: {', '.join(valid)}",
                       field="domain", valid=valid)
    return cat["domains"][name]
