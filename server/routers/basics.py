"""Domain-free endpoints: health, time, frames, geodesy."""
from __future__ import annotations

from typing import Optional

import numpy as np
from fastapi import APIRouter, Query, Request

from envcore import geodesy, rotation
from envcore.errors import InputError
from envcore.timescales import SCALES

from .. import schemas as S
from ..common import (VECTOR_DOC, answer, as_array, batch, body_doc, env_q, environment,
                      epoch_q, lat_q, match_length, parse_epoch, q, query_vector, scale_q)

router = APIRouter()


@router.get("/healthz", response_model=S.Health, tags=["service"])
async def healthz():
    """Liveness: the process answers."""
    return {"status": "ok"}


@router.get("/readyz", response_model=S.Ready, tags=["service"])
async def readyz(request: Request):
    """Readiness: the store is readable; which envcore domains this build has."""
    from ..catalogue import domains_available
    names = request.app.state.store.names()
    return {"status": "ready", "environments": len(names), "domains": domains_available()}


# --------------------------------------------------------------------------------- time
def _time(t) -> dict:
    jd2 = {s: [a, b] for s, (a, b) in ((s, t.jd2(s)) for s in SCALES)}
    return {"epoch": t.iso(6), "jd": {s: t.jd(s) for s in SCALES}, "jd2": jd2,
            "mjd_utc": t.mjd("utc"), "tai_minus_utc_s": t.tai_minus_utc_s(),
            "ut1_minus_utc_s": t.ut1_minus_utc_s(), "era_rad": rotation.era_rad(t),
            "gmst_rad": rotation.gmst_rad(t), "decimal_year": t.decimal_year()}


@router.get("/v1/time", response_model=S.TimeResponse, responses=S.ERRORS, tags=["time"])
async def time_get(request: Request,
                   epoch: Optional[str] = epoch_q(S.EPOCH_DOC + " (or now, when no "
                                                  "environment is named)"),
                   scale: str = scale_q(), environment_: Optional[str] = env_q()):
    """One epoch in every time scale (UTC, TAI, TT, UT1, TDB), with ERA and GMST."""
    env = environment(request, environment_) if environment_ is not None else None
    return answer(request, _time(parse_epoch(epoch, scale, env)))


@router.post("/v1/time", response_model=S.TimeResponse, responses=S.ERRORS, tags=["time"],
             openapi_extra=body_doc(S.TimeRequest))
async def time_post(request: Request):
    """Many epochs at once (arrays of ISO strings or Julian dates)."""
    def compute(b):
        name = b.get("environment")
        env = environment(request, name) if name is not None else None
        return _time(parse_epoch(b.get("epoch"), b.get("scale", "utc"), env))
    return await batch(request, S.TimeRequest, ("epoch",), compute)


# ------------------------------------------------------------------------------- frames
_FRAMES = {"gcrs": "gcrs", "eci": "gcrs", "itrs": "itrs", "ecef": "itrs"}


def _frame(name, field):
    try:
        return _FRAMES[str(name).lower()]
    except KeyError:
        raise InputError(f"{field} must be one of {', '.join(_FRAMES)}; got {name!r}",
                         field=field, valid_range=list(_FRAMES)) from None


def _transform(request, from_frame, to_frame, r, v, epoch, scale, model, env_name):
    env = environment(request, env_name)
    f, t = _frame(from_frame, "from_frame"), _frame(to_frame, "to_frame")
    model = env.rotation_model if model is None else model
    if model not in rotation.MODELS:
        from envcore.errors import UnknownModelError
        raise UnknownModelError(f"unknown rotation model {model!r}; valid: "
                                f"{', '.join(rotation.MODELS)}", field="model",
                                valid_range=list(rotation.MODELS))
    ep = parse_epoch(epoch, scale, env)
    r = as_array("r_m", r)
    v = None if v is None else as_array("v_m_s", v)
    if r.ndim == 2:
        match_length(r_m=r, v_m_s=v, epoch=ep)
    if f == t:
        m = np.broadcast_to(np.eye(3), ep.shape + (3, 3))
        r2, v2 = np.array(r), (None if v is None else np.array(v))
    else:
        fn = rotation.gcrs_to_itrs if f == "gcrs" else rotation.itrs_to_gcrs
        kw = {"v_eci_m_s" if f == "gcrs" else "v_ecef_m_s": v} if v is not None else {}
        out = fn(r, ep, model, **kw)
        r2, v2 = (out if v is not None else (out, None))
        mf = rotation.gcrs_to_itrs_matrix if f == "gcrs" else rotation.itrs_to_gcrs_matrix
        m = mf(ep, model)
    res = {"from_frame": f, "to_frame": t, "model": model, "epoch": ep.iso(6), "r_m": r2,
           "v_m_s": v2}
    if ep.shape == ():
        res["matrix"] = m
    return res


@router.get("/v1/frames/transform", response_model=S.TransformResponse, responses=S.ERRORS,
            tags=["frames"])
async def transform_get(request: Request,
                        from_frame: str = q(..., description="gcrs|eci or itrs|ecef",
                                            enum=S.FRAMES),
                        to_frame: str = q(..., description="gcrs|eci or itrs|ecef",
                                          enum=S.FRAMES),
                        r_m: str = q(..., description="x,y,z in metres", **VECTOR_DOC),
                        v_m_s: Optional[str] = q(None, description="vx,vy,vz in m/s",
                                                 **VECTOR_DOC),
                        epoch: Optional[str] = epoch_q(), scale: str = scale_q(),
                        model: Optional[str] = q(None, description="rotation model",
                                                 enum=S.ROTATION_MODELS),
                        environment_: Optional[str] = env_q()):
    """Position (and velocity) between GCRS (ECI) and ITRS (ECEF), with the rotation matrix."""
    return answer(request, _transform(request, from_frame, to_frame,
                                      query_vector(r_m, "r_m"),
                                      query_vector(v_m_s, "v_m_s", required=False), epoch,
                                      scale, model, environment_))


@router.post("/v1/frames/transform", response_model=S.TransformResponse, responses=S.ERRORS,
             tags=["frames"], openapi_extra=body_doc(S.TransformRequest))
async def transform_post(request: Request):
    return await batch(request, S.TransformRequest, ("r_m", "v_m_s", "epoch"),
                       lambda b: _transform(request, b["from_frame"], b["to_frame"], b["r_m"],
                                            b.get("v_m_s"), b.get("epoch"),
                                            b.get("scale", "utc"), b.get("model"),
                                            b.get("environment")))


# ------------------------------------------------------------------------------ geodesy
def _ell(request, ellipsoid, env_name):
    """The ellipsoid: explicit, else the named environment's, else WGS84."""
    if ellipsoid is not None:
        return ellipsoid
    if env_name is not None:
        return environment(request, env_name).config["ellipsoid"]
    return "wgs84"


_ENV_Q = env_q("take the ellipsoid from this environment")
_ELL_Q = q(None, description="wgs84 or grs80 (default: the environment's, else wgs84)",
           enum=S.ELLIPSOIDS)

@router.get("/v1/geodesy/geodetic-to-ecef", response_model=S.EcefResponse, responses=S.ERRORS,
            tags=["geodesy"])
async def to_ecef_get(request: Request, lat_deg: float = lat_q(), lon_deg: float = Query(...),
                      alt_m: float = 0.0, ellipsoid: Optional[str] = _ELL_Q,
                      environment_: Optional[str] = _ENV_Q):
    """Geodetic latitude, longitude (deg) and ellipsoidal height (m) -> ECEF (m)."""
    return answer(request, {"r_ecef_m": geodesy.geodetic_to_ecef(
        lat_deg, lon_deg, alt_m, _ell(request, ellipsoid, environment_))})


@router.post("/v1/geodesy/geodetic-to-ecef", response_model=S.EcefResponse, responses=S.ERRORS,
             tags=["geodesy"], openapi_extra=body_doc(S.GeodeticRequest))
async def to_ecef_post(request: Request):
    def compute(b):
        lat, lon, h = (as_array(k, b.get(k, 0.0)) for k in ("lat_deg", "lon_deg", "alt_m"))
        match_length(lat_deg=lat, lon_deg=lon, alt_m=h)
        return {"r_ecef_m": geodesy.geodetic_to_ecef(
            lat, lon, h, _ell(request, b.get("ellipsoid"), b.get("environment")))}
    return await batch(request, S.GeodeticRequest, ("lat_deg", "lon_deg", "alt_m"), compute)


@router.get("/v1/geodesy/ecef-to-geodetic", response_model=S.GeodeticResponse,
            responses=S.ERRORS, tags=["geodesy"])
async def to_geodetic_get(request: Request,
                          r_ecef_m: str = q(..., description="x,y,z in metres", **VECTOR_DOC),
                          ellipsoid: Optional[str] = _ELL_Q,
                          environment_: Optional[str] = _ENV_Q):
    """ECEF (m) -> geodetic latitude, longitude (deg) and ellipsoidal height (m)."""
    lat, lon, h = geodesy.ecef_to_geodetic(query_vector(r_ecef_m, "r_ecef_m"),
                                           _ell(request, ellipsoid, environment_))
    return answer(request, {"lat_deg": lat, "lon_deg": lon, "alt_m": h})


@router.post("/v1/geodesy/ecef-to-geodetic", response_model=S.GeodeticResponse,
             responses=S.ERRORS, tags=["geodesy"], openapi_extra=body_doc(S.EcefRequest))
async def to_geodetic_post(request: Request):
    def compute(b):
        lat, lon, h = geodesy.ecef_to_geodetic(as_array("r_ecef_m", b["r_ecef_m"]),
                                               _ell(request, b.get("ellipsoid"),
                                                    b.get("environment")))
        return {"lat_deg": lat, "lon_deg": lon, "alt_m": h}
    return await batch(request, S.EcefRequest, ("r_ecef_m",), compute)


@router.get("/v1/geodesy/ned-basis", response_model=S.NedBasisResponse, responses=S.ERRORS,
            tags=["geodesy"])
async def ned_get(request: Request, lat_deg: float = lat_q(), lon_deg: float = Query(...)):
    """Rows North, East, Down in ECEF: v_ned = M v_ecef."""
    return answer(request, {"ned_basis": geodesy.ned_basis(lat_deg, lon_deg)})


@router.post("/v1/geodesy/ned-basis", response_model=S.NedBasisResponse, responses=S.ERRORS,
             tags=["geodesy"], openapi_extra=body_doc(S.LatLonRequest))
async def ned_post(request: Request):
    def compute(b):
        lat, lon = as_array("lat_deg", b["lat_deg"]), as_array("lon_deg", b["lon_deg"])
        match_length(lat_deg=lat, lon_deg=lon)
        return {"ned_basis": geodesy.ned_basis(lat, lon)}
    return await batch(request, S.LatLonRequest, ("lat_deg", "lon_deg"), compute)


def _geoid(lat, lon):
    from ..catalogue import require_domain
    require_domain("geoid")
    return {"geoid_undulation_m": geodesy.geoid_undulation_m(lat, lon)}


@router.get("/v1/geodesy/geoid", response_model=S.GeoidResponse, responses=S.ERRORS,
            tags=["geodesy"])
async def geoid_get(request: Request, lat_deg: float = lat_q(), lon_deg: float = Query(...)):
    """EGM96 geoid height above the WGS84 ellipsoid (m)."""
    return answer(request, _geoid(lat_deg, lon_deg))


@router.post("/v1/geodesy/geoid", response_model=S.GeoidResponse, responses=S.ERRORS,
             tags=["geodesy"], openapi_extra=body_doc(S.LatLonRequest))
async def geoid_post(request: Request):
    def compute(b):
        lat, lon = as_array("lat_deg", b["lat_deg"]), as_array("lon_deg", b["lon_deg"])
        match_length(lat_deg=lat, lon_deg=lon)
        return _geoid(lat, lon)
    return await batch(request, S.LatLonRequest, ("lat_deg", "lon_deg"), compute)
