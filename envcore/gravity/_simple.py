"""Closed-form gravity models: none, uniform, point mass, zonal harmonics (J2, J2..J6).

All take Cartesian ECEF positions (x, y, z) in metres and return the *gravitational*
acceleration (no centrifugal term; envcore.gravity.acceleration adds it on request).

Zonal terms (Bate, Mueller & White 1971, sec. 1.4; Vallado 2013, sec. 8.6.1): with the
potential U = GM/r [1 - sum_n J_n (a/r)^n P_n(u)], u = z/r, the gradient in Cartesian form is

    a_x = GM J_n a^n / r^(n+2) (x/r) P'_(n+1)(u)        (likewise a_y)
    a_z = GM J_n a^n / r^(n+2) (n+1) P_(n+1)(u)

(from d/du identities of the Legendre polynomials: (n+1) P_n + u P'_n = P'_(n+1) and
u P'_(n+1) - P'_n = (n+1) P_(n+1)). Polynomials only: no singularity at the poles or on the axis.
"""
from __future__ import annotations

import math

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
