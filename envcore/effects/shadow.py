"""Shadow factor (fraction of the solar disk visible) with the Earth and the Moon as occulters.

Two models (``MODELS``):

- ``cylindrical``: the model of Briese, Klöckner, Reiner 2017 (Montenbruck & Gill 2000,
  sec. 3.4.2, first part): the shadow is a cylinder of the occulter's radius behind it along
  the Sun direction; chi is 0 inside it and 1 outside. No penumbra.
- ``conical``: the umbra/penumbra model of Montenbruck & Gill sec. 3.4.2 (eqs. 3.85-3.89): the
  apparent radii of the Sun, a = asin(R_sun / |r_sun - r|), and of the occulter,
  b = asin(R_B / |r_B - r|), and their apparent separation c as seen from the satellite give
  chi = 1 (c >= a + b), 0 (c <= b - a, umbra), 1 - b^2/a^2 (c < a - b, annular) or
  1 - A / (pi a^2) in the penumbra, with the overlap area of the two disks
  A = a^2 acos(x/a) + b^2 acos((c - x)/b) - c y, x = (c^2 + a^2 - b^2) / (2c), y = sqrt(a^2 - x^2).

With both occulters the factors multiply (exact when one body alone occults, which is the case
except in the rare moments when the Earth and the Moon overlap the Sun for the same satellite).

All positions are geocentric and in one frame (ECI by convention); the Sun and Moon come from
:mod:`envcore.ephemeris` when not given.
"""
from __future__ import annotations

import math
from collections.abc import Collection

import numpy as np
from numpy.typing import ArrayLike

from .. import ephemeris as eph
from .._validate import as_vectors, scalar_out
from ..constants import R_MOON_M, R_SUN_M, WGS84_A_M
from ..errors import InputError
from ..registry import ModelInfo, Parameter, lookup
from ..results import FloatOrArray, Vector3
from ..timescales import EpochLike

R_EARTH_M = WGS84_A_M          # occulting radius of the Earth (equatorial; M&G use 6378.137 km)
OCCULTERS = ("earth", "moon")


def _dot(a, b):
    return np.einsum("...i,...i->...", a, b)


def cylindrical(r_m: ArrayLike, r_sun_m: ArrayLike, r_body_m: ArrayLike = 0.0,
                radius_m: float = R_EARTH_M) -> np.ndarray:
    """0 inside the cylindrical shadow of a sphere (centre ``r_body_m``, ``radius_m``) cast
    along the Sun direction, 1 outside (M&G eq. 3.84 generalised to any occulter)."""
    r = np.asarray(r_m, float) - r_body_m
    u = np.asarray(r_sun_m, float) - r_body_m
    u = u / np.linalg.norm(u, axis=-1, keepdims=True)
    along = _dot(r, u)
    perp2 = _dot(r, r) - along * along
    return np.where((along < 0.0) & (perp2 < radius_m * radius_m), 0.0, 1.0)


def conical(r_m: ArrayLike, r_sun_m: ArrayLike, r_body_m: ArrayLike = 0.0,
            radius_m: float = R_EARTH_M, sun_radius_m: float = R_SUN_M) -> np.ndarray:
    """Fraction of the Sun's disk seen from ``r_m`` past a spherical occulter (M&G 3.4.2)."""
    r = np.asarray(r_m, float)
    to_sun = np.asarray(r_sun_m, float) - r
    to_body = np.asarray(r_body_m, float) - r
    d_sun = np.linalg.norm(to_sun, axis=-1)
    d_body = np.linalg.norm(to_body, axis=-1)
    a = np.arcsin(np.minimum(sun_radius_m / d_sun, 1.0))
    b = np.arcsin(np.minimum(radius_m / np.maximum(d_body, radius_m), 1.0))
    cosc = _dot(to_sun, to_body) / (d_sun * d_body)
    c = np.arccos(np.clip(cosc, -1.0, 1.0))
    with np.errstate(invalid="ignore", divide="ignore"):
        x = (c * c + a * a - b * b) / (2.0 * c)
        y = np.sqrt(np.maximum(a * a - x * x, 0.0))
        area = (a * a * np.arccos(np.clip(x / a, -1.0, 1.0))
                + b * b * np.arccos(np.clip((c - x) / b, -1.0, 1.0)) - c * y)
        partial = 1.0 - area / (np.pi * a * a)
    chi = np.where(c >= a + b, 1.0,
                   np.where(c <= b - a, 0.0,
                            np.where(c < a - b, 1.0 - (b * b) / (a * a), partial)))
    return np.clip(chi, 0.0, 1.0)


_asin, _acos = np.arcsin, np.arccos


def conical_point(r_m: Vector3, r_sun_m: Vector3, r_body_m: Vector3 = (0.0, 0.0, 0.0),
                  radius_m: float = R_EARTH_M, sun_radius_m: float = R_SUN_M) -> float:
    """:func:`conical` for one point, in plain floats (the math module): the same formulas and
    the same branches, for the one-point fast path of ``Environment.at`` (numpy's per-call
    overhead is most of the vectorised model's cost for one point). The arcsines and
    arccosines are numpy's (on one value, the same implementation as on arrays: libm's differ
    by an ulp in ~10% of cases, and the penumbra's disk-overlap area amplifies an ulp of c
    near the tangencies to ~1e-11); the rest is the same arithmetic in the same order, so the
    result equals :func:`conical` to ~1e-15 (tests/effects). A point at the Sun's or the
    occulter's centre (zero distance) is handed to :func:`conical`."""
    x, y, z = float(r_m[0]), float(r_m[1]), float(r_m[2])
    sx, sy, sz = float(r_sun_m[0]) - x, float(r_sun_m[1]) - y, float(r_sun_m[2]) - z
    bx, by, bz = float(r_body_m[0]) - x, float(r_body_m[1]) - y, float(r_body_m[2]) - z
    d_sun = math.sqrt(sx * sx + sy * sy + sz * sz)
    d_body = math.sqrt(bx * bx + by * by + bz * bz)
    if not (d_sun > 0.0 and d_body > 0.0 and math.isfinite(d_sun * d_body)):
        return float(conical(np.asarray(r_m, float), np.asarray(r_sun_m, float),
                             np.asarray(r_body_m, float), radius_m, sun_radius_m))
    a = float(_asin(min(sun_radius_m / d_sun, 1.0)))
    b = float(_asin(min(radius_m / max(d_body, radius_m), 1.0)))
    cosc = ((sx * bx + sz * bz) + sy * by) / (d_sun * d_body)   # einsum's order of the sum
    c = float(_acos(min(max(cosc, -1.0), 1.0)))
    if c >= a + b:
        return 1.0                                   # no overlap
    if c <= b - a:
        return 0.0                                   # umbra
    if c < a - b:
        chi = 1.0 - (b * b) / (a * a)                # annular
    else:                                            # penumbra: the overlap of the two disks
        xx = (c * c + a * a - b * b) / (2.0 * c)
        yy = math.sqrt(max(a * a - xx * xx, 0.0))
        area = (a * a * float(_acos(min(max(xx / a, -1.0), 1.0)))
                + b * b * float(_acos(min(max((c - xx) / b, -1.0), 1.0))) - c * yy)
        chi = 1.0 - area / (math.pi * a * a)
    return min(max(chi, 0.0), 1.0)


def factor_point(r_m: Vector3, r_sun_m: Vector3, r_moon_m: Vector3 | None = None, *,
                 occulters: Collection[str] = OCCULTERS) -> float:
    """:func:`factor` with ``model="conical"`` for one point and given Sun (and Moon)
    positions (any one frame), in plain floats: the product of :func:`conical_point` over the
    occulters, as :func:`factor` multiplies them."""
    chi = 1.0
    if "earth" in occulters:
        chi = chi * conical_point(r_m, r_sun_m, (0.0, 0.0, 0.0), R_EARTH_M)
    if "moon" in occulters:
        if r_moon_m is None:
            raise InputError("the Moon position is needed (r_moon_m=)", field="r_moon_m")
        chi = chi * conical_point(r_m, r_sun_m, r_moon_m, R_MOON_M)
    return chi


_KERNELS = {"cylindrical": cylindrical, "conical": conical}


def factor(r_eci_m: ArrayLike, epoch: EpochLike | None = None, *, model: str = "conical",
           occulters: str | Collection[str] = OCCULTERS, r_sun_m: ArrayLike | None = None,
           r_moon_m: ArrayLike | None = None, ephemeris: str = "analytic") -> FloatOrArray:
    """Shadow factor chi in [0, 1] (1 = full sunlight) at geocentric positions ``r_eci_m``.

    ``r_sun_m`` / ``r_moon_m``: geocentric Sun / Moon positions in the same frame; when not
    given they come from ``envcore.ephemeris.position(body, epoch, source=ephemeris)`` (ECI,
    GCRS), which needs ``epoch``. ``occulters``: any of "earth", "moon"."""
    info = lookup(MODELS, model, "shadow")
    r = as_vectors("r_eci_m", r_eci_m)
    if isinstance(occulters, str):
        occulters = (occulters,)
    for body in occulters:
        if body not in OCCULTERS:
            raise InputError(f"occulters must be among {', '.join(OCCULTERS)}; got {body!r}",
                             field="occulters", valid_range=list(OCCULTERS))
    r_sun = _body("sun", r_sun_m, epoch, ephemeris, "r_sun_m")
    kernel = info.function
    chi = np.ones(np.broadcast_shapes(r.shape, r_sun.shape)[:-1])
    if "earth" in occulters:
        chi = chi * kernel(r, r_sun, 0.0, R_EARTH_M)
    if "moon" in occulters:
        r_moon = _body("moon", r_moon_m, epoch, ephemeris, "r_moon_m")
        chi = chi * kernel(r, r_sun, r_moon, R_MOON_M)
    return scalar_out(chi)


def _body(body, given, epoch, ephemeris, name):
    if given is not None:
        return as_vectors(name, given)
    if epoch is None:
        raise InputError(f"the {body} position is needed: pass epoch= (to use the ephemeris) "
                         f"or {name}=", field="epoch")
    return eph.position(body, epoch, source=ephemeris, frame="eci")


def _info(name, description, reference):
    return ModelInfo(name=name, function=_KERNELS[name], description=description,
                     reference=reference, validity={},
                     parameters=(Parameter("occulters", "", list(OCCULTERS),
                                           "occulting bodies: earth, moon"),),
                     outputs=("shadow_factor",))


MODELS = {
    "cylindrical": _info("cylindrical", "cylindrical shadow, no penumbra (0 or 1)",
                         "Montenbruck & Gill 2000, Satellite Orbits, sec. 3.4.2"),
    "conical": _info("conical", "conical umbra/penumbra, fraction of the solar disk visible",
                     "Montenbruck & Gill 2000, Satellite Orbits, sec. 3.4.2, eqs. 3.85-3.89"),
}

__all__ = ["factor", "factor_point", "cylindrical", "conical", "conical_point", "MODELS",
           "R_EARTH_M", "OCCULTERS"]
