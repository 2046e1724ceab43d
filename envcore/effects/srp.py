"""Solar radiation pressure: flat plate and cannonball, with the shadow factor.

Flat plate (Briese, Klöckner, Reiner 2017, eqs. (3)-(5); Montenbruck & Gill 2000, Satellite
Orbits, eq. 3.72): a plate of area A with unit normal n, reflectivity xi (specular fraction;
the rest is absorbed), lit from the unit direction e_sun (satellite -> Sun),
cos(theta) = n . e_sun:

    F = -chi p_sun A cos(theta) [(1 - xi) e_sun + 2 xi cos(theta) n]

with p_sun = P_1AU (AU / d)^2, P_1AU = 4.56e-6 N/m^2 (M&G sec. 3.4.1), d = |r_sun - r| and the
shadow factor chi (envcore.effects.shadow). A two-sided plate (default) is lit on the side
facing the Sun (n flipped when cos(theta) < 0); a one-sided plate feels nothing from behind.

Cannonball (M&G eq. 3.75): F = -chi p_sun Cr A e_sun, Cr = 1 + (specular reflectivity).

Positions are geocentric, in one frame (ECI by convention); forces are in that frame, in N.
``force`` composes the pieces: Sun position from envcore.ephemeris, shadow, plate or sphere.
"""
from __future__ import annotations

from collections.abc import Collection
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from .._validate import as_float_array, as_vectors, batch_shape, check_range, scalar_out
from ..constants import AU_M, SOLAR_PRESSURE_1AU_N_M2
from ..errors import InputError
from ..registry import ModelInfo, Parameter, lookup
from ..results import FloatOrArray, ResultMixin
from ..timescales import EpochLike
from . import shadow as _shadow


def _dot(a, b):
    return np.einsum("...i,...i->...", a, b)


def pressure_N_m2(r_m: ArrayLike, r_sun_m: ArrayLike) -> FloatOrArray:
    """Solar radiation pressure p_sun = P_1AU (AU / d)^2 at distance d from the Sun."""
    d = np.linalg.norm(np.asarray(r_sun_m, float) - np.asarray(r_m, float), axis=-1)
    return scalar_out(SOLAR_PRESSURE_1AU_N_M2 * (AU_M / d) ** 2)


def _sun_unit(r, r_sun):
    d = r_sun - r
    return d / np.linalg.norm(d, axis=-1, keepdims=True)


def flat_plate(r_m: ArrayLike, r_sun_m: ArrayLike, normal: ArrayLike, area_m2: ArrayLike,
               reflectivity: ArrayLike, shadow: ArrayLike = 1.0,
               two_sided: bool = True) -> np.ndarray:
    """Force (..., 3) N on a flat plate (M&G eq. 3.72), ``normal`` in the frame of the
    positions (need not be unit length)."""
    r = as_vectors("r_m", r_m)
    r_sun = as_vectors("r_sun_m", r_sun_m)
    n = as_vectors("normal", normal)
    area = as_float_array("area_m2", area_m2)
    xi = as_float_array("reflectivity", reflectivity)
    check_range("area_m2", area, 0.0, None, error=InputError)
    check_range("reflectivity", xi, 0.0, 1.0, error=InputError)
    batch_shape(r_m=(r, 1), r_sun_m=(r_sun, 1), normal=(n, 1), area_m2=(area, 0),
                reflectivity=(xi, 0), shadow=(np.asarray(shadow), 0))
    norm = np.linalg.norm(n, axis=-1, keepdims=True)
    if np.any(norm == 0):
        raise InputError("normal must be a non-zero vector", field="normal")
    n = n / norm
    e = _sun_unit(r, r_sun)
    cos_t = _dot(n, e)
    if two_sided:
        n = np.where((cos_t < 0)[..., None], -n, n)
        cos_t = np.abs(cos_t)
    else:
        cos_t = np.maximum(cos_t, 0.0)
    p = pressure_N_m2(r, r_sun) * np.asarray(shadow, float)
    scale = (-p * area * cos_t)[..., None]
    return scale * ((1.0 - xi)[..., None] * e + (2.0 * xi * cos_t)[..., None] * n)


def cannonball(r_m: ArrayLike, r_sun_m: ArrayLike, area_m2: ArrayLike, cr: ArrayLike = 1.3,
               shadow: ArrayLike = 1.0) -> np.ndarray:
    """Force (..., 3) N on a sphere of cross-section ``area_m2`` (M&G eq. 3.75)."""
    r = as_vectors("r_m", r_m)
    r_sun = as_vectors("r_sun_m", r_sun_m)
    area = as_float_array("area_m2", area_m2)
    cr = as_float_array("cr", cr)
    check_range("area_m2", area, 0.0, None, error=InputError)
    check_range("cr", cr, 0.0, 2.0, error=InputError)
    batch_shape(r_m=(r, 1), r_sun_m=(r_sun, 1), area_m2=(area, 0), cr=(cr, 0),
                shadow=(np.asarray(shadow), 0))
    p = pressure_N_m2(r, r_sun) * np.asarray(shadow, float)
    return (-p * cr * area)[..., None] * _sun_unit(r, r_sun)


@dataclass(frozen=True)
class SRPResult(ResultMixin):
    force_N: np.ndarray              # (..., 3), frame of the positions (ECI)
    acceleration_m_s2: np.ndarray | None
    torque_N_m: np.ndarray | None    # about the centre of mass, when cop_offset_m is given
    shadow_factor: FloatOrArray
    pressure_N_m2: FloatOrArray
    sun_direction: np.ndarray        # unit vector satellite -> Sun


def force(r_eci_m: ArrayLike, epoch: EpochLike | None = None, *, model: str = "cannonball",
          area_m2: ArrayLike = 1.0, cr: ArrayLike = 1.3, normal: ArrayLike | None = None,
          reflectivity: ArrayLike = 0.3, two_sided: bool = True, mass_kg: ArrayLike | None = None,
          cop_offset_m: ArrayLike | None = None, shadow: str | None = "conical",
          occulters: str | Collection[str] = _shadow.OCCULTERS, ephemeris: str = "analytic",
          r_sun_m: ArrayLike | None = None, r_moon_m: ArrayLike | None = None) -> SRPResult:
    """Solar radiation pressure at geocentric positions ``r_eci_m`` (GCRS) and ``epoch``.

    ``model``: "cannonball" (``area_m2``, ``cr``) or "flat_plate" (``area_m2``, ``normal``
    in ECI, ``reflectivity``, ``two_sided``). ``shadow``: "conical", "cylindrical" or None
    (always lit). ``mass_kg`` adds the acceleration, ``cop_offset_m`` (centre of pressure
    minus centre of mass, ECI) the torque r x F. Sun and Moon from ``ephemeris`` unless given.
    """
    lookup(MODELS, model, "srp")
    r = as_vectors("r_eci_m", r_eci_m)
    r_sun = _shadow._body("sun", r_sun_m, epoch, ephemeris, "r_sun_m")
    if shadow is None:
        chi = np.ones(np.broadcast_shapes(r.shape, r_sun.shape)[:-1])
    else:
        chi = np.asarray(_shadow.factor(r, epoch, model=shadow, occulters=occulters,
                                        r_sun_m=r_sun, r_moon_m=r_moon_m,
                                        ephemeris=ephemeris), float)
    if model == "cannonball":
        f = cannonball(r, r_sun, area_m2, cr, chi)
    else:
        if normal is None:
            raise InputError("the flat_plate model needs the plate normal (normal=, ECI)",
                             field="normal")
        f = flat_plate(r, r_sun, normal, area_m2, reflectivity, chi, two_sided)
    acc = None
    if mass_kg is not None:
        m = as_float_array("mass_kg", mass_kg)
        check_range("mass_kg", m, 1e-12, None, error=InputError)
        batch_shape(r_eci_m=(r, 1), mass_kg=(m, 0))
        acc = f / m[..., None]
    torque = None
    if cop_offset_m is not None:
        cop = as_vectors("cop_offset_m", cop_offset_m)
        batch_shape(r_eci_m=(r, 1), cop_offset_m=(cop, 1))
        torque = np.cross(cop, f)
    return SRPResult(force_N=f, acceleration_m_s2=acc, torque_N_m=torque,
                     shadow_factor=scalar_out(chi), pressure_N_m2=pressure_N_m2(r, r_sun),
                     sun_direction=_sun_unit(r, r_sun))


MODELS = {
    "cannonball": ModelInfo(
        name="cannonball", function=cannonball,
        description="sphere: F = -chi p_sun Cr A e_sun",
        reference="Montenbruck & Gill 2000, Satellite Orbits, eq. 3.75",
        parameters=(Parameter("area_m2", "m^2", 1.0, "cross-section", (0.0, None)),
                    Parameter("cr", "", 1.3, "radiation pressure coefficient", (0.0, 2.0))),
        outputs=("force_N",)),
    "flat_plate": ModelInfo(
        name="flat_plate", function=flat_plate,
        description="flat plate with specular reflectivity: "
                    "F = -chi p_sun A cos(theta) [(1 - xi) e_sun + 2 xi cos(theta) n]",
        reference="Montenbruck & Gill 2000, eq. 3.72; Briese, Klöckner, Reiner 2017 (DLR "
                  "Environment Library) eqs. 3-5",
        parameters=(Parameter("area_m2", "m^2", 1.0, "plate area", (0.0, None)),
                    Parameter("normal", "", None, "plate normal (ECI)"),
                    Parameter("reflectivity", "", 0.3, "specular reflectivity xi", (0.0, 1.0)),
                    Parameter("two_sided", "", True, "lit on either side")),
        outputs=("force_N",)),
}

__all__ = ["force", "flat_plate", "cannonball", "pressure_N_m2", "SRPResult", "MODELS"]
