"""Mean wind models: none, constant, logarithmic boundary-layer profile, user table.

Each ``compute_*`` takes flat, checked float64 altitudes (m) and returns (north, east, down) in
m/s. Direction convention: ``direction_from_deg`` is where the wind blows FROM, clockwise from
true north (the meteorological convention of METAR and MIL-F-8785C): a 270 deg wind blows
towards the east, wind_ned = (-V cos psi, -V sin psi, 0).
"""
from __future__ import annotations

from collections.abc import Mapping
from typing import TypeAlias, overload

import numpy as np
from numpy.typing import ArrayLike

from .._validate import as_float_array
from ..errors import InputError, OutOfDomainError
from ..results import FloatOrArray

NED: TypeAlias = tuple[np.ndarray, np.ndarray, np.ndarray]
"""(north, east, down) wind components (m/s), one array each."""
WindNodes: TypeAlias = tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]
"""Checked wind-table nodes: (alt_m, north_m_s, east_m_s, down_m_s) arrays of one length."""

MAX_ROWS = 10000


def _number(name, value, *, positive=False, nonneg=False):
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise InputError(f"{name} must be a number; got {value!r}", field=name) from None
    if not np.isfinite(v) or (positive and v <= 0) or (nonneg and v < 0):
        cond = " > 0" if positive else (" >= 0" if nonneg else "")
        raise InputError(f"{name} must be a finite number{cond}; got {value!r}", field=name)
    return v


@overload
def from_direction(speed: float, direction_from_deg: float) -> tuple[float, float]: ...
@overload
def from_direction(speed: np.ndarray,
                   direction_from_deg: ArrayLike) -> tuple[np.ndarray, np.ndarray]: ...


def from_direction(speed: FloatOrArray,
                   direction_from_deg: ArrayLike) -> tuple[FloatOrArray, FloatOrArray]:
    """(north, east) components of a horizontal wind of ``speed`` from ``direction_from_deg``."""
    psi = np.radians(direction_from_deg)
    return -speed * np.cos(psi), -speed * np.sin(psi)


def compute_none(alt_m: np.ndarray) -> NED:
    z = np.zeros_like(alt_m)
    return z, z, z


def compute_constant(alt_m: np.ndarray, north_m_s: float | None = None,
                     east_m_s: float | None = None, down_m_s: float = 0.0,
                     speed_m_s: float | None = None,
                     direction_from_deg: float | None = None) -> NED:
    """The same wind everywhere: NED components, or a horizontal speed and direction."""
    if speed_m_s is not None or direction_from_deg is not None:
        if north_m_s is not None or east_m_s is not None:
            raise InputError("give either north_m_s/east_m_s or speed_m_s/direction_from_deg",
                             field="speed_m_s")
        v = _number("speed_m_s", 0.0 if speed_m_s is None else speed_m_s, nonneg=True)
        d = _number("direction_from_deg", 0.0 if direction_from_deg is None
                    else direction_from_deg)
        n, e = from_direction(v, d)
    else:
        n = _number("north_m_s", 0.0 if north_m_s is None else north_m_s)
        e = _number("east_m_s", 0.0 if east_m_s is None else east_m_s)
    d = _number("down_m_s", down_m_s)
    return (np.full(alt_m.shape, n), np.full(alt_m.shape, e), np.full(alt_m.shape, d))


def compute_log_profile(alt_m: np.ndarray, speed_ref_m_s: float = 5.0, height_ref_m: float = 10.0,
                        roughness_m: float = 0.03, direction_from_deg: float = 270.0,
                        ground_alt_m: float = 0.0, height_max_m: float | None = None) -> NED:
    """Logarithmic mean-wind profile of the neutral surface layer:

        V(h) = V_ref ln(h / z0) / ln(h_ref / z0)   for h > z0,   0 for h <= z0,

    h = alt_m - ground_alt_m the height above ground, z0 the aerodynamic roughness length
    (0.03 m: open flat terrain, WMO / Davenport class 3; 0.0002 m open sea; 1 m city centre),
    V_ref the speed at the reference height (10 m: the WMO anemometer height). Above
    ``height_max_m`` (if given: the top of the surface layer) the speed stays at V(height_max).
    Reference: e.g. Stull, An Introduction to Boundary Layer Meteorology (1988), sec. 9.7;
    ESDU 82026; the DLR Environment Library's mean current."""
    v_ref = _number("speed_ref_m_s", speed_ref_m_s, nonneg=True)
    z0 = _number("roughness_m", roughness_m, positive=True)
    h_ref = _number("height_ref_m", height_ref_m, positive=True)
    if h_ref <= z0:
        raise InputError(f"height_ref_m ({h_ref:g}) must be above roughness_m ({z0:g})",
                         field="height_ref_m")
    psi = _number("direction_from_deg", direction_from_deg)
    ground = _number("ground_alt_m", ground_alt_m)
    h = alt_m - ground
    if height_max_m is not None:
        hmax = _number("height_max_m", height_max_m, positive=True)
        h = np.minimum(h, hmax)
    with np.errstate(divide="ignore", invalid="ignore"):
        speed = np.where(h > z0, v_ref * np.log(np.maximum(h, z0) / z0) / np.log(h_ref / z0),
                         0.0)
    n, e = from_direction(speed, psi)
    return n, e, np.zeros_like(h)


def parse_table(table: Mapping[str, ArrayLike | None]) -> WindNodes:
    """Checked (alt, north, east, down) nodes of a wind table: ``alt_m`` (strictly increasing)
    with ``north_m_s``, ``east_m_s`` (, ``down_m_s``) or ``speed_m_s``, ``direction_from_deg``."""
    if not isinstance(table, Mapping):
        raise InputError("table must be an object of columns {alt_m: [...], north_m_s: [...], "
                         "east_m_s: [...]} or {alt_m, speed_m_s, direction_from_deg}",
                         field="table")
    valid = ("alt_m", "north_m_s", "east_m_s", "down_m_s", "speed_m_s", "direction_from_deg")
    unknown = [k for k in table if k not in valid]
    if unknown:
        raise InputError(f"unknown wind table column {unknown[0]!r}; valid: {', '.join(valid)}",
                         field=f"table.{unknown[0]}", valid_range=list(valid))
    if "alt_m" not in table:
        raise InputError("wind table needs an alt_m column", field="table.alt_m")
    alt = as_float_array("table.alt_m", table["alt_m"])
    if alt.ndim != 1 or not 1 <= alt.size <= MAX_ROWS:
        raise InputError(f"table.alt_m must be a list of 1 to {MAX_ROWS} altitudes; got shape "
                         f"{alt.shape}", field="table.alt_m", valid_range=(1, MAX_ROWS))
    if alt.size > 1 and not (np.diff(alt) > 0).all():
        i = int(np.flatnonzero(np.diff(alt) <= 0)[0]) + 1
        raise InputError(f"table.alt_m must be strictly increasing; got {alt[i]:g} after "
                         f"{alt[i - 1]:g} at index {i}", field="table.alt_m", index=i)

    def col(name, default=None):
        if name not in table or table[name] is None:
            if default is None:
                return None
            return np.full(alt.shape, default)
        v = as_float_array(f"table.{name}", table[name])
        if v.shape != alt.shape:
            raise InputError(f"table.{name} must have as many rows as table.alt_m ({alt.size})"
                             f"; got shape {v.shape}", field=f"table.{name}")
        return v
    if "speed_m_s" in table or "direction_from_deg" in table:
        if "north_m_s" in table or "east_m_s" in table:
            raise InputError("a wind table has either north_m_s/east_m_s or speed_m_s/"
                             "direction_from_deg columns", field="table")
        speed, psi = col("speed_m_s"), col("direction_from_deg")
        if speed is None or psi is None:
            raise InputError("a wind table with speed_m_s needs direction_from_deg too (and "
                             "vice versa)", field="table")
        if (speed < 0).any():
            i = int(np.flatnonzero(speed < 0)[0])
            raise InputError(f"table.speed_m_s must be >= 0; got {speed[i]:g} at index {i}",
                             field="table.speed_m_s", index=i)
        n, e = from_direction(speed, psi)
    else:
        n, e = col("north_m_s"), col("east_m_s")
        if n is None or e is None:
            raise InputError("a wind table needs north_m_s and east_m_s (or speed_m_s and "
                             "direction_from_deg)", field="table")
    return alt, n, e, col("down_m_s", 0.0)


def compute_table(alt_m: np.ndarray, nodes: WindNodes, outside: str = "hold") -> NED:
    """Linear interpolation of the NED components (so that directions never wrap the wrong way
    round). Outside the table: ``hold`` the end rows (default), ``zero``, or ``error``."""
    alt, n, e, d = nodes
    if outside not in ("hold", "zero", "error"):
        raise InputError(f"outside must be 'hold', 'zero' or 'error'; got {outside!r}",
                         field="outside", valid_range=["hold", "zero", "error"])
    out = [np.interp(alt_m, alt, c) for c in (n, e, d)]
    beyond = (alt_m < alt[0]) | (alt_m > alt[-1])
    if beyond.any():
        if outside == "error":
            i = int(np.flatnonzero(beyond)[0])
            raise OutOfDomainError(f"alt_m must be within [{alt[0]:g}, {alt[-1]:g}] for this "
                                   f"wind table; got {alt_m[i]:g} at index {i}", field="alt_m",
                                   index=i, valid_range=(float(alt[0]), float(alt[-1])))
        if outside == "zero":
            out = [np.where(beyond, 0.0, c) for c in out]
    return tuple(out)
