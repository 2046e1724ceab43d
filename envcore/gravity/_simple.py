"""Closed-form gravity models: none, uniform, point mass, zonal harmonics (J2, J2..J6).

All take Cartesian ECEF positions (x, y, z) in metres and return the *gravitational*
acceleration (no centrifugal term; envcore.gravity.acceleration adds it on request).

Zonal terms (Bate, Mueller & White 1971, sec. 1.4; Vallado 2013, sec. 8.6.1): with the
potential U = GM/r [1 - sum_n J_n (a/r)^n P_n(u)], u = z/r, the gradient in Cartesian form is

    a_x = GM J_n a^n / r^(n+2) (x/r) P'_(n+1)(u)        (likewise a_y)
    a_z = GM J_n a^n / r^(n+2) (n+1) P_(n+1)(u)

(from d/du identities of the Legendre polynomials: (n+1) P_n + u P'_n = P'_(n+1) and
u P'_(n+1) - P'_n = (n+1) P_(n+1)). Polynomials only: no singularity at the poles or on the axis.

:func:`point_function` is the same point-mass and zonal formulas for one position in plain
Python floats (the flight-loop fast path).
"""
from __future__ import annotations

import math
from collections.abc import Callable, Sequence

import numpy as np

from .. import constants as K

GM = K.EGM96_GM_M3_S2
A = K.EGM96_A_M
# J_n = -sqrt(2n+1) Cbar(n,0) (Heiskanen & Moritz 1967, eq. 1-82), EGM96 values.
J_EGM96 = {2: -math.sqrt(5.0) * K.EGM96_C20_NORMALIZED,
           3: -math.sqrt(7.0) * K.EGM96_C30_NORMALIZED,
           4: -math.sqrt(9.0) * K.EGM96_C40_NORMALIZED,
           5: -math.sqrt(11.0) * K.EGM96_C50_NORMALIZED,
           6: -math.sqrt(13.0) * K.EGM96_C60_NORMALIZED}


def point(r: np.ndarray, gm: float = GM, potential: bool = False):
    r2 = np.einsum("...i,...i->...", r, r)
    inv_r = 1.0 / np.sqrt(r2)
    acc = (-gm * inv_r ** 3)[..., None] * r
    if potential:
        return acc, gm * inv_r
    return acc


def zonal(r: np.ndarray, jn: dict, gm: float = GM, a: float = A, potential: bool = False):
    """Point mass plus the zonal terms ``jn = {n: J_n}`` (n >= 2)."""
    x, y, z = r[..., 0], r[..., 1], r[..., 2]
    r2 = x * x + y * y + z * z
    inv_r = 1.0 / np.sqrt(r2)
    u = z * inv_r
    nmax = max(jn) + 1
    # Legendre polynomials P_0..P_nmax and derivatives by Bonnet's recursion.
    p = [np.ones_like(u), u]
    dp = [np.zeros_like(u), np.ones_like(u)]
    for n in range(1, nmax):
        p.append(((2 * n + 1) * u * p[n] - n * p[n - 1]) / (n + 1))
        dp.append(dp[n - 1] + (2 * n + 1) * p[n])
    gm_r2 = gm * inv_r * inv_r
    horiz = -np.ones_like(u)      # point mass: a = -GM/r^2 (r/r)
    vert = -u
    pot = np.ones_like(u)
    ar = a * inv_r
    for n, j in sorted(jn.items()):
        f = j * ar ** n
        horiz = horiz + f * dp[n + 1]
        vert = vert + f * (n + 1) * p[n + 1]
        if potential:
            pot = pot - f * p[n]
    scale = gm_r2 * inv_r
    acc = np.stack([scale * horiz * x, scale * horiz * y, gm_r2 * vert], axis=-1)
    if potential:
        return acc, gm * inv_r * pot
    return acc


def point_function(gm: float, a: float, jn: dict, *, omega2_rad2_s2: float = 0.0,
                   outside: tuple | None = None
                   ) -> Callable[[Sequence[float]], np.ndarray | None]:
    """f((x, y, z)) -> the (3,) acceleration of :func:`point` (``jn`` empty) or
    :func:`zonal` at one ECEF position, in plain floats, plus omega^2 (x, y, 0) when
    ``omega2_rad2_s2`` is given. ``outside = (a2, b2, min_alt_m)``: None for a position more
    than ``min_alt_m`` below the ellipsoid of squared semi-axes a2, b2 (the altitude along the
    geocentric radius, as envcore.gravity checks it); without it, None only at the centre."""
    terms = sorted(jn.items())
    nmax = max(jn) + 1 if jn else 0
    w2 = float(omega2_rad2_s2)
    check = outside is not None
    a2, b2, min_alt = outside if outside is not None else (0.0, 0.0, 0.0)
    sqrt = math.sqrt

    def acceleration(r: Sequence[float]) -> np.ndarray | None:
        x, y, z = float(r[0]), float(r[1]), float(r[2])
        r2 = x * x + y * y + z * z
        if check:
            z2 = z * z
            den = b2 * (r2 - z2) + a2 * z2
            if not (r2 > 0 and den > 0) or sqrt(r2) - sqrt(a2 * b2 * r2 / den) < min_alt:
                return None
        elif r2 == 0.0:
            return None
        inv_r = 1.0 / sqrt(r2)
        if not terms:                        # point
            k = -gm * inv_r ** 3
            gx, gy, gz = k * x, k * y, k * z
        else:                                # zonal, term by term
            u = z * inv_r
            p = [1.0, u]
            dp = [0.0, 1.0]
            for n in range(1, nmax):
                p.append(((2 * n + 1) * u * p[n] - n * p[n - 1]) / (n + 1))
                dp.append(dp[n - 1] + (2 * n + 1) * p[n])
            gm_r2 = gm * inv_r * inv_r
            horiz = -1.0
            vert = -u
            ar = a * inv_r
            for n, j in terms:
                f = j * ar ** n
                horiz = horiz + f * dp[n + 1]
                vert = vert + f * (n + 1) * p[n + 1]
            scale = gm_r2 * inv_r
            gx, gy, gz = scale * horiz * x, scale * horiz * y, gm_r2 * vert
        if w2:
            gx, gy = gx + w2 * x, gy + w2 * y
        return np.array([gx, gy, gz])
    return acceleration
