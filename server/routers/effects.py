"""Mean wind, effects (shadow, SRP, drag, gravity-gradient torque) and TLE propagation.

GET for one point (vectors as "x,y,z", 3x3 matrices as nine comma-separated numbers, row by
row), POST for batches. Results are envcore's own (``envcore.wind.evaluate``,
``envcore.effects.shadow.factor``, ``srp.force``, ``drag.drag``, ``gravity_gradient.torque``,
``envcore.orbits.tle.propagate``).
"""
from __future__ import annotations

import importlib
from typing import Optional

import numpy as np
from fastapi import APIRouter, Query, Request

from envcore.errors import InputError

from .. import schemas as S
from ..codec import flat_dict
from ..catalogue import require_domain
from ..common import (MATRIX_DOC, VECTOR_DOC, answer, as_array, batch, body_doc, env_q,
                      environment, epoch_q, lat_q, match_length, parse_epoch, q, query_list,
                      query_vector, scale_q)
from .domains import _extra_query, _fields, _model_and_options, _wants_bin

router = APIRouter()


def _effect(name: str):
    require_domain("effects")
    try:
        return importlib.import_module(f"envcore.effects.{name}")
    except ModuleNotFoundError:
        from ..errors import ServiceError
        raise ServiceError(503, "DataUnavailableError", f"envcore.effects.{name} is not part "
                           "of this build", field="model") from None


def _finite(name: str, value) -> None:
    """InputError when an output overflowed: inputs that are each allowed (an area, Cd, a
    density, an inertia: no upper bound is physical law) can still multiply beyond the
    largest double, and inf/NaN is no answer (JSON has no number for it)."""
    a = np.asarray(value)
    if a.dtype.kind != "f" or not a.size or np.isfinite(a.sum()):
        return
    bad = ~np.isfinite(a)
    if not bad.any():
        return
    from envcore._validate import first_index
    idx = first_index(bad)
    raise InputError(f"the inputs are too large for a finite {name} (it overflows"
                     + (f" at index {idx}" if idx is not None else "") + "): give physically "
                     "sized parameters", field=name,
                     index=list(idx) if isinstance(idx, tuple) else idx)


def _result(request, model, res) -> dict:
    import dataclasses
    for f in dataclasses.fields(res):
        _finite(f.name, getattr(res, f.name))
    body = _fields(res) if _wants_bin(request) else flat_dict(res)
    return {"model": model, **body} if model is not None else body


_R_MIN_M = 6356752.314245 - 1000.0     # WGS84 polar radius less 1 km, as envcore.gravity


def _outside_earth(name: str, r) -> None:
    """Effects on a vehicle are undefined inside the Earth (the shadow and SRP at the
    geocentre are 0/0): OutOfDomainError naming the first such point."""
    from envcore._validate import first_index
    from envcore.errors import OutOfDomainError
    rr = np.linalg.norm(np.asarray(r, float), axis=-1)
    if rr.size and rr.min() < _R_MIN_M:
        idx = first_index(rr < _R_MIN_M)
        got = float(rr[idx] if idx is not None else rr)
        raise OutOfDomainError(f"{name} must lie outside the Earth (|r| >= {_R_MIN_M:.0f} m); "
                               f"got |r| = {got:g} m" + (f" at index {idx}" if idx is not None
                                                         else ""), field=name, index=idx,
                               valid_range=[_R_MIN_M, None])


def _matrix(text: Optional[str], field: str):
    if text is None:
        return None
    try:
        vals = [float(p) for p in text.split(",") if p.strip()]
    except ValueError:
        raise InputError(f"{field} must be nine comma-separated numbers (row by row)",
                         field=field) from None
    if len(vals) != 9:
        raise InputError(f"{field} must have 9 numbers (a 3x3 matrix, row by row); got "
                         f"{len(vals)}", field=field, valid_range=[9, 9])
    return np.array(vals).reshape(3, 3)


# --------------------------------------------------------------------------------- wind
_WIND_Q = {"model", "alt_m", "lat_deg", "lon_deg", "epoch", "scale", "environment"}


def _wind(request, model, alt, lat, lon, epoch, scale, env_name, options):
    env = environment(request, env_name)
    mod = require_domain("wind")
    base = {}
    if model is None:
        model = env.config["wind"]["mean"]
        names = {p.name for p in mod.MODELS[model].parameters} if model in mod.MODELS else set()
        base = {k: v for k, v in env.config["wind"].items() if k in names}
    from envcore.registry import lookup
    info = lookup(mod.MODELS, model, "wind")
    opts = {**base, **options}
    valid = {p.name for p in info.parameters}
    for k in opts:
        if k not in valid:
            raise InputError(f"unknown option {k!r} for wind model {model!r}; valid: "
                             f"{', '.join(sorted(valid)) or 'none'}", field=k,
                             valid_range=sorted(valid))
    alt, lat, lon = as_array("alt_m", alt), as_array("lat_deg", lat), as_array("lon_deg", lon)
    ep = parse_epoch(epoch, scale, env)
    match_length(alt_m=alt, lat_deg=lat, lon_deg=lon)
    return _result(request, None, mod.evaluate(model, alt, lat, lon, ep, **opts))


@router.get("/v1/wind", response_model=S.WindResponse, responses=S.ERRORS, tags=["wind"])
async def wind_get(request: Request, alt_m: float,
                   model: Optional[str] = q(None, description="none, constant, log-profile, "
                                            "table", enum=S.WIND_MODELS),
                   lat_deg: float = lat_q(0.0), lon_deg: float = 0.0,
                   epoch: Optional[str] = epoch_q(), scale: str = scale_q(),
                   environment_: Optional[str] = env_q()):
    """Mean wind (NED, m/s; speed; direction it blows from). Turbulence is stateful per
    vehicle: it comes with the vehicle stream and the environment samples."""
    return answer(request, _wind(request, model, alt_m, lat_deg, lon_deg, epoch, scale,
                                 environment_, _extra_query(request, _WIND_Q)))


@router.post("/v1/wind", response_model=S.WindResponse, responses=S.ERRORS, tags=["wind"],
             openapi_extra=body_doc(S.WindRequest))
async def wind_post(request: Request):
    return await batch(request, S.WindRequest, ("alt_m", "lat_deg", "lon_deg"),
                       lambda b: _wind(request, b.get("model"), b["alt_m"],
                                       b.get("lat_deg", 0.0), b.get("lon_deg", 0.0),
                                       b.get("epoch"), b.get("scale", "utc"),
                                       b.get("environment"), b.get("options", {})))


# ------------------------------------------------------------------------------- shadow
def _shadow(request, r, epoch, scale, model, occulters, env_name):
    env = environment(request, env_name)
    mod = _effect("shadow")
    r = as_array("r_eci_m", r)
    _outside_earth("r_eci_m", r)
    ep = parse_epoch(epoch, scale, env)
    if np.ndim(r) == 2:
        match_length(r_eci_m=r, epoch=ep)
    chi = mod.factor(r, ep, model=model, occulters=tuple(occulters),
                     ephemeris=env.config["ephemeris"]["source"])
    return {"model": model, "epoch": ep.iso(6), "shadow_factor": chi}


@router.get("/v1/effects/shadow", response_model=S.ShadowResponse, responses=S.ERRORS,
            tags=["effects"])
async def shadow_get(request: Request,
                     r_eci_m: str = q(..., description="x,y,z (m, GCRS), outside the Earth",
                                      **VECTOR_DOC),
                     epoch: Optional[str] = epoch_q(), scale: str = scale_q(),
                     model: str = q("conical", description="conical or cylindrical",
                                    enum=S.SHADOW_MODELS),
                     occulters: str = Query("earth,moon", description="comma-separated: "
                                            "earth, moon"),
                     environment_: Optional[str] = env_q()):
    """Shadow factor (1 = full sunlight, 0 = umbra) with the Earth and the Moon occulting."""
    return answer(request, _shadow(request, query_vector(r_eci_m, "r_eci_m"), epoch, scale,
                                   model, query_list(occulters), environment_))


@router.post("/v1/effects/shadow", response_model=S.ShadowResponse, responses=S.ERRORS,
             tags=["effects"], openapi_extra=body_doc(S.ShadowRequest))
async def shadow_post(request: Request):
    return await batch(request, S.ShadowRequest, ("r_eci_m", "epoch"),
                       lambda b: _shadow(request, b["r_eci_m"], b.get("epoch"),
                                         b.get("scale", "utc"), b.get("model", "conical"),
                                         b.get("occulters", ["earth", "moon"]),
                                         b.get("environment")))


# ---------------------------------------------------------------------------------- srp
def _srp(request, b: dict):
    env = environment(request, b.get("environment"))
    mod = _effect("srp")
    r = as_array("r_eci_m", b["r_eci_m"])
    _outside_earth("r_eci_m", r)
    ep = parse_epoch(b.get("epoch"), b.get("scale", "utc"), env)
    if np.ndim(r) == 2:
        match_length(r_eci_m=r, epoch=ep)
    normal = b.get("normal")
    model = b.get("model", "cannonball")
    # every model's parameters within their ranges (each model checks only its own): the
    # documented bounds hold whichever model is asked for
    from envcore._validate import as_float_array, check_range
    par = {}
    for k, default, lo, hi in (("area_m2", 1.0, 0.0, None), ("cr", 1.3, 0.0, 2.0),
                               ("reflectivity", 0.3, 0.0, 1.0)):
        par[k] = as_float_array(k, b.get(k, default))
        check_range(k, par[k], lo, hi, error=InputError)
    res = mod.force(r, ep, model=model, area_m2=par["area_m2"], cr=par["cr"],
                    normal=None if normal is None else as_array("normal", normal),
                    reflectivity=par["reflectivity"],
                    two_sided=b.get("two_sided", True), mass_kg=b.get("mass_kg"),
                    shadow=b.get("shadow", "conical"),
                    ephemeris=env.config["ephemeris"]["source"])
    return _result(request, model, res)


@router.get("/v1/effects/srp", response_model=S.SrpResponse, responses=S.ERRORS,
            tags=["effects"])
async def srp_get(request: Request,
                  r_eci_m: str = q(..., description="x,y,z (m, GCRS), outside the Earth",
                                   **VECTOR_DOC),
                  epoch: Optional[str] = epoch_q(), scale: str = scale_q(),
                  model: str = q("cannonball", description="cannonball or flat_plate",
                                 enum=S.SRP_MODELS),
                  area_m2: float = q(1.0, minimum=0.0), cr: float = q(1.3, minimum=0.0,
                                                                       maximum=2.0),
                  normal: Optional[str] = q(None, description="x,y,z", **VECTOR_DOC),
                  reflectivity: float = q(0.3, minimum=0.0, maximum=1.0),
                  two_sided: bool = True,
                  mass_kg: Optional[float] = q(None, minimum=1e-12),
                  shadow: Optional[str] = q("conical", description="conical, cylindrical or "
                                            "none (always lit)",
                                            enum=[*S.SHADOW_MODELS, "none", "null"]),
                  environment_: Optional[str] = env_q()):
    """Solar radiation pressure force (N, ECI), with the shadow factor; acceleration with
    mass_kg. ``shadow=none`` for always lit."""
    return answer(request, _srp(request, {
        "r_eci_m": query_vector(r_eci_m, "r_eci_m"), "epoch": epoch, "scale": scale,
        "model": model, "area_m2": area_m2, "cr": cr,
        "normal": query_vector(normal, "normal", required=False),
        "reflectivity": reflectivity, "two_sided": two_sided, "mass_kg": mass_kg,
        "shadow": None if shadow in (None, "none", "null") else shadow,
        "environment": environment_}))


@router.post("/v1/effects/srp", response_model=S.SrpResponse, responses=S.ERRORS,
             tags=["effects"], openapi_extra=body_doc(S.SrpRequest))
async def srp_post(request: Request):
    return await batch(request, S.SrpRequest, ("r_eci_m", "epoch", "normal"),
                       lambda b: _srp(request, b))


# --------------------------------------------------------------------------------- drag
def _drag(request, b: dict):
    env = environment(request, b.get("environment"))
    mod = _effect("drag")
    r, v = as_array("r_m", b["r_m"]), as_array("v_m_s", b["v_m_s"])
    _outside_earth("r_m", r)
    ep = parse_epoch(b.get("epoch"), b.get("scale", "utc"), env)
    if np.ndim(r) == 2:
        match_length(r_m=r, v_m_s=v, epoch=ep)
    frame = b.get("frame", "eci")
    if frame not in ("eci", "ecef"):
        raise InputError(f"frame must be 'eci' or 'ecef'; got {frame!r}", field="frame",
                         valid_range=["eci", "ecef"])
    atm = b.get("atmosphere")
    atm_model, atm_opts, air = None, {}, None
    rho = b.get("density_kg_m3")
    if rho is None:
        require_domain("atmosphere")
        atm_model, atm_opts = _model_and_options("atmosphere", atm, {}, env)
        if atm is None:
            # the environment's own air, with its policies (geoid heights, vacuum above the
            # model's ceiling): what every vehicle sharing this environment feels
            def env_air(r_ecef, t):
                return env.at(t, r_ecef, include=("atmosphere",)).atmosphere.density_kg_m3
            air = env_air
    res = mod.drag(r, v, ep, cd=b.get("cd", 2.2), area_m2=b.get("area_m2", 1.0),
                   density_kg_m3=None if rho is None else as_array("density_kg_m3", rho),
                   atmosphere=air or atm_model or "us76", atmosphere_options=atm_opts,
                   mass_kg=b.get("mass_kg"), frame=frame, rotation=env.rotation_model)
    return {"atmosphere": atm_model, **_result(request, None, res)}


@router.get("/v1/effects/drag", response_model=S.DragResponse, responses=S.ERRORS,
            tags=["effects"])
async def drag_get(request: Request,
                   r_m: str = q(..., description="x,y,z (m), outside the Earth", **VECTOR_DOC),
                   v_m_s: str = q(..., description="vx,vy,vz (m/s)", **VECTOR_DOC),
                   epoch: Optional[str] = epoch_q(), scale: str = scale_q(),
                   frame: str = q("eci", description="eci (GCRS) or ecef (ITRS)",
                                  enum=["eci", "ecef"]),
                   cd: float = q(2.2, minimum=0.0), area_m2: float = q(1.0, minimum=0.0),
                   mass_kg: Optional[float] = q(None, minimum=1e-12),
                   density_kg_m3: Optional[float] = q(None, minimum=0.0),
                   atmosphere: Optional[str] = q(None, description="atmosphere model (default: "
                                                 "the environment's)",
                                                 enum=S.ATMOSPHERE_MODELS),
                   environment_: Optional[str] = env_q()):
    """Aerodynamic drag force (N, in ``frame``) with the velocity relative to the rotating
    atmosphere. Density: ``density_kg_m3`` if given, else the ``atmosphere`` model if named,
    else the environment's air with its policies (geoid heights, and above the model's
    ceiling vacuum - zero drag - or an error, as its ``atmosphere.above_top`` says)."""
    return answer(request, _drag(request, {
        "r_m": query_vector(r_m, "r_m"), "v_m_s": query_vector(v_m_s, "v_m_s"),
        "epoch": epoch, "scale": scale, "frame": frame, "cd": cd, "area_m2": area_m2,
        "mass_kg": mass_kg, "density_kg_m3": density_kg_m3, "atmosphere": atmosphere,
        "environment": environment_}))


@router.post("/v1/effects/drag", response_model=S.DragResponse, responses=S.ERRORS,
             tags=["effects"], openapi_extra=body_doc(S.DragRequest))
async def drag_post(request: Request):
    return await batch(request, S.DragRequest, ("r_m", "v_m_s", "epoch", "density_kg_m3"),
                       lambda b: _drag(request, b))


# ---------------------------------------------------------------------- gravity gradient
def _gg(request, b: dict):
    env = environment(request, b.get("environment"))
    mod = _effect("gravity_gradient")
    inertia = as_array("inertia_kg_m2", b["inertia_kg_m2"])
    r = as_array("r_m", b["r_m"])
    _outside_earth("r_m", r)
    dcm = b.get("dcm_body_from_frame")
    dcm = None if dcm is None else as_array("dcm_body_from_frame", dcm)
    ep = parse_epoch(b.get("epoch"), b.get("scale", "utc"), env)
    model = b.get("model", "point")
    tq = mod.torque(inertia, r, dcm, model=model, epoch=ep)
    _finite("torque_N_m", tq)
    return {"model": model, "torque_N_m": tq}


@router.get("/v1/effects/gravity-gradient", response_model=S.GravityGradientResponse,
            responses=S.ERRORS, tags=["effects"])
async def gg_get(request: Request,
                 inertia_kg_m2: str = q(..., description="Ixx,Ixy,Ixz,Iyx,...,Izz",
                                        **MATRIX_DOC),
                 r_m: str = q(..., description="x,y,z (m), outside the Earth", **VECTOR_DOC),
                 dcm_body_from_frame: Optional[str] = q(None, description="nine numbers",
                                                        **MATRIX_DOC),
                 model: str = q("point", description="point, or any gravity model (r in "
                                "ECEF)", enum=S.GRAVITY_MODELS),
                 epoch: Optional[str] = epoch_q(), scale: str = scale_q(),
                 environment_: Optional[str] = env_q()):
    """Gravity-gradient torque (N m, body axes) on a rigid body."""
    return answer(request, _gg(request, {
        "inertia_kg_m2": _matrix(inertia_kg_m2, "inertia_kg_m2"),
        "r_m": query_vector(r_m, "r_m"),
        "dcm_body_from_frame": _matrix(dcm_body_from_frame, "dcm_body_from_frame"),
        "model": model, "epoch": epoch, "scale": scale, "environment": environment_}))


@router.post("/v1/effects/gravity-gradient", response_model=S.GravityGradientResponse,
             responses=S.ERRORS, tags=["effects"],
             openapi_extra=body_doc(S.GravityGradientRequest))
async def gg_post(request: Request):
    return await batch(request, S.GravityGradientRequest,
                       ("inertia_kg_m2", "r_m", "dcm_body_from_frame", "epoch"),
                       lambda b: _gg(request, b))


# ---------------------------------------------------------------------------------- TLE
def _tle(request, b: dict):
    env = environment(request, b.get("environment"))
    require_domain("orbits")
    mod = importlib.import_module("envcore.orbits.tle")
    if b.get("tles"):
        tles = b["tles"]
        # a malformed entry is a 422 whatever the count: the entries within the limit (and
        # one more) are parsed before the count is checked
        sats = []
        for i, t in enumerate(tles[:S.MAX_TLES + 1]):
            if "line1" not in t or "line2" not in t:
                raise InputError(f"tles[{i}] needs line1 and line2", field="tles", index=i)
            try:
                sats.append(mod.parse(t["line1"], t["line2"], t.get("name")))
            except InputError as exc:
                raise InputError(f"tles[{i}]: {exc.message}", field=f"tles.{exc.field}",
                                 index=i) from None
        if len(tles) > S.MAX_TLES:
            from ..errors import PayloadTooLarge
            raise PayloadTooLarge(f"at most {S.MAX_TLES} TLEs per request", field="tles",
                                  limit=S.MAX_TLES)
    else:
        if not b.get("line1") or not b.get("line2"):
            raise InputError("give line1 and line2 (or tles)", field="line1")
        sats = [mod.parse(b["line1"], b["line2"], b.get("name"))]
    ep = parse_epoch(b.get("epoch"), b.get("scale", "utc"), env)
    st = mod.propagate(sats if len(sats) > 1 else sats[0], ep, frame=b.get("frame", "gcrs"),
                       rotation=env.rotation_model)
    r, v, e = np.asarray(st.r_m), np.asarray(st.v_m_s), np.asarray(st.error_code)
    if len(sats) == 1 and not b.get("tles"):
        r, v, e = r[0], v[0], e[0]
    if ep.shape == ():
        r, v, e = r[..., 0, :], v[..., 0, :], e[..., 0]
    return {"frame": st.frame, "epoch": ep.iso(6), "names": [s.name for s in sats],
            "r_m": r, "v_m_s": v, "error_code": e.astype(int)}


@router.get("/v1/orbits/tle", response_model=S.TleResponse, responses=S.ERRORS,
            tags=["orbits"])
async def tle_get(request: Request,
                  line1: str = q(..., description="TLE line 1", pattern=S.TLE_LINE1_PATTERN,
                                 examples=[S.TLE_EXAMPLE[0]]),
                  line2: str = q(..., description="TLE line 2", pattern=S.TLE_LINE2_PATTERN,
                                 examples=[S.TLE_EXAMPLE[1]]),
                  epoch: Optional[str] = epoch_q(), scale: str = scale_q(),
                  frame: str = q("gcrs", description="teme, itrs (ECEF) or gcrs (ECI)",
                                 enum=S.TLE_FRAMES),
                  name: Optional[str] = None, environment_: Optional[str] = env_q()):
    """SGP4 state (m, m/s) of one TLE at one epoch, in TEME, ITRS (ECEF) or GCRS (ECI)."""
    return answer(request, _tle(request, {"line1": line1, "line2": line2, "name": name,
                                          "epoch": epoch, "scale": scale, "frame": frame,
                                          "environment": environment_}))


@router.post("/v1/orbits/tle", response_model=S.TleResponse, responses=S.ERRORS,
             tags=["orbits"], openapi_extra=body_doc(S.TleRequest))
async def tle_post(request: Request):
    """SGP4 states of one or several TLEs at one or many epochs."""
    def compute(b):
        from ..codec import check_points
        n_t = 1 if not isinstance(b.get("epoch"), (list, np.ndarray)) else len(b["epoch"])
        check_points(n_t * max(1, len(b.get("tles") or [1])),
                     request.app.state.settings.max_points, "epoch")
        return _tle(request, b)
    return await batch(request, S.TleRequest, ("epoch",), compute)
