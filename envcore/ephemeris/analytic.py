"""Low-precision analytic Sun and Moon: van Flandern & Pulkkinen (1979), vectorised.

T. C. van Flandern & K. F. Pulkkinen, "Low-precision formulae for planetary positions",
Astrophysical Journal Supplement 41, 391-411 (1979): trigonometric series in the fundamental
arguments (mean longitudes and anomalies, in revolutions, linear in d = JD - 2451545.0) for the
geocentric ecliptic longitude, latitude and distance of the Moon (terms to ~1") and the Sun.
The authors give their accuracy as about 1 arcminute over several centuries around 2000.
Measured here against JPL DE405 over 1900-2100 (2000 random epochs): Sun direction <= 0.25
arcmin (RMS 0.07'), Moon direction <= 0.47 arcmin (RMS 0.16'), distances <= 1.4e-4 relative;
tests/ephemeris/test_ephemeris.py asserts 1 arcmin and 1e-3.

Frame: the series refer to the true ecliptic and equinox of date (they carry the principal
nutation term, -17.2" sin(Omega), and the obliquity carries +9.2" cos(Omega)). Here the
principal nutation is removed (longitude and obliquity then refer to the mean ecliptic and
equinox of date) and the vector is precessed to the mean equator and equinox of J2000 with the
IAU 1976 angles zeta_A, z_A, theta_A (Lieske et al. 1977, A&A 58, 1). The result is within the
23 mas frame bias of GCRS/ICRF axes, which is far below the accuracy of the series: the
positions are "ECI" in the GCRS sense. Geometric positions (no light time, no aberration).

Time argument: TT (TDB-TT < 2 ms is irrelevant at this accuracy).

The module is a little over 400 lines because the published series (the data) and the one
program that evaluates them on either back end are read together, term against equation.

Evaluation: each term's angle is built by angle addition (complex products of exp(i a) of the
fundamental arguments, see ``_Plan``), so the ~130 terms of the Sun and Moon cost one sine and
cosine per fundamental argument and ~1 complex multiplication per term. The program runs in
``vfp_position`` of ``envcore._ckernels`` when it is built (``BACKEND = "c"``), else (or with
``ENVCORE_NO_CKERNELS=1``) in numpy (``"numpy"``); the two agree to ~2e-15 relative
(tests/ephemeris/test_ephemeris_kernels.py).

Speed: for many epochs within a short span (the usual case: a trajectory), the series are
evaluated on a grid of nodes every 1/16 day and interpolated with 4-point (cubic) Lagrange
polynomials; the interpolation error (< 2 m for the Moon, ~1e-3 arcsec) is negligible against
the series' own. Sparse epochs are evaluated directly.
"""
from __future__ import annotations

import numpy as np

from .. import _compiled
from .._chunks import map_chunks
from ..constants import ARCSEC_RAD, AU_M

# Fundamental arguments (revolutions): value at J2000.0 and rate per day (V&P 1979, table 1).
#                      name: (at J2000,   per day)
_ARGS = {
    "lm": (0.606434, 0.03660110129),   # Moon mean longitude
    "gm": (0.374897, 0.03629164709),   # Moon mean anomaly
    "fm": (0.259091, 0.03674819520),   # Moon argument of latitude
    "em": (0.827362, 0.03386319198),   # Moon mean elongation from the Sun
    "rm": (0.347343, -0.00014709391),  # longitude of the Moon's ascending node
    "ls": (0.779072, 0.00273790931),   # Sun mean longitude
    "gs": (0.993126, 0.00273777850),   # Sun mean anomaly
    "lv": (0.505498, 0.00445046867),   # Venus mean longitude
    "g2": (0.140023, 0.00445036173),   # Venus mean anomaly
    "g4": (0.053856, 0.00145561327),   # Mars mean anomaly
    "g5": (0.056531, 0.00023080893),   # Jupiter mean anomaly
}
_NAMES = tuple(_ARGS)
_IDX = {n: i for i, n in enumerate(_NAMES)}
_A0 = np.array([_ARGS[n][0] for n in _NAMES])
_A1 = np.array([_ARGS[n][1] for n in _NAMES])


def _term(coef, expr, func="sin", tcoef=0.0):
    """One series term: coef * func(sum of multiples of the arguments) (+ tcoef * T * ...).
    ``expr`` is like "gm-2em+gs" (integer multiples of argument names)."""
    mult = np.zeros(len(_NAMES))
    for token in expr.replace("-", "+-").split("+"):
        token = token.strip()
        if not token:
            continue
        sign = -1.0 if token.startswith("-") else 1.0
        token = token.lstrip("-")
        digits = ""
        while token[0].isdigit():
            digits, token = digits + token[0], token[1:]
        mult[_IDX[token]] += sign * (float(digits) if digits else 1.0)
    return coef, tcoef, func, mult


# Moon: ecliptic longitude (arcsec, added to lm), V&P 1979 table 4.
_MOON_LON = [
    _term(22640, "gm"), _term(-4586, "gm-2em"), _term(2370, "2em"), _term(769, "2gm"),
    _term(-668, "gs"), _term(-412, "2fm"), _term(-212, "2gm-2em"), _term(-206, "gm-2em+gs"),
    _term(192, "gm+2em"), _term(165, "2em-gs"), _term(148, "gm-gs"), _term(-125, "em"),
    _term(-110, "gm+gs"), _term(-55, "2fm-2em"), _term(-45, "gm+2fm"), _term(40, "gm-2fm"),
    _term(-38, "gm-4em"), _term(36, "3gm"), _term(-31, "2gm-4em"), _term(28, "gm-2em-gs"),
    _term(-24, "2em+gs"), _term(19, "gm-em"), _term(18, "em+gs"), _term(15, "gm+2em-gs"),
    _term(14, "2gm+2em"), _term(14, "4em"), _term(-13, "3gm-2em"), _term(-10, "rm"),
    _term(-11, "gm+16ls-18lv", tcoef=4), _term(9, "gm+16ls-18lv", "cos", tcoef=4),
    _term(10, "2gm-gs"), _term(9, "gm-2fm-2em"), _term(-9, "2gm-2em+gs"), _term(-8, "gm+em"),
    _term(8, "2em-2gs"), _term(-8, "2gm+gs"), _term(-7, "2gs"), _term(-7, "gm-2em+2gs"),
    _term(-6, "gm-2fm+2em"), _term(-6, "2fm+2em"), _term(-4, "gm-4em+gs"),
    _term(-4, "2gm+2fm"), _term(3, "gm-3em"), _term(-3, "gm+2em+gs"),
    _term(-3, "2gm-4em+gs"), _term(3, "gm-2gs"), _term(3, "gm-2em-2gs"),
    _term(-2, "2gm-2em-gs"), _term(-2, "2fm-2em+gs"), _term(2, "gm+4em"), _term(2, "4gm"),
    _term(2, "4em-gs"), _term(2, "2gm-em"),
]
# (the -10" sin(rm) above is V&P's -17" nutation term plus their +7" lunar term; the nutation
# part is removed again in _mean_of_date, leaving the mean-equinox longitude.)

# Moon: ecliptic latitude (arcsec).
_MOON_LAT = [
    _term(18461, "fm"), _term(1010, "gm+fm"), _term(1000, "gm-fm"), _term(-624, "fm-2em"),
    _term(-199, "gm-fm-2em"), _term(-167, "gm+fm-2em"), _term(117, "fm+2em"),
    _term(62, "2gm+fm"), _term(33, "gm-fm+2em"), _term(32, "2gm-fm"), _term(-30, "fm-2em+gs"),
    _term(-16, "2gm-2em+fm"), _term(15, "gm+fm+2em"), _term(12, "fm-2em-gs"),
    _term(-9, "gm-fm-2em+gs"), _term(-8, "fm+rm"), _term(8, "fm+2em-gs"),
    _term(-7, "gm+fm-2em+gs"), _term(7, "gm+fm-gs"), _term(-7, "gm+fm-4em"), _term(-6, "fm+gs"),
    _term(-6, "3fm"), _term(6, "gm-fm-gs"), _term(-5, "fm+em"), _term(-5, "gm+fm+gs"),
    _term(-5, "gm-fm+gs"), _term(5, "fm-gs"), _term(5, "fm-em"), _term(4, "3gm+fm"),
    _term(-4, "fm-4em"), _term(-3, "gm-fm-4em"), _term(3, "gm-3fm"), _term(-2, "2gm-fm-4em"),
    _term(-2, "3fm-2em"), _term(2, "2gm-fm+2em"), _term(2, "gm-fm+2em-gs"),
    _term(2, "2gm-fm-2em"), _term(2, "3gm-fm"),
]

# Moon: distance (Earth radii of 6378.14 km); constant 60.36298.
_MOON_DIST = [
    _term(-3.27746, "gm", "cos"), _term(-0.57994, "gm-2em", "cos"),
    _term(-0.46357, "2em", "cos"), _term(-0.08904, "2gm", "cos"),
    _term(0.03865, "2gm-2em", "cos"), _term(-0.03237, "2em-gs", "cos"),
    _term(-0.02688, "gm+2em", "cos"), _term(-0.02358, "gm-2em+gs", "cos"),
    _term(-0.02030, "gm-gs", "cos"), _term(0.01719, "em", "cos"),
    _term(0.01671, "gm+gs", "cos"), _term(0.01247, "gm-2fm", "cos"),
    _term(0.00704, "gs", "cos"), _term(0.00529, "2em+gs", "cos"),
    _term(-0.00524, "gm-4em", "cos"), _term(0.00398, "gm-2em-gs", "cos"),
    _term(-0.00366, "3gm", "cos"), _term(-0.00295, "2gm-4em", "cos"),
    _term(-0.00263, "em+gs", "cos"), _term(0.00249, "3gm-2em", "cos"),
    _term(-0.00221, "gm+2em-gs", "cos"), _term(0.00185, "2fm-2em", "cos"),
    _term(-0.00161, "2em-2gs", "cos"), _term(0.00147, "gm+2fm-2em", "cos"),
    _term(-0.00142, "4em", "cos"), _term(0.00139, "2gm-2em+gs", "cos"),
    _term(-0.00118, "gm-4em+gs", "cos"), _term(-0.00116, "2gm+2em", "cos"),
    _term(-0.00110, "2gm-gs", "cos"),
]
_MOON_DIST0 = 60.36298
_EARTH_RADIUS_VP_M = 6378140.0

# Sun: ecliptic longitude (arcsec, added to ls), V&P 1979 table 3; -17" sin(rm) is nutation.
_SUN_LON = [
    _term(6910, "gs", tcoef=-17), _term(72, "2gs"), _term(-7, "gs-g5", "cos"),
    _term(6, "lm-ls"), _term(5, "4gs-8g4+3g5"), _term(-5, "2gs-2g2", "cos"),
    _term(-4, "gs-g2"), _term(4, "4gs-8g4+3g5", "cos"), _term(3, "2gs-2g2"), _term(-3, "g5"),
    _term(-3, "2gs-2g5"), _term(-17, "rm"),
]
# Sun: distance (AU); constant 1.00014.
_SUN_DIST = [_term(-0.01675, "gs", "cos"), _term(-0.00014, "2gs", "cos")]
_SUN_DIST0 = 1.00014

# Principal nutation (IAU 1980 theory, leading terms): dpsi = -17.1996" sin(Omega),
# deps = 9.2025" cos(Omega). Mean obliquity eps_A = 84428" - 47" t (t centuries from 1900).
_DPSI0 = -17.1996
_DEPS0 = 9.2025


class _Plan:
    """One body's series as a program of complex multiplications (angle addition).

    Every term is c sin(m . a) or c cos(m . a), with a the fundamental arguments and m a vector
    of small integers. Slot k of the program holds z_k = exp(i m_k . a): the first slots are
    the arguments the body uses (cos + i sin: the only trigonometric evaluations of the
    series), each further slot the product of two earlier ones, or of one and the conjugate of
    another (exp(i (m + n) . a) = exp(i m . a) exp(i n . a), exp(i (m - n) . a) =
    exp(i m . a) conj(exp(i n . a))); a term then reads the imaginary (sin) or real (cos)
    part of its slot. Terms are brought to the form with the first non-zero multiple positive
    (sin(-x) = -sin x, cos(-x) = cos x), terms of one series on one slot are merged, and each
    slot is built from the two earlier slots found first (multiples of one argument by
    doubling), so that the ~120 terms of the Moon cost ~1 complex multiplication each instead
    of one sine or cosine each.

    Series: 0 longitude (arcsec, added to the mean longitude ``base``), 1 its T-proportional
    part (arcsec per century from 1900), 2 latitude (arcsec), 3 distance (``unit_m``). The
    program runs in ``envcore._ckernels.vfp_position`` (C) or :meth:`evaluate_numpy`."""

    def __init__(self, lon, lat, dist, dist0, base, unit_m):
        entries = {}                  # (m, series, imaginary part) -> coefficient

        def put(m, series, func, coef):
            m = tuple(int(round(x)) for x in m)
            sign = next((1 if x > 0 else -1 for x in m if x), 1)
            if sign < 0:
                m = tuple(-x for x in m)
                coef = -coef if func == "sin" else coef
            k = (m, series, func == "sin")
            entries[k] = entries.get(k, 0.0) + coef
        for coef, tcoef, func, mult in lon:
            put(mult, 0, func, coef)
            if tcoef:
                put(mult, 1, func, tcoef)
        # the principal nutation in longitude removed (mean ecliptic and equinox of date)
        put(np.eye(len(_NAMES))[_IDX["rm"]], 0, "sin", -_DPSI0)
        for coef, _, func, mult in lat:
            put(mult, 2, func, coef)
        for coef, _, func, mult in dist:
            put(mult, 3, func, coef)
        used = sorted({j for (m, _, _) in entries for j, x in enumerate(m) if x}
                      | {_IDX[base]})
        self.names = tuple(_NAMES[j] for j in used)
        self.a0 = np.array([_A0[j] for j in used])
        self.a1 = np.array([_A1[j] for j in used])
        self.base = used.index(_IDX[base])
        self.unit_m = float(unit_m)
        self.consts = np.array([0.0, 0.0, 0.0, float(dist0)])
        self.has_lat = any(series == 2 for (_, series, _) in entries)
        self._slot = {}
        self._ops = []
        for i, j in enumerate(used):
            self._slot[tuple(1 if q == j else 0 for q in range(len(_NAMES)))] = i
        for m in sorted({m for (m, _, _) in entries}, key=lambda m: (sum(map(abs, m)), m)):
            self._build(m)
        self.n_args = len(used)
        self.ops = np.array(self._ops, float).reshape(-1, 3)
        acc = [(self._slot[m], series, float(imag), coef)
               for (m, series, imag), coef in entries.items() if coef != 0.0]
        acc.sort(key=lambda e: (e[1], e[0], e[2]))
        self.acc = np.array(acc, float).reshape(-1, 4)
        self.n_slots = self.n_args + len(self._ops)
        # numpy fallback: per series, the slots and coefficients of its cos and sin terms
        self._sums = []
        for series in range(4):
            parts = []
            for imag in (0.0, 1.0):
                sel = (self.acc[:, 1] == series) & (self.acc[:, 2] == imag)
                if sel.any():
                    parts.append((bool(imag), self.acc[sel, 0].astype(np.intp),
                                  self.acc[sel, 3].copy()))
            self._sums.append(parts)
        self._op_list = [(int(p), int(q), bool(c)) for p, q, c in self.ops]

    def _op(self, m, p, q, conj):
        self._ops.append((p, q, 1 if conj else 0))
        self._slot[m] = len(self._slot)
        return self._slot[m]

    def _build(self, m):
        """The slot of exp(i m . a) for a canonical m (first non-zero multiple positive)."""
        if m in self._slot:
            return self._slot[m]
        for u, iu in list(self._slot.items()):
            w = tuple(x - y for x, y in zip(m, u, strict=True))
            if w in self._slot:
                return self._op(m, iu, self._slot[w], False)
            nw = tuple(-x for x in w)
            if nw in self._slot:
                return self._op(m, iu, self._slot[nw], True)
        nz = [j for j, x in enumerate(m) if x]
        j = max(nz, key=lambda q: abs(m[q]))
        if len(nz) == 1:                  # k a_j: doubling, or (k - 1) a_j + a_j
            k = m[j]
            unit = tuple(1 if q == j else 0 for q in range(len(m)))
            half = tuple(x * (k // 2) for x in unit)
            if k % 2 == 0:
                h = self._build(half)
                return self._op(m, h, h, False)
            rest = tuple(x * (k - 1) for x in unit)
            return self._op(m, self._build(rest), self._slot[unit], False)
        single = tuple(x if q == j else 0 for q, x in enumerate(m))
        rest = tuple(0 if q == j else x for q, x in enumerate(m))
        s1 = 1 if m[j] > 0 else -1
        s2 = next(1 if x > 0 else -1 for x in rest if x)
        i1 = self._build(tuple(s1 * x for x in single))
        i2 = self._build(tuple(s2 * x for x in rest))
        if s1 > 0:
            return self._op(m, i1, i2, s2 < 0)
        return self._op(m, i2, i1, True)       # m canonical: then s2 > 0

    def evaluate_numpy(self, days: np.ndarray, work=None):
        """The program on numpy arrays: (revolutions of the mean longitude (n,), the 4 series
        (4, n)) at TT days from J2000.0 (the fallback of the C kernel). ``work``: optional
        buffers (complex (>= n_slots, >= n), complex (>= n)) to reuse."""
        n = days.shape[0]
        rev = self.a0 + np.multiply.outer(days, self.a1)
        rev -= np.floor(rev)
        ang = (rev * _TWO_PI).T
        if work is None or work[1].shape[0] < n:
            work = (np.empty((self.n_slots, n), complex), np.empty(n, complex))
        z, tmp = work[0][:self.n_slots, :n], work[1][:n]
        z.real[:self.n_args] = np.cos(ang)
        z.imag[:self.n_args] = np.sin(ang)
        rows = list(z)
        for k, (p, q, conj) in enumerate(self._op_list, start=self.n_args):
            if conj:
                np.multiply(rows[p], np.conjugate(rows[q], out=tmp), out=rows[k])
            else:
                np.multiply(rows[p], rows[q], out=rows[k])
        sums = np.empty((4, days.shape[0]))
        for series, parts in enumerate(self._sums):
            sums[series] = self.consts[series]
            for imag, slots, coef in parts:
                rows = (z.imag if imag else z.real)[slots]
                sums[series] += np.einsum("kn,k->n", rows, coef)
        return rev[:, self.base], sums


_TWO_PI = 2.0 * np.pi
_PLANS = {
    "moon": _Plan(_MOON_LON, _MOON_LAT, _MOON_DIST, _MOON_DIST0, "lm", _EARTH_RADIUS_VP_M),
    "sun": _Plan(_SUN_LON, [], _SUN_DIST, _SUN_DIST0, "ls", AU_M),
}
_CK = _compiled.load()
BACKENDS = ("c", "numpy") if _CK is not None else ("numpy",)
BACKEND = BACKENDS[0]


def _precession_to_j2000(t_c: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Mean equator/equinox of date -> of J2000: r_J2000 = P^T r_date, with
    P = R3(-z_A) R2(theta_A) R3(-zeta_A) (Lieske et al. 1977; IAU 1976 precession)."""
    zeta = (2306.2181 + (0.30188 + 0.017998 * t_c) * t_c) * t_c * ARCSEC_RAD
    z = (2306.2181 + (1.09468 + 0.018203 * t_c) * t_c) * t_c * ARCSEC_RAD
    theta = (2004.3109 - (0.42665 + 0.041833 * t_c) * t_c) * t_c * ARCSEC_RAD
    x, y, w = v[:, 0], v[:, 1], v[:, 2]
    # P^T = R3(zeta) R2(-theta) R3(z): apply R3(z) first.
    cz, sz = np.cos(z), np.sin(z)
    x1 = cz * x + sz * y
    y1 = -sz * x + cz * y
    ct, st = np.cos(theta), np.sin(theta)
    x2 = ct * x1 + st * w
    w2 = -st * x1 + ct * w
    cq, sq = np.cos(zeta), np.sin(zeta)
    return np.stack([cq * x2 + sq * y1, -sq * x2 + cq * y1, w2], axis=-1)


def _direct_numpy(plan: _Plan, days: np.ndarray, work=None) -> np.ndarray:
    base_rev, (lon_s, lon_t, lat_s, dist_s) = plan.evaluate_numpy(days, work)
    t_1900 = days / 36525.0 + 1.0          # V&P's T: Julian centuries from 1900.0
    lon = base_rev * _TWO_PI + (lon_s + t_1900 * lon_t) * ARCSEC_RAD
    lat = lat_s * ARCSEC_RAD if plan.has_lat else 0.0
    dist = dist_s * plan.unit_m
    eps = (84428.0 - 47.0 * t_1900) * ARCSEC_RAD          # mean obliquity of date
    cb = np.cos(lat)
    xe, ye, ze = cb * np.cos(lon), cb * np.sin(lon), np.sin(lat)
    ce, se = np.cos(eps), np.sin(eps)
    v = np.stack([xe, ce * ye - se * ze, se * ye + ce * ze], axis=-1) * dist[:, None]
    return _precession_to_j2000((days / 36525.0), v)


def _direct(body: str, days: np.ndarray, backend: str | None = None) -> np.ndarray:
    """Geocentric position (n, 3) in metres, J2000 mean equator (~GCRS), at TT days from J2000,
    evaluated term by term (``backend`` "c", "numpy" or None for ``BACKEND``)."""
    plan = _PLANS[body]
    backend = BACKEND if backend is None else backend
    days = np.ascontiguousarray(days, dtype=float)
    if backend == "c":
        out = np.empty((days.shape[0], 3))
        _CK.vfp_position(plan.a0, plan.a1, plan.ops, plan.acc, plan.consts, plan.base,
                         plan.unit_m, days, out)
        return out
    if backend != "numpy":
        raise ValueError(f"backend must be one of {', '.join(BACKENDS)}; got {backend!r}")
    out = np.empty((days.shape[0], 3))
    work = (np.empty((plan.n_slots, min(_NP_CHUNK, days.shape[0])), complex),
            np.empty(min(_NP_CHUNK, days.shape[0]), complex))
    for s in range(0, days.shape[0], _NP_CHUNK):
        out[s:s + _NP_CHUNK] = _direct_numpy(plan, days[s:s + _NP_CHUNK], work)
    return out


_GRID_DAYS = 1.0 / 16.0
_NP_CHUNK = 2048      # epochs per numpy pass: the slots (~100 x 2048 complex) stay in L2/L3
_INTERP_CHUNK = 8192  # epochs per pass of the interpolation


def position_days(body: str, days: np.ndarray) -> np.ndarray:
    """Geocentric position (n, 3) m, J2000/GCRS axes, at 1-d TT days since J2000.0."""
    days = np.asarray(days, float).ravel()
    n = days.size
    if n == 0:
        return np.empty((0, 3))
    lo, hi = float(days.min()), float(days.max())
    d0 = np.floor(lo)
    # the first and last grid intervals (floor is monotonic: the same as min/max of k below)
    kmin, kmax = int(np.floor((lo - d0) / _GRID_DAYS)), int(np.floor((hi - d0) / _GRID_DAYS))
    if kmax - kmin + 4 > n // 4:                  # sparse epochs: evaluate directly
        return _direct(body, days)
    nodes = np.arange(kmin - 1, kmax + 3)          # 4-point Lagrange: k-1, k, k+1, k+2
    v = _direct(body, d0 + nodes * _GRID_DAYS)
    v0, v1, v2, v3 = v[:-3], v[1:-2], v[2:-1], v[3:]
    # The cubic through the four nodes, as a polynomial in f = u - k in [0, 1) per interval:
    # table (12, n_intervals): rows c0, c1, c2, c3 for x, y, z (component-major, so that the
    # evaluation runs on contiguous 1-d arrays).
    table = np.concatenate([v1, -v0 / 3.0 - v1 / 2.0 + v2 - v3 / 6.0,
                            v0 / 2.0 - v1 + v2 / 2.0,
                            (v3 - v0) / 6.0 + (v1 - v2) / 2.0], axis=1).T.copy()

    def interpolate(d):
        u = (d - d0) / _GRID_DAYS
        k = np.floor(u)
        f = u - k
        idx = k.astype(np.int64) - kmin
        if idx[-1] >= idx[0] and bool(np.all(idx[1:] >= idx[:-1])):
            # sorted epochs (a trajectory): each interval's coefficients repeated over its
            # run of epochs, ~5x faster than a gather
            c = np.repeat(table, np.bincount(idx, minlength=table.shape[1]), axis=1)
        else:
            c = np.take(table, idx, axis=1)
        out = np.empty((d.shape[0], 3))
        for i in range(3):
            o = c[9 + i] * f
            o += c[6 + i]
            o *= f
            o += c[3 + i]
            o *= f
            o += c[i]
            out[:, i] = o
        return out

    # in chunks: the temporaries (12 coefficient rows per epoch) stay in cache
    return map_chunks(interpolate, days, chunk=_INTERP_CHUNK)[0]
