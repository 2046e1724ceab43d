"""The environment: one named, composed configuration that every vehicle shares.

``Environment(config)`` is built from a plain JSON-able dict (shared/DESIGN.md section 4); every
key has a default, so ``Environment()`` works out of the box::

    {"name": "default", "planet": "earth", "epoch": "2026-01-01T00:00:00Z",
     "rotation": "iau2006", "ellipsoid": "wgs84",
     "gravity": {"model": "j2", "degree": null, "third_bodies": [], "ephemeris": "analytic"},
     "atmosphere": {"model": "us76", "geoid": false, "above_top": "vacuum"},
     "wind": {"mean": "none", "turbulence": "none", "seed": 0},
     "magnetic": {"model": "wmm2025", "above_top": "extrapolate"},
     "ephemeris": {"source": "analytic"}}

Shorthands: ``"magnetic": "wmm2020"``, ``"atmosphere": "isa3"``, ``"gravity": "zonal6"``. The
model-specific options of a section (``f107``, ``f107a``, ``ap`` of NRLMSISE-00; ``degree`` of
spherical harmonics) are the model's registry ``parameters`` and are checked against them.

``env.at(t, r_ecef_m, v_ecef_m_s)`` answers an :class:`EnvironmentSample` with every field a
vehicle needs: geodetic position, atmosphere, mean wind and turbulence in NED, gravity in ECEF and
NED, magnetic field, Sun and Moon positions, shadow factor. ``t`` is anything ``Epoch`` accepts,
or a number: seconds since the environment's epoch. Vectorised over points; a single point
(``r_ecef_m`` of shape (3,) and a scalar ``t``) takes a fast path with plain floats, where Earth
rotation and the Sun and Moon come from cached, interpolated grid nodes (``envcore._fastframe``:
< 3e-10 rad, < 1 m from the direct functions); batches whose epochs span a few hours use the
same caches, longer spans call envcore.rotation and envcore.ephemeris directly. The one-point
path's kernels give the vectorised models' numbers: atmosphere and gravity
(``envcore._pointpath``, to 1e-15), the magnetic field (``magnetic.PointField``: the compiled
kernels on one point, bit for bit), the shadow factor (``shadow.factor_point``); the sample's
ISO epoch string is formatted from the cached UTC day (``_IsoDay``), ~50 us less per call.
``include=`` limits the sample to some fields (the others are None), e.g. a flight loop asks for
``("atmosphere", "wind", "gravity")`` only.

Policies (explicit, never silent):
- A domain whose package is not installed in this build leaves its fields None and is listed in
  ``env.unavailable``; a configuration that names a model of an installed domain is checked
  against that domain's registry (UnknownModelError listing the valid names).
- ``atmosphere.above_top = "vacuum"`` (default): points above the atmosphere model's validity
  ceiling (for ``table``, the table's last altitude) get every amount of gas 0 - pressure,
  density, effective density (NRLMSISE-00) and the number densities - and the gas's own
  properties of the ceiling: temperature, speed of sound, mean molar mass, dynamic and
  kinematic viscosity (finite, so that an orbit still samples cleanly; mu/rho has no vacuum
  value, so a Reynolds number is formed from the zero density, not from it); ``"error"``
  raises OutOfDomainError instead.
- ``magnetic.above_top = "extrapolate"`` (default): above the WMM's 850 km ceiling the model's
  internal-field potential is evaluated upward (what orbit tools do; accuracy degrades with
  external fields), never outside its 5-year span; ``"error"`` raises OutOfDomainError.
  ``b_eci_nT`` is rotated with the environment's ``rotation`` (a ``magnetic.rotation`` option
  is superseded by it).
- Turbulence is stateful per vehicle: ``at(..., vehicle="id")`` advances that vehicle's Dryden
  filter (envcore.wind.DrydenTurbulence, one stream per vehicle seeded by (seed, crc32(id)),
  so a vehicle's turbulence never depends on the other vehicles) by whole
  steps of ``dt_s`` of the vehicle's own time since its previous call (a gap of more than 16
  steps in one pass, ``DrydenTurbulence.record``, at the new call's conditions; beyond 100000
  steps the filter restarts from stationarity); calls without a
  vehicle get ``turbulence_ned_m_s = None`` (no history to continue). Different vehicles never
  share turbulence state. Wind options are the mean model's and the turbulence model's
  registry parameters (``speed_ref_m_s``, ``intensity``, ``dt_s``, ...).
"""
from __future__ import annotations

import copy
import dataclasses
import importlib
import importlib.util
import json
import math
import re
import threading
import zlib
from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np

from . import geodesy, rotation
from ._validate import as_float_array, as_vectors, vector3
from .errors import DataUnavailableError, EnvcoreError, InputError, UnknownModelError
from .registry import resolve
from .results import ResultMixin, to_jsonable
from .timescales import Epoch

NAME_RE = re.compile(r"^[A-Za-z0-9][A-Za-z0-9._-]{0,63}$")

PLANETS = ("earth",)
FIELDS = ("geodetic", "atmosphere", "wind", "gravity", "magnetic", "ephemeris", "shadow")
_ALL_FIELDS = frozenset(FIELDS)
_INCLUDE_SETS: dict = {}        # include (tuple) -> the checked set of fields

DEFAULTS: dict = {
    "name": "default",
    "description": "",
    "planet": "earth",
    "epoch": "2026-01-01T00:00:00Z",
    "rotation": "iau2006",
    "ellipsoid": "wgs84",
    "gravity": {"model": "j2", "third_bodies": [], "ephemeris": "analytic"},
    "atmosphere": {"model": "us76", "geoid": False, "above_top": "vacuum"},
    "wind": {"mean": "none", "turbulence": "none", "seed": 0},
    "magnetic": {"model": "wmm2025", "above_top": "extrapolate"},
    "ephemeris": {"source": "analytic"},
}

_SECTION_KEYS = {
    "gravity": {"model", "third_bodies", "ephemeris"},
    "atmosphere": {"model", "geoid", "above_top"},
    "wind": {"mean", "turbulence", "seed"},
    "magnetic": {"model", "above_top"},
    "ephemeris": {"source"},
}
_SHORTHAND = {"gravity": "model", "atmosphere": "model", "magnetic": "model",
              "ephemeris": "source"}
_TOP_KEYS = set(DEFAULTS)


def domain(name: str):
    """The envcore domain package ``name``, or None when this build does not have it."""
    try:
        mod = importlib.import_module(f"envcore.{name}")
    except ModuleNotFoundError as exc:
        if exc.name and (exc.name == f"envcore.{name}" or exc.name.startswith(f"envcore.{name}.")):
            return None
        raise
    if getattr(mod, "__file__", None) is None:
        return None  # an empty folder (namespace package): the domain has not landed
    return mod


def _err(msg: str, field: str, valid=None):
    return InputError(msg, field=field, valid_range=valid)


def validate_config(config: dict | None = None) -> dict:
    """The complete configuration (defaults filled in) or an InputError naming the field."""
    if config is None:
        config = {}
    if not isinstance(config, dict):
        raise _err(f"an environment configuration must be a JSON object; got "
                   f"{type(config).__name__}", "config")
    try:
        json.dumps(config, allow_nan=False)
    except (TypeError, ValueError) as exc:
        raise _err(f"an environment configuration must be plain JSON: {exc}", "config") from None
    unknown = sorted(set(config) - _TOP_KEYS)
    if unknown:
        raise _err(f"unknown configuration key {unknown[0]!r}; valid: {', '.join(DEFAULTS)}",
                   unknown[0], sorted(_TOP_KEYS))
    out = copy.deepcopy(DEFAULTS)
    for key, value in config.items():
        if key in _SECTION_KEYS:
            if isinstance(value, str) and key in _SHORTHAND:
                value = {_SHORTHAND[key]: value}
            if not isinstance(value, dict):
                raise _err(f"{key} must be an object (or a model name); got {value!r}", key)
            section = dict(out[key])
            section.update(value)
            out[key] = section
        else:
            out[key] = value
    name = out["name"]
    if not isinstance(name, str) or not NAME_RE.match(name):
        raise _err("name must be 1-64 characters of letters, digits, '.', '_' or '-', starting "
                   f"with a letter or digit; got {name!r}", "name")
    if not isinstance(out["description"], str):
        raise _err("description must be a string", "description")
    for key in ("planet", "rotation", "ellipsoid"):
        if not isinstance(out[key], str):  # a name; an object here is a type error, not a model
            raise _err(f"{key} must be a model name (a string); got {out[key]!r}", key)
    if out["planet"] not in PLANETS:
        raise _err(f"planet must be one of {', '.join(PLANETS)}; got {out['planet']!r}",
                   "planet", list(PLANETS))
    if out["rotation"] not in rotation.MODELS:
        raise UnknownModelError(f"unknown rotation model {out['rotation']!r}; valid: "
                                f"{', '.join(rotation.MODELS)}", field="rotation",
                                valid_range=list(rotation.MODELS))
    if out["ellipsoid"] not in geodesy.ELLIPSOIDS:
        raise _err(f"ellipsoid must be one of {', '.join(geodesy.ELLIPSOIDS)}; got "
                   f"{out['ellipsoid']!r}", "ellipsoid", list(geodesy.ELLIPSOIDS))
    try:
        Epoch(out["epoch"]) if isinstance(out["epoch"], str) else None
    except InputError as exc:
        raise _err(f"epoch: {exc.message}", "epoch") from None
    if not isinstance(out["epoch"], str):
        raise _err("epoch must be an ISO-8601 UTC string like '2026-01-01T00:00:00Z'", "epoch")
    _check_sections(out)
    return out


def _check_sections(out: dict) -> None:
    for section, allowed_keys in _SECTION_KEYS.items():
        sec = out[section]
        modname = _section_model_key(section)
        options = _options(sec, allowed_keys)
        if section == "wind" and domain("wind") is not None:
            _check_wind_options(options, allowed_keys, *_wind_infos(sec))
            continue
        info = _model_info(section, sec.get(modname))
        if info is None:
            continue  # a domain this build lacks: options cannot be checked yet
        resolve(info, options, field=section, domain=section, also_valid=allowed_keys)
    if out["magnetic"]["above_top"] not in ("extrapolate", "error"):
        raise _err("magnetic.above_top must be 'extrapolate' or 'error'", "magnetic.above_top",
                   ["extrapolate", "error"])
    atm = out["atmosphere"]
    if atm["above_top"] not in ("vacuum", "error"):
        raise _err("atmosphere.above_top must be 'vacuum' or 'error'", "atmosphere.above_top",
                   ["vacuum", "error"])
    if not isinstance(atm["geoid"], bool):
        raise _err("atmosphere.geoid must be true or false", "atmosphere.geoid")
    grav = out["gravity"]
    tb = grav["third_bodies"]
    if not isinstance(tb, list) or any(b not in ("sun", "moon") for b in tb):
        raise _err("gravity.third_bodies must be a list of 'sun' and/or 'moon'",
                   "gravity.third_bodies", ["sun", "moon"])
    eph_mod = domain("ephemeris")
    sources = list(eph_mod.SOURCES) if eph_mod is not None else None
    if not isinstance(grav["ephemeris"], str) or (sources and grav["ephemeris"] not in sources):
        raise _err("gravity.ephemeris (the third bodies' ephemeris) must be one of "
                   f"{', '.join(sources or ['a source name'])}; got {grav['ephemeris']!r}",
                   "gravity.ephemeris", sources)
    seed = out["wind"]["seed"]
    if not isinstance(seed, int) or isinstance(seed, bool) or seed < 0:
        raise _err("wind.seed must be a non-negative integer", "wind.seed")


_DOMAIN_OF = {"gravity": "gravity", "atmosphere": "atmosphere", "wind": "wind",
              "magnetic": "magnetic", "ephemeris": "ephemeris"}


def _section_model_key(section: str) -> str:
    return {"ephemeris": "source", "wind": "mean"}.get(section, "model")


def _check_wind_options(options: dict, allowed_keys, mean, turb) -> None:
    """A wind section's options: the mean model's parameters and the turbulence model's
    (its seed is the section's own key), each checked by registry.resolve."""
    turb_names = {p.name for p in turb.parameters} - {"seed"} if turb is not None else set()
    mean_names = {p.name for p in mean.parameters}
    rest = {k: v for k, v in options.items() if k not in turb_names}
    # the mean model's options and the unknown names (resolve names them with every valid one)
    resolve(mean, rest, field="wind", domain="wind", also_valid=set(allowed_keys) | turb_names)
    if turb is not None:
        resolve(turb, {k: v for k, v in options.items()
                       if k in turb_names and k not in mean_names},
                field="wind", domain="turbulence")


def _wind_infos(sec: dict):
    """(mean ModelInfo, turbulence ModelInfo or None) of a wind section (envcore.wind)."""
    from .registry import lookup
    mod = domain("wind")
    mean = lookup(mod.MODELS, sec.get("mean"), "wind", field="wind.mean")
    turb = sec.get("turbulence")
    if turb == "none":
        return mean, None
    try:
        return mean, lookup(mod.TURBULENCE, turb, "turbulence")
    except UnknownModelError:
        valid = ["none"] + list(mod.TURBULENCE)
        raise UnknownModelError(f"unknown turbulence model {turb!r}; valid: "
                                f"{', '.join(valid)}", field="wind.turbulence",
                                valid_range=valid) from None


def _model_info(section: str, name):
    """The registry entry of a section's model (None when the domain is not installed)."""
    if section == "wind":
        return None
    mod = domain(_DOMAIN_OF[section])
    if mod is None:
        return None
    models = getattr(mod, "MODELS", None)
    if models is None:
        return None
    from .registry import lookup
    try:
        return lookup(models, name, section)
    except UnknownModelError as exc:
        raise UnknownModelError(exc.message, field=f"{section}.{_section_model_key(section)}",
                                valid_range=exc.valid_range) from None


def _options(section: dict, fixed: set) -> dict:
    return {k: v for k, v in section.items() if k not in fixed}


# ----------------------------------------------------------------------------- the sample
@dataclass(frozen=True)
class EnvironmentSample(ResultMixin):
    """Everything a vehicle needs at one or many points (fields not asked for are None).

    Frames: ECEF is ITRS/WGS84, ECI is GCRS; NED is the local geodetic North-East-Down frame."""
    epoch: Any                      # Epoch
    r_ecef_m: Any
    v_ecef_m_s: Any
    lat_deg: Any = None
    lon_deg: Any = None
    alt_m: Any = None               # height above the ellipsoid
    alt_msl_m: Any = None           # height above the geoid (= alt_m when geoid is off)
    atmosphere: Any = None          # AtmosphereState
    wind_ned_m_s: Any = None        # mean wind
    turbulence_ned_m_s: Any = None
    gravity_ecef_m_s2: Any = None
    gravity_ned_m_s2: Any = None
    magnetic: Any = None            # MagneticField (north_nT, east_nT, down_nT, ...)
    sun_ecef_m: Any = None
    moon_ecef_m: Any = None
    sun_eci_m: Any = None
    moon_eci_m: Any = None
    shadow_factor: Any = None       # 1 = full sunlight, 0 = umbra (conical, Earth and Moon)

    def to_dict(self) -> dict:
        """Plain JSON-able dict (lists and floats); nested results as dicts."""
        out = {}
        for name, v in self.__dict__.items():
            if v is None or type(v) is float:
                out[name] = v
            elif type(v) is np.ndarray:
                out[name] = v.tolist()
            elif name == "epoch":
                out["epoch"] = _plain(_iso(v) if isinstance(v, Epoch) else v)
            elif dataclasses.is_dataclass(v):
                out[name] = {k: x if x is None or type(x) is float else _plain(x)
                             for k, x in v.__dict__.items()}
            else:
                out[name] = _plain(v)
        return out

    def __getitem__(self, key):
        kwargs = {}
        for f in dataclasses.fields(self):
            v = getattr(self, f.name)
            if isinstance(v, Epoch):
                kwargs[f.name] = v if v.shape == () else v[key]
            elif isinstance(v, ResultMixin):
                kwargs[f.name] = v[key]
            elif isinstance(v, np.ndarray) and v.ndim > 0:
                kwargs[f.name] = v[key]
            else:
                kwargs[f.name] = v
        return type(self)(**kwargs)


def _plain(v):
    """numpy -> lists/floats (the fast path of results.to_jsonable for flat values)."""
    if v is None or type(v) is float or isinstance(v, (int, str, bool, list)):
        return v
    if isinstance(v, np.ndarray):
        return v.tolist()
    if isinstance(v, np.generic):
        return v.item()
    if isinstance(v, float):
        return float(v)
    return to_jsonable(v)


def _iso(t: Epoch):
    """ISO-8601 UTC with microseconds. One epoch: through datetime64 (inside a leap second it
    reads as the next second's start), with the UTC day of the previous call kept
    (:class:`_IsoDay`); arrays: ``Epoch.iso``."""
    if t.shape == ():
        return _ISO_DAY(t)
    return t.iso(6)


def _iso_datetime64(t: Epoch) -> str:
    return str(np.datetime_as_string(np.datetime64(t.datetime64(), "us"))) + "Z"


class _IsoDay:
    """The ISO string of one epoch without ERFA on every call (a stream answers each state
    with its epoch: the leap-second table and the calendar cost ~30 us per epoch).

    Keeps the UTC day of the previous call: its start as a two-part TT Julian date and its
    date. Inside a day without a leap second UTC runs with TT, so the UTC time of day is the
    TT time elapsed since the day's start; it is rounded as ``Epoch.datetime64`` rounds (to
    the nanosecond, then down to the microsecond), which gives the same string as
    :func:`_iso_datetime64` (tested; the two differ only when an instant lies within ~1e-11 s
    of a half nanosecond just below a whole microsecond, where the last digit may differ by
    one). Other days, the first call of a day and non-default time-scale overrides take
    :func:`_iso_datetime64`."""

    def __init__(self):
        self._day = None      # (tt1, tt2 of the day's start, "YYYY-MM-DD"): replaced whole

    def __call__(self, t: Epoch) -> str:
        day = self._day
        plain = t.tai_utc_override is None
        if day is not None and plain:
            s = ((float(t._tt1) - day[0]) + (float(t._tt2) - day[1])) * 86400.0
            if 0.0 <= s < 86400.0:
                us = round(s * 1e9) // 1000
                if us < 86_400_000_000:
                    sec, frac = divmod(us, 1_000_000)
                    h, rest = divmod(sec, 3600)
                    m, sec = divmod(rest, 60)
                    return f"{day[2]}T{h:02d}:{m:02d}:{sec:02d}.{frac:06d}Z"
        iso = _iso_datetime64(t)
        if plain:
            self._remember(iso[:10])
        return iso

    def _remember(self, date: str) -> None:
        try:
            start = Epoch(date + "T00:00:00Z")
            y, mo, d = (int(x) for x in date.split("-"))
            import datetime as _dt
            nxt = _dt.date(y, mo, d) + _dt.timedelta(days=1)
            end = Epoch(nxt.isoformat() + "T00:00:00Z")
        except (EnvcoreError, ValueError, OverflowError):
            return
        if abs((end - start) - 86400.0) < 1e-6:          # no leap second in this day
            self._day = (float(start._tt1), float(start._tt2), date)


_ISO_DAY = _IsoDay()


# The one-point geodesy lives in envcore.geodesy; these names are kept for callers that still
# import them from here.
_geodetic_scalar = geodesy.ecef_to_geodetic_point
_ned_rows_scalar = geodesy.ned_rows_point
_rot3 = geodesy.rotate_point


_NUMBER = (int, float, np.floating, np.integer)


def _is_point(x) -> bool:
    """One 3-vector (a list or tuple of three numbers, or an array of shape (3,))."""
    if isinstance(x, np.ndarray):
        return x.ndim == 1
    if isinstance(x, (list, tuple)):
        if len(x) == 3:
            a, b, c = x
            if type(a) is float and type(b) is float and type(c) is float:
                return True
            if all(isinstance(q, _NUMBER) and not isinstance(q, bool) for q in x):
                return True
        return np.ndim(x) == 1
    return False


_point3 = vector3


def _vacuum(state, zero):
    """The vacuum policy on an AtmosphereState evaluated at (or below) the model's ceiling:
    ``zero(value)`` applied to every quantity that measures the amount of gas (pressure,
    density, effective density, the number densities), which are 0 in vacuum; the
    properties of the gas itself (temperature, speed of sound, mean molar mass, dynamic and
    kinematic viscosity, exospheric temperature) stay the ceiling's, so that an orbit samples
    finite values (the kinematic viscosity mu/rho has no vacuum value; a Reynolds number must
    be formed from the zero density, not from it)."""
    kwargs = {}
    for f in dataclasses.fields(state):
        val = getattr(state, f.name)
        if val is not None and _is_amount(f.name):
            val = zero(val)
        kwargs[f.name] = val if (val is None or isinstance(val, (str, float)) or np.ndim(val)
                                 ) else np.asarray(val)[()]
    return type(state)(**kwargs)


def _is_amount(name: str) -> bool:
    return (name in ("pressure_Pa", "density_kg_m3", "effective_density_kg_m3")
            or name.startswith(("density_", "number_density_")))


# --------------------------------------------------------------------------- environment
class Environment:
    """A named, validated environment; ``at(t, r_ecef_m, v_ecef_m_s)`` samples it."""

    def __init__(self, config: dict | None = None):
        self.config = validate_config(config)
        self.name = self.config["name"]
        self.epoch = Epoch(self.config["epoch"])
        self._epoch_tt = (float(self.epoch._tt1), float(self.epoch._tt2))
        self.rotation_model = self.config["rotation"]
        self.ellipsoid = geodesy.ellipsoid(self.config["ellipsoid"])
        self.unavailable: dict[str, str] = {}
        self._sessions: dict = {}     # vehicle id -> VehicleSession (at(..., vehicle=))
        self._lock = threading.Lock()
        self._setup_domains()
        from ._fastframe import FrameCache
        self._frames = FrameCache(self.rotation_model, self.config["ephemeris"]["source"])

    def __repr__(self) -> str:
        return f"Environment({self.name!r})"

    def to_dict(self) -> dict:
        return copy.deepcopy(self.config)

    # ------------------------------------------------------------------ domain set-up
    def _setup_domains(self) -> None:
        cfg = self.config
        self._atm = self._grav = self._mag = self._eph = self._wind = self._effects = None
        self._mag_point = None
        atm_mod = domain("atmosphere")
        if atm_mod is None:
            self.unavailable["atmosphere"] = "envcore.atmosphere is not part of this build"
        else:
            sec = cfg["atmosphere"]
            self._atm = (atm_mod, sec["model"], _options(sec, _SECTION_KEYS["atmosphere"]))
            self._atm_info = _model_info("atmosphere", sec["model"])
        grav_mod = domain("gravity")
        if grav_mod is None:
            self.unavailable["gravity"] = "envcore.gravity is not part of this build"
        else:
            sec = cfg["gravity"]
            self._grav = (grav_mod, sec["model"], _options(sec, _SECTION_KEYS["gravity"]))
        mag_mod = domain("magnetic")
        if mag_mod is None:
            self.unavailable["magnetic"] = "envcore.magnetic is not part of this build"
        else:
            sec = cfg["magnetic"]
            opts = _options(sec, _SECTION_KEYS["magnetic"])
            # b_eci_nT is rotated with the environment's own rotation model (the option
            # would be a second, conflicting one)
            opts.pop("rotation", None)
            self._mag = (mag_mod, sec["model"], opts, _model_info("magnetic", sec["model"]))
            point = getattr(mag_mod, "PointField", None)
            self._mag_point = (point(sec["model"], opts.get("secular_variation", True))
                               if point is not None else None)
        if cfg["gravity"]["third_bodies"]:
            info = _model_info("gravity", cfg["gravity"]["model"]) if grav_mod else None
            names = {p.name for p in getattr(info, "parameters", ())}
            if "third_bodies" not in names:
                raise DataUnavailableError("gravity.third_bodies needs envcore.gravity's "
                                           "third-body model, which this build lacks; use []",
                                           field="gravity.third_bodies")
            self._grav[2]["third_bodies"] = tuple(cfg["gravity"]["third_bodies"])
            self._grav[2]["ephemeris"] = cfg["gravity"]["ephemeris"]
        eph_mod = domain("ephemeris")
        if eph_mod is None:
            self.unavailable["ephemeris"] = "envcore.ephemeris is not part of this build"
        else:
            self._eph = (eph_mod, cfg["ephemeris"]["source"])
        wind = cfg["wind"]
        self._turb = None
        wind_mod = domain("wind")
        if wind_mod is None:
            if wind["mean"] != "none" or wind["turbulence"] != "none":
                raise DataUnavailableError("wind models need envcore.wind, which is not part "
                                           "of this build; use wind.mean = 'none'",
                                           field="wind.mean")
        else:
            mean_info, turb_info = _wind_infos(wind)
            mean_names = {p.name for p in mean_info.parameters}
            self._wind = (wind_mod, wind["mean"],
                          {k: v for k, v in wind.items() if k in mean_names})
            if turb_info is not None:
                names = {p.name for p in turb_info.parameters} - {"seed"}
                self._turb_opts = {k: v for k, v in wind.items() if k in names}
                self._turb = wind_mod.DrydenTurbulence   # checked once here:
                self._turb(0, seed=wind["seed"], **self._turb_opts)
        # plain-float kernels for one point (envcore._pointpath; None where not covered)
        from . import _pointpath
        self._atm_point = (_pointpath.atmosphere_kernel(self._atm[1], self._atm[2])
                           if self._atm is not None else None)
        self._grav_point = (_pointpath.gravity_kernel(self._grav[1], self._grav[2])
                            if self._grav is not None else None)
        self._atm_ceiling = self._atmosphere_top() if self._atm is not None else None
        self._atm_vacuum = (self._atm_ceiling is not None
                            and self.config["atmosphere"]["above_top"] == "vacuum")
        # flight_values' plain-float path (calm air, WGS84, no geoid), decided once
        fields = getattr(self._atm_point, "fields", None)
        calm = (self._wind is None or self._wind[1] == "none") and self._turb is None
        self._flight_kernels = (
            (fields, self._atm_point.lo, self._atm_point.hi, self._grav_point)
            if (fields is not None and self._grav_point is not None and calm
                and self.ellipsoid is geodesy.WGS84 and not cfg["atmosphere"]["geoid"])
            else None)
        self._shadow = None
        if domain("effects") is not None and importlib.util.find_spec("envcore.effects.shadow"):
            if self._eph is not None:
                self._shadow = importlib.import_module("envcore.effects.shadow")
            else:
                self.unavailable["shadow"] = "the shadow factor needs envcore.ephemeris"
        else:
            self.unavailable["shadow"] = "envcore.effects.shadow is not part of this build"

    # ------------------------------------------------------------------ sampling
    def epoch_at(self, t) -> Epoch:
        """An Epoch from ``t``: an Epoch, anything Epoch() accepts, or seconds since the
        environment's epoch (numbers)."""
        if isinstance(t, Epoch):
            return t
        if t is None:
            return self.epoch
        if isinstance(t, (int, float, np.floating, np.integer)) and not isinstance(t, bool):
            return self._epoch_plus(float(t))
        arr = np.asarray(t)
        if arr.dtype.kind in "fiu":
            return self.epoch + as_float_array("t", arr)
        return Epoch(t)

    def _epoch_plus(self, seconds: float) -> Epoch:
        """self.epoch + seconds for one number, in plain floats (Epoch._from_tt's
        normalisation: whole days into the first part, np.round's half-to-even as round())."""
        if not math.isfinite(seconds):
            raise InputError(f"t must be finite; got {seconds}", field="t")
        e = self.epoch
        tt2 = self._epoch_tt[1] + seconds / 86400.0
        day = round(tt2)
        obj = Epoch.__new__(Epoch)
        obj._tt1, obj._tt2 = np.array(self._epoch_tt[0] + day), np.array(tt2 - day)
        obj._cache = {}
        obj.tai_utc_override = e.tai_utc_override
        obj.dut1_override = e.dut1_override
        obj.pm_override = e.pm_override
        return obj

    def at(self, t, r_ecef_m, v_ecef_m_s=None, *, vehicle: str | None = None,
           include=None) -> EnvironmentSample:
        """Sample the environment at epoch(s) ``t`` and ECEF position(s) ``r_ecef_m`` (m) with
        ECEF velocity ``v_ecef_m_s`` (m/s, default 0: needed for turbulence). With
        ``vehicle``, that vehicle's turbulence advances (its session in this environment's
        table of sessions, see :meth:`session`)."""
        session = (self._table_session(vehicle)
                   if vehicle is not None and self._turb is not None else None)
        return self._sample(t, r_ecef_m, v_ecef_m_s, session, include)

    def session(self, vehicle: str) -> VehicleSession:
        """A new session of ``vehicle`` in this environment: its own turbulence stream
        (seeded by (seed, crc32(vehicle)), as ``at(..., vehicle=)``), independent of every
        other session and of the environment's own table of vehicles."""
        return VehicleSession(self, vehicle)

    def flight_values(self, t, r_ecef_m, v_ecef_m_s=None, *,
                      vehicle: str | None = None) -> FlightValues:
        """What a flight loop writes into its simulator each step, as plain floats: the
        atmosphere, the wind (mean + the vehicle's turbulence) and gravity of
        ``at(t, r, v, vehicle=vehicle)`` at one point, without building the sample."""
        session = (self._table_session(vehicle)
                   if vehicle is not None and self._turb is not None else None)
        return self._flight_values(t, r_ecef_m, v_ecef_m_s, session)

    def _table_session(self, vehicle) -> VehicleSession:
        """The session of ``vehicle`` in this environment's bounded table (``at(vehicle=)``)."""
        session = self._sessions.get(vehicle)
        if session is None:
            with self._lock:
                session = self._sessions.get(vehicle)
                if session is None:
                    if len(self._sessions) >= _MAX_VEHICLES:
                        raise InputError("too many vehicles with turbulence in this "
                                         f"environment ({_MAX_VEHICLES})", field="vehicle")
                    session = self._sessions[vehicle] = VehicleSession(self, vehicle)
        return session

    def _sample(self, t, r_ecef_m, v_ecef_m_s, session, include) -> EnvironmentSample:
        want = self._include(include)
        epoch = self.epoch_at(t)
        if (_is_point(r_ecef_m) and epoch.shape == ()
                and (v_ecef_m_s is None or _is_point(v_ecef_m_s))):
            return self._at_point(epoch, r_ecef_m, v_ecef_m_s, session, want)
        return self._at_array(epoch, r_ecef_m, v_ecef_m_s, session, want)

    def _flight_values(self, t, r, v, session) -> FlightValues:
        """See :meth:`flight_values`. Where the plain-float kernels cover the configuration
        (decided once, ``_flight_kernels``: calm air, WGS84, no geoid) and the point lies
        within the atmosphere kernel's range, the kernels alone; otherwise the values of
        ``at`` itself."""
        kernels = self._flight_kernels
        if kernels is not None:
            fields, lo, hi, grav = kernels
            x, y, z = float(r[0]), float(r[1]), float(r[2])
            h = geodesy.ecef_to_geodetic_point(x, y, z)[2]
            if lo <= h <= hi:
                g = grav((x, y, z))
                if g is not None:
                    f = fields(h)
                    return FlightValues(f["temperature_K"], f["pressure_Pa"],
                                        f["density_kg_m3"], f["speed_of_sound_m_s"],
                                        (0.0, 0.0, 0.0), (float(g[0]), float(g[1]), float(g[2])))
        s = self._sample(t, r, v, session, _FLIGHT_FIELDS)
        atm = s.atmosphere
        wind = [0.0, 0.0, 0.0] if s.wind_ned_m_s is None else [float(c) for c in s.wind_ned_m_s]
        if s.turbulence_ned_m_s is not None:
            wind = [wind[i] + float(s.turbulence_ned_m_s[i]) for i in range(3)]
        g = s.gravity_ecef_m_s2
        return FlightValues(float(atm.temperature_K), float(atm.pressure_Pa),
                            float(atm.density_kg_m3), float(atm.speed_of_sound_m_s),
                            tuple(wind), (float(g[0]), float(g[1]), float(g[2])))

    def _include(self, include):
        if include is None:
            return _ALL_FIELDS
        if isinstance(include, str):
            include = (include,)
        key = (tuple(include) if isinstance(include, (list, tuple))
               and all(isinstance(f, str) for f in include) else None)
        known = _INCLUDE_SETS.get(key) if key is not None else None
        if known is not None:
            return known
        bad = [f for f in include if f not in FIELDS]
        if bad:
            raise InputError(f"unknown sample field {bad[0]!r}; valid: {', '.join(FIELDS)}",
                             field="include", valid_range=list(FIELDS))
        want = frozenset(include) | {"geodetic"}
        if key is not None and len(_INCLUDE_SETS) < 256:
            _INCLUDE_SETS[key] = want
        return want

    def _at_point(self, epoch, r, v, session, want):
        x, y, z = vector3("r_ecef_m", r)
        r = np.array((x, y, z))
        v = np.zeros(3) if v is None else np.array(vector3("v_ecef_m_s", v))
        if self.ellipsoid is geodesy.WGS84:
            phi, lam, h = geodesy.ecef_to_geodetic_point(x, y, z)
            lat, lon = math.degrees(phi), math.degrees(lam)
        else:
            lat, lon, h = (float(q) for q in geodesy.ecef_to_geodetic(r, self.ellipsoid))
            phi, lam = math.radians(lat), math.radians(lon)
        ned = geodesy.ned_rows_point(phi, lam)
        rotate = geodesy.rotate_point
        return self._fill(epoch, r, v, lat, lon, h, lambda vec: rotate(ned, vec), session,
                          want, fast=True)

    def _at_array(self, epoch, r, v, session, want):
        r = as_vectors("r_ecef_m", r)
        v = np.zeros_like(r) if v is None else as_vectors("v_ecef_m_s", v)
        try:
            shape = np.broadcast_shapes(r.shape[:-1], v.shape[:-1], epoch.shape)
        except ValueError:
            raise InputError(f"shapes do not broadcast together: r_ecef_m {r.shape}, "
                             f"v_ecef_m_s {v.shape}, t {epoch.shape}", field="r_ecef_m") from None
        r = np.broadcast_to(r, shape + (3,))
        v = np.broadcast_to(v, shape + (3,))
        lat, lon, h = geodesy.ecef_to_geodetic(r, self.ellipsoid)
        lat, lon, h = np.asarray(lat), np.asarray(lon), np.asarray(h)
        basis = geodesy.ned_basis(lat, lon)
        return self._fill(epoch, r, v, lat, lon, h,
                          lambda vec: (basis @ np.asarray(vec)[..., None])[..., 0], session,
                          want)

    def _fill(self, epoch, r, v, lat, lon, h, to_ned, session, want, fast=False):
        out: dict = {"epoch": epoch, "r_ecef_m": r, "v_ecef_m_s": v,
                     "lat_deg": lat, "lon_deg": lon, "alt_m": h, "alt_msl_m": h}
        if self.config["atmosphere"]["geoid"] and ("atmosphere" in want or "wind" in want):
            out["alt_msl_m"] = h - geodesy.geoid_undulation_m(lat, lon)
        if "atmosphere" in want and self._atm is not None:
            state = (self._atmosphere_point(out["alt_msl_m"])
                     if fast and self._atm_point is not None else None)
            out["atmosphere"] = (state if state is not None
                                 else self._atmosphere(out["alt_msl_m"], lat, lon, epoch))
        if "wind" in want:
            self._wind_fields(out, epoch, lat, lon, v, to_ned, session, fast)
        if "gravity" in want and self._grav is not None:
            mod, model, opts = self._grav
            # the Earth's fields are static (envcore.gravity): the epoch enters only with
            # third bodies, and passing none skips its conversions
            g = self._grav_point(r) if fast and self._grav_point is not None else None
            if g is None:
                g = np.asarray(mod.acceleration(
                    model, r, epoch if "third_bodies" in opts else None, **opts))
            out["gravity_ecef_m_s2"] = g
            out["gravity_ned_m_s2"] = to_ned(g)
        # one point: the cached GCRS -> ITRS rotation, once for the magnetic field and the bodies
        m = (self._frames.gcrs_to_itrs(epoch) if fast and (
            ("magnetic" in want and self._mag is not None)
            or (("ephemeris" in want or "shadow" in want) and self._eph is not None)) else None)
        if "magnetic" in want and self._mag is not None:
            out["magnetic"] = self._magnetic(lat, lon, h, epoch, fast, m)
        if ("ephemeris" in want or "shadow" in want) and self._eph is not None:
            self._bodies(out, epoch, fast, m)
            if "shadow" in want and self._shadow is not None:
                # conical umbra/penumbra, Earth and Moon occulting (all positions in ECEF);
                # one point in plain floats (shadow.factor_point: the same numbers)
                if fast:
                    out["shadow_factor"] = self._shadow.factor_point(
                        r, out["sun_ecef_m"], out["moon_ecef_m"])
                else:
                    out["shadow_factor"] = self._shadow.factor(
                        r, model="conical", r_sun_m=out["sun_ecef_m"],
                        r_moon_m=out["moon_ecef_m"])
            if "ephemeris" not in want:
                for k in ("sun_ecef_m", "moon_ecef_m", "sun_eci_m", "moon_eci_m"):
                    out.pop(k)
        return EnvironmentSample(**out)

    def _wind_fields(self, out, epoch, lat, lon, v, to_ned, session, fast):
        alt = out["alt_msl_m"]
        if self._wind is None or self._wind[1] == "none":
            w = np.zeros(np.shape(alt) + (3,))   # calm air: what envcore.wind's "none" gives
        else:
            mod, model, opts = self._wind
            w = np.asarray(mod.evaluate(model, alt, lat, lon, epoch, **opts).wind_ned_m_s)
        out["wind_ned_m_s"] = w
        if self._turb is None or session is None:
            return                      # turbulence only for a named vehicle (it has a state)
        v_air = np.asarray(to_ned(v)) - w
        with session._lock:
            if fast:
                out["turbulence_ned_m_s"] = session._gust(epoch, float(alt), v_air)
            else:
                # one vehicle's states in the order given: its filter advances through them
                flat_t = epoch.ravel() if epoch.shape else None
                alts = np.broadcast_to(alt, np.shape(alt)).ravel()
                va = v_air.reshape(-1, 3)
                gust = np.empty_like(va)
                for i in range(va.shape[0]):
                    ti = flat_t[i if flat_t.size > 1 else 0] if flat_t is not None else epoch
                    gust[i] = session._gust(ti, float(alts[i]), va[i])
                out["turbulence_ned_m_s"] = gust.reshape(v_air.shape)

    def _magnetic(self, lat, lon, h, epoch, fast, m=None):
        mod, model, opts, info = self._mag
        opts = dict(opts)
        top = (info.validity.get("alt_m", (None, None))[1]
               if info is not None else None)
        dy = self._frames.decimal_year(epoch) if fast else None
        extrapolate = (self.config["magnetic"]["above_top"] == "extrapolate" and top is not None
                       and (h if fast else np.max(h)) > top
                       and not opts.get("allow_extrapolation"))
        span = info.validity.get("decimal_year") if info is not None else None
        if fast and self._mag_point is not None and (
                not extrapolate or span is None or span[0] <= dy < span[1]):
            # the compiled kernels on one point (magnetic.PointField: the same numbers as
            # mod.field); None where it does not apply, then the general call below
            f = self._mag_point(lat, lon, h, dy, rot=m.T,
                                allow_extrapolation=bool(extrapolate
                                                         or opts.get("allow_extrapolation")))
            if f is not None:
                return f
        if extrapolate:
            # Upward continuation of the internal field above the WMM's ceiling, never outside
            # its time span: check the span here, then let the model extrapolate in height.
            years = np.asarray(dy if dy is not None else epoch.decimal_year())
            if span is not None and (years.min() < span[0] or years.max() >= span[1]):
                from ._validate import check_range
                check_range("epoch", years, span[0], span[1] - 1e-12, context=model,
                            unit=" (decimal year)")
            opts["allow_extrapolation"] = True
        if fast:   # decimal year and b_eci from the caches (see envcore._fastframe)
            f = mod.field(model, lat, lon, h, decimal_year=dy, rotation=None, **opts)
            if m is None:
                m = self._frames.gcrs_to_itrs(epoch)
            return dataclasses.replace(f, b_eci_nT=m.T @ np.asarray(f.b_ecef_nT))
        m = self._frames.gcrs_to_itrs_many(epoch)
        if m is None:
            return mod.field(model, lat, lon, h, epoch, rotation=self.rotation_model, **opts)
        f = mod.field(model, lat, lon, h, epoch, rotation=None, **opts)
        return dataclasses.replace(f, b_eci_nT=np.einsum("...ji,...j->...i", m, f.b_ecef_nT))

    def _atmosphere_top(self):
        """The atmosphere model's validity ceiling (m) for the vacuum policy, or None: the
        registry's, or for ``table`` the table's own last altitude."""
        info = self._atm_info
        top = info.validity.get("alt_m", (None, None))[1] if info is not None else None
        if isinstance(top, str):        # "table": the top of the environment's own table
            k = self._atm_point
            if k is not None and getattr(k, "hi", None) is not None:
                return float(k.hi)
            try:
                from .atmosphere import table
                opts = self._atm[2]
                nodes = table.parse_table(opts["table"], mean_molar_mass_kg_kmol=opts.get(
                    "mean_molar_mass_kg_kmol", 28.9644),
                    base_pressure_Pa=opts.get("base_pressure_Pa"))
                return float(nodes[0][-1])
            except Exception:  # noqa: BLE001 - a bad table: evaluation names the error
                return None
        return None if top is None else float(top)

    def _atmosphere(self, alt, lat, lon, epoch):
        mod, model, opts = self._atm
        top = self._atm_ceiling
        if (self.config["atmosphere"]["above_top"] == "vacuum" and top is not None
                and np.max(alt) > top):
            return self._atmosphere_vacuum(alt, lat, lon, epoch, top)
        return mod.evaluate(model, alt, lat, lon, epoch, **opts)

    def _atmosphere_point(self, alt):
        """The one-point kernel (envcore._pointpath), with the vacuum policy above its
        ceiling; None where it does not apply (the general path then decides)."""
        k = self._atm_point
        state = k(alt)
        if (state is None and self._atm_vacuum and alt > self._atm_ceiling
                and k.hi == self._atm_ceiling):
            ceiling = k(k.hi)
            if ceiling is not None:
                return _vacuum(ceiling, lambda val: 0.0)
        return state

    def _atmosphere_vacuum(self, alt, lat, lon, epoch, top):
        mod, model, opts = self._atm
        above = np.asarray(alt) > top
        state = mod.evaluate(model, np.minimum(alt, top), lat, lon, epoch, **opts)
        return _vacuum(state, lambda val: np.where(above, 0.0, val))

    def _bodies(self, out, epoch, fast=False, m=None):
        mod, source = self._eph
        if fast:
            sun, moon = self._frames.sun_moon_gcrs(epoch)
            if m is None:
                m = self._frames.gcrs_to_itrs(epoch)
            out["sun_eci_m"], out["moon_eci_m"] = sun, moon
            out["sun_ecef_m"], out["moon_ecef_m"] = m @ sun, m @ moon
            return
        cached = self._frames.sun_moon_gcrs_many(epoch)
        m = self._frames.gcrs_to_itrs_many(epoch)
        if cached is not None and m is not None:   # epochs within a short span: the caches
            sun, moon = cached
        else:
            # as envcore.ephemeris.position(..., frame="ecef") does it, with the environment's
            # rotation model, from one rotation matrix for both bodies.
            sun = np.asarray(mod.position("sun", epoch, source=source, frame="eci"))
            moon = np.asarray(mod.position("moon", epoch, source=source, frame="eci"))
            m = rotation.gcrs_to_itrs_matrix(epoch, self.rotation_model)
        out["sun_eci_m"], out["moon_eci_m"] = sun, moon
        out["sun_ecef_m"] = np.einsum("...ij,...j->...i", m, sun)
        out["moon_ecef_m"] = np.einsum("...ij,...j->...i", m, moon)


_GUST_LOOP_STEPS = 16          # up to this many turbulence steps per call: step() in a loop
_MAX_VEHICLES = 10000          # vehicles with turbulence in one environment's table
_FLIGHT_FIELDS = ("atmosphere", "wind", "gravity")


class FlightValues(NamedTuple):
    """The values a flight loop writes into its simulator each step (plain floats)."""
    temperature_K: float
    pressure_Pa: float
    density_kg_m3: float
    speed_of_sound_m_s: float
    wind_ned_m_s: tuple          # mean wind + turbulence, NED, m/s
    gravity_ecef_m_s2: tuple     # ECEF, m/s^2


class VehicleSession:
    """One vehicle in a shared :class:`Environment`: the vehicle's own mutable state (its
    Dryden turbulence filter and the time and gust of its previous call) lives here, the
    environment itself is read-only. ``at`` and ``flight_values`` are the environment's, with
    this vehicle's turbulence.

    The turbulence stream advances by whole steps of dt_s of the vehicle's own time since its
    previous call (the first call starts it); a call within half a step of the previous one
    returns the same gust; a call back in time is an error (a vehicle's turbulence has one
    history)."""

    def __init__(self, env: Environment, vehicle: str):
        self.env = env
        self.vehicle = vehicle
        self._lock = threading.Lock()
        self._turb = None          # DrydenTurbulence of one stream, made at the first gust
        self._last = None          # (TT seconds, gust NED) of the previous call

    def __repr__(self) -> str:
        return f"VehicleSession({self.env.name!r}, {self.vehicle!r})"

    def at(self, t, r_ecef_m, v_ecef_m_s=None, *, include=None) -> EnvironmentSample:
        """``env.at(t, r_ecef_m, v_ecef_m_s, include=include)`` with this vehicle's
        turbulence."""
        return self.env._sample(t, r_ecef_m, v_ecef_m_s, self, include)

    def flight_values(self, t, r_ecef_m, v_ecef_m_s=None) -> FlightValues:
        """``env.flight_values(t, r_ecef_m, v_ecef_m_s)`` with this vehicle's turbulence."""
        return self.env._flight_values(t, r_ecef_m, v_ecef_m_s, self)

    def _gust(self, t, alt, v_air):
        """The Dryden gust (NED) at ``t`` (see the class docstring); the caller holds
        ``self._lock``."""
        env = self.env
        tt1, tt2 = t.jd2("tt")
        sec = ((float(tt1) - 2451545.0) + float(tt2)) * 86400.0
        turb = self._turb
        idx = 0
        if turb is None:
            # the stream depends only on (seed, vehicle id), not on the other vehicles
            seed = env.config["wind"]["seed"] * 2 ** 32 + zlib.crc32(str(self.vehicle).encode())
            turb = self._turb = env._turb(1, seed=seed, **env._turb_opts)
            steps = 1
        else:
            last_sec, last_gust = self._last
            steps = int(round((sec - last_sec) / turb.dt_s))
            if steps < 0:
                raise InputError(f"vehicle {self.vehicle!r} went back in time by "
                                 f"{last_sec - sec:g} s; its turbulence has one history (use "
                                 "another id to restart)", field="t")
            if steps == 0:
                return last_gust
            if steps > 100000:
                turb.reset([idx])       # a long gap: the filter restarts from stationarity
                steps = 1
        airspeed = float(np.linalg.norm(v_air))
        if steps <= _GUST_LOOP_STEPS:
            for _ in range(steps):
                state = turb.step(alt, airspeed, idx)
        else:
            # a gap of many steps at this state's conditions: the recursions in one pass
            # (DrydenTurbulence.record: the same samples as that many step() calls, to
            # rounding), of which the last is the gust now
            rec = turb.record(steps, alt, airspeed, idx)
            state = type(rec)(*(float(np.asarray(c)[-1]) for c in dataclasses.astuple(rec)))
        gust = np.asarray(state.ned_m_s(v_air), float)
        self._last = (sec, gust)
        return gust


def default_environment() -> Environment:
    return Environment()
