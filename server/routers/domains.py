"""Model endpoints: /v1/atmosphere, /v1/gravity, /v1/magnetic, /v1/ephemeris.

Each has a GET for one point (query parameters; model options such as ``f107`` or ``degree``
as further query parameters) and a POST for batches (JSON or msgpack). ``environment=NAME``
takes the model, its options and the epoch from that environment; explicit values win.
Results are envcore's own, field for field.
"""
from __future__ import annotations

from typing import Optional

import numpy as np
from fastapi import APIRouter, Query, Request

from envcore import geodesy
from envcore.errors import InputError
from envcore.registry import lookup

from .. import schemas as S
from ..codec import flat_dict
from ..catalogue import registry, require_domain
from ..common import (VECTOR_DOC, answer, as_array, batch, body_doc, env_q, environment,
                      epoch_q, lat_q, match_length, parse_epoch, q, query_vector, scale_q)

router = APIRouter()


def _coerce(text: str):
    low = text.strip().lower()
    if low in ("true", "false"):
        return low == "true"
    try:
        f = float(text)
        return int(f) if f.is_integer() and "." not in text and "e" not in low else f
    except ValueError:
        return text


def _extra_query(request: Request, declared: set) -> dict:
    return {k: _coerce(v) for k, v in request.query_params.items() if k not in declared}


def _model_and_options(domain: str, model, options: dict, env, env_key: str = "model"):
    """Resolve the model name (explicit, else the environment's) and its options (the
    environment's for its own model, overridden by explicit ones), checked against the
    registry's parameters."""
    models = registry(domain)
    section = env.config.get(domain, {}) if domain != "ephemeris" else {}
    fixed = {"model", "geoid", "above_top", "third_bodies", "ephemeris"}
    base = {}
    if model is None:
        model = section.get(env_key)
        base = {k: v for k, v in section.items() if k not in fixed}
    info = lookup(models, model, domain)
    params = {p.name: p for p in getattr(info, "parameters", ())}
    opts = {**base, **options}
    for k, v in opts.items():
        if k not in params:
            valid = ", ".join(params) or "none"
            raise InputError(f"unknown option {k!r} for {domain} model {model!r}; valid: "
                             f"{valid}", field=k, valid_range=list(params))
        p = params[k]
        _check_type(domain, model, p, v)
        if p.valid_range and isinstance(v, (int, float)) and not isinstance(v, bool):
            lo, hi = p.valid_range[0], p.valid_range[1]
            if (lo is not None and v < lo) or (hi is not None and v > hi):
                raise InputError(f"{k} must be within [{lo}, {hi}] for {model}; got {v}",
                                 field=k, valid_range=[lo, hi])
    return model, opts


def _check_type(domain, model, p, v) -> None:
    """An option's value has the type of its registry default (numbers, flags, names)."""
    d = p.default
    if isinstance(d, bool):
        ok = isinstance(v, bool)
        kind = "true or false"
    elif isinstance(d, (int, float)):
        ok = isinstance(v, (int, float)) and not isinstance(v, bool)
        if ok and isinstance(v, float) and not np.isfinite(v):
            raise InputError(f"{p.name} must be finite; got {v}", field=p.name)
        kind = "a number"
    elif isinstance(d, str):
        ok = isinstance(v, str)
        kind = "a string"
    else:
        return
    if not ok:
        raise InputError(f"{p.name} must be {kind} for {domain} model {model!r}; got {v!r}",
                         field=p.name)


# --------------------------------------------------------------------------- atmosphere
_ATM_Q = {"model", "alt_m", "lat_deg", "lon_deg", "epoch", "scale", "environment"}


def _atmosphere(request, model, alt, lat, lon, epoch, scale, env_name, options):
    env = environment(request, env_name)
    mod = require_domain("atmosphere")
    model, opts = _model_and_options("atmosphere", model, options, env)
    alt, lat, lon = as_array("alt_m", alt), as_array("lat_deg", lat), as_array("lon_deg", lon)
    ep = parse_epoch(epoch, scale, env)
    match_length(alt_m=alt, lat_deg=lat, lon_deg=lon, epoch=ep)
    state = mod.evaluate(model, alt, lat, lon, ep, **opts)
    return {**flat_dict(state), "model": model} if not _wants_bin(request) else \
        {**_fields(state), "model": model}


def _wants_bin(request):
    from ..codec import wants_msgpack
    return wants_msgpack(request.headers.get("accept"))


def _fields(result) -> dict:
    import dataclasses
    return {f.name: getattr(result, f.name) for f in dataclasses.fields(result)}


@router.get("/v1/atmosphere", response_model=S.AtmosphereResponse, responses=S.ERRORS,
            tags=["atmosphere"])
async def atmosphere_get(request: Request, alt_m: float,
                         model: Optional[str] = q(None, description="us76, isa2, isa3, "
                                                  "nrlmsise00, ... (see /v1/models)",
                                                  enum=S.ATMOSPHERE_MODELS),
                         lat_deg: float = lat_q(0.0), lon_deg: float = 0.0,
                         epoch: Optional[str] = epoch_q(), scale: str = scale_q(),
                         environment_: Optional[str] = env_q()):
    """Atmosphere at one point; model options (f107, f107a, ap, ...) as further parameters."""
    return answer(request, _atmosphere(request, model, alt_m, lat_deg, lon_deg, epoch, scale,
                                       environment_, _extra_query(request, _ATM_Q)))


@router.post("/v1/atmosphere", response_model=S.AtmosphereResponse, responses=S.ERRORS,
             tags=["atmosphere"], openapi_extra=body_doc(S.AtmosphereRequest))
async def atmosphere_post(request: Request):
    """Atmosphere at many points (arrays broadcast; JSON or msgpack)."""
    return await batch(request, S.AtmosphereRequest, ("alt_m", "lat_deg", "lon_deg", "epoch"),
                       lambda b: _atmosphere(request, b.get("model"), b["alt_m"],
                                             b.get("lat_deg", 0.0), b.get("lon_deg", 0.0),
                                             b.get("epoch"), b.get("scale", "utc"),
                                             b.get("environment"), b.get("options", {})))


# ------------------------------------------------------------------------------ gravity
_GRAV_Q = {"model", "r_ecef_m", "epoch", "scale", "environment"}


def _gravity(request, model, r, epoch, scale, env_name, options):
    env = environment(request, env_name)
    mod = require_domain("gravity")
    model, opts = _model_and_options("gravity", model, options, env)
    r = as_array("r_ecef_m", r)
    if r.ndim == 0 or r.shape[-1] != 3:
        raise InputError(f"r_ecef_m must have shape (3,) or (n, 3); got {r.shape}",
                         field="r_ecef_m")
    ep = parse_epoch(epoch, scale, env)
    if r.ndim == 2:
        match_length(r_ecef_m=r, epoch=ep)
    g = np.asarray(mod.acceleration(model, r, ep, **opts))
    if r.ndim == 1:            # one point: the environment's plain-float geodesy (same result)
        from envcore.environment import _geodetic_scalar, _ned_rows_scalar, _rot3
        phi, lam, _ = _geodetic_scalar(float(r[0]), float(r[1]), float(r[2]))
        g_ned = _rot3(_ned_rows_scalar(phi, lam), g)
    else:
        lat, lon, _ = geodesy.ecef_to_geodetic(r)
        g_ned = (geodesy.ned_basis(lat, lon) @ g[..., None])[..., 0]
    return {"model": model, "acceleration_m_s2": g, "acceleration_ned_m_s2": g_ned}


@router.get("/v1/gravity", response_model=S.GravityResponse, responses=S.ERRORS,
            tags=["gravity"])
async def gravity_get(request: Request,
                      r_ecef_m: str = q(..., description="x,y,z in metres (ECEF)",
                                        **VECTOR_DOC),
                      model: Optional[str] = q(None, description="point, j2, zonal6, "
                                               "spherical_harmonics, ... (see /v1/models)",
                                               enum=S.GRAVITY_MODELS),
                      epoch: Optional[str] = epoch_q(), scale: str = scale_q(),
                      environment_: Optional[str] = env_q()):
    """Gravitational acceleration (ECEF and NED, m/s^2) at one point; options (degree, ...) as
    further parameters."""
    return answer(request, _gravity(request, model, query_vector(r_ecef_m, "r_ecef_m"), epoch,
                                    scale, environment_, _extra_query(request, _GRAV_Q)))


@router.post("/v1/gravity", response_model=S.GravityResponse, responses=S.ERRORS,
             tags=["gravity"], openapi_extra=body_doc(S.GravityRequest))
async def gravity_post(request: Request):
    return await batch(request, S.GravityRequest, ("r_ecef_m", "epoch"),
                       lambda b: _gravity(request, b.get("model"), b["r_ecef_m"], b.get("epoch"),
                                          b.get("scale", "utc"), b.get("environment"),
                                          b.get("options", {})))


# ----------------------------------------------------------------------------- magnetic
_MAG_Q = {"model", "lat_deg", "lon_deg", "alt_m", "epoch", "scale", "environment"}


def _magnetic(request, model, lat, lon, alt, epoch, scale, env_name, options=None):
    env = environment(request, env_name)
    mod = require_domain("magnetic")
    model, opts = _model_and_options("magnetic", model, options or {}, env)
    lat, lon, alt = as_array("lat_deg", lat), as_array("lon_deg", lon), as_array("alt_m", alt)
    ep = parse_epoch(epoch, scale, env)
    match_length(lat_deg=lat, lon_deg=lon, alt_m=alt, epoch=ep)
    f = mod.field(model, lat, lon, alt, ep, **opts)
    return {**(_fields(f) if _wants_bin(request) else flat_dict(f)), "model": model}


@router.get("/v1/magnetic", response_model=S.MagneticResponse, responses=S.ERRORS,
            tags=["magnetic"])
async def magnetic_get(request: Request, lat_deg: float = lat_q(), lon_deg: float = Query(...),
                       alt_m: float = 0.0,
                       model: Optional[str] = q(None, description="wmm2010, wmm2015, "
                                                "wmm2020, wmm2025", enum=S.MAGNETIC_MODELS),
                       epoch: Optional[str] = epoch_q(), scale: str = scale_q(),
                       environment_: Optional[str] = env_q()):
    """Geomagnetic field (NED components, intensity, inclination, declination) at one point."""
    return answer(request, _magnetic(request, model, lat_deg, lon_deg, alt_m, epoch, scale,
                                     environment_, _extra_query(request, _MAG_Q)))


@router.post("/v1/magnetic", response_model=S.MagneticResponse, responses=S.ERRORS,
             tags=["magnetic"], openapi_extra=body_doc(S.MagneticRequest))
async def magnetic_post(request: Request):
    return await batch(request, S.MagneticRequest, ("lat_deg", "lon_deg", "alt_m", "epoch"),
                       lambda b: _magnetic(request, b.get("model"), b["lat_deg"], b["lon_deg"],
                                           b.get("alt_m", 0.0), b.get("epoch"),
                                           b.get("scale", "utc"), b.get("environment"),
                                           b.get("options", {})))


# ---------------------------------------------------------------------------- ephemeris
def _ephemeris(request, body, epoch, scale, source, frame, env_name):
    env = environment(request, env_name)
    mod = require_domain("ephemeris")
    if body not in ("sun", "moon"):
        raise InputError(f"body must be 'sun' or 'moon'; got {body!r}", field="body",
                         valid_range=["sun", "moon"])
    if frame not in ("eci", "ecef"):
        raise InputError(f"frame must be 'eci' or 'ecef'; got {frame!r}", field="frame",
                         valid_range=["eci", "ecef"])
    source = env.config["ephemeris"]["source"] if source is None else source
    models = getattr(mod, "MODELS", None)
    if isinstance(models, dict):
        lookup(models, source, "ephemeris", field="source")
    ep = parse_epoch(epoch, scale, env)
    pos = np.asarray(mod.position(body, ep, source=source, frame=frame,
                                  rotation=env.rotation_model))
    return {"body": body, "source": source, "frame": frame, "epoch": ep.iso(6),
            "position_m": pos}


@router.get("/v1/ephemeris", response_model=S.EphemerisResponse, responses=S.ERRORS,
            tags=["ephemeris"])
async def ephemeris_get(request: Request,
                        body: str = q(..., description="sun or moon", enum=S.BODIES),
                        epoch: Optional[str] = epoch_q(), scale: str = scale_q(),
                        source: Optional[str] = q(None, description="analytic, de405, de421 "
                                                  "(default: the environment's)",
                                                  enum=S.EPHEMERIS_SOURCES),
                        frame: str = q("eci", description="eci (GCRS) or ecef (ITRS)",
                                       enum=["eci", "ecef"]),
                        environment_: Optional[str] = env_q()):
    """Geocentric position of the Sun or the Moon (m), in ECI (GCRS) or ECEF (ITRS, with the
    environment's rotation model)."""
    return answer(request, _ephemeris(request, body, epoch, scale, source, frame, environment_))


@router.post("/v1/ephemeris", response_model=S.EphemerisResponse, responses=S.ERRORS,
             tags=["ephemeris"], openapi_extra=body_doc(S.EphemerisRequest))
async def ephemeris_post(request: Request):
    return await batch(request, S.EphemerisRequest, ("epoch",),
                       lambda b: _ephemeris(request, b["body"], b.get("epoch"),
                                            b.get("scale", "utc"), b.get("source"),
                                            b.get("frame", "eci"), b.get("environment")))
