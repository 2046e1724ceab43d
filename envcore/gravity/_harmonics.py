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

Two backends evaluate these sums (``evaluate(..., backend=)``; ``BACKEND`` is the default):

- ``"c"``: ``sh_gravity`` in ``envcore._ckernels`` (envcore/_ckernels.c), used whenever the
  extension is built: per block of points, column by column, the recursion fused with the
  six (or eight) sums, GIL released. It reads the table of :func:`_ctable`.
- ``"numpy"`` (the fallback, or with ``ENVCORE_NO_CKERNELS=1``): :func:`_kernel` below, the
  column recursion on arrays of points and the sums over degree as matrix products.

Both compute the same sums from the same coefficients (:func:`_recursion`) and agree to a
few ulp (tests/gravity/test_gravity.py runs every test on both).
"""
from __future__ import annotations

import functools

import numpy as np

from .. import _compiled
from ._fields import SphericalHarmonicField

CHUNK = 4096      # points per pass: the L table (degree x CHUNK) stays in L2/L3 cache

_CK = _compiled.load()
_ACC_ROWS = [0, 1, 2, 4, 5, 6]      # A, B, Cz real parts, then imaginary parts (no U)
BACKENDS = ("c", "numpy") if _CK is not None else ("numpy",)
BACKEND = BACKENDS[0]


@functools.lru_cache(maxsize=16)
def _recursion(field: SphericalHarmonicField, n_max: int, m_max: int):
    """Recursion coefficients a, b (jrows, kcols), the sectoral factors (kcols) and the
    summation matrix (kcols, 8, jrows): rows (A, B, Cz, U) real parts, then imaginary parts,
    for one field truncated at (n, m)."""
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
    k_u[n_idx, m_idx] = c
    # Ratios of the normalising factors N(n, m) = sqrt((2 - delta_m0)(2n + 1)(n - m)!/(n + m)!)
    # in closed form: the factorials cancel, so nothing overflows or underflows at any degree
    # (N itself underflows beyond n + m ~ 340).
    nf, mf = n_idx.astype(float), m_idx.astype(float)
    g = (2 * nf + 1) / (2 * nf + 3)
    f3 = (nf - mf + 1) * np.sqrt(g * (nf + mf + 1) / (nf - mf + 1))      # N(n,m)/N(n+1,m)
    k_c[n_idx + 1, m_idx] = -f3 * c
    f1 = np.sqrt(np.where(m_idx == 0, 0.5, 1.0) * g * (nf + mf + 1) * (nf + mf + 2))
    f1 = np.where(m_idx == 0, f1, 0.5 * f1)                              # N(n,m)/N(n+1,m+1)
    k_a[n_idx + 1, m_idx + 1] = -f1 * c
    sel = m_idx >= 1
    n1, m1, g1 = nf[sel], mf[sel], g[sel]
    f2 = (0.5 * (n1 - m1 + 2) * (n1 - m1 + 1)                            # N(n,m)/N(n+1,m-1)
          * np.sqrt(np.where(m1 == 1, 2.0, 1.0) * g1 / ((n1 - m1 + 1) * (n1 - m1 + 2))))
    k_b[n_idx[sel] + 1, m_idx[sel] - 1] = f2 * c[sel]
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
    return a, b, sect, kmat


@functools.lru_cache(maxsize=16)
def _tables(field: SphericalHarmonicField, n_max: int, m_max: int):
    """The numpy kernel's per-column tables."""
    a, b, sect, kmat = _recursion(field, n_max, m_max)
    kcols, _, jrows = kmat.shape
    # Per column: the a, b coefficients of its rows (contiguous), and its summation blocks
    # (all 8 rows, and the 6 acceleration rows: A, B, Cz real then imaginary).
    cols = []
    for kk in range(kcols):
        block = kmat[kk][:, kk:]
        cols.append((np.ascontiguousarray(a[kk + 2:, kk]), np.ascontiguousarray(b[kk + 2:, kk]),
                     float(a[kk + 1, kk]) if kk + 1 < jrows else 0.0,
                     np.ascontiguousarray(block), np.ascontiguousarray(block[_ACC_ROWS])))
    return cols, sect, jrows


@functools.lru_cache(maxsize=16)
def _ctable(field: SphericalHarmonicField, n_max: int, m_max: int, potential: bool):
    """The C kernel's table: per column k and row j = k..jrows-1 (lower triangle, column by
    column), a(j, k), b(j, k) and the 6 (or with the potential 8) summation coefficients."""
    a, b, sect, kmat = _recursion(field, n_max, m_max)
    kcols, _, jrows = kmat.shape
    sums = kmat if potential else kmat[:, _ACC_ROWS, :]
    full = np.concatenate([a.T[:, :, None], b.T[:, :, None], sums.transpose(0, 2, 1)], axis=2)
    lower = np.arange(jrows)[None, :] >= np.arange(kcols)[:, None]
    return np.ascontiguousarray(full[lower]), np.ascontiguousarray(sect), jrows, kcols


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


def evaluate(field: SphericalHarmonicField, r_ecef_m: np.ndarray, n_max: int, m_max: int,
             potential: bool = False, chunk: int = CHUNK, backend: str | None = None):
    """Acceleration (..., 3) m/s^2 (ECEF, gravitation only) and, if asked, potential (...)
    m^2/s^2 of ``field`` truncated to degree ``n_max`` and order ``m_max``.

    ``backend``: "c" (``envcore._ckernels``), "numpy", or None for ``BACKEND`` (the C kernel
    when the extension is built and not disabled by ``ENVCORE_NO_CKERNELS=1``)."""
    backend = BACKEND if backend is None else backend
    if backend not in BACKENDS:
        raise ValueError(f"backend must be one of {', '.join(BACKENDS)}; got {backend!r}"
                         + (" (envcore._ckernels is not built or is disabled)"
                            if backend == "c" else ""))
    shape = r_ecef_m.shape[:-1]
    n_max, m_max = int(n_max), int(m_max)
    if backend == "c":
        table, sect, jrows, kcols = _ctable(field, n_max, m_max, bool(potential))
        r = np.ascontiguousarray(r_ecef_m, dtype=float).reshape(-1, 3)
        acc_out: np.ndarray = np.empty(r.shape)
        pot_out = np.empty(r.shape[0]) if potential else None
        _CK.sh_gravity(table, sect, jrows, kcols, field.radius_m, field.gm_m3_s2, r, acc_out,
                       pot_out)
        acc_out = acc_out.reshape(shape + (3,))
        return (acc_out, pot_out.reshape(shape)) if pot_out is not None else acc_out
    flat = r_ecef_m.reshape(-1, 3) / field.radius_m     # unit radius: R = 1 in the recursion
    cols, sect, jrows = _tables(field, n_max, m_max)
    n = flat.shape[0]
    acc_out = np.empty((n, 3))
    pot_out = np.empty(n) if potential else None      # None exactly when not potential
    gm_r2 = field.gm_m3_s2 / field.radius_m ** 2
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
        if pot_out is not None:
            pot_out[start:stop] = field.gm_m3_s2 / field.radius_m * acc[3].real
    acc_out = acc_out.reshape(shape + (3,))
    if pot_out is not None:
        return acc_out, pot_out.reshape(shape)
    return acc_out
