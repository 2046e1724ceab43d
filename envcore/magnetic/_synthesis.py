"""Spherical-harmonic synthesis of a degree-12 internal field (the WMM): two backends.

- ``CSynthesis`` (used when the compiled extension ``envcore._ckernels`` imports): the WMM
  report's / NOAA GeomagnetismLibrary's algorithm per point (geodetic -> geocentric, Gauss-
  normalised Legendre recursion with the Schmidt factors folded into the coefficients, the
  sums, NOAA's special sum for the east component at the poles, rotation to geodetic NED),
  in C with the GIL released; see ``envcore/_ckernels.c``.
- ``NumpySynthesis`` (below; the fallback when the extension is missing or disabled with
  ``ENVCORE_NO_CKERNELS=1``): the same field by polynomial features and BLAS products.

Both have one interface (``sets`` of (g, h), ``linear``, ``evaluate``); ``Synthesis`` is the
chosen one, ``BACKEND`` names it ("c" or "numpy"), ``BACKENDS`` holds the available ones. Both
are tested against NOAA's test values and agree to ~1e-10 nT (tests/magnetic/test_backends.py);
bench/magnetic.py times both.

The numpy backend, in detail.

The field follows the WMM report (Chulliat et al. 2020/2025, NOAA Technical Report, sections
1.2-1.3): geodetic (phi, lambda, h) -> geocentric spherical (phi', lambda, r) by eqs. (7)-(8),
the geocentric components

    X' = -sum_n (a/r)^(n+2) sum_m (g cos m lambda + h sin m lambda) dP_nm(sin phi')/dphi'
    Y' =  1/cos phi' sum_n (a/r)^(n+2) sum_m m (g sin m lambda - h cos m lambda) P_nm(sin phi')
    Z' = -sum_n (n+1) (a/r)^(n+2) sum_m (g cos m lambda + h sin m lambda) P_nm(sin phi')

(eqs. 10-12, P_nm Schmidt semi-normalised, a = 6371200 m) and the rotation to the geodetic
north/east/down frame X = X' cos(phi'-phi) - Z' sin(phi'-phi), Y = Y',
Z = X' sin(phi'-phi) + Z' cos(phi'-phi) (eq. 17).

How it is evaluated (~1-2e6 points/s here; the C kernel is 3-5x faster): with x = sin phi',
s = cos phi', every Schmidt function is P_nm(x) = s^m Q_nm(x) with Q_nm a polynomial of degree
n-m and parity n-m, and its derivative is dP_nm/dphi' = -s^(m-1) R_nm(x) with
R_nm = m x Q_nm - (1-x^2) Q_nm', a polynomial of parity n-m+1 (exact rational coefficients,
computed once). So each component is a sum over features
f_(n,m,c|s) = (a/r)^(n+2) s^m (cos|sin)(m lambda) of polynomials in x whose coefficients are
fixed numbers (Gauss coefficient x polynomial coefficient). Splitting the terms
by the parity of n-m, the contraction "features x fixed weights -> coefficients of the powers of
x" is one matrix product per parity class (BLAS), then a short sum over the even powers of x.
The Legendre values are never formed one by one; no Python loop runs over degrees or points
(only over m-blocks and over chunks of points).

Poles: X' and Y' are computed as (sum with an extra factor s) / s, which keeps full relative
precision as s -> 0 (every term of those sums carries at least one factor s) and gives the
proper limits at the geographic poles without special cases.
"""
from __future__ import annotations

from fractions import Fraction
from math import comb, factorial, sqrt
from typing import Any

import numpy as np

from .. import _compiled
from ..constants import WGS84_A_M, WGS84_E2

NMAX = 12
WMM_REFERENCE_RADIUS_M = 6371200.0          # WMM report, table 2 ("a")
CHUNK = 2048                                # points per pass (features stay in cache)
_NJ = NMAX // 2 + 1                         # powers x^(k0 + 2j), j = 0..6
_S_FLOOR = 1e-150                           # cos(phi') at an exact pole; keeps s^m finite


def _legendre_polys():
    """Q_nm and R_nm coefficient arrays (ascending powers of x) for 1 <= n <= 12, 0 <= m <= n.

    P_n(x) = 2^-n sum_k (-1)^k C(n,k) C(2n-2k, n) x^(n-2k) (Rodrigues), Q_nm = S_nm d^m P_n/dx^m
    with the Schmidt factor S_nm = sqrt((2 - delta_m0) (n-m)! / (n+m)!); exact until that factor.
    """
    q, r, dq = {}, {}, {}
    for n in range(1, NMAX + 1):
        base = [Fraction(0)] * (n + 1)
        for k in range(n // 2 + 1):
            base[n - 2 * k] += Fraction((-1) ** k * comb(n, k) * comb(2 * n - 2 * k, n), 2 ** n)
        c = base
        for m in range(n + 1):
            if m:
                c = [c[i + 1] * (i + 1) for i in range(len(c) - 1)]
            norm = sqrt((2.0 if m else 1.0) * factorial(n - m) / factorial(n + m))
            dc = [c[i + 1] * (i + 1) for i in range(len(c) - 1)]
            # R = m x Q - (1 - x^2) Q'
            rr = [Fraction(0)] * (len(c) + 1)
            for i, ci in enumerate(c):
                rr[i + 1] += m * ci
            for i, di in enumerate(dc):
                rr[i] -= di
                rr[i + 2] += di
            q[n, m] = np.array([float(v) for v in c]) * norm
            r[n, m] = np.array([float(v) for v in rr]) * norm
            dq[n, m] = np.array([float(v) for v in dc] or [0.0]) * norm
    return q, r, dq


_Q, _R, _DQ = _legendre_polys()


_CONTROLLER: list[Any] = []      # [threadpoolctl's ThreadpoolController or None], once


def _one_blas_thread():
    """Run the matrix products on one BLAS thread. The products are small (42 x ~90 x 2048):
    a second OpenBLAS thread gains little on an idle machine, and when the cores are shared
    (other processes, server requests) its spin-waiting made the synthesis 5-7x slower
    (measured here). threadpoolctl's limit costs ~20 us per call; without it, no limit."""
    if not _CONTROLLER:
        try:
            from threadpoolctl import ThreadpoolController
            _CONTROLLER.append(ThreadpoolController())
        except ImportError:
            _CONTROLLER.append(None)
    ctl = _CONTROLLER[0]
    if ctl is None:
        import contextlib
        return contextlib.nullcontext()
    return ctl.limit(limits=1, user_api="blas")


def _coef(poly: np.ndarray, k: int) -> float:
    return float(poly[k]) if 0 <= k < poly.size else 0.0


class _Layout:
    """One parity class p = (n - m) mod 2: which features it has, in which order."""

    def __init__(self, p: int):
        self.p = p
        # zonal features (m = 0): the degrees n with n = p (mod 2), as rows n-1 of rho
        self.zonal = slice(1 - p, NMAX, 2)
        zonal_n = list(range(2 - p, NMAX + 1, 2))
        self.nz = len(zonal_n)
        self.blocks = []                                     # (m, first rho row, count)
        self.feats = [("z", n, 0, 0) for n in zonal_n] + [("x", n, 0, 0) for n in zonal_n]
        for m in range(1, NMAX + 1):
            ns = list(range(m + p, NMAX + 1, 2))
            if ns:
                self.blocks.append((m, ns[0] - 1, len(ns)))
                self.feats += [("t", n, m, t) for n in ns for t in (0, 1)]
        self.nfeat = len(self.feats)

    def weights(self, g, h) -> np.ndarray:
        """Weight matrix (3 * 7, nfeat) of one coefficient set: rows (component X|Y|Z, j)."""
        kx, kyz = 1 - self.p, self.p                         # lowest power of x per output
        w = np.zeros((3, _NJ, self.nfeat))
        for fi, (kind, n, m, t) in enumerate(self.feats):
            for j in range(_NJ):
                if kind == "z":      # rho_n: zonal part of Z'
                    w[2, j, fi] = -(n + 1) * g[n, 0] * _coef(_Q[n, 0], kyz + 2 * j)
                elif kind == "x":    # s^2 rho_n: zonal part of s X' = -s^2 rho g Q'
                    w[0, j, fi] = -g[n, 0] * _coef(_DQ[n, 0], kx + 2 * j)
                else:                # rho_n s^m (cos|sin) m lambda
                    gc = g[n, m] if t == 0 else h[n, m]
                    w[0, j, fi] = gc * _coef(_R[n, m], kx + 2 * j)
                    ym = -m * h[n, m] if t == 0 else m * g[n, m]
                    w[1, j, fi] = ym * _coef(_Q[n, m], kyz + 2 * j)
                    w[2, j, fi] = -(n + 1) * gc * _coef(_Q[n, m], kyz + 2 * j)
        return w.reshape(3 * _NJ, self.nfeat)


_LAYOUTS = (_Layout(0), _Layout(1))


class NumpySynthesis:
    """Geodetic north/east/down field (nT) of one or more coefficient sets (g, h) at points.

    ``sets`` is a sequence of (g, h) arrays indexed [n, m] (e.g. the main field at an epoch and
    its secular variation); ``evaluate`` returns an array (len(sets), 3, npoints). The weights
    are linear in (g, h): ``Synthesis.linear`` combines precomputed ones without recomputing.
    """

    def __init__(self, sets=None, *, weights=None):
        self.classes = _LAYOUTS
        if weights is None:
            weights = [np.vstack([cls.weights(g, h) for g, h in sets]) for cls in _LAYOUTS]
        self.weights = [np.ascontiguousarray(w) for w in weights]
        self.nsets = self.weights[0].shape[0] // (3 * _NJ)

    @classmethod
    def linear(cls, terms) -> NumpySynthesis:
        """The kernel whose sets are linear combinations: ``terms`` is a list (one per output
        set) of lists of (factor, Synthesis of one set)."""
        weights = []
        for ci in range(len(_LAYOUTS)):
            rows = [sum(f * k.weights[ci] for f, k in combo) for combo in terms]
            weights.append(np.vstack(rows))
        return cls(weights=weights)

    def evaluate(self, sphi, cphi, slam, clam, h_m, chunk: int = CHUNK, post=None):
        """Field of every set at the points: (nsets, 3, n) array, or, with ``post``, None after
        calling ``post(start, stop, chunk_result)`` on each chunk (while it is in cache)."""
        n = sphi.shape[0]
        full = np.empty((self.nsets, 3, n)) if post is None else None
        workspaces: dict[int, dict[str, Any]] = {}
        with _one_blas_thread():
            self._run(sphi, cphi, slam, clam, h_m, chunk, post, full, workspaces, n)
        return full

    def _run(self, sphi, cphi, slam, clam, h_m, chunk, post, full, workspaces, n):
        for start in range(0, n, chunk):
            stop = min(start + chunk, n)
            size = stop - start
            ws = workspaces.get(size)
            if ws is None:
                ws = workspaces[size] = self._workspace(size)
            out = full[:, :, start:stop] if post is None else ws["out"]
            self._chunk(sphi[start:stop], cphi[start:stop], slam[start:stop],
                        clam[start:stop], h_m[start:stop], out, ws)
            if post is not None:
                post(start, stop, out)

    def _workspace(self, n):
        rows = self.nsets * 3 * _NJ
        return {"rho": np.empty((NMAX, n)), "x2p": np.empty((_NJ, n)),
                "tau": np.empty((NMAX, n), dtype=complex),
                "F": [np.empty((c.nfeat, n)) for c in self.classes],
                "o": np.empty((rows, n)), "S": np.empty((2, self.nsets * 3, n)),
                "out": np.empty((self.nsets, 3, n))}

    def _chunk(self, sphi, cphi, slam, clam, h, out, ws):
        n = sphi.shape[0]
        # Geodetic -> geocentric (WMM report eqs. 7-8).
        rc = WGS84_A_M / np.sqrt(1.0 - WGS84_E2 * sphi * sphi)
        p = (rc + h) * cphi
        z = (rc * (1.0 - WGS84_E2) + h) * sphi
        rinv = 1.0 / np.sqrt(p * p + z * z)
        x = z * rinv                                   # sin phi'
        s = np.maximum(p * rinv, _S_FLOOR)             # cos phi'
        q = WMM_REFERENCE_RADIUS_M * rinv
        rho, x2p, tau = ws["rho"], ws["x2p"], ws["tau"]
        np.multiply(q * q, q, out=rho[0])              # (a/r)^(n+2), n = 1..12
        for i in range(1, NMAX):
            np.multiply(rho[i - 1], q, out=rho[i])
        x2 = x * x
        x2p[0] = 1.0
        x2p[1] = x2
        for j in range(2, _NJ):
            np.multiply(x2p[j - 1], x2, out=x2p[j])
        tau[0].real = clam                             # s^m exp(i m lambda), m = 1..12
        tau[0].imag = slam
        tau[0] *= s
        for m in range(1, NMAX):
            np.multiply(tau[m - 1], tau[0], out=tau[m])
        trig = tau.view(np.float64).reshape(NMAX, n, 2).transpose(0, 2, 1)   # (m-1, cos|sin, n)
        s2 = s * s
        S, o = ws["S"], ws["o"]
        for ci, (cls, W, F) in enumerate(zip(self.classes, self.weights, ws["F"], strict=True)):
            nz = cls.nz
            F[:nz] = rho[cls.zonal]
            np.multiply(rho[cls.zonal], s2, out=F[nz:2 * nz])
            row = 2 * nz
            for m, first, count in cls.blocks:
                np.multiply(rho[first:first + 2 * count - 1:2, None, :], trig[m - 1][None],
                            out=F[row:row + 2 * count].reshape(count, 2, n))
                row += 2 * count
            np.matmul(W, F, out=o)
            np.einsum("cjn,jn->cn", o.reshape(self.nsets * 3, _NJ, n), x2p, out=S[ci])
        # lowest powers: class 0 has X at x^1, Y and Z at x^0; class 1 the opposite
        S0 = S[0].reshape(self.nsets, 3, n)
        S1 = S[1].reshape(self.nsets, 3, n)
        S0[:, 0] *= x
        S1[:, 1:] *= x
        S0 += S1
        xs = S0[:, 0] / s                              # X' (geocentric north)
        ys = S0[:, 1] / s                              # Y' (east)
        zs = S0[:, 2]                                  # Z' (geocentric down)
        cpsi = s * cphi + x * sphi                     # cos(phi' - phi)
        spsi = x * cphi - s * sphi                     # sin(phi' - phi)
        np.subtract(xs * cpsi, zs * spsi, out=out[:, 0])
        out[:, 1] = ys
        np.add(xs * spsi, zs * cpsi, out=out[:, 2])


# ----------------------------------------------------------------------------- C backend
_CK = _compiled.load()
C_CHUNK = 8192          # points per call of ``post`` (the derived elements, while in cache)


class CSynthesis:
    """The interface of :class:`NumpySynthesis`, evaluated by ``envcore._ckernels``
    (``wmm_synthesis``: one pass per point, GIL released). Holds the sets' Gauss coefficients
    as arrays g, h of shape (nsets, 13, 13)."""

    def __init__(self, sets=None, *, gh=None):
        if gh is None:
            gh = (np.stack([np.asarray(g, dtype=float) for g, _ in sets]),
                  np.stack([np.asarray(h, dtype=float) for _, h in sets]))
        self.g = np.ascontiguousarray(gh[0], dtype=float).reshape(-1, NMAX + 1, NMAX + 1)
        self.h = np.ascontiguousarray(gh[1], dtype=float).reshape(-1, NMAX + 1, NMAX + 1)
        self.nsets = self.g.shape[0]

    @classmethod
    def linear(cls, terms) -> CSynthesis:
        """As :meth:`NumpySynthesis.linear`: the sets are linear in (g, h), so the combined
        coefficients are the same combinations (e.g. g(t) = g(t0) + (t - t0) dg/dt)."""
        g = np.vstack([sum(f * k.g for f, k in combo) for combo in terms])
        h = np.vstack([sum(f * k.h for f, k in combo) for combo in terms])
        return cls(gh=(g, h))

    def evaluate(self, sphi, cphi, slam, clam, h_m, chunk: int = C_CHUNK, post=None):
        """Field of every set at the points: (nsets, 3, n) array, or, with ``post``, None after
        calling ``post(start, stop, chunk_result)`` on each chunk of ``chunk`` points."""
        args = [np.ascontiguousarray(a, dtype=float) for a in (sphi, cphi, slam, clam, h_m)]
        n = args[0].shape[0]
        run = _CK.wmm_synthesis
        consts = (self.g, self.h, NMAX, WMM_REFERENCE_RADIUS_M, WGS84_A_M, WGS84_E2)
        if post is None:
            full = np.empty((self.nsets, 3, n))
            run(*consts, *args, full)
            return full
        buf = np.empty(self.nsets * 3 * min(chunk, max(n, 1)))
        for start in range(0, n, chunk):
            stop = min(start + chunk, n)
            out = buf[:self.nsets * 3 * (stop - start)].reshape(self.nsets, 3, stop - start)
            run(*consts, *(a[start:stop] for a in args), out)
            post(start, stop, out)
        return None


BACKENDS: dict[str, type[NumpySynthesis] | type[CSynthesis]] = {"numpy": NumpySynthesis}
if _CK is not None:
    BACKENDS["c"] = CSynthesis
BACKEND = "c" if _CK is not None else "numpy"
Synthesis = BACKENDS[BACKEND]
