"""Request and response schemas (pydantic). Field names are envcore's names, units included."""
from __future__ import annotations

from typing import Any, Optional, Union

from pydantic import BaseModel, ConfigDict, Field

FloatOrList = Union[float, list[float]]
Vectors = Union[list[float], list[list[float]]]
EpochIn = Optional[Union[str, float, list[str], list[float]]]

EPOCH_DOC = ("ISO-8601 UTC string(s) ('2026-12-12T12:00:00Z') or Julian date(s) in `scale`; "
             "default: the environment's epoch")


class Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", strict=True)   # no bools or strings as numbers


class Open(BaseModel):
    model_config = ConfigDict(extra="allow")


class ErrorBody(BaseModel):
    type: str = Field(description="error class, e.g. InputError, OutOfDomainError, NotFound")
    detail: str = Field(description="what is wrong and how to fix it")
    field: Optional[str] = None
    index: Optional[Union[int, list[int]]] = None
    valid_range: Optional[list[Any]] = None


ERRORS = {s: {"model": ErrorBody} for s in (401, 404, 413, 415, 422, 503)}


# ----------------------------------------------------------------------------- time
class TimeRequest(Strict):
    epoch: EpochIn = Field(None, description=EPOCH_DOC)
    scale: str = Field("utc", description="time scale of numeric epochs: utc, tai, tt, ut1, tdb")
    environment: Optional[str] = None


class TimeResponse(Open):
    epoch: Union[str, list[str]]
    jd: dict[str, Union[float, list[float]]]
    jd2: dict[str, list[Union[float, list[float]]]]
    mjd_utc: Union[float, list[float]]
    tai_minus_utc_s: Union[float, list[float]]
    ut1_minus_utc_s: Union[float, list[float]]
    era_rad: Union[float, list[float]]
    gmst_rad: Union[float, list[float]]
    decimal_year: Union[float, list[float]]


# ----------------------------------------------------------------------------- frames
class TransformRequest(Strict):
    from_frame: str = Field(description="gcrs (= eci) or itrs (= ecef)")
    to_frame: str = Field(description="gcrs (= eci) or itrs (= ecef)")
    r_m: Vectors = Field(description="position(s), (3,) or (n, 3), metres")
    v_m_s: Optional[Vectors] = Field(None, description="velocity(ies), m/s (optional)")
    epoch: EpochIn = Field(None, description=EPOCH_DOC)
    scale: str = "utc"
    model: Optional[str] = Field(None, description="rotation model: iau2006 or era "
                                 "(default: the environment's)")
    environment: Optional[str] = None


class TransformResponse(Open):
    from_frame: str
    to_frame: str
    model: str
    r_m: Vectors
    v_m_s: Optional[Vectors] = None
    matrix: Optional[list[list[float]]] = None


# ----------------------------------------------------------------------------- geodesy
class GeodeticRequest(Strict):
    lat_deg: FloatOrList
    lon_deg: FloatOrList
    alt_m: FloatOrList = 0.0
    ellipsoid: Optional[str] = Field(None, description="wgs84 or grs80 (default: the "
                                     "environment's, else wgs84)")
    environment: Optional[str] = None


class EcefResponse(Open):
    r_ecef_m: Vectors


class EcefRequest(Strict):
    r_ecef_m: Vectors
    ellipsoid: Optional[str] = Field(None, description="wgs84 or grs80 (default: the "
                                     "environment's, else wgs84)")
    environment: Optional[str] = None


class GeodeticResponse(Open):
    lat_deg: FloatOrList
    lon_deg: FloatOrList
    alt_m: FloatOrList


class LatLonRequest(Strict):
    lat_deg: FloatOrList
    lon_deg: FloatOrList


class NedBasisResponse(Open):
    ned_basis: Union[list[list[float]], list[list[list[float]]]]


class GeoidResponse(Open):
    geoid_undulation_m: FloatOrList


# ----------------------------------------------------------------------------- domains
class AtmosphereRequest(Strict):
    model: Optional[str] = Field(None, description="us76, isa2, isa3, nrlmsise00, ... "
                                 "(default: the environment's)")
    alt_m: FloatOrList
    lat_deg: FloatOrList = 0.0
    lon_deg: FloatOrList = 0.0
    epoch: EpochIn = Field(None, description=EPOCH_DOC)
    scale: str = "utc"
    environment: Optional[str] = None
    options: dict[str, Union[float, int, str, bool]] = Field(
        default_factory=dict, description="model parameters, e.g. f107, f107a, ap")


class AtmosphereResponse(Open):
    model: str
    temperature_K: FloatOrList
    pressure_Pa: FloatOrList
    density_kg_m3: FloatOrList
    speed_of_sound_m_s: FloatOrList


class GravityRequest(Strict):
    model: Optional[str] = Field(None, description="point, j2, zonal6, spherical_harmonics, ...")
    r_ecef_m: Vectors
    epoch: EpochIn = Field(None, description=EPOCH_DOC)
    scale: str = "utc"
    environment: Optional[str] = None
    options: dict[str, Union[float, int, str, bool]] = Field(
        default_factory=dict, description="model parameters, e.g. degree")


class GravityResponse(Open):
    model: str
    acceleration_m_s2: Vectors
    acceleration_ned_m_s2: Vectors


class MagneticRequest(Strict):
    model: Optional[str] = Field(None, description="wmm2010, wmm2015, wmm2020, wmm2025")
    lat_deg: FloatOrList
    lon_deg: FloatOrList
    alt_m: FloatOrList = 0.0
    epoch: EpochIn = Field(None, description=EPOCH_DOC)
    scale: str = "utc"
    environment: Optional[str] = None
    options: dict[str, Union[float, int, str, bool]] = Field(
        default_factory=dict, description="model parameters, e.g. allow_extrapolation")


class MagneticResponse(Open):
    model: str
    north_nT: FloatOrList
    east_nT: FloatOrList
    down_nT: FloatOrList


class EphemerisRequest(Strict):
    body: str = Field(description="sun or moon")
    epoch: EpochIn = Field(None, description=EPOCH_DOC)
    scale: str = "utc"
    source: Optional[str] = Field(None, description="analytic or de405 (default: the "
                                  "environment's)")
    frame: str = Field("eci", description="eci (GCRS) or ecef (ITRS)")
    environment: Optional[str] = None


class EphemerisResponse(Open):
    body: str
    source: str
    frame: str
    position_m: Vectors


# ----------------------------------------------------------------------------- environments
class EnvironmentConfig(Open):
    """An environment configuration (shared/DESIGN.md section 4); every key but `name` has a
    default. See GET /v1/environments/default for the complete default document."""
    name: str = Field(description="letters, digits, '.', '_', '-' (1-64 characters)")
    description: Optional[str] = None
    planet: Optional[str] = None
    epoch: Optional[str] = None
    rotation: Optional[str] = None
    ellipsoid: Optional[str] = None
    gravity: Optional[Union[str, dict[str, Any]]] = None
    atmosphere: Optional[Union[str, dict[str, Any]]] = None
    wind: Optional[dict[str, Any]] = None
    magnetic: Optional[Union[str, dict[str, Any]]] = None
    ephemeris: Optional[Union[str, dict[str, Any]]] = None


class EnvironmentSummary(BaseModel):
    name: str
    description: str = ""


class EnvironmentList(BaseModel):
    environments: list[EnvironmentSummary]


class Deleted(BaseModel):
    deleted: str


class SampleRequest(Strict):
    t: Optional[FloatOrList] = Field(None, description="seconds since the environment's epoch")
    epoch: EpochIn = Field(None, description="absolute epoch(s) instead of t")
    scale: str = "utc"
    r_ecef_m: Optional[Vectors] = Field(None, description="ECEF position(s), m")
    v_ecef_m_s: Optional[Vectors] = Field(None, description="ECEF velocity(ies), m/s")
    lat_deg: Optional[FloatOrList] = Field(None, description="instead of r_ecef_m")
    lon_deg: Optional[FloatOrList] = None
    alt_m: Optional[FloatOrList] = None
    include: Optional[list[str]] = Field(None, description="fields to compute: geodetic, "
                                         "atmosphere, wind, gravity, magnetic, ephemeris, "
                                         "shadow (default all)")
    vehicle: Optional[str] = Field(None, description="vehicle id: steps its turbulence "
                                   "(stateful per vehicle, in the order of the points)")


class SampleResponse(Open):
    environment: str
    epoch: Union[str, list[str]]
    r_ecef_m: Vectors
    v_ecef_m_s: Vectors
    lat_deg: FloatOrList
    lon_deg: FloatOrList
    alt_m: FloatOrList
    alt_msl_m: Optional[FloatOrList] = None
    atmosphere: Optional[dict[str, Any]] = None
    wind_ned_m_s: Optional[Vectors] = None
    turbulence_ned_m_s: Optional[Vectors] = None
    gravity_ecef_m_s2: Optional[Vectors] = None
    gravity_ned_m_s2: Optional[Vectors] = None
    magnetic: Optional[dict[str, Any]] = None
    sun_ecef_m: Optional[Vectors] = None
    moon_ecef_m: Optional[Vectors] = None
    sun_eci_m: Optional[Vectors] = None
    moon_eci_m: Optional[Vectors] = None
    shadow_factor: Optional[FloatOrList] = None


# ----------------------------------------------------------------------------- meta
class Health(BaseModel):
    status: str


class Ready(Open):
    status: str
    environments: int
    domains: dict[str, bool]


class Catalogue(Open):
    domains: dict[str, Any]
    unavailable: dict[str, str]


# ----------------------------------------------------------------------------- wind, effects
class WindRequest(Strict):
    model: Optional[str] = Field(None, description="mean wind: none, constant, log-profile, "
                                 "table (default: the environment's)")
    alt_m: FloatOrList
    lat_deg: FloatOrList = 0.0
    lon_deg: FloatOrList = 0.0
    epoch: EpochIn = Field(None, description=EPOCH_DOC)
    scale: str = "utc"
    environment: Optional[str] = None
    options: dict[str, Any] = Field(default_factory=dict,
                                    description="model parameters, e.g. speed_ref_m_s")


class WindResponse(Open):
    model: str
    wind_ned_m_s: Vectors
    speed_m_s: FloatOrList
    direction_from_deg: FloatOrList


class ShadowRequest(Strict):
    r_eci_m: Vectors = Field(description="geocentric GCRS position(s), m")
    epoch: EpochIn = Field(None, description=EPOCH_DOC)
    scale: str = "utc"
    model: str = Field("conical", description="conical or cylindrical")
    occulters: list[str] = Field(["earth", "moon"], description="earth and/or moon")
    environment: Optional[str] = None


class ShadowResponse(Open):
    model: str
    shadow_factor: FloatOrList


class SrpRequest(Strict):
    r_eci_m: Vectors = Field(description="geocentric GCRS position(s), m")
    epoch: EpochIn = Field(None, description=EPOCH_DOC)
    scale: str = "utc"
    model: str = Field("cannonball", description="cannonball or flat_plate")
    area_m2: float = 1.0
    cr: float = 1.3
    normal: Optional[Vectors] = Field(None, description="plate normal (ECI), flat_plate")
    reflectivity: float = 0.3
    two_sided: bool = True
    mass_kg: Optional[float] = None
    shadow: Optional[str] = Field("conical", description="conical, cylindrical or null")
    environment: Optional[str] = None


class SrpResponse(Open):
    model: str
    force_N: Vectors
    shadow_factor: FloatOrList


class DragRequest(Strict):
    r_m: Vectors = Field(description="position(s), m, in `frame`")
    v_m_s: Vectors = Field(description="velocity(ies), m/s, in `frame` (ECEF: over the Earth)")
    epoch: EpochIn = Field(None, description=EPOCH_DOC)
    scale: str = "utc"
    frame: str = Field("eci", description="eci (GCRS) or ecef (ITRS)")
    cd: float = 2.2
    area_m2: float = 1.0
    mass_kg: Optional[float] = None
    density_kg_m3: Optional[FloatOrList] = Field(None, description="instead of the model")
    atmosphere: Optional[str] = Field(None, description="atmosphere model (default: the "
                                      "environment's)")
    environment: Optional[str] = None


class DragResponse(Open):
    force_N: Vectors
    density_kg_m3: FloatOrList
    dynamic_pressure_Pa: FloatOrList


class GravityGradientRequest(Strict):
    inertia_kg_m2: Union[list[list[float]], list[list[list[float]]]] = Field(
        description="inertia tensor(s) about the centre of mass, body axes, (3, 3) or (n, 3, 3)")
    r_m: Vectors = Field(description="position(s) of the centre of mass, m (ECEF unless "
                         "model=point)")
    dcm_body_from_frame: Optional[Union[list[list[float]], list[list[list[float]]]]] = None
    model: str = Field("point", description="point, or any gravity model (r in ECEF)")
    epoch: EpochIn = Field(None, description=EPOCH_DOC)
    scale: str = "utc"
    environment: Optional[str] = None


class GravityGradientResponse(Open):
    model: str
    torque_N_m: Vectors


class TleRequest(Strict):
    line1: Optional[str] = None
    line2: Optional[str] = None
    name: Optional[str] = None
    tles: Optional[list[dict[str, str]]] = Field(None, description="several: [{line1, line2, "
                                                 "name}] instead of line1/line2")
    epoch: EpochIn = Field(None, description=EPOCH_DOC)
    scale: str = "utc"
    frame: str = Field("gcrs", description="teme, itrs (ECEF) or gcrs (ECI)")
    environment: Optional[str] = None


class TleResponse(Open):
    frame: str
    r_m: Any = Field(description="(ntime, 3), or (nsat, ntime, 3) for several TLEs; null "
                     "where SGP4 failed")
    v_m_s: Any
    error_code: Any
