"""JSBSim's Earth, reproduced: its gravitation and its constant-rate rotation.

JSBSim (1.3.3, ``FGInertial``) offers no gravity override, so the adapter keeps JSBSim's gravity
and adds the difference ``g_environment - g_jsbsim`` as an external force. That needs JSBSim's own
gravitation at the same point, computed here with JSBSim's formula and constants:

- ``simulation/gravity-model`` 1 (default, ``gtWGS84``): ``FGInertial::GetGravityJ2``, Stevens &
  Lewis (2003) eq. 1.4-16, with the geocentric latitude (sin = z/r):
  ``g_xy = -GM/r^2 (1 + 1.5 J2 (a/r)^2 (1 - 5 sin^2)) x/r``,
  ``g_z = -GM/r^2 (1 + 1.5 J2 (a/r)^2 (3 - 5 sin^2)) z/r``, in ECEF (pure gravitation: the
  centrifugal term is in JSBSim's equations of motion).
- ``simulation/gravity-model`` 0 (``gtStandard``): ``-GM/r^2 r/|r|``.

JSBSim's ECI frame is its ECEF frame rotated back by the Earth position angle ``epa``
(``position/epa-rad``), which grows at the constant ``JSB_OMEGA_RAD_S``:
``r_eci = Rz(-epa) r_ecef``, i.e. ``x_eci = cos(epa) x - sin(epa) y``, ``y_eci = sin(epa) x +
cos(epa) y``.
"""
from __future__ import annotations

import math
from collections.abc import Callable
from typing import TYPE_CHECKING

import numpy as np

from ._units import JSB_A_FT, JSB_GM_FT3_S2, JSB_J2, JSB_OMEGA_RAD_S

if TYPE_CHECKING:
    from numpy.typing import ArrayLike

GRAVITY_J2 = 1        # simulation/gravity-model values (FGInertial::eGravType)
GRAVITY_SPHERICAL = 0

Vector3 = tuple[float, float, float]


def gravity_function(model: int = GRAVITY_J2, gm: float = JSB_GM_FT3_S2, j2: float = JSB_J2,
                     a: float = JSB_A_FT) -> Callable[[float, float, float], Vector3]:
    """``g(x, y, z)``: JSBSim's gravitation (ft/s^2, ECEF) at ECEF (x, y, z) ft for one point
    (plain floats), with the model and its constants bound once (the flight loop calls it
    every step)."""
    sqrt = math.sqrt
    if model == GRAVITY_SPHERICAL:
        def spherical(x: float, y: float, z: float) -> Vector3:
            r2 = x * x + y * y + z * z
            gm_r3 = gm / (r2 * sqrt(r2))
            return -gm_r3 * x, -gm_r3 * y, -gm_r3 * z
        return spherical
    j2_a2 = 1.5 * j2 * a * a          # the same product, in the same order, as per point

    def j2_gravity(x: float, y: float, z: float) -> Vector3:
        r2 = x * x + y * y + z * z
        gm_r3 = gm / (r2 * sqrt(r2))
        s2 = z * z / r2
        pre = j2_a2 / r2
        kxy = gm_r3 * (1.0 + pre * (1.0 - 5.0 * s2))
        return -kxy * x, -kxy * y, -gm_r3 * (1.0 + pre * (3.0 - 5.0 * s2)) * z
    return j2_gravity


def gravity_ecef_ft_s2(x: float, y: float, z: float, model: int = GRAVITY_J2,
                       gm: float = JSB_GM_FT3_S2, j2: float = JSB_J2,
                       a: float = JSB_A_FT) -> Vector3:
    """JSBSim's gravitation (ft/s^2, ECEF) at ECEF (x, y, z) ft, for one point (plain floats)."""
    return gravity_function(model, gm, j2, a)(x, y, z)


def gravity_ecef_ft_s2_array(r_ecef_ft: ArrayLike, model: int = GRAVITY_J2,
                             gm: float = JSB_GM_FT3_S2, j2: float = JSB_J2,
                             a: float = JSB_A_FT) -> np.ndarray:
    """Vectorised :func:`gravity_ecef_ft_s2` over ``(..., 3)`` positions (ft)."""
    r = np.asarray(r_ecef_ft, dtype=float)
    x, y, z = r[..., 0], r[..., 1], r[..., 2]
    r2 = x * x + y * y + z * z
    rn = np.sqrt(r2)
    gm_r3 = gm / (r2 * rn)
    if model == GRAVITY_SPHERICAL:
        return -gm_r3[..., None] * r
    s2 = z * z / r2
    pre = 1.5 * j2 * a * a / r2
    kxy = gm_r3 * (1.0 + pre * (1.0 - 5.0 * s2))
    kz = gm_r3 * (1.0 + pre * (3.0 - 5.0 * s2))
    return -np.stack([kxy * x, kxy * y, kz * z], axis=-1)


def ecef_to_eci(vx: float, vy: float, vz: float, epa: float) -> tuple[float, float, float]:
    """Rotate an ECEF vector into JSBSim's ECI axes at Earth position angle ``epa`` (rad)."""
    c, s = math.cos(epa), math.sin(epa)
    return c * vx - s * vy, s * vx + c * vy, vz


def eci_to_ecef_array(v_eci: ArrayLike, epa: ArrayLike) -> np.ndarray:
    """Vectorised ECI -> ECEF rotation (``(..., 3)`` vectors, ``epa`` broadcasting)."""
    v = np.asarray(v_eci, dtype=float)
    c, s = np.cos(epa), np.sin(epa)
    return np.stack([c * v[..., 0] + s * v[..., 1], -s * v[..., 0] + c * v[..., 1], v[..., 2]],
                    axis=-1)


def ecef_to_eci_array(v_ecef: ArrayLike, epa: ArrayLike) -> np.ndarray:
    v = np.asarray(v_ecef, dtype=float)
    c, s = np.cos(epa), np.sin(epa)
    return np.stack([c * v[..., 0] - s * v[..., 1], s * v[..., 0] + c * v[..., 1], v[..., 2]],
                    axis=-1)


OMEGA_RAD_S = JSB_OMEGA_RAD_S
