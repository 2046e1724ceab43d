"""/healthz (liveness) and /readyz (readiness)."""
from __future__ import annotations

from typing import Any

from fastapi import APIRouter

from .. import schemas as S
from ..catalogue import DOMAINS
from ..deps import Context

router = APIRouter(tags=["service"])
_DOMAINS = {d: True for d in DOMAINS}      # every domain ships with the service


@router.get("/healthz", response_model=S.Health)
async def healthz() -> dict[str, str]:
    """Liveness: the process answers."""
    return {"status": "ok"}


@router.get("/readyz", response_model=S.Ready)
async def readyz(ctx: Context) -> dict[str, Any]:
    """Readiness: the store is readable; which envcore domains this build has."""
    return {"status": "ready", "environments": len(ctx.store.names()), "domains": _DOMAINS}
