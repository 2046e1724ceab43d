"""Third-body (tidal) perturbations of the Sun and the Moon on a near-Earth point.

Briese, Klöckner, Reiner 2017, eq. (1), relative to the (freely falling) Earth:

    g = GM_b (s - r)/|s - r|^3 - GM_b s/|s|^3          s: body, r: point, both geocentric

evaluated in the cancellation-free form of Montenbruck & Gill, Satellite Orbits (2000),
sec. 3.2, after Battin (1987): with d = s - r and q = r.(r - 2 s)/|s|^2 (so |d|^2 = |s|^2 (1+q)),

    g = -GM_b/|d|^3 [r + F(q) s],   F(q) = (1+q)^(3/2) - 1 = q (3 + 3q + q^2)/(1 + (1+q)^(3/2))

which keeps full relative precision when |r| << |s| (the direct difference of two nearly
equal terms loses ~|s|/|r| in precision: ~5 digits for the Sun at GEO).

Tidal potential (a = grad U): U = GM_b (1/|d| - 1/|s| - r.s/|s|^3), zero at the geocentre.

GM: DE405 values (constants.GM_SUN_M3_S2, GM_MOON_M3_S2). Positions of the bodies from
envcore.ephemeris (analytic or JPL). Works in ECEF (default) or ECI: both vectors in the same
axes; the result is in those axes. The tidal acceleration is the same physical vector in any
frame with the geocentre as origin (the rotating frame's own terms are the centrifugal option
of envcore.gravity).
"""
from __future__ import annotations

from collections.abc import Sequence
from typing import Literal, overload

import numpy as np
from numpy.typing import ArrayLike

from .. import constants as K
from .. import ephemeris
from .._validate import as_vectors
from ..errors import InputError
from ..results import FloatOrArray
from ..timescales import EpochLike

GM = {"sun": K.GM_SUN_M3_S2, "moon": K.GM_MOON_M3_S2}


def _dot(a, b):
    return np.einsum("...i,...i->...", a, b)


@overload
def tidal(r_m: ArrayLike, s_m: ArrayLike, gm_m3_s2: float,
          potential: Literal[False] = False) -> np.ndarray: ...
@overload
def tidal(r_m: ArrayLike, s_m: ArrayLike, gm_m3_s2: float,
          potential: Literal[True]) -> tuple[np.ndarray, FloatOrArray]: ...
@overload
def tidal(r_m: ArrayLike, s_m: ArrayLike, gm_m3_s2: float,
          potential: bool = False) -> np.ndarray | tuple[np.ndarray, FloatOrArray]: ...


def tidal(r_m: ArrayLike, s_m: ArrayLike, gm_m3_s2: float,
          potential: bool = False) -> np.ndarray | tuple[np.ndarray, FloatOrArray]:
    """Tidal acceleration (..., 3) m/s^2 of a body of ``gm_m3_s2`` at ``s_m`` on points ``r_m``
    (same axes, geocentric, metres), by the stable form above; with the potential if asked."""
    r = np.asarray(r_m, float)
    s = np.asarray(s_m, float)
    s2 = _dot(s, s)
    q = _dot(r, r - 2.0 * s) / s2
    p = (1.0 + q) ** 1.5
    f = q * (3.0 + 3.0 * q + q * q) / (1.0 + p)
    d3 = s2 ** 1.5 * p                           # |d|^3 = |s|^3 (1+q)^(3/2)
    acc = (-gm_m3_s2 / d3)[..., None] * (r + f[..., None] * s)
    if not potential:
        return acc
    inv_s = 1.0 / np.sqrt(s2)
    # 1/|d| - 1/|s| = (1/|s|) ((1+q)^(-1/2) - 1) = -(1/|s|) q / (sqrt(1+q) (1 + sqrt(1+q)))
    sq = np.sqrt(1.0 + q)
    pot = gm_m3_s2 * (-inv_s * q / (sq * (1.0 + sq)) - _dot(r, s) * inv_s ** 3)
    return acc, pot


def direct(r_m: ArrayLike, s_m: ArrayLike, gm_m3_s2: float) -> np.ndarray:
    """The plain difference of the two point-mass terms (for checks; loses precision)."""
    r = np.asarray(r_m, float)
    s = np.asarray(s_m, float)
    d = s - r
    return (gm_m3_s2 * (d / (_dot(d, d) ** 1.5)[..., None] - s / (_dot(s, s) ** 1.5)[..., None]))


@overload
def acceleration(r_m: ArrayLike, epoch: EpochLike, bodies: str | Sequence[str] = ...,
                 source: str = ..., frame: str = ..., rotation: str = ...,
                 potential: Literal[False] = False) -> np.ndarray: ...
@overload
def acceleration(r_m: ArrayLike, epoch: EpochLike, bodies: str | Sequence[str] = ...,
                 source: str = ..., frame: str = ..., rotation: str = ..., *,
                 potential: Literal[True]) -> tuple[np.ndarray, np.ndarray]: ...
@overload
def acceleration(r_m: ArrayLike, epoch: EpochLike, bodies: str | Sequence[str] = ...,
                 source: str = ..., frame: str = ..., rotation: str = ...,
                 potential: bool = False) -> np.ndarray | tuple[np.ndarray, np.ndarray]: ...


def acceleration(r_m: ArrayLike, epoch: EpochLike, bodies: str | Sequence[str] = ("sun", "moon"),
                 source: str = "analytic", frame: str = "ecef", rotation: str = "iau2006",
                 potential: bool = False) -> np.ndarray | tuple[np.ndarray, np.ndarray]:
    """Sum of the tidal accelerations (..., 3) m/s^2 of ``bodies`` on the points ``r_m``.

    ``frame``: "ecef" (r in ITRS, result in ITRS; default) or "eci" (GCRS). ``source``: the
    ephemeris ("analytic", "de405", "de421"). ``epoch``: one epoch or one per point."""
    name = "r_ecef_m" if frame == "ecef" else "r_eci_m"
    r = as_vectors(name, r_m)
    if isinstance(bodies, str):
        bodies = (bodies,)
    acc: np.ndarray = np.zeros(np.broadcast_shapes(r.shape, (3,)))
    pot = np.zeros(acc.shape[:-1]) if potential else None     # None exactly when not potential
    for body in bodies:
        if body not in GM:
            raise InputError(f"third body must be 'sun' or 'moon'; got {body!r}",
                             field="third_bodies", valid_range=list(GM))
        s = ephemeris.position(body, epoch, source=source, frame=frame, rotation=rotation)
        try:
            shape = np.broadcast_shapes(r.shape, np.shape(s))
        except ValueError:
            raise InputError(f"{name} of shape {r.shape} does not broadcast with the epochs "
                             f"of shape {np.shape(s)[:-1]}", field=name) from None
        if pot is not None:
            a_body, pot_body = tidal(r, s, GM[body], True)
            acc = acc + a_body
            pot = pot + pot_body
        else:
            acc = acc + tidal(r, s, GM[body], False)
        del shape
    return (acc, pot) if pot is not None else acc
