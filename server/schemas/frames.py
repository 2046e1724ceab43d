"""Schemas of /v1/time, /v1/frames and /v1/geodesy."""
from __future__ import annotations

from typing import Optional, Union

from pydantic import Field

from ._base import *  # noqa: F403 - the building blocks
from ._base import EPOCH_DOC, Open, Strict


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

