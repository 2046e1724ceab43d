"""Named environments: create, list, read, delete, and sample them."""
from __future__ import annotations

from typing import Optional

import numpy as np
from fastapi import APIRouter, Depends, Path, Query, Request

from envcore import geodesy
from envcore.errors import InputError

from .. import schemas as S
from ..common import (VECTOR_DOC, answer, as_array, batch, body_doc, check_table_sizes,
                      epoch_q, lat_q, match_length, parse_epoch, q, query_list, query_vector,
                      require_key, scale_q)
from ..offload import of
from ..errors import ServiceError

router = APIRouter(tags=["environments"])
NAME = Path(description="environment name (letters, digits, '-', '_', '.')", examples=["default"],
            json_schema_extra={"pattern": S.ENV_NAME_PATTERN})


@router.get("/v1/environments", response_model=S.EnvironmentList)
async def list_environments(request: Request):
    """Every stored environment (``default`` always first)."""
    st = request.app.state.store
    out = []
    for n in st.names():
        try:
            out.append({"name": n, "description": st.config(n).get("description", "")})
        except ServiceError:
            continue  # deleted meanwhile by another worker
    return {"environments": out}


@router.post("/v1/environments", response_model=S.EnvironmentConfig, status_code=201,
             responses={**S.ERRORS, 200: {"model": S.EnvironmentConfig,
                                          "description": "replaced an existing environment"},
                        409: {"model": S.ErrorBody}},
             dependencies=[Depends(require_key)], openapi_extra=body_doc(S.EnvironmentConfig))
async def create_environment(request: Request):
    """Create (201) or replace (200) a named environment from a configuration; answers the
    complete configuration with every default filled in."""
    raw = await request.body()
    from .. import codec
    settings = request.app.state.settings
    if len(raw) > settings.max_environment_bytes:
        from ..errors import PayloadTooLarge
        raise PayloadTooLarge(f"an environment configuration of {len(raw)} bytes exceeds "
                              f"{settings.max_environment_bytes} (ENVCORE_MAX_ENVIRONMENT_BYTES)",
                              field="body", limit=settings.max_environment_bytes)

    def work():     # in a compute thread: decoding, validation, a probe, an fsynced write
        if codec.is_msgpack(request.headers.get("content-type")):
            doc = codec.unpack(raw)
        else:
            doc = codec.loads_json(raw)
        if not isinstance(doc, dict):
            raise InputError("the body must be a JSON object (an environment configuration)",
                             field="body")
        if "name" not in doc:
            raise InputError("name is required", field="name")
        check_table_sizes(doc, settings.max_table_rows)
        full, created = request.app.state.store.put(doc)
        return answer(request, full, status_code=201 if created else 200)
    return await of(request.app).run(work)


@router.get("/v1/environments/{name}", response_model=S.EnvironmentConfig,
            responses=S.ERRORS)
async def get_environment(request: Request, name: str = NAME):
    """The complete configuration of one environment."""
    return answer(request, request.app.state.store.config(name))


@router.delete("/v1/environments/{name}", response_model=S.Deleted,
               responses={**S.ERRORS, 409: {"model": S.ErrorBody}},
               dependencies=[Depends(require_key)])
async def delete_environment(request: Request, name: str = NAME):
    await of(request.app).run(lambda: request.app.state.store.delete(name))  # fsynced write
    return {"deleted": name}


def _sample(request, name, t, epoch, scale, r, v, lat, lon, alt, include, vehicle=None):
    env = request.app.state.store.get(name)
    if r is None:
        if lat is None or lon is None:
            raise InputError("give r_ecef_m, or lat_deg and lon_deg (and alt_m)",
                             field="r_ecef_m")
        lat, lon = as_array("lat_deg", lat), as_array("lon_deg", lon)
        alt = as_array("alt_m", 0.0 if alt is None else alt)
        match_length(lat_deg=lat, lon_deg=lon, alt_m=alt)
        r = geodesy.geodetic_to_ecef(lat, lon, alt, env.ellipsoid)
    else:
        r = as_array("r_ecef_m", r)
    if np.size(r) == 0:
        raise InputError("give at least one point (r_ecef_m or lat_deg/lon_deg)",
                         field="r_ecef_m")
    if v is not None:
        v = as_array("v_ecef_m_s", v)
    if t is not None and epoch is not None:
        raise InputError("give t (seconds since the environment's epoch) or epoch, not both",
                         field="t")
    when = env.epoch_at(as_array("t", t)) if t is not None else parse_epoch(epoch, scale, env)
    if 0 in when.shape:
        raise InputError("give at least one time (t or epoch)", field="t" if t is not None
                         else "epoch")
    if np.ndim(r) == 2:
        match_length(r_ecef_m=r, v_ecef_m_s=v, t=when)
    if vehicle is not None and (not isinstance(vehicle, str) or not 0 < len(vehicle) <= 128):
        raise InputError("vehicle must be a string of 1-128 characters", field="vehicle")
    sample = env.at(when, r, v, include=include, vehicle=vehicle)
    out = sample.to_dict()
    if request is not None and _bin(request):
        out = {**{k: getattr(sample, k) for k in out if k != "epoch"}, "epoch": out["epoch"]}
        for k in ("atmosphere", "magnetic"):
            val = getattr(sample, k)
            if val is not None:
                import dataclasses
                out[k] = {f.name: getattr(val, f.name) for f in dataclasses.fields(val)}
    return {"environment": env.name, **out}


def _bin(request):
    from ..codec import wants_msgpack
    return wants_msgpack(request.headers.get("accept"))


@router.get("/v1/environments/{name}/sample", response_model=S.SampleResponse,
            responses=S.ERRORS)
async def sample_get(request: Request, name: str = NAME,
                     t: Optional[float] = q(None, description="seconds since the "
                                            "environment's epoch",
                                            minimum=-S.TIME_OFFSET_LIMIT_S,
                                            maximum=S.TIME_OFFSET_LIMIT_S),
                     epoch: Optional[str] = epoch_q("absolute epoch instead of t"),
                     scale: str = scale_q(),
                     r_ecef_m: Optional[str] = q(None, description="x,y,z (m)", **VECTOR_DOC),
                     v_ecef_m_s: Optional[str] = q(None, description="vx,vy,vz (m/s)",
                                                   **VECTOR_DOC),
                     lat_deg: Optional[float] = lat_q(None), lon_deg: Optional[float] = None,
                     alt_m: Optional[float] = None,
                     include: Optional[str] = Query(None, description="comma-separated "
                                                    "fields (default all)"),
                     vehicle: Optional[str] = q(None, minLength=1, maxLength=128,
                                                description="vehicle id: steps its "
                                                "turbulence (stateful per vehicle)")):
    """Everything a vehicle needs at one state: geodetic position, atmosphere, wind, gravity
    (ECEF, NED), magnetic field, Sun and Moon, shadow."""
    return answer(request, _sample(request, name, t, epoch, scale,
                                   query_vector(r_ecef_m, "r_ecef_m", required=False),
                                   query_vector(v_ecef_m_s, "v_ecef_m_s", required=False),
                                   lat_deg, lon_deg, alt_m, query_list(include), vehicle))


@router.post("/v1/environments/{name}/sample", response_model=S.SampleResponse,
             responses=S.ERRORS, openapi_extra=body_doc(S.SampleRequest))
async def sample_post(request: Request, name: str = NAME):
    return await batch(request, S.SampleRequest, ("t", "epoch", "r_ecef_m", "v_ecef_m_s",
                                                  "lat_deg", "lon_deg", "alt_m"),
                       lambda b: _sample(request, name, b.get("t"), b.get("epoch"),
                                         b.get("scale", "utc"), b.get("r_ecef_m"),
                                         b.get("v_ecef_m_s"), b.get("lat_deg"),
                                         b.get("lon_deg"), b.get("alt_m"), b.get("include"),
                                         b.get("vehicle")))
