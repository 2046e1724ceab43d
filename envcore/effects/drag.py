"""Aerodynamic drag force and torque (Briese, Klöckner, Reiner 2017, eqs. (6) and (7)).

    F = -1/2 rho Cd A |v_rel| v_rel          (6)
    T = r_cp x F                             (7)

with the velocity relative to the air v_rel = v - omega_E x r - v_wind (the atmosphere
co-rotates with the Earth; the wind, when a wind model is in use, is the air's motion relative
to the rotating Earth), rho from any envcore.atmosphere model (NRLMSISE-00 by default, as in
orbit) or given directly, and r_cp the centre-of-pressure offset from the centre of mass.

Frames: in ``eci`` (GCRS) with an epoch, v_rel is formed exactly through envcore.rotation
(v_ecef = R v_eci - omega x r_ecef, then back to GCRS); without an epoch, omega_E = 7.2921e-5
rad/s about the GCRS z axis is used (the CIP differs from it by precession, < 0.5 deg this
century: < 4e-4 relative on v_rel in LEO). In ``ecef`` the velocity is already relative to the
rotating Earth. Forces and torques are in the frame of the inputs.
"""
from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from .. import atmosphere as atm
from .._validate import as_float_array, as_vectors, batch_shape, check_range, scalar_out
from ..constants import EARTH_ROTATION_RATE_RAD_S
from ..errors import InputError
from ..geodesy import ecef_to_geodetic, ned_basis
from ..results import FloatOrArray, ResultMixin
from ..rotation import gcrs_to_itrs_matrix
from ..timescales import EpochLike


def _optional(name, value):
    return None if value is None else as_float_array(name, value)


def _gcrs_to_itrs_m(epoch, rotation):
    return gcrs_to_itrs_matrix(epoch, rotation)


def force_N(v_rel_m_s: ArrayLike, density_kg_m3: ArrayLike, cd: ArrayLike,
            area_m2: ArrayLike) -> np.ndarray:
    """Drag force (..., 3) N, eq. (6): -1/2 rho Cd A |v_rel| v_rel."""
    v = as_vectors("v_rel_m_s", v_rel_m_s)
    rho = as_float_array("density_kg_m3", density_kg_m3)
    cd = as_float_array("cd", cd)
    area = as_float_array("area_m2", area_m2)
    for name, arr in (("density_kg_m3", rho), ("cd", cd), ("area_m2", area)):
        check_range(name, arr, 0.0, None, error=InputError)
    speed = np.linalg.norm(v, axis=-1)
    return (-0.5 * rho * cd * area * speed)[..., None] * v


def torque_N_m(force: ArrayLike, cop_offset_m: ArrayLike) -> np.ndarray:
    """Torque (..., 3) N m about the centre of mass, eq. (7): r_cp x F."""
    return np.cross(as_vectors("cop_offset_m", cop_offset_m), as_vectors("force_N", force))


def relative_velocity(r_m: ArrayLike, v_m_s: ArrayLike, epoch: EpochLike | None = None,
                      frame: str = "eci", wind_ned_m_s: ArrayLike | None = None,
                      rotation: str = "iau2006",
                      gcrs_to_itrs_m: np.ndarray | None = None) -> np.ndarray:
    """Velocity relative to the local air, (..., 3) m/s, in ``frame`` ("eci" or "ecef").
    ``gcrs_to_itrs_m``: the epoch's GCRS -> ITRS matrix when the caller has it already."""
    r = as_vectors("r_m", r_m)
    v = as_vectors("v_m_s", v_m_s)
    if frame not in ("eci", "ecef"):
        raise InputError(f"frame must be 'eci' or 'ecef'; got {frame!r}", field="frame")
    m = None
    if frame == "ecef":
        r_ecef, v_rel = r, v
    elif epoch is not None:
        m = _gcrs_to_itrs_m(epoch, rotation) if gcrs_to_itrs_m is None else gcrs_to_itrs_m
        r_ecef = np.einsum("...ij,...j->...i", m, r)
        # the velocity over the rotating Earth, ECEF axes: M v - omega x r_ecef
        v_rel = (np.einsum("...ij,...j->...i", m, v)
                 - np.cross([0.0, 0.0, EARTH_ROTATION_RATE_RAD_S], r_ecef))
    else:
        omega = np.array([0.0, 0.0, EARTH_ROTATION_RATE_RAD_S])
        v_rel = v - np.cross(omega, r)
        r_ecef = None
    if wind_ned_m_s is not None:
        wind = as_vectors("wind_ned_m_s", wind_ned_m_s)
        if r_ecef is None:
            raise InputError("a wind in NED needs the epoch (to place the point on the "
                             "rotating Earth) or frame='ecef'", field="epoch")
        lat, lon, _ = ecef_to_geodetic(r_ecef)
        w_ecef = np.einsum("...ji,...j->...i", ned_basis(lat, lon), wind)
        v_rel = v_rel - w_ecef          # in ECI v_rel is still in ECEF axes here
    if m is not None:
        v_rel = np.einsum("...ji,...j->...i", m, v_rel)   # back to GCRS axes
    return v_rel


@dataclass(frozen=True)
class DragResult(ResultMixin):
    force_N: np.ndarray
    torque_N_m: np.ndarray | None
    acceleration_m_s2: np.ndarray | None
    density_kg_m3: FloatOrArray
    v_rel_m_s: np.ndarray
    dynamic_pressure_Pa: FloatOrArray


def drag(r_m: ArrayLike, v_m_s: ArrayLike, epoch: EpochLike | None = None, *, cd: ArrayLike = 2.2,
         area_m2: ArrayLike = 1.0, density_kg_m3: ArrayLike | None = None,
         atmosphere: str | Callable[[np.ndarray, Any], ArrayLike] = "nrlmsise00",
         atmosphere_options: Mapping[str, Any] | None = None,
         wind_ned_m_s: ArrayLike | None = None, cop_offset_m: ArrayLike | None = None,
         mass_kg: ArrayLike | None = None, frame: str = "eci",
         rotation: str = "iau2006") -> DragResult:
    """Drag at positions/velocities ``r_m``, ``v_m_s`` (``frame`` "eci" = GCRS or "ecef").

    Density: ``density_kg_m3`` if given, else ``envcore.atmosphere.evaluate(atmosphere,
    alt_m, lat_deg, lon_deg, epoch, **atmosphere_options)`` at the geodetic point (which needs
    ``epoch`` in ECI); ``atmosphere`` may also be a callable ``(r_ecef_m, epoch) -> density``
    (e.g. an Environment's air, with its policies). ``wind_ned_m_s``: the wind (air velocity
    over the rotating Earth) in the local NED frame. ``cop_offset_m``: centre of pressure minus
    centre of mass, in ``frame``.
    """
    r = as_vectors("r_m", r_m)
    batch_shape(r_m=(r, 1), v_m_s=(as_vectors("v_m_s", v_m_s), 1),
                epoch=(None if epoch is None else np.empty(getattr(epoch, "shape", ())), 0),
                density_kg_m3=(_optional("density_kg_m3", density_kg_m3), 0),
                cd=(_optional("cd", cd), 0), area_m2=(_optional("area_m2", area_m2), 0),
                mass_kg=(_optional("mass_kg", mass_kg), 0),
                wind_ned_m_s=(_optional("wind_ned_m_s", wind_ned_m_s), 1),
                cop_offset_m=(_optional("cop_offset_m", cop_offset_m), 1))
    # the GCRS -> ITRS matrix once, for the relative velocity and the density's position
    m = _gcrs_to_itrs_m(epoch, rotation) if frame == "eci" and epoch is not None else None
    v_rel = relative_velocity(r, v_m_s, epoch, frame, wind_ned_m_s, rotation, m)
    if density_kg_m3 is None:
        if frame == "eci" and epoch is None:
            raise InputError("the density from an atmosphere model needs the epoch in "
                             "ECI (or pass density_kg_m3=)", field="epoch")
        r_ecef = r if m is None else np.einsum("...ij,...j->...i", m, r)
        if callable(atmosphere):
            rho = atmosphere(r_ecef, epoch)
        else:
            lat, lon, alt = ecef_to_geodetic(r_ecef)
            rho = atm.evaluate(atmosphere, alt, lat, lon, epoch,
                               **dict(atmosphere_options or {})).density_kg_m3
    else:
        rho = as_float_array("density_kg_m3", density_kg_m3)
    f = force_N(v_rel, rho, cd, area_m2)
    speed2 = np.einsum("...i,...i->...", v_rel, v_rel)
    acc = None
    if mass_kg is not None:
        m = as_float_array("mass_kg", mass_kg)
        check_range("mass_kg", m, 1e-12, None, error=InputError)
        acc = f / m[..., None]
    tq = None if cop_offset_m is None else torque_N_m(f, cop_offset_m)
    return DragResult(force_N=f, torque_N_m=tq, acceleration_m_s2=acc,
                      density_kg_m3=scalar_out(np.asarray(rho, float)), v_rel_m_s=v_rel,
                      dynamic_pressure_Pa=scalar_out(0.5 * np.asarray(rho) * speed2))


__all__ = ["drag", "force_N", "torque_N_m", "relative_velocity", "DragResult"]
