"""Fully normalised spherical-harmonic gravity: a pole-free Cartesian recursion, vectorised.

Algorithm: the V/W recursion of Cunningham (1970) as given by Montenbruck & Gill, *Satellite
Orbits* (2000), sec. 3.2.4-3.2.5, eqs. 3.29-3.33, rewritten for fully normalised coefficients.
With Z(n, m) = V(n, m) + i W(n, m) = (R/r)^(n+1) Pbar(n, m)(sin phi) e^(i m lambda), which
depends on x, y, z only through rational expressions (no latitude, no 1/cos(phi)), so there
is no singularity at the poles or on the axis:

    Z(0, 0) = R/r
    Z(m, m) = c_m (x + i y) R/r^2 Z(m-1, m-1)      c_1 = sqrt(3), c_m = sqrt((2m+1)/(2m))
    Z(n, m) = a(n, m) z R/r^2 Z(n-1, m) - b(n, m) R^2/r^2 Z(n-2, m)
    a = sqrt((2n+1)(2n-1)/((n-m)(n+m)))
    b = sqrt((2n+1)(n+m-1)(n-m-1)/((2n-3)(n+m)(n-m)))

(the same normalised coefficients as the standard forward-column recursion, Holmes &
Featherstone 2002, eqs. 11-12). Each column m is Z(m, m) times a real sequence L(n, m) with
the same recursion started at L(m, m) = 1, so the column recursion runs on real arrays over
points; the sums over degree of each column are one matrix product (coefficients x L).

Accelerations (M&G eq. 3.33), with Chat = C - i S and the normalisation ratios folded in:

    a_x = GM/R^2 Re(A + B),   a_y = GM/R^2 Im(A - B),   a_z = GM/R^2 Re(Cz)
    A  = -sum f1(n, m) Chat(n, m) Z(n+1, m+1)        f1 = N(n,m)/N(n+1,m+1) (x 1/2 for m > 0)
    B  =  sum f2(n, m) Chat(n, m) Z(n+1, m-1), m>0   f2 = (n-m+2)(n-m+1)/2 N(n,m)/N(n+1,m-1)
    Cz = -sum f3(n, m) Chat(n, m) Z(n+1, m)          f3 = (n-m+1) N(n,m)/N(n+1,m)

and the potential U = GM/R Re(sum Chat(n, m) Z(n, m)). Values underflow gracefully (to 0)
only for terms far below double precision; the recursion is stable to degree ~1000 outside
the polar caps and to well beyond the shipped degrees everywhere.
"""
from __future__ import annotations

import functools

import numpy as np

from ._fields import SphericalHarmonicField, normalisation

CHUNK = 4096      # points per pass: the L table (degree x CHUNK) stays in L2/L3 cache


@functools.lru_cache(maxsize=16)
def _tables(field: SphericalHarmonicField, n_max: int, m_max: int):
    """Recursion coefficients and the summation matrix for one field truncated at (n, m)."""
    nn, mm = n_max, m_max
    chat = np.zeros((nn + 1, mm + 1), complex)
    chat[:, :] = (field.c[:nn + 1, :mm + 1] - 1j * field.s[:nn + 1, :mm + 1])
    chat[np.triu_indices(nn + 1, 1, mm + 1)] = 0.0
    jrows, kcols = nn + 2, mm + 2
    k_a = np.zeros((jrows, kcols), complex)   # rows j = n + 1 (or n for the potential)
    k_b = np.zeros_like(k_a)
    k_c = np.zeros_like(k_a)
    k_u = np.zeros_like(k_a)
    n_idx, m_idx = np.nonzero(np.tril(np.ones((nn + 1, mm + 1), bool)))
    c = chat[n_idx, m_idx]
    log_n = np.log(normalisation(n_idx, m_idx))
    k_u[n_idx, m_idx] = c
    f3 = (n_idx - m_idx + 1) * np.exp(log_n - np.log(normalisation(n_idx + 1, m_idx)))
    k_c[n_idx + 1, m_idx] = -f3 * c
    f1 = np.exp(log_n - np.log(normalisation(n_idx + 1, m_idx + 1)))
    f1 = np.where(m_idx == 0, f1, 0.5 * f1)
    k_a[n_idx + 1, m_idx + 1] = -f1 * c
    sel = m_idx >= 1
    n1, m1 = n_idx[sel], m_idx[sel]
    f2 = (0.5 * (n1 - m1 + 2) * (n1 - m1 + 1)
          * np.exp(log_n[sel] - np.log(normalisation(n1 + 1, m1 - 1))))
    k_b[n1 + 1, m1 - 1] = f2 * c[sel]
    # Rows (A, B, Cz, U), real parts then imaginary parts: (8, jrows, kcols).
    kmat = np.stack([k_a, k_b, k_c, k_u])
    kmat = np.ascontiguousarray(np.concatenate([kmat.real, kmat.imag]).transpose(2, 0, 1))
    j = np.arange(jrows, dtype=float)[:, None]
    k = np.arange(kcols, dtype=float)[None, :]
    with np.errstate(divide="ignore", invalid="ignore"):
        a = np.sqrt((2 * j + 1) * (2 * j - 1) / ((j - k) * (j + k)))
        b = np.sqrt((2 * j + 1) * (j + k - 1) * (j - k - 1) / ((2 * j - 3) * (j + k) * (j - k)))
    a = np.where(j > k, a, 0.0)
    b = np.where(j > k + 1, b, 0.0)
    sect = np.ones(kcols)
    if kcols > 1:
        sect[1] = np.sqrt(3.0)
    ks = np.arange(2, kcols)
    sect[2:] = np.sqrt((2 * ks + 1) / (2 * ks))
    # Per column: the a, b coefficients of its rows (contiguous), and its summation blocks
    # (all 8 rows, and the 6 acceleration rows: A, B, Cz real then imaginary).
    cols = []
    for kk in range(kcols):
        block = kmat[kk][:, kk:]
        cols.append((np.ascontiguousarray(a[kk + 2:, kk]), np.ascontiguousarray(b[kk + 2:, kk]),
                     float(a[kk + 1, kk]) if kk + 1 < jrows else 0.0,
                     np.ascontiguousarray(block), np.ascontiguousarray(block[[0, 1, 2, 4, 5, 6]])))
    dense = (a, b, sect, np.ascontiguousarray(kmat),
             np.ascontiguousarray(kmat[:, [0, 1, 2, 4, 5, 6], :]))
    return cols, sect, jrows, dense


# OpenBLAS runs a matrix product on several threads once m*n*k exceeds 65536 * 4; on a loaded
# machine those threads wait for cores and a 0.3 ms product takes 3 ms (measured here, bench/
# gravity.py). The (rows x J) @ (J x points) products are therefore cut into column blocks
# that stay below that size and run on the calling thread.
_BLAS_SINGLE_THREAD_MNK = 262144


def _product(kb: np.ndarray, lmat: np.ndarray) -> np.ndarray:
    rows, j = kb.shape
    npts = lmat.shape[1]
    step = max(32, (_BLAS_SINGLE_THREAD_MNK // max(rows * j, 1)) // 32 * 32)
    if step >= npts:
        return kb @ lmat
    out = np.empty((rows, npts))
    for s in range(0, npts, step):
        out[:, s:s + step] = kb @ lmat[:, s:s + step]
    return out


def _kernel(x, y, z, cols, sect, jrows, potential: bool):
    """Sums (A, B, Cz[, U]) of the module docstring for one chunk of points (1-d arrays)."""
    npts = x.shape[0]
    r2 = x * x + y * y + z * z
    rho = 1.0 / r2
    rr = np.sqrt(rho)                       # 1/r (R scaled out: see _evaluate)
    zr = z * rho
    q = rho
    xy = (x + 1j * y) * rho
    zkk = rr.astype(complex)
    lmat = np.empty((jrows, npts))
    rows = list(lmat)
    tmp = np.empty(npts)
    nsum = 8 if potential else 6
    acc = np.zeros((4, npts), complex)
    for kk, (acol, bcol, a1, kblock8, kblock6) in enumerate(cols):
        if kk:
            zkk = zkk * (sect[kk] * xy)
        rows[kk].fill(1.0)
        if kk + 1 < jrows:
            np.multiply(zr, a1, out=rows[kk + 1])
        if acol.size:
            az = np.multiply.outer(acol, zr)
            bq = np.multiply.outer(bcol, q)
            for i in range(acol.size):
                j = kk + 2 + i
                np.multiply(az[i], rows[j - 1], out=rows[j])
                np.multiply(bq[i], rows[j - 2], out=tmp)
                rows[j] -= tmp
        if nsum == 8:
            part = _product(kblock8, lmat[kk:])
            acc += (part[:4] + 1j * part[4:]) * zkk
        else:
            part = _product(kblock6, lmat[kk:])
            acc[:3] += (part[:3] + 1j * part[3:]) * zkk
    return acc


_COMPILED = []


def _compiled():
    """The numba kernel (``_harmonics_numba``) if numba is installed and not disabled by
    ``ENVCORE_NO_NUMBA=1``; else None (numpy kernel)."""
    if not _COMPILED:
        import os
        kern = None
        if os.environ.get("ENVCORE_NO_NUMBA", "") not in ("1", "true", "yes"):
            try:
                from ._harmonics_numba import kernel as kern
            except ImportError:
                kern = None
        _COMPILED.append(kern)
    return _COMPILED[0]


def evaluate(field: SphericalHarmonicField, r_ecef_m: np.ndarray, n_max: int, m_max: int,
             potential: bool = False, chunk: int = CHUNK, use_compiled: bool | None = None):
    """Acceleration (..., 3) m/s^2 (ECEF, gravitation only) and, if asked, potential (...)
    m^2/s^2 of ``field`` truncated to degree ``n_max`` and order ``m_max``.

    ``use_compiled``: None = the numba kernel when available, True/False to choose (False =
    numpy; True falls back to numpy when numba is missing)."""
    shape = r_ecef_m.shape[:-1]
    flat = r_ecef_m.reshape(-1, 3) / field.radius_m     # unit radius: R = 1 in the recursion
    cols, sect, jrows, dense = _tables(field, int(n_max), int(m_max))
    n = flat.shape[0]
    acc_out = np.empty((n, 3))
    pot_out = np.empty(n) if potential else None
    gm_r2 = field.gm_m3_s2 / field.radius_m ** 2
    compiled = _compiled() if use_compiled is None else (_compiled() if use_compiled else None)
    if compiled is not None and n:
        a, b, sect_, k8, k6 = dense
        nsum = 8 if potential else 6
        acc_re = np.zeros((nsum // 2, n))
        acc_im = np.zeros((nsum // 2, n))
        x, y, z = (np.ascontiguousarray(flat[:, i]) for i in range(3))
        compiled(x, y, z, a, b, sect_, k8 if potential else k6, nsum, acc_re, acc_im)
        acc_out[:, 0] = gm_r2 * (acc_re[0] + acc_re[1])
        acc_out[:, 1] = gm_r2 * (acc_im[0] - acc_im[1])
        acc_out[:, 2] = gm_r2 * acc_re[2]
        acc_out = acc_out.reshape(shape + (3,))
        if potential:
            return acc_out, (field.gm_m3_s2 / field.radius_m * acc_re[3]).reshape(shape)
        return acc_out
    for start in range(0, max(n, 1), chunk):
        stop = min(start + chunk, n)
        if stop <= start:
            break
        p = flat[start:stop]
        acc = _kernel(np.ascontiguousarray(p[:, 0]), np.ascontiguousarray(p[:, 1]),
                      np.ascontiguousarray(p[:, 2]), cols, sect, jrows, potential)
        a_sum, b_sum, c_sum = acc[0], acc[1], acc[2]
        acc_out[start:stop, 0] = gm_r2 * (a_sum + b_sum).real
        acc_out[start:stop, 1] = gm_r2 * (a_sum - b_sum).imag
        acc_out[start:stop, 2] = gm_r2 * c_sum.real
        if potential:
            pot_out[start:stop] = field.gm_m3_s2 / field.radius_m * acc[3].real
    acc_out = acc_out.reshape(shape + (3,))
    if potential:
        return acc_out, pot_out.reshape(shape)
    return acc_out
