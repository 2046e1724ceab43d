"""Optional compiled kernel for the spherical-harmonic sums (used when numba is installed).

The same algorithm as ``_harmonics._kernel`` (normalised Cunningham recursion, column by
column, sums over degree), written as loops: per block of 256 points, for each order column
and degree row, an inner loop over the points that the compiler vectorises. The numpy kernel
makes 5 memory passes per coefficient pair and point; this one keeps the block in L1 cache and
fuses the recursion and the six (or eight) sums. Install with ``pip install "envcore[fast]"``;
``ENVCORE_NO_NUMBA=1`` forces the numpy kernel. Compiled once and cached on disk.
"""
from __future__ import annotations

import numpy as np
from numba import njit

_BLOCK = 256


@njit(cache=True)
def kernel(x, y, z, a, b, sect, kmat, nsum, acc_re, acc_im):  # pragma: no cover - compiled
    """acc_re/acc_im (nsum//2, n): real and imaginary parts of the sums A, B, Cz(, U)."""
    n = x.shape[0]
    jrows, kcols = a.shape
    half = nsum // 2
    l0 = np.empty(_BLOCK)      # rolling rows L(j-2), L(j-1), L(j) of the column recursion
    l1 = np.empty(_BLOCK)
    l2 = np.empty(_BLOCK)
    zr = np.empty(_BLOCK)
    q = np.empty(_BLOCK)
    xr = np.empty(_BLOCK)
    yr = np.empty(_BLOCK)
    zre = np.empty(_BLOCK)
    zim = np.empty(_BLOCK)
    tr = np.empty((nsum, _BLOCK))
    for s0 in range(0, n, _BLOCK):
        m = min(_BLOCK, n - s0)
        for i in range(m):
            xi, yi, zi = x[s0 + i], y[s0 + i], z[s0 + i]
            rho = 1.0 / (xi * xi + yi * yi + zi * zi)
            zr[i] = zi * rho
            q[i] = rho
            xr[i] = xi * rho
            yr[i] = yi * rho
            zre[i] = np.sqrt(rho)
            zim[i] = 0.0
        for k in range(kcols):
            if k > 0:
                c = sect[k]
                for i in range(m):
                    re = zre[i] * xr[i] - zim[i] * yr[i]
                    im = zre[i] * yr[i] + zim[i] * xr[i]
                    zre[i] = c * re
                    zim[i] = c * im
            # row j = k: L = 1
            for s in range(nsum):
                cs = kmat[k, s, k]
                for i in range(m):
                    tr[s, i] = cs
            if k + 1 < jrows:
                a1 = a[k + 1, k]
                for i in range(m):
                    l0[i] = 1.0
                    l1[i] = a1 * zr[i]
                for s in range(nsum):
                    cs = kmat[k, s, k + 1]
                    if cs != 0.0:
                        for i in range(m):
                            tr[s, i] += cs * l1[i]
            for j in range(k + 2, jrows):
                aj = a[j, k]
                bj = b[j, k]
                for i in range(m):
                    l2[i] = aj * zr[i] * l1[i] - bj * q[i] * l0[i]
                for s in range(nsum):
                    cs = kmat[k, s, j]
                    if cs != 0.0:
                        for i in range(m):
                            tr[s, i] += cs * l2[i]
                l0, l1, l2 = l1, l2, l0
            for s in range(half):
                for i in range(m):
                    acc_re[s, s0 + i] += tr[s, i] * zre[i] - tr[s + half, i] * zim[i]
                    acc_im[s, s0 + i] += tr[s, i] * zim[i] + tr[s + half, i] * zre[i]
