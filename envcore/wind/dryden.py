"""Dryden continuous turbulence (MIL-F-8785C 3.7.2; MIL-HDBK-1797 / MIL-STD-1797A app. A).

Spectra (one-sided, Omega = omega / V the spatial frequency, sigma^2 = integral over [0, inf)):

    Phi_u(Omega) = sigma_u^2 (2 L_u / pi) / (1 + (L_u Omega)^2)
    Phi_v(Omega) = sigma_v^2 (L_v / pi) (1 + 3 (L_v Omega)^2) / (1 + (L_v Omega)^2)^2   (w alike)
    Phi_p(omega) = sigma_w^2 / (V L_w) 0.8 (pi L_w / (4 b))^(1/3) / (1 + (4 b omega / (pi V))^2)
    Phi_q(omega) = (omega / V)^2 / (1 + (4 b omega / (pi V))^2) Phi_w(omega)
    Phi_r(omega) = (omega / V)^2 / (1 + (3 b omega / (pi V))^2) Phi_v(omega)

Scale lengths and intensities (h = height above ground, in ft inside the formulas):
- low altitude, h < 1000 ft: L_w = h, L_u = L_v = h / (0.177 + 0.000823 h)^1.2,
  sigma_w = 0.1 W20, sigma_u = sigma_v = sigma_w / (0.177 + 0.000823 h)^0.4, h >= 10 ft;
  W20 (wind at 20 ft) = 15 / 30 / 45 kt for light / moderate / severe;
- medium/high altitude, h > 2000 ft: L_u = L_v = L_w = 1750 ft, sigma_u = sigma_v = sigma_w from
  the probability-of-exceedance curves of MIL-F-8785C figure 7 (table below), light / moderate
  / severe = 1e-2 / 1e-3 / 1e-5, held beyond 80 000 ft;
- 1000-2000 ft: sigmas and lengths linear in h between the two.
MIL-HDBK-1797 writes the same spectra with L_v = L_u / 2, L_w = h / 2 and 2 L in the formulas;
the lengths here are MIL-F-8785C's.

Shaping filters (unit-variance normalised states, scaled by sigma at the output):
u and p are first-order lags, v and w the double lag (1 + sqrt(3) a s) / (1 + a s)^2
(a = L / V) realised as x1 = eta/(1 + a s), x2 = x1/(1 + a s), y = sqrt(3) x1 + (1 - sqrt(3)) x2;
q (from w) and r (from v) are (s / V) / (1 + c s) times that, split into partial fractions over
x1, x2 and a third lag x3 = eta / (1 + c s) driven by the same noise, c = 4b/(pi V) or 3b/(pi V).
Signs (Etkin's convention, body axes x forward, z down): q_g = -dw_g/dx, r_g = +dv_g/dx, i.e.
q = -(s/V)/(1 + 4bs/(pi V)) w and r = +(s/V)/(1 + 3bs/(pi V)) v.

Discretisation is exact for a sample step dt held constant over the step: each channel's
state transition matrix and the covariance of its noise increment are closed forms (integrals
of s^k exp(-a s)), Cholesky-factored, driven by standard normals. The first sample of every
vehicle is drawn from the stationary distribution, so records are stationary from the start.

Random streams: vehicle i draws from numpy's PCG64 seeded with SeedSequence(seed,
spawn_key=(i,)), 8 normals per step (u; v, r channel; w, q channel; p) in blocks, so a
vehicle's record depends only on (seed, i, its own inputs), never on how many other vehicles
there are or in which order they are stepped.

The module is over 400 lines because the spectra, the intensities and the exact discretisation
are one model; each formula is written once for arrays and floats.
"""
from __future__ import annotations

import bisect
import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from .._validate import as_float_array, check_range, scalar_out
from ..constants import FT_M
from ..errors import InputError
from ..results import FloatOrArray, ResultMixin

KT_M_S = 1852.0 / 3600.0
SQRT3 = math.sqrt(3.0)

# MIL-F-8785C figure 7: sigma (ft/s) versus altitude (ft) for probabilities of exceedance
# 2e-1, 1e-1, 1e-2, 1e-3, 1e-4, 1e-5, 1e-6 (the table MIL-HDBK-1797 and JSBSim also carry).
POE_ALT_FT = np.array([500.0, 1750.0, 3750.0, 7500.0, 15000.0, 25000.0, 35000.0, 45000.0,
                       55000.0, 65000.0, 75000.0, 80000.0])
POE_LEVELS = np.array([2e-1, 1e-1, 1e-2, 1e-3, 1e-4, 1e-5, 1e-6])
POE_SIGMA_FT_S = np.array([
    [3.2, 2.2, 1.5, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [4.2, 3.6, 3.3, 1.6, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [6.6, 6.9, 7.4, 6.7, 4.6, 2.7, 0.4, 0.0, 0.0, 0.0, 0.0, 0.0],
    [8.6, 9.6, 10.6, 10.1, 8.0, 6.6, 5.0, 4.2, 2.7, 0.0, 0.0, 0.0],
    [11.8, 13.0, 16.0, 15.1, 11.6, 9.7, 8.1, 8.2, 7.9, 4.9, 3.2, 2.1],
    [15.6, 17.6, 23.0, 23.6, 22.1, 20.0, 16.0, 15.1, 12.1, 7.9, 6.2, 5.1],
    [18.7, 21.5, 28.4, 30.2, 30.7, 31.0, 25.2, 23.1, 17.5, 10.7, 8.4, 7.2]])
INTENSITIES = {"light": (1e-2, 15.0), "moderate": (1e-3, 30.0), "severe": (1e-5, 45.0)}
L_HIGH_FT = 1750.0
LOW_FT, HIGH_FT, MIN_FT = 1000.0, 2000.0, 10.0
MIN_AIRSPEED_M_S = 1.0
_BLOCK = 256          # normals are drawn in blocks of this many steps per vehicle
_NOISE = 8


@dataclass(frozen=True)
class DrydenParameters(ResultMixin):
    """Intensities (m/s) and scale lengths (m, MIL-F-8785C convention) at some heights."""
    sigma_u_m_s: Any
    sigma_v_m_s: Any
    sigma_w_m_s: Any
    length_u_m: Any
    length_v_m: Any
    length_w_m: Any


@dataclass(frozen=True)
class TurbulenceState(ResultMixin):
    """Gust velocities (m/s) along the vehicle's x (along the airspeed), y, z axes and the
    gust angular rates (rad/s) about them."""
    u_m_s: Any
    v_m_s: Any
    w_m_s: Any
    p_rad_s: Any
    q_rad_s: Any
    r_rad_s: Any

    def ned_m_s(self, v_air_ned_m_s: ArrayLike) -> np.ndarray:
        """The gust velocity in NED, given the air-relative velocity in NED (..., 3): x along
        it, y horizontal to the right (east for a vertical climb), z completing (down-ish)."""
        va = np.asarray(v_air_ned_m_s, dtype=np.float64)
        x = va / np.maximum(np.linalg.norm(va, axis=-1, keepdims=True), 1e-12)
        y = np.stack([-x[..., 1], x[..., 0], np.zeros_like(x[..., 0])], axis=-1)
        ny = np.linalg.norm(y, axis=-1, keepdims=True)
        y = np.where(ny > 1e-9, y / np.maximum(ny, 1e-300), np.array([0.0, 1.0, 0.0]))
        z = np.cross(x, y)
        return (np.asarray(self.u_m_s)[..., None] * x + np.asarray(self.v_m_s)[..., None] * y
                + np.asarray(self.w_m_s)[..., None] * z)


def _poe_and_w20(intensity, probability_of_exceedance, wind20_m_s):
    if probability_of_exceedance is None:
        if intensity not in INTENSITIES:
            raise InputError(f"intensity must be one of {', '.join(INTENSITIES)}; got "
                             f"{intensity!r}", field="intensity",
                             valid_range=list(INTENSITIES))
        poe, w20_kt = INTENSITIES[intensity]
    else:
        poe = float(probability_of_exceedance)
        if not 1e-6 <= poe <= 0.2:
            raise InputError(f"probability_of_exceedance must be within [1e-06, 0.2]; got "
                             f"{probability_of_exceedance!r}", field="probability_of_exceedance",
                             valid_range=(1e-6, 0.2))
        # W20: 15 / 30 / 45 kt at 1e-2 / 1e-3 / 1e-5, linear in log10(P), held beyond
        w20_kt = float(np.interp(-math.log10(poe), [2.0, 3.0, 5.0], [15.0, 30.0, 45.0]))
    if wind20_m_s is not None:
        w20 = float(wind20_m_s)
        if not (np.isfinite(w20) and w20 >= 0):
            raise InputError(f"wind20_m_s must be >= 0; got {wind20_m_s!r}", field="wind20_m_s")
    else:
        w20 = w20_kt * KT_M_S
    return poe, w20


def _high_sigma_ft_s(h_ft, poe):
    """Figure 7 interpolated linearly in altitude and in log10(probability)."""
    lp = -np.log10(POE_LEVELS)
    rows = np.array([np.interp(h_ft, POE_ALT_FT, r) for r in POE_SIGMA_FT_S])   # (7, n)
    x = -math.log10(poe)
    j = int(np.clip(np.searchsorted(lp, x) - 1, 0, len(lp) - 2))
    f = (x - lp[j]) / (lp[j + 1] - lp[j])
    return rows[j] + f * (rows[j + 1] - rows[j])


def mil_parameters(height_m: ArrayLike, intensity: str = "moderate", *,
                   probability_of_exceedance: float | None = None,
                   wind20_m_s: float | None = None) -> DrydenParameters:
    """Dryden intensities and scale lengths at heights above ground ``height_m`` (m)."""
    hm = as_float_array("height_m", height_m)
    shape = hm.shape
    poe, w20 = _poe_and_w20(intensity, probability_of_exceedance, wind20_m_s)
    h = np.maximum(hm.reshape(-1) / FT_M, MIN_FT)
    s_h = _high_sigma_ft_s(np.maximum(h, HIGH_FT), poe)
    su, sw, lu, lw = _scales(h, 0.1 * w20 / FT_M, s_h, np)
    r = lambda a: scalar_out(a.reshape(shape))  # noqa: E731
    return DrydenParameters(r(su), r(su), r(sw), r(lu), r(lu), r(lw))


def _scales(h_ft, sw_low_ft_s, s_high_ft_s, xp):
    """(sigma_u = sigma_v, sigma_w, L_u = L_v, L_w) in m/s and m at heights ``h_ft`` (ft
    above ground, >= MIN_FT), given the low-altitude sigma_w (0.1 W20) and the figure-7 sigma
    at max(h, 2000 ft): the low-altitude formulas below 1000 ft, the high-altitude values
    above 2000 ft, linear in h between (MIL-F-8785C 3.7.2; see the module docstring)."""
    hl = xp.minimum(h_ft, LOW_FT)
    den = 0.177 + 0.000823 * hl
    luv_l = hl / den ** 1.2
    suv_l = sw_low_ft_s / den ** 0.4
    f = xp.clip((h_ft - LOW_FT) * (1.0 / (HIGH_FT - LOW_FT)), 0.0, 1.0)
    su = (suv_l + f * (s_high_ft_s - suv_l)) * FT_M
    sw = (sw_low_ft_s + f * (s_high_ft_s - sw_low_ft_s)) * FT_M
    lu = (luv_l + f * (L_HIGH_FT - luv_l)) * FT_M
    lw = (hl + f * (L_HIGH_FT - hl)) * FT_M
    return su, sw, lu, lw


def dryden_psd(omega_rad_s: ArrayLike, airspeed_m_s: float, params: DrydenParameters,
               wingspan_m: float) -> dict[str, np.ndarray]:
    """The analytic one-sided temporal spectra {u, v, w, p, q, r}(omega) (units^2 per rad/s)."""
    w = np.asarray(omega_rad_s, dtype=np.float64)
    v = float(airspeed_m_s)
    b = float(wingspan_m)
    su, sv, sw = (float(params.sigma_u_m_s), float(params.sigma_v_m_s),
                  float(params.sigma_w_m_s))
    lu, lv, lw = float(params.length_u_m), float(params.length_v_m), float(params.length_w_m)
    om = w / v

    def dbl(s, L):
        x = (L * om) ** 2
        return s * s * (L / math.pi) * (1 + 3 * x) / (1 + x) ** 2 / v
    pu = su * su * (2 * lu / math.pi) / (1 + (lu * om) ** 2) / v
    pv, pw = dbl(sv, lv), dbl(sw, lw)
    pp = sw * sw / (v * lw) * 0.8 * (math.pi * lw / (4 * b)) ** (1 / 3) / (
        1 + (4 * b * w / (math.pi * v)) ** 2)
    pq = om ** 2 / (1 + (4 * b * w / (math.pi * v)) ** 2) * pw
    pr = om ** 2 / (1 + (3 * b * w / (math.pi * v)) ** 2) * pv
    return {"u": pu, "v": pv, "w": pw, "p": pp, "q": pq, "r": pr}


def sigma_p(params: DrydenParameters, wingspan_m: float) -> FloatOrArray:
    """RMS roll-rate gust (rad/s): sigma_w^2 0.1 pi^2 (pi L_w/(4b))^(1/3) / (b L_w), the
    integral of Phi_p."""
    lw = np.asarray(params.length_w_m, dtype=np.float64)
    b = wingspan_m
    return np.asarray(params.sigma_w_m_s) * np.sqrt(
        0.1 * math.pi ** 2 * (math.pi * lw / (4 * b)) ** (1 / 3) / (b * lw))


# ------------------------------------------------------------------ exact discretisation
# Each formula below is written once and serves both forms: numpy arrays (many vehicles) and
# plain floats (one vehicle per call, the environment's flight loop, where numpy's per-call
# overhead would be most of the cost). ``xp`` is numpy or _FLOATS, the same operations on floats.
class _Floats:
    """numpy's operations used below, for plain floats."""
    exp = staticmethod(math.exp)
    expm1 = staticmethod(math.expm1)
    sqrt = staticmethod(math.sqrt)
    maximum = staticmethod(max)
    minimum = staticmethod(min)

    @staticmethod
    def clip(x, lo, hi):
        return min(max(x, lo), hi)

    @staticmethod
    def where(condition, a, b):
        return a if condition else b

    all = any = bool


_FLOATS = _Floats
_SERIES_TERMS = 10
# coefficients (-1)^n / (n! (n + k + 1)) of the three series, highest n first (Horner's rule)
_SERIES_FIRST, *_SERIES_REST = zip(*[[(-1) ** n / (math.factorial(n) * (n + k + 1))
                                       for n in range(_SERIES_TERMS - 1, -1, -1)]
                                      for k in range(3)], strict=True)


def _moments(a, h, xp=np):
    """I_k = integral_0^h s^k exp(-a s) ds for k = 0, 1, 2 (a > 0), without cancellation:
    the series h^(k+1) sum_n (-x)^n / (n! (n + k + 1)), x = a h, below x = 0.05 (10 terms:
    truncation < 1e-20, Horner's rule), the closed forms above (their cancellation costs
    < 1e-12 there)."""
    x = a * h
    small = x < 0.05
    series = None
    if xp.any(small):
        p0, p1, p2 = _SERIES_FIRST
        for c0, c1, c2 in _SERIES_REST:
            p0 = p0 * x + c0
            p1 = p1 * x + c1
            p2 = p2 * x + c2
        series = (h ** 1 * p0, h ** 2 * p1, h ** 3 * p2)
        if xp.all(small):
            return series
    e = xp.exp(-x)
    em1 = -xp.expm1(-x)
    closed = (em1 / a, (em1 - x * e) / (a * a), (2.0 * em1 - e * x * (2.0 + x)) / (a * a * a))
    if series is None:
        return closed
    return tuple(xp.where(small, m, c) for m, c in zip(series, closed, strict=True))


def _chol3(q11, q12, q22, q13, q23, q33, xp=np):
    """Cholesky factor of the symmetric 3x3 covariances [[q11, q12, q13], [., q22, q23],
    [., ., q33]]. Round-off can leave a pivot a hair below zero: clamped to a 1e-300 floor,
    i.e. that direction gets no noise."""
    l11 = xp.sqrt(xp.maximum(q11, 1e-300))
    l21 = q12 / l11
    l31 = q13 / l11
    l22 = xp.sqrt(xp.maximum(q22 - l21 * l21, 1e-300))
    l32 = (q23 - l31 * l21) / l22
    l33 = xp.sqrt(xp.maximum(q33 - l31 * l31 - l32 * l32, 0.0))
    return l11, l21, l22, l31, l32, l33


def _channel(lam, mu, h, xp=np, moments=None):
    """Transition factors and Cholesky factor of the noise increment of the 3-state channel
    x1 = eta/(1+s/lam), x2 = x1/(1+s/lam), x3 = eta/(1+s/mu), noise intensity 1/lam (so that
    sqrt(3) x1 + (1 - sqrt(3)) x2 has unit variance). h = inf: the stationary covariance.

    Q = (1/lam) integral_0^h g g^T ds with the impulse responses g = (lam e^(-lam s),
    lam^2 s e^(-lam s), mu e^(-mu s)); transition x1' = E x1, x2' = E (x2 + lam h x1),
    x3' = e^(-mu h) x3 with E = e^(-lam h). ``moments``: the integrals of the three
    exponents 2 lam, lam + mu, 2 mu if already at hand (:func:`_moments`)."""
    if math.isinf(h):
        return None, None, None, _chol3(0.5, 0.25, 0.25, mu / (lam + mu),
                                        lam * mu / (lam + mu) ** 2, mu / (2 * lam), xp)
    if moments is None:
        moments = (_moments(2 * lam, h, xp), _moments(lam + mu, h, xp)[:2],
                   _moments(2 * mu, h, xp)[0])
    (a0, a1, a2), (b0, b1), c0 = moments
    ea = xp.exp(-lam * h)
    return ea, ea * lam * h, xp.exp(-mu * h), _chol3(
        lam * a0, lam * lam * a1, lam * lam * lam * a2, mu * b0, lam * mu * b1,
        mu * mu / lam * c0, xp)


def _partial_fractions(a, c, xp=np):
    """A1, A2, A3 with s (1 + sqrt3 a s) / ((1 + c s)(1 + a s)^2)
    = A1/(1 + a s) + A2/(1 + a s)^2 + A3/(1 + c s)."""
    c = xp.where(abs(c - a) < 1e-6 * a, a * (1 + 1e-6), c)     # repeated pole: nudge 1e-6
    a2 = (SQRT3 - 1.0) / (a - c)
    a3 = -(c - SQRT3 * a) / (c - a) ** 2
    return -a2 - a3, a2, a3


# The filter states as 8 columns (u; v1, v2, v3 (r); w1, w2, w3 (q); p), each an array over
# vehicles or a float: the same recursions for both forms.
def _advance(x, dyn, xi) -> list:
    """One exact step of the normalised states ``x`` with the normals ``xi``."""
    phi_u, g_u, ch_v, ch_w, phi_p, g_p = dyn
    new = [phi_u * x[0] + g_u * xi[0]]
    for c0, ch in ((1, ch_v), (4, ch_w)):
        ea, eah, ec, (l11, l21, l22, l31, l32, l33) = ch
        z1, z2, z3 = xi[c0], xi[c0 + 1], xi[c0 + 2]
        x1, x2, x3 = x[c0], x[c0 + 1], x[c0 + 2]
        new += [ea * x1 + l11 * z1, ea * x2 + eah * x1 + (l21 * z1 + l22 * z2),
                ec * x3 + (l31 * z1 + l32 * z2 + l33 * z3)]
    new.append(phi_p * x[7] + g_p * xi[7])
    return new


def _stationary(dyn_inf, xi) -> list:
    """A state drawn from the stationary distribution with the normals ``xi``."""
    _, _, ch_v, ch_w, _, _ = dyn_inf
    x = [xi[0]]
    for c0, ch in ((1, ch_v), (4, ch_w)):
        l11, l21, l22, l31, l32, l33 = ch[3]
        z1, z2, z3 = xi[c0], xi[c0 + 1], xi[c0 + 2]
        x += [l11 * z1, l21 * z1 + l22 * z2, l31 * z1 + l32 * z2 + l33 * z3]
    x.append(xi[7])
    return x


def _outputs(x, out) -> tuple:
    """The gusts (u, v, w, p, q, r) of the normalised states ``x``."""
    su, sv, sw, spp, (av1, av2, av3), (aw1, aw2, aw3), vel = out
    yv = SQRT3 * x[1] + (1 - SQRT3) * x[2]
    yw = SQRT3 * x[4] + (1 - SQRT3) * x[5]
    r = (sv / vel) * (av1 * x[1] + av2 * x[2] + av3 * x[3])
    q = -(sw / vel) * (aw1 * x[4] + aw2 * x[5] + aw3 * x[6])
    return (su * x[0], sv * yv, sw * yw, spp * x[7], q, r)


def _interp(x: float, xs: list, ys: list) -> float:
    """np.interp for one float (the same clamping at the ends)."""
    if x >= xs[-1]:
        return ys[-1]
    if x <= xs[0]:
        return ys[0]
    j = bisect.bisect_right(xs, x) - 1
    w = (x - xs[j]) / (xs[j + 1] - xs[j])
    return ys[j] + w * (ys[j + 1] - ys[j])


class DrydenTurbulence:
    """N independent vehicle streams of Dryden turbulence sampled every ``dt_s``.

    ``step(alt_m, airspeed_m_s, vehicles=None)`` advances the chosen vehicles (default all) by
    one step and returns their gust sample; altitude is height above ``ground_alt_m``. A
    vehicle's record depends only on (seed, its index, its inputs), so the environment service
    can step one vehicle per request in any order. ``record(n, ...)`` produces n steps of one
    vehicle at constant conditions quickly (the same samples as n calls of step)."""

    def __init__(self, n_vehicles: int = 1, *, dt_s: float = 0.01, seed: int = 0,
                 intensity: str = "moderate", probability_of_exceedance: float | None = None,
                 wind20_m_s: float | None = None, wingspan_m: float = 10.0,
                 ground_alt_m: float = 0.0) -> None:
        if not isinstance(n_vehicles, (int, np.integer)) or n_vehicles < 0:
            raise InputError(f"n_vehicles must be an integer >= 0; got {n_vehicles!r}",
                             field="n_vehicles")
        self.dt_s = float(dt_s)
        if not (np.isfinite(self.dt_s) and self.dt_s > 0):
            raise InputError(f"dt_s must be > 0; got {dt_s!r}", field="dt_s")
        if not isinstance(seed, (int, np.integer)) or seed < 0:
            raise InputError(f"seed must be an integer >= 0; got {seed!r}", field="seed")
        self.seed = int(seed)
        self.wingspan_m = float(wingspan_m)
        if not (np.isfinite(self.wingspan_m) and self.wingspan_m > 0):
            raise InputError(f"wingspan_m must be > 0; got {wingspan_m!r}", field="wingspan_m")
        self.ground_alt_m = float(ground_alt_m)
        self.intensity = intensity
        self.probability_of_exceedance = probability_of_exceedance
        self.wind20_m_s = wind20_m_s
        poe, w20 = _poe_and_w20(intensity, probability_of_exceedance, wind20_m_s)
        # figure 7 at this probability, once: sigma (ft/s) versus altitude (ft)
        self._row_ft_s = _high_sigma_ft_s(POE_ALT_FT, poe)
        self._row_list = self._row_ft_s.tolist()
        self._alt_list = POE_ALT_FT.tolist()
        self._sw_low_ft_s = 0.1 * w20 / FT_M
        n = int(n_vehicles)
        self._gens: list = [self._generator(i) for i in range(n)]
        self._buf = np.empty((n, _BLOCK, _NOISE))
        self._pos = np.full(n, _BLOCK, dtype=np.intp)     # empty: refilled on first use
        self._x = np.zeros((n, 8))        # u, v1, v2, v3 (r), w1, w2, w3 (q), p
        self._started = np.zeros(n, dtype=bool)

    # ------------------------------------------------------------------ streams
    @property
    def n_vehicles(self) -> int:
        return len(self._gens)

    def _generator(self, i):
        return np.random.Generator(np.random.PCG64(np.random.SeedSequence(self.seed,
                                                                          spawn_key=(i,))))

    def add_vehicle(self) -> int:
        """Add one vehicle stream; returns its index."""
        i = len(self._gens)
        self._gens.append(self._generator(i))
        self._buf = np.concatenate([self._buf, np.empty((1, _BLOCK, _NOISE))])
        self._pos = np.append(self._pos, _BLOCK)          # empty: refilled on first use
        self._x = np.concatenate([self._x, np.zeros((1, 8))])
        self._started = np.append(self._started, False)
        return i

    def reset(self, vehicles: ArrayLike | None = None) -> None:
        """Restart the chosen vehicles' streams from the seed (the same records again)."""
        for i in self._indices(vehicles):
            self._gens[i] = self._generator(int(i))
            self._pos[i] = _BLOCK
            self._x[i] = 0.0
            self._started[i] = False

    def _indices(self, vehicles):
        if vehicles is None:
            return np.arange(self.n_vehicles)
        idx = np.atleast_1d(np.asarray(vehicles))
        if idx.dtype.kind not in "iu" or idx.ndim != 1 or (idx.size and (
                idx.min() < 0 or idx.max() >= self.n_vehicles)):
            raise InputError(f"vehicles must be indices in [0, {self.n_vehicles - 1}]; got "
                             f"{vehicles!r}", field="vehicles")
        if np.unique(idx).size != idx.size:
            raise InputError("vehicles must not repeat an index", field="vehicles")
        return idx

    def _noise(self, idx):
        """One row of 8 standard normals per vehicle in ``idx``, from each vehicle's stream.
        (numpy's Generator yields the same sequence however the draws are split.)"""
        for i in idx[self._pos[idx] >= _BLOCK]:
            self._buf[i] = self._gens[i].standard_normal((_BLOCK, _NOISE))
            self._pos[i] = 0
        rows = self._buf[idx, self._pos[idx]]
        self._pos[idx] += 1
        return rows

    def _noise_many(self, i, n):
        """n rows of vehicle i's stream (the buffered rest first, then one large draw)."""
        out = np.empty((n, _NOISE))
        take = min(n, _BLOCK - int(self._pos[i]))
        if take > 0:
            out[:take] = self._buf[i, self._pos[i]:self._pos[i] + take]
            self._pos[i] += take
        if n > take:
            out[take:] = self._gens[i].standard_normal((n - take, _NOISE))
            self._pos[i] = _BLOCK
        return out

    # ------------------------------------------------------------------ filters
    def parameters(self, alt_m: ArrayLike) -> DrydenParameters:
        """Intensities and scale lengths at altitude(s) ``alt_m`` (m, above ground_alt_m)."""
        return mil_parameters(np.asarray(alt_m) - self.ground_alt_m, self.intensity,
                              probability_of_exceedance=self.probability_of_exceedance,
                              wind20_m_s=self.wind20_m_s)

    def _coefficients(self, alt, vel, h, xp=np):
        """The step's transition and noise factors (``dyn``, h = inf: only the stationary
        factors) and the output factors (``out``) at altitudes ``alt`` and airspeeds ``vel``."""
        h_ft = xp.maximum((alt - self.ground_alt_m) / FT_M, MIN_FT)
        if xp is np:
            s_h = np.interp(np.maximum(h_ft, HIGH_FT), POE_ALT_FT, self._row_ft_s)
        else:
            s_h = _interp(max(h_ft, HIGH_FT), self._alt_list, self._row_list)
        su, sw, lu, lw = _scales(h_ft, self._sw_low_ft_s, s_h, xp)
        b = self.wingspan_m
        cq = 4 * b / (math.pi * vel)
        cr = 3 * b / (math.pi * vel)
        lam_v, mu_v = vel / lu, 1.0 / cr
        lam_w, mu_w = vel / lw, 1.0 / cq
        if math.isinf(h):
            dyn = (None, None, _channel(lam_v, mu_v, h, xp), _channel(lam_w, mu_w, h, xp),
                   None, None)
        else:
            if xp is np:        # the six exponents of both channels in one vectorised call
                n = vel.size
                i0, i1, i2 = _moments(np.concatenate([2 * lam_v, lam_v + mu_v, 2 * mu_v,
                                                      2 * lam_w, lam_w + mu_w, 2 * mu_w]), h)
                part = lambda k: slice(k * n, (k + 1) * n)  # noqa: E731
                mv = ((i0[part(0)], i1[part(0)], i2[part(0)]), (i0[part(1)], i1[part(1)]),
                      i0[part(2)])
                mw = ((i0[part(3)], i1[part(3)], i2[part(3)]), (i0[part(4)], i1[part(4)]),
                      i0[part(5)])
            else:
                mv = mw = None
            dyn = (xp.exp(-h * vel / lu), xp.sqrt(-xp.expm1(-2 * h * vel / lu)),
                   _channel(lam_v, mu_v, h, xp, mv), _channel(lam_w, mu_w, h, xp, mw),
                   xp.exp(-h * mu_w), xp.sqrt(-xp.expm1(-2 * h * mu_w)))
        # sigma_p = sigma_w sqrt(0.1 pi^2 (pi L_w/(4b))^(1/3) / (b L_w)), the integral of Phi_p
        spp = sw * xp.sqrt(0.1 * math.pi ** 2 * (math.pi * lw / (4 * b)) ** (1 / 3) / (b * lw))
        out_v = _partial_fractions(lu / vel, cr, xp)
        out_w = _partial_fractions(lw / vel, cq, xp)
        return dyn, (su, su, sw, spp, out_v, out_w, vel)

    def _inputs(self, alt_m, airspeed_m_s, n):
        alt = as_float_array("alt_m", alt_m)
        vel = as_float_array("airspeed_m_s", airspeed_m_s)
        check_range("airspeed_m_s", vel, 0.0, None, error=InputError)
        try:
            alt = np.broadcast_to(alt, (n,)).astype(np.float64)
            vel = np.broadcast_to(vel, (n,)).astype(np.float64)
        except ValueError:
            raise InputError(f"alt_m {np.shape(alt_m)} and airspeed_m_s {np.shape(airspeed_m_s)}"
                             f" must be scalars or one value per stepped vehicle ({n})",
                             field="alt_m") from None
        return alt, np.maximum(vel, MIN_AIRSPEED_M_S)

    def _start(self, idx, alt, vel):
        """Draw the stationary initial state of the vehicles in idx that have none yet."""
        new = ~self._started[idx]
        if new.any():
            dyn_inf, _ = self._coefficients(alt[new], vel[new], np.inf)
            xi = self._noise(idx[new])
            self._x[idx[new]] = np.stack(_stationary(dyn_inf, xi.T), axis=-1)
            self._started[idx[new]] = True

    def _step_one(self, i, alt, vel) -> TurbulenceState:
        """step() for one vehicle in plain floats (the service steps one vehicle per request):
        the same formulas as the vectorised path, about ten times fewer interpreter calls."""
        if not self._started[i]:
            dyn_inf, _ = self._coefficients(alt, vel, math.inf, _FLOATS)
            self._x[i] = _stationary(dyn_inf, self._noise(np.array([i]))[0].tolist())
            self._started[i] = True
        dyn, out = self._coefficients(alt, vel, self.dt_s, _FLOATS)
        new = _advance(self._x[i].tolist(), dyn, self._noise(np.array([i]))[0].tolist())
        self._x[i] = new
        return TurbulenceState(*_outputs(new, out))

    def step(self, alt_m: ArrayLike, airspeed_m_s: ArrayLike,
             vehicles: ArrayLike | None = None) -> TurbulenceState:
        """Advance ``vehicles`` (an index, indices, or None = all) by dt_s at height ``alt_m``
        (m, above ground_alt_m) and true airspeed ``airspeed_m_s`` (clamped to >= 1 m/s);
        returns their gusts (floats for a single integer index)."""
        single = isinstance(vehicles, (int, np.integer))
        if single and np.ndim(alt_m) == 0 and np.ndim(airspeed_m_s) == 0:
            i = int(self._indices(vehicles)[0])
            # both are 0-d here (np.ndim checked), which the ArrayLike annotation cannot say
            alt, vel = float(alt_m), float(airspeed_m_s)  # type: ignore[arg-type]
            if not math.isfinite(alt):
                raise InputError(f"alt_m must be finite; got {alt_m!s}", field="alt_m")
            if not math.isfinite(vel) or vel < 0:
                raise InputError(f"airspeed_m_s must be within [0, inf]; got "
                                 f"{airspeed_m_s:g}",  # type: ignore[str-bytes-safe]
                                 field="airspeed_m_s", valid_range=(0.0, None))
            return self._step_one(i, alt, max(vel, MIN_AIRSPEED_M_S))
        idx = self._indices(vehicles)
        alt, vel = self._inputs(alt_m, airspeed_m_s, idx.size)
        self._start(idx, alt, vel)
        xi = self._noise(idx)
        dyn, out = self._coefficients(alt, vel, self.dt_s)
        x = _advance(self._x[idx].T, dyn, xi.T)
        self._x[idx] = np.stack(x, axis=-1)
        res = _outputs(x, out)
        if single:
            return TurbulenceState(*(scalar_out(r[0]) for r in res))
        return TurbulenceState(*res)

    def record(self, n_steps: int, alt_m: ArrayLike, airspeed_m_s: ArrayLike,
               vehicle: int = 0) -> TurbulenceState:
        """``n_steps`` consecutive steps of one vehicle at constant height and airspeed, fast
        (the recursions run in scipy.signal.lfilter): the same samples, to rounding, as n_steps
        calls of step(), and the stream continues where it ends."""
        from scipy.signal import lfilter
        idx = self._indices(int(vehicle))
        n = int(n_steps)
        if n < 1:
            raise InputError(f"n_steps must be >= 1; got {n_steps!r}", field="n_steps")
        alt, vel = self._inputs(alt_m, airspeed_m_s, 1)
        self._start(idx, alt, vel)
        i = int(idx[0])
        xi = np.ascontiguousarray(self._noise_many(i, n).T)     # (8, n): one row per normal
        dyn, out = self._coefficients(alt, vel, self.dt_s)
        phi_u, g_u, ch_v, ch_w, phi_p, g_p = dyn
        x0 = self._x[i]
        xs = np.empty((8, n))

        def lag(phi, e, start):          # x[k+1] = phi x[k] + e[k], x[0] = start
            phi = float(phi)
            return lfilter([1.0], [1.0, -phi], e, zi=[phi * start])[0]
        xs[0] = lag(phi_u[0], g_u[0] * xi[0], x0[0])
        for c0, ch in ((1, ch_v), (4, ch_w)):
            ea, eah, ec, (l11, l21, l22, l31, l32, l33) = ch
            z1, z2, z3 = xi[c0], xi[c0 + 1], xi[c0 + 2]
            xs[c0] = lag(ea[0], l11[0] * z1, x0[c0])
            prev1 = np.concatenate([[x0[c0]], xs[c0, :-1]])
            xs[c0 + 1] = lag(ea[0], eah[0] * prev1 + (l21[0] * z1 + l22[0] * z2), x0[c0 + 1])
            xs[c0 + 2] = lag(ec[0], l31[0] * z1 + l32[0] * z2 + l33[0] * z3, x0[c0 + 2])
        xs[7] = lag(phi_p[0], g_p[0] * xi[7], x0[7])
        self._x[i] = xs[:, -1]
        out1 = tuple(tuple(a[0] for a in o) if isinstance(o, tuple) else o[0] for o in out)
        return TurbulenceState(*_outputs(xs, out1))
