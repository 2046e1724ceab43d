"""/v1/models: every model with its parameters, units, validity and reference."""
from __future__ import annotations

from typing import Any

from fastapi import Path

from .. import catalogue as cat
from .. import schemas as S
from ..deps import Router
from ..errors import NotFound

router = Router(prefix="/v1/models", tags=["models"])


@router.get("", response_model=S.Catalogue)
async def models() -> dict[str, Any]:
    """The catalogue of every model of every domain this build has (from envcore's registries),
    and the domains it lacks."""
    return cat.catalogue()


@router.get("/{domain}", response_model=dict[str, Any], responses=S.ERRORS)
async def models_of(domain: str = Path(examples=["atmosphere"])) -> dict[str, Any]:
    return cat.domain_catalogue(domain)


@router.get("/{domain}/{name}", response_model=dict[str, Any], responses=S.ERRORS)
async def model_info(domain: str = Path(examples=["atmosphere"]),
                     name: str = Path(examples=["us76"])) -> dict[str, Any]:
    models = cat.domain_catalogue(domain)
    if name not in models:
        raise NotFound(f"unknown {domain} model {name!r}; valid: {', '.join(models)}",
                       field="model", valid=list(models))
    return models[name]
