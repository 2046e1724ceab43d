"""Request and response schemas (pydantic). Field names are envcore's names, units included.

How the request schemas are bounded (what the clients and schemathesis read from the OpenAPI
document, so that generated requests reach the models):

- **shapes** are pydantic constraints, enforced where a body is parsed: a 3-vector is exactly
  3 numbers, a batch a list of 1 or more of them, ``(3, 3)`` matrices 3 rows of 3; one value
  or a batch is chosen by the value's own shape (a callable discriminator), so an error names
  the one shape that was meant;
- **ranges, names and formats** that envcore or the handlers check with their own message
  (latitude within [-90, 90], the service's position/speed/time bounds, model names - an
  unknown one is a 404 listing the valid names -, frames, scales, TLE columns, effect
  parameters) are documented only (``doc(...)``): the answer keeps that message, with the
  field, index and valid range. tests/server/test_schema_bounds.py checks that each one is
  enforced, as schemathesis' negative cases do;
- **batch sizes** (``maxItems``) are the point limit, answered 413 by the handlers; the served
  document carries the configured ENVCORE_MAX_POINTS (``LIMIT_KEY`` marks where).
"""
from __future__ import annotations

from typing import Annotated, Any, Optional, Union

from pydantic import BaseModel, ConfigDict, Discriminator, Field, Tag

import envcore.atmosphere
import envcore.effects.shadow
import envcore.effects.srp
import envcore.ephemeris
import envcore.gravity
import envcore.magnetic
import envcore.orbits.tle
import envcore.wind
from envcore import environment as _environment
from envcore import geodesy, rotation
from envcore.timescales import SCALES

# the service's bounds on vectors and time offsets (checked by common.check_bounds)
from .common import POSITION_LIMIT_M, SPEED_LIMIT_M_S, TIME_OFFSET_LIMIT_S
from .settings import Settings

# Response fields (anything the models answer).
FloatOrList = Union[float, list[float]]
Vectors = Union[list[float], list[list[float]]]

EPOCH_DOC = ("ISO-8601 UTC string(s) ('2026-12-12T12:00:00Z') or Julian date(s) in `scale`; "
             "default: the environment's epoch")
EPOCH_EXAMPLE = "2026-12-12T12:00:00Z"

# ----------------------------------------------------------------------- request constraints
MAX_POINTS = Settings.max_points   # the default (the committed document's)
LIMIT_KEY = "x-envcore-limit"   # marks a maxItems that is ENVCORE_MAX_POINTS in the served doc

# model and option names, from envcore's registries
ATMOSPHERE_MODELS = list(envcore.atmosphere.MODELS)
GRAVITY_MODELS = list(envcore.gravity.MODELS)
MAGNETIC_MODELS = list(envcore.magnetic.MODELS)
WIND_MODELS = list(envcore.wind.MODELS)
TURBULENCE_MODELS = ["none", *envcore.wind.TURBULENCE]
EPHEMERIS_SOURCES = list(envcore.ephemeris.MODELS)
BODIES = list(envcore.ephemeris.BODIES)
ROTATION_MODELS = list(rotation.MODELS)
SHADOW_MODELS = list(envcore.effects.shadow.MODELS)
OCCULTERS = list(envcore.effects.shadow.OCCULTERS)
SRP_MODELS = list(envcore.effects.srp.MODELS)
TLE_FRAMES = list(envcore.orbits.tle.FRAMES)
ELLIPSOIDS = list(geodesy.ELLIPSOIDS)
FRAMES = ["gcrs", "eci", "itrs", "ecef"]          # server/routers/basics.py _FRAMES
SAMPLE_FIELDS = list(_environment.FIELDS)


def _options(*registries) -> list:
    return sorted({p.name for reg in registries for info in reg.values()
                   for p in getattr(info, "parameters", ())})


def doc(**schema):
    """A Field documenting ``schema`` (enforced by the handlers, not by pydantic)."""
    return Field(json_schema_extra=schema)


def names(values, **more):
    """A string that is one of ``values`` (documented; the handlers answer others)."""
    return Annotated[str, doc(enum=list(values), **more)]


def _points_max() -> dict:
    return {"maxItems": MAX_POINTS, LIMIT_KEY: "ENVCORE_MAX_POINTS"}


def _one_or_many(value) -> str:
    return "many" if isinstance(value, list) else "one"


def _vector_or_vectors(value) -> str:
    return "many" if isinstance(value, list) and value and isinstance(value[0], list) else "one"


def numbers(lo: float | None = None, hi: float | None = None):
    """One number or a batch of them (1-d, up to the point limit); [lo, hi] documented."""
    bounds = {k: v for k, v in (("minimum", lo), ("maximum", hi)) if v is not None}
    item = Annotated[float, doc(**bounds)] if bounds else float
    batch = Annotated[list[item], Field(json_schema_extra=_points_max())]
    return Annotated[Union[Annotated[item, Tag("one")], Annotated[batch, Tag("many")]],
                     Discriminator(_one_or_many)]


def _vec3(limit: float | None):
    item = Annotated[float, doc(minimum=-limit, maximum=limit)] if limit else float
    return Annotated[list[item], Field(min_length=3, max_length=3)]


def vectors(limit: float | None = None):
    """One 3-vector [x, y, z] or a batch [[x, y, z], ...] (1 to the point limit); components
    within [-limit, limit] documented."""
    one = _vec3(limit)
    batch = Annotated[list[one], Field(min_length=1, json_schema_extra=_points_max())]
    return Annotated[Union[Annotated[one, Tag("one")], Annotated[batch, Tag("many")]],
                     Discriminator(_vector_or_vectors)]


def matrices():
    """One 3x3 matrix (3 rows of 3 numbers) or a batch of them."""
    one = Annotated[list[_vec3(None)], Field(min_length=3, max_length=3)]
    batch = Annotated[list[one], Field(min_length=1, json_schema_extra=_points_max())]
    return Annotated[Union[Annotated[one, Tag("one")], Annotated[batch, Tag("many")]],
                     Discriminator(lambda v: "many" if isinstance(v, list) and v and
                                   isinstance(v[0], list) and v[0] and
                                   isinstance(v[0][0], list) else "one")]


Position = vectors(POSITION_LIMIT_M)
Velocity = vectors(SPEED_LIMIT_M_S)
Latitude = numbers(-90.0, 90.0)
Numbers = numbers()
EpochIn = Optional[Union[
    Annotated[str, doc(examples=[EPOCH_EXAMPLE])], float,
    Annotated[list[str], Field(json_schema_extra=_points_max())],
    Annotated[list[float], Field(json_schema_extra=_points_max())]]]
Scale = names(SCALES)
ENV_NAME_PATTERN = _environment.NAME_RE.pattern
ENV_NAME = doc(pattern=ENV_NAME_PATTERN, examples=["default"])
EnvName = Optional[Annotated[str, ENV_NAME]]


def options_field(description: str, *registries):
    """Model options: names from the registries (documented; each model takes its own)."""
    return Field(default_factory=dict, description=description,
                 json_schema_extra={"propertyNames": {"enum": _options(*registries)}})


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
    scale: Scale = Field("utc", description="time scale of numeric epochs: utc, tai, tt, ut1, tdb")
    environment: EnvName = None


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
    from_frame: names(FRAMES) = Field(description="gcrs (= eci) or itrs (= ecef)")
    to_frame: names(FRAMES) = Field(description="gcrs (= eci) or itrs (= ecef)")
    r_m: Position = Field(description="position(s), (3,) or (n, 3), metres")
    v_m_s: Optional[Velocity] = Field(None, description="velocity(ies), m/s (optional)")
    epoch: EpochIn = Field(None, description=EPOCH_DOC)
    scale: Scale = "utc"
    model: Optional[names(ROTATION_MODELS)] = Field(
        None, description="rotation model: iau2006 or era (default: the environment's)")
    environment: EnvName = None


class TransformResponse(Open):
    from_frame: str
    to_frame: str
    model: str
    r_m: Vectors
    v_m_s: Optional[Vectors] = None
    matrix: Optional[list[list[float]]] = None


# ----------------------------------------------------------------------------- geodesy
class GeodeticRequest(Strict):
    lat_deg: Latitude
    lon_deg: Numbers
    alt_m: Numbers = 0.0
    ellipsoid: Optional[names(ELLIPSOIDS)] = Field(None, description="wgs84 or grs80 (default: "
                                                   "the environment's, else wgs84)")
    environment: EnvName = None


class EcefResponse(Open):
    r_ecef_m: Vectors


class EcefRequest(Strict):
    r_ecef_m: Position
    ellipsoid: Optional[names(ELLIPSOIDS)] = Field(None, description="wgs84 or grs80 (default: "
                                                   "the environment's, else wgs84)")
    environment: EnvName = None


class GeodeticResponse(Open):
    lat_deg: FloatOrList
    lon_deg: FloatOrList
    alt_m: FloatOrList


class LatLonRequest(Strict):
    lat_deg: Latitude
    lon_deg: Numbers


class NedBasisResponse(Open):
    ned_basis: Union[list[list[float]], list[list[list[float]]]]


class GeoidResponse(Open):
    geoid_undulation_m: FloatOrList


# ----------------------------------------------------------------------------- domains
class AtmosphereRequest(Strict):
    model: Optional[names(ATMOSPHERE_MODELS)] = Field(
        None, description="us76, isa2, isa3, nrlmsise00, ... (default: the environment's)")
    alt_m: Numbers
    lat_deg: Latitude = 0.0
    lon_deg: Numbers = 0.0
    epoch: EpochIn = Field(None, description=EPOCH_DOC)
    scale: Scale = "utc"
    environment: EnvName = None
    options: dict[str, Union[float, int, str, bool]] = options_field(
        "model parameters, e.g. f107, f107a, ap", envcore.atmosphere.MODELS)


class AtmosphereResponse(Open):
    model: str
    temperature_K: FloatOrList
    pressure_Pa: FloatOrList
    density_kg_m3: FloatOrList
    speed_of_sound_m_s: FloatOrList


class GravityRequest(Strict):
    model: Optional[names(GRAVITY_MODELS)] = Field(
        None, description="point, j2, zonal6, spherical_harmonics, ...")
    r_ecef_m: Position
    epoch: EpochIn = Field(None, description=EPOCH_DOC)
    scale: Scale = "utc"
    environment: EnvName = None
    options: dict[str, Union[float, int, str, bool]] = options_field(
        "model parameters, e.g. degree", envcore.gravity.MODELS)


class GravityResponse(Open):
    model: str
    acceleration_m_s2: Vectors
    acceleration_ned_m_s2: Vectors


class MagneticRequest(Strict):
    model: Optional[names(MAGNETIC_MODELS)] = Field(
        None, description="wmm2010, wmm2015, wmm2020, wmm2025")
    lat_deg: Latitude
    lon_deg: Numbers
    alt_m: Numbers = 0.0
    epoch: EpochIn = Field(None, description=EPOCH_DOC)
    scale: Scale = "utc"
    environment: EnvName = None
    options: dict[str, Union[float, int, str, bool]] = options_field(
        "model parameters, e.g. allow_extrapolation", envcore.magnetic.MODELS)


class MagneticResponse(Open):
    model: str
    north_nT: FloatOrList
    east_nT: FloatOrList
    down_nT: FloatOrList


class EphemerisRequest(Strict):
    body: names(BODIES) = Field(description="sun or moon")
    epoch: EpochIn = Field(None, description=EPOCH_DOC)
    scale: Scale = "utc"
    source: Optional[names(EPHEMERIS_SOURCES)] = Field(
        None, description="analytic or de405 (default: the environment's)")
    frame: names(("eci", "ecef")) = Field("eci", description="eci (GCRS) or ecef (ITRS)")
    environment: EnvName = None


class EphemerisResponse(Open):
    body: str
    source: str
    frame: str
    position_m: Vectors


# ----------------------------------------------------------------------------- environments
_D = _environment.DEFAULTS
_SK = _environment._SECTION_KEYS


def _section(title: str, keys: set, *registries, **fields):
    """A section object of an environment configuration: its own keys and the options of its
    models (documented: ``envcore.environment.validate_config`` checks them)."""
    extra = {"propertyNames": {"enum": sorted(set(keys) | set(_options(*registries)))}}
    return type(title, (Open,), {"__annotations__": {k: v[0] for k, v in fields.items()},
                                 "model_config": ConfigDict(extra="allow",
                                                            json_schema_extra=extra),
                                 **{k: v[1] for k, v in fields.items()}})


GravitySection = _section(
    "GravitySection", _SK["gravity"], envcore.gravity.MODELS,
    model=(names(GRAVITY_MODELS), Field(_D["gravity"]["model"])),
    third_bodies=(list[names(BODIES)], Field(default_factory=list)),
    ephemeris=(names(EPHEMERIS_SOURCES), Field(_D["gravity"]["ephemeris"])))
AtmosphereSection = _section(
    "AtmosphereSection", _SK["atmosphere"], envcore.atmosphere.MODELS,
    model=(names(ATMOSPHERE_MODELS), Field(_D["atmosphere"]["model"])),
    geoid=(bool, Field(_D["atmosphere"]["geoid"])),
    above_top=(names(("vacuum", "error")), Field(_D["atmosphere"]["above_top"])))
WindSection = _section(
    "WindSection", _SK["wind"], envcore.wind.MODELS, envcore.wind.TURBULENCE,
    mean=(names(WIND_MODELS), Field(_D["wind"]["mean"])),
    turbulence=(names(TURBULENCE_MODELS), Field(_D["wind"]["turbulence"])),
    seed=(Annotated[int, doc(minimum=0)], Field(_D["wind"]["seed"])))
MagneticSection = _section(
    "MagneticSection", _SK["magnetic"], envcore.magnetic.MODELS,
    model=(names(MAGNETIC_MODELS), Field(_D["magnetic"]["model"])),
    above_top=(names(("extrapolate", "error")), Field(_D["magnetic"]["above_top"])))
EphemerisSection = _section(
    "EphemerisSection", _SK["ephemeris"], envcore.ephemeris.MODELS,
    source=(names(EPHEMERIS_SOURCES), Field(_D["ephemeris"]["source"])))


class EnvironmentConfig(Open):
    """An environment configuration (shared/DESIGN.md section 4); every key but `name` has a
    default. See GET /v1/environments/default for the complete default document. A section
    is an object of its model and that model's options (see /v1/models), or just the model's
    name. Checked by envcore.environment.validate_config (422 naming the key)."""
    model_config = ConfigDict(extra="forbid")
    name: Annotated[str, doc(pattern=_environment.NAME_RE.pattern)] = Field(
        description="letters, digits, '.', '_', '-' (1-64 characters, the first a letter or "
        "digit)", examples=["ascent-2026"])
    description: str = _D["description"]
    planet: names(_environment.PLANETS) = _D["planet"]
    epoch: str = Field(_D["epoch"], description="ISO-8601 UTC", examples=[EPOCH_EXAMPLE])
    rotation: names(ROTATION_MODELS) = _D["rotation"]
    ellipsoid: names(ELLIPSOIDS) = _D["ellipsoid"]
    gravity: Union[names(GRAVITY_MODELS), GravitySection] = Field(
        default_factory=lambda: dict(_D["gravity"]))
    atmosphere: Union[names(ATMOSPHERE_MODELS), AtmosphereSection] = Field(
        default_factory=lambda: dict(_D["atmosphere"]))
    wind: WindSection = Field(default_factory=lambda: dict(_D["wind"]))
    magnetic: Union[names(MAGNETIC_MODELS), MagneticSection] = Field(
        default_factory=lambda: dict(_D["magnetic"]))
    ephemeris: Union[names(EPHEMERIS_SOURCES), EphemerisSection] = Field(
        default_factory=lambda: dict(_D["ephemeris"]))


class EnvironmentSummary(BaseModel):
    name: str
    description: str = ""


class EnvironmentList(BaseModel):
    environments: list[EnvironmentSummary]


class Deleted(BaseModel):
    deleted: str


class SampleRequest(Strict):
    # r_ecef_m, or lat_deg and lon_deg (checked by the handler; t or epoch, not both, too,
    # which the schema cannot say: a null t is no t)
    model_config = ConfigDict(json_schema_extra={
        "anyOf": [{"required": ["r_ecef_m"]}, {"required": ["lat_deg", "lon_deg"]}]})
    t: Optional[numbers(-TIME_OFFSET_LIMIT_S, TIME_OFFSET_LIMIT_S)] = Field(
        None, description="seconds since the environment's epoch")
    epoch: EpochIn = Field(None, description="absolute epoch(s) instead of t")
    scale: Scale = "utc"
    r_ecef_m: Optional[Position] = Field(None, description="ECEF position(s), m")
    v_ecef_m_s: Optional[Velocity] = Field(None, description="ECEF velocity(ies), m/s")
    lat_deg: Optional[Latitude] = Field(None, description="instead of r_ecef_m")
    lon_deg: Optional[Numbers] = None
    alt_m: Optional[Numbers] = None
    include: Optional[list[names(SAMPLE_FIELDS)]] = Field(
        None, description="fields to compute: geodetic, atmosphere, wind, gravity, magnetic, "
        "ephemeris, shadow (default all)")
    vehicle: Optional[Annotated[str, doc(minLength=1, maxLength=128)]] = Field(
        None, description="vehicle id: steps its turbulence (stateful per vehicle, in the "
        "order of the points)")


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
    model: Optional[names(WIND_MODELS)] = Field(
        None, description="mean wind: none, constant, log-profile, table (default: the "
        "environment's)")
    alt_m: Numbers
    lat_deg: Latitude = 0.0
    lon_deg: Numbers = 0.0
    epoch: EpochIn = Field(None, description=EPOCH_DOC)
    scale: Scale = "utc"
    environment: EnvName = None
    options: dict[str, Any] = options_field("model parameters, e.g. speed_ref_m_s",
                                            envcore.wind.MODELS)


class WindResponse(Open):
    model: str
    wind_ned_m_s: Vectors
    speed_m_s: FloatOrList
    direction_from_deg: FloatOrList


class ShadowRequest(Strict):
    r_eci_m: Position = Field(description="geocentric GCRS position(s), m, outside the Earth")
    epoch: EpochIn = Field(None, description=EPOCH_DOC)
    scale: Scale = "utc"
    model: names(SHADOW_MODELS) = Field("conical", description="conical or cylindrical")
    occulters: list[names(OCCULTERS)] = Field(["earth", "moon"], description="earth and/or moon")
    environment: EnvName = None


class ShadowResponse(Open):
    model: str
    shadow_factor: FloatOrList


class SrpRequest(Strict):
    r_eci_m: Position = Field(description="geocentric GCRS position(s), m, outside the Earth")
    epoch: EpochIn = Field(None, description=EPOCH_DOC)
    scale: Scale = "utc"
    model: names(SRP_MODELS) = Field("cannonball", description="cannonball or flat_plate")
    area_m2: Annotated[float, doc(minimum=0.0)] = 1.0
    cr: Annotated[float, doc(minimum=0.0, maximum=2.0)] = 1.3
    normal: Optional[vectors()] = Field(None, description="plate normal (ECI), flat_plate")
    reflectivity: Annotated[float, doc(minimum=0.0, maximum=1.0)] = 0.3
    two_sided: bool = True
    mass_kg: Optional[Annotated[float, doc(minimum=1e-12)]] = None
    shadow: Optional[names(SHADOW_MODELS)] = Field("conical",
                                                   description="conical, cylindrical or null")
    environment: EnvName = None


class SrpResponse(Open):
    model: str
    force_N: Vectors
    shadow_factor: FloatOrList


class DragRequest(Strict):
    r_m: Position = Field(description="position(s), m, in `frame`, outside the Earth")
    v_m_s: Velocity = Field(description="velocity(ies), m/s, in `frame` (ECEF: over the Earth)")
    epoch: EpochIn = Field(None, description=EPOCH_DOC)
    scale: Scale = "utc"
    frame: names(("eci", "ecef")) = Field("eci", description="eci (GCRS) or ecef (ITRS)")
    cd: Annotated[float, doc(minimum=0.0)] = 2.2
    area_m2: Annotated[float, doc(minimum=0.0)] = 1.0
    mass_kg: Optional[Annotated[float, doc(minimum=1e-12)]] = None
    density_kg_m3: Optional[numbers(0.0)] = Field(None, description="instead of the model")
    atmosphere: Optional[names(ATMOSPHERE_MODELS)] = Field(
        None, description="atmosphere model (default: the environment's)")
    environment: EnvName = None


class DragResponse(Open):
    force_N: Vectors
    density_kg_m3: FloatOrList
    dynamic_pressure_Pa: FloatOrList


class GravityGradientRequest(Strict):
    inertia_kg_m2: matrices() = Field(
        description="inertia tensor(s) about the centre of mass, body axes, (3, 3) or (n, 3, 3)")
    r_m: Position = Field(description="position(s) of the centre of mass, m (ECEF unless "
                          "model=point), outside the Earth")
    dcm_body_from_frame: Optional[matrices()] = None
    model: names(GRAVITY_MODELS) = Field("point", description="point, or any gravity model (r "
                                         "in ECEF)")
    epoch: EpochIn = Field(None, description=EPOCH_DOC)
    scale: Scale = "utc"
    environment: EnvName = None


class GravityGradientResponse(Open):
    model: str
    torque_N_m: Vectors


# TLE lines in the fixed columns of Spacetrack Report #3 (what envcore.orbits.tle.parse and
# SGP4 read); column 69, the checksum, may be left out (then it is not checked).
TLE_LINE1_PATTERN = (r"^1 [0-9A-Z ][0-9 ]{3}[0-9][UCS ] [0-9A-Z ]{8} [0-9]{5}\.[0-9]{8} "
                     r"[-+ ]\.[0-9]{8} [-+ ][0-9]{5}[-+ ][0-9] [-+ ][0-9]{5}[-+ ][0-9] [0-9 ] "
                     r"[0-9 ]{4}[0-9]?\s*$")
TLE_LINE2_PATTERN = (r"^2 [0-9A-Z ][0-9 ]{3}[0-9] [ 0-9]{3}\.[0-9]{4} [ 0-9]{3}\.[0-9]{4} "
                     r"[0-9]{7} [ 0-9]{3}\.[0-9]{4} [ 0-9]{3}\.[0-9]{4} [ 0-9]{2}\.[0-9]{8}"
                     r"[ 0-9]{5}[0-9]?\s*$")
TLE_EXAMPLE = ("1 25544U 98067A   08264.51782528 -.00002182  00000-0 -11606-4 0  2927",
               "2 25544  51.6416 247.4627 0006703 130.5360 325.0288 15.72125391563537")
TLE_LINE1_DOC = {"type": "string", "pattern": TLE_LINE1_PATTERN, "examples": [TLE_EXAMPLE[0]]}
TLE_LINE2_DOC = {"type": "string", "pattern": TLE_LINE2_PATTERN, "examples": [TLE_EXAMPLE[1]]}
TleLine1 = Annotated[str, doc(pattern=TLE_LINE1_PATTERN, examples=[TLE_EXAMPLE[0]])]
TleLine2 = Annotated[str, doc(pattern=TLE_LINE2_PATTERN, examples=[TLE_EXAMPLE[1]])]
MAX_TLES = 1000                 # TLEs per request (413 above)


class TleRequest(Strict):
    # line1 and line2, or tles (checked by the handler)
    model_config = ConfigDict(json_schema_extra={
        "anyOf": [{"required": ["line1", "line2"]}, {"required": ["tles"]}]})
    line1: Optional[TleLine1] = None
    line2: Optional[TleLine2] = None
    name: Optional[str] = None
    tles: Optional[Annotated[list[Annotated[dict[str, str], doc(
        properties={"line1": TLE_LINE1_DOC, "line2": TLE_LINE2_DOC, "name": {"type": "string"}},
        required=["line1", "line2"])]], doc(maxItems=MAX_TLES)]] = Field(
        None, description=f"several (at most {MAX_TLES}): [{{line1, line2, name}}] instead of "
        "line1/line2")
    epoch: EpochIn = Field(None, description=EPOCH_DOC)
    scale: Scale = "utc"
    frame: names(TLE_FRAMES) = Field("gcrs", description="teme, itrs (ECEF) or gcrs (ECI)")
    environment: EnvName = None


class TleResponse(Open):
    frame: str
    r_m: Any = Field(description="(ntime, 3), or (nsat, ntime, 3) for several TLEs; null "
                     "where SGP4 failed")
    v_m_s: Any
    error_code: Any
