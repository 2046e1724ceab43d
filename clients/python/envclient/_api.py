"""The endpoints, once: each method builds a request; Client runs it, AsyncClient awaits it."""
from __future__ import annotations

from typing import Any

import numpy as np

from ._codec import vec


class ServiceError(RuntimeError):
    """An error answer of the service: ``status`` and the body's type, detail, field, index,
    valid_range."""

    def __init__(self, status: int, body: dict):
        self.status = status
        self.body = body
        self.type = body.get("type")
        self.detail = body.get("detail")
        self.field = body.get("field")
        self.index = body.get("index")
        self.valid_range = body.get("valid_range")
        super().__init__(f"{status} {self.type}: {self.detail}")


class Call:
    """One request: method, path, query parameters or body, and whether to use msgpack."""
    __slots__ = ("method", "path", "params", "body", "binary")

    def __init__(self, method, path, params=None, body=None, binary=False):
        self.method, self.path, self.params, self.body, self.binary = (method, path, params,
                                                                       body, binary)


def _scalar(x) -> bool:
    return x is None or isinstance(x, (str, int, float, np.generic)) or (
        isinstance(x, np.ndarray) and x.ndim == 0)


def _one_vector(x) -> bool:
    return x is None or np.ndim(x) == 1


def _q(**kw) -> dict:
    out = {}
    for k, v in kw.items():
        if v is None:
            continue
        if isinstance(v, bool):
            out[k] = "true" if v else "false"
        elif isinstance(v, np.generic):
            out[k] = v.item()
        else:
            out[k] = v
    return out


def _b(**kw) -> dict:
    return {k: (np.asarray(v, dtype=float) if isinstance(v, (list, tuple)) and v and
                not isinstance(v[0], str) else v)
            for k, v in kw.items() if v is not None}


class Api:
    """Every endpoint of the service. Scalars go as one GET; arrays as a POST batch (msgpack
    when ``binary`` is true, or automatically from ``binary_threshold`` points)."""

    binary_threshold = 2000

    def _call(self, call: Call) -> Any:   # pragma: no cover - implemented by the clients
        raise NotImplementedError

    def _bin(self, binary, *arrays) -> bool:
        if binary is not None:
            return bool(binary)
        n = max((np.size(a) for a in arrays if a is not None), default=0)
        return n >= self.binary_threshold

    # ------------------------------------------------------------------ service
    def health(self):
        return self._call(Call("GET", "/healthz"))

    def ready(self):
        return self._call(Call("GET", "/readyz"))

    def models(self, domain: str | None = None, name: str | None = None):
        path = "/v1/models" + (f"/{domain}" if domain else "") + (f"/{name}" if name else "")
        return self._call(Call("GET", path))

    # ------------------------------------------------------------------ time and frames
    def time(self, epoch=None, scale: str = "utc", environment: str | None = None):
        """Every time scale of one epoch (GET) or many (POST)."""
        if _scalar(epoch):
            return self._call(Call("GET", "/v1/time", _q(epoch=epoch, scale=scale,
                                                         environment=environment)))
        ep = list(np.asarray(epoch).tolist())
        return self._call(Call("POST", "/v1/time", body=_b(epoch=ep, scale=scale,
                                                           environment=environment)))

    def transform(self, from_frame: str, to_frame: str, r_m, v_m_s=None, epoch=None,
                  model: str | None = None, scale: str = "utc", environment=None,
                  binary=None):
        if _one_vector(r_m) and _one_vector(v_m_s) and _scalar(epoch):
            return self._call(Call("GET", "/v1/frames/transform", _q(
                from_frame=from_frame, to_frame=to_frame, r_m=vec(r_m),
                v_m_s=None if v_m_s is None else vec(v_m_s), epoch=epoch, scale=scale,
                model=model, environment=environment)))
        return self._call(Call("POST", "/v1/frames/transform", body=_b(
            from_frame=from_frame, to_frame=to_frame, r_m=r_m, v_m_s=v_m_s,
            epoch=_epochs(epoch), scale=scale, model=model, environment=environment),
            binary=self._bin(binary, r_m)))

    # ------------------------------------------------------------------ geodesy
    def geodetic_to_ecef(self, lat_deg, lon_deg, alt_m=0.0, ellipsoid=None, binary=None,
                         environment=None):
        if _scalar(lat_deg) and _scalar(lon_deg) and _scalar(alt_m):
            return self._call(Call("GET", "/v1/geodesy/geodetic-to-ecef", _q(
                lat_deg=lat_deg, lon_deg=lon_deg, alt_m=alt_m, ellipsoid=ellipsoid,
                environment=environment)))
        return self._call(Call("POST", "/v1/geodesy/geodetic-to-ecef", body=_b(
            lat_deg=lat_deg, lon_deg=lon_deg, alt_m=alt_m, ellipsoid=ellipsoid,
            environment=environment), binary=self._bin(binary, lat_deg, lon_deg, alt_m)))

    def ecef_to_geodetic(self, r_ecef_m, ellipsoid=None, binary=None, environment=None):
        if _one_vector(r_ecef_m):
            return self._call(Call("GET", "/v1/geodesy/ecef-to-geodetic", _q(
                r_ecef_m=vec(r_ecef_m), ellipsoid=ellipsoid, environment=environment)))
        return self._call(Call("POST", "/v1/geodesy/ecef-to-geodetic", body=_b(
            r_ecef_m=r_ecef_m, ellipsoid=ellipsoid, environment=environment),
            binary=self._bin(binary, r_ecef_m)))

    def ned_basis(self, lat_deg, lon_deg, binary=None):
        if _scalar(lat_deg) and _scalar(lon_deg):
            return self._call(Call("GET", "/v1/geodesy/ned-basis", _q(lat_deg=lat_deg,
                                                                       lon_deg=lon_deg)))
        return self._call(Call("POST", "/v1/geodesy/ned-basis", body=_b(
            lat_deg=lat_deg, lon_deg=lon_deg), binary=self._bin(binary, lat_deg, lon_deg)))

    def geoid(self, lat_deg, lon_deg, binary=None):
        if _scalar(lat_deg) and _scalar(lon_deg):
            return self._call(Call("GET", "/v1/geodesy/geoid", _q(lat_deg=lat_deg,
                                                                   lon_deg=lon_deg)))
        return self._call(Call("POST", "/v1/geodesy/geoid", body=_b(
            lat_deg=lat_deg, lon_deg=lon_deg), binary=self._bin(binary, lat_deg, lon_deg)))

    # ------------------------------------------------------------------ models
    def atmosphere(self, alt_m, lat_deg=0.0, lon_deg=0.0, epoch=None, model=None,
                   environment=None, scale="utc", binary=None, **options):
        """Atmosphere state (temperature_K, pressure_Pa, density_kg_m3, speed_of_sound_m_s,
        ...); model options (f107, f107a, ap, ...) as keywords."""
        if _scalar(alt_m) and _scalar(lat_deg) and _scalar(lon_deg) and _scalar(epoch):
            return self._call(Call("GET", "/v1/atmosphere", _q(
                alt_m=alt_m, lat_deg=lat_deg, lon_deg=lon_deg, epoch=epoch, model=model,
                scale=scale, environment=environment, **options)))
        return self._call(Call("POST", "/v1/atmosphere", body=_b(
            alt_m=alt_m, lat_deg=lat_deg, lon_deg=lon_deg, epoch=_epochs(epoch), model=model,
            scale=scale, environment=environment, options=options or None),
            binary=self._bin(binary, alt_m, lat_deg, lon_deg)))

    def gravity(self, r_ecef_m, model=None, epoch=None, environment=None, scale="utc",
                binary=None, **options):
        """Gravitational acceleration (acceleration_m_s2 in ECEF, acceleration_ned_m_s2)."""
        if _one_vector(r_ecef_m) and _scalar(epoch):
            return self._call(Call("GET", "/v1/gravity", _q(
                r_ecef_m=vec(r_ecef_m), model=model, epoch=epoch, scale=scale,
                environment=environment, **options)))
        return self._call(Call("POST", "/v1/gravity", body=_b(
            r_ecef_m=r_ecef_m, model=model, epoch=_epochs(epoch), scale=scale,
            environment=environment, options=options or None),
            binary=self._bin(binary, r_ecef_m)))

    def magnetic(self, lat_deg, lon_deg, alt_m=0.0, epoch=None, model=None, environment=None,
                 scale="utc", binary=None):
        if _scalar(lat_deg) and _scalar(lon_deg) and _scalar(alt_m) and _scalar(epoch):
            return self._call(Call("GET", "/v1/magnetic", _q(
                lat_deg=lat_deg, lon_deg=lon_deg, alt_m=alt_m, epoch=epoch, model=model,
                scale=scale, environment=environment)))
        return self._call(Call("POST", "/v1/magnetic", body=_b(
            lat_deg=lat_deg, lon_deg=lon_deg, alt_m=alt_m, epoch=_epochs(epoch), model=model,
            scale=scale, environment=environment), binary=self._bin(binary, lat_deg, lon_deg)))

    def ephemeris(self, body: str, epoch=None, source=None, frame="eci", environment=None,
                  scale="utc"):
        if _scalar(epoch):
            return self._call(Call("GET", "/v1/ephemeris", _q(
                body=body, epoch=epoch, source=source, frame=frame, scale=scale,
                environment=environment)))
        return self._call(Call("POST", "/v1/ephemeris", body=_b(
            body=body, epoch=_epochs(epoch), source=source, frame=frame, scale=scale,
            environment=environment)))

    def wind(self, alt_m, lat_deg=0.0, lon_deg=0.0, epoch=None, model=None, environment=None,
             scale="utc", binary=None, **options):
        """Mean wind (wind_ned_m_s, speed_m_s, direction_from_deg); options as keywords."""
        if _scalar(alt_m) and _scalar(lat_deg) and _scalar(lon_deg) and _scalar(epoch):
            return self._call(Call("GET", "/v1/wind", _q(
                alt_m=alt_m, lat_deg=lat_deg, lon_deg=lon_deg, epoch=epoch, model=model,
                scale=scale, environment=environment, **options)))
        return self._call(Call("POST", "/v1/wind", body=_b(
            alt_m=alt_m, lat_deg=lat_deg, lon_deg=lon_deg, epoch=_epochs(epoch), model=model,
            scale=scale, environment=environment, options=options or None),
            binary=self._bin(binary, alt_m)))

    def shadow(self, r_eci_m, epoch=None, model="conical", environment=None, scale="utc"):
        if _one_vector(r_eci_m) and _scalar(epoch):
            return self._call(Call("GET", "/v1/effects/shadow", _q(
                r_eci_m=vec(r_eci_m), epoch=epoch, model=model, scale=scale,
                environment=environment)))
        return self._call(Call("POST", "/v1/effects/shadow", body=_b(
            r_eci_m=r_eci_m, epoch=_epochs(epoch), model=model, scale=scale,
            environment=environment)))

    def srp(self, r_eci_m, epoch=None, *, model="cannonball", area_m2=1.0, cr=1.3,
            normal=None, reflectivity=0.3, mass_kg=None, shadow="conical", environment=None):
        """Solar radiation pressure force (N, ECI) and, with mass_kg, acceleration."""
        return self._call(Call("POST", "/v1/effects/srp", body=_b(
            r_eci_m=r_eci_m, epoch=_epochs(epoch), model=model, area_m2=area_m2, cr=cr,
            normal=normal, reflectivity=reflectivity, mass_kg=mass_kg, shadow=shadow,
            environment=environment)))

    def drag(self, r_m, v_m_s, epoch=None, *, frame="eci", cd=2.2, area_m2=1.0, mass_kg=None,
             density_kg_m3=None, atmosphere=None, environment=None):
        return self._call(Call("POST", "/v1/effects/drag", body=_b(
            r_m=r_m, v_m_s=v_m_s, epoch=_epochs(epoch), frame=frame, cd=cd, area_m2=area_m2,
            mass_kg=mass_kg, density_kg_m3=density_kg_m3, atmosphere=atmosphere,
            environment=environment)))

    def gravity_gradient(self, inertia_kg_m2, r_m, dcm_body_from_frame=None, model="point",
                         epoch=None, environment=None):
        return self._call(Call("POST", "/v1/effects/gravity-gradient", body=_b(
            inertia_kg_m2=np.asarray(inertia_kg_m2, float).tolist(), r_m=r_m,
            dcm_body_from_frame=None if dcm_body_from_frame is None else
            np.asarray(dcm_body_from_frame, float).tolist(), model=model,
            epoch=_epochs(epoch), environment=environment)))

    def tle(self, line1=None, line2=None, epoch=None, *, frame="gcrs", tles=None, name=None,
            environment=None):
        """SGP4 states of one TLE (line1, line2) or several (tles=[{line1, line2}, ...])."""
        return self._call(Call("POST", "/v1/orbits/tle", body=_b(
            line1=line1, line2=line2, name=name, tles=tles, epoch=_epochs(epoch),
            frame=frame, environment=environment)))

    # ------------------------------------------------------------------ environments
    def environments(self):
        return self._call(Call("GET", "/v1/environments"))

    def environment(self, name: str):
        return self._call(Call("GET", f"/v1/environments/{name}"))

    def create_environment(self, config: dict):
        return self._call(Call("POST", "/v1/environments", body=dict(config)))

    def delete_environment(self, name: str):
        return self._call(Call("DELETE", f"/v1/environments/{name}"))

    def sample(self, environment: str = "default", r_ecef_m=None, v_ecef_m_s=None, t=None,
               epoch=None, include=None, lat_deg=None, lon_deg=None, alt_m=None, scale="utc",
               binary=None):
        """Everything a vehicle needs at one state (GET) or many (POST)."""
        path = f"/v1/environments/{environment}/sample"
        if (_one_vector(r_ecef_m) and _one_vector(v_ecef_m_s) and _scalar(t) and
                _scalar(epoch) and _scalar(lat_deg) and _scalar(lon_deg) and _scalar(alt_m)):
            return self._call(Call("GET", path, _q(
                r_ecef_m=None if r_ecef_m is None else vec(r_ecef_m),
                v_ecef_m_s=None if v_ecef_m_s is None else vec(v_ecef_m_s), t=t, epoch=epoch,
                scale=scale, lat_deg=lat_deg, lon_deg=lon_deg, alt_m=alt_m,
                include=None if include is None else ",".join(include))))
        return self._call(Call("POST", path, body=_b(
            r_ecef_m=r_ecef_m, v_ecef_m_s=v_ecef_m_s, t=t, epoch=_epochs(epoch), scale=scale,
            lat_deg=lat_deg, lon_deg=lon_deg, alt_m=alt_m,
            include=None if include is None else list(include)),
            binary=self._bin(binary, r_ecef_m, lat_deg)))


def _epochs(epoch):
    if epoch is None or isinstance(epoch, str):
        return epoch
    a = np.asarray(epoch)
    if a.dtype.kind in "US" or a.dtype == object:
        return [str(x) for x in a.ravel()]
    return a.astype(float)
