"""Classical (Kepler) orbital elements <-> Cartesian state, and the anomalies, for a given GM.

Elements: semi-major axis ``a_m`` (negative for hyperbolas), eccentricity ``e``, inclination
``i_rad`` in [0, pi], right ascension of the ascending node ``raan_rad``, argument of periapsis
``argp_rad`` and true anomaly ``nu_rad``, the last three in [0, 2 pi). The state is in the inertial
frame the elements refer to (ECI/GCRS for Earth orbits), metres and m/s.

Where an angle is undefined, the conventions of Vallado (Fundamentals of Astrodynamics and
Applications, 4th ed., Algorithm 9) are followed, with the extra angle folded into
the ones that remain, so that ``elements_to_state(state_to_elements(r, v))`` gives (r, v) back:

- circular (e < ``E_CIRCULAR``): argp = 0 and nu is the argument of latitude u (from the node);
- equatorial (sin i < ``SIN_I_EQUATORIAL``): raan = 0 and argp is the longitude of periapsis
  (from the x axis);
- circular and equatorial: raan = argp = 0 and nu is the true longitude (from the x axis).

For retrograde equatorial orbits (i = pi) these longitudes are counted in the orbit's own sense of
motion, as the rotation R3(-raan) R1(-i) R3(-argp) implies. Parabolas (e = 1) have no finite
semi-major axis: state_to_elements returns a = inf and elements_to_state rejects e = 1.

Sources: Vallado Algorithms 9 (RV2COE) and 10 (COE2RV), Algorithms 2 and 4 (Kepler's equation,
elliptic and hyperbolic); Curtis, Orbital Mechanics for Engineering Students, ch. 4.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from .._validate import as_float_array, as_vectors, check_range, first_index, scalar_out
from ..constants import WGS84_GM_M3_S2
from ..errors import InputError, OutOfDomainError
from ..results import FloatOrArray, ResultMixin

E_CIRCULAR = 1e-11          # below: circular (position error of the convention < 1e-11 a)
SIN_I_EQUATORIAL = 1e-11    # below: equatorial
_TWO_PI = 2.0 * np.pi
_NEWTON_ITERATIONS = 50


@dataclass(frozen=True)
class KeplerElements(ResultMixin):
    a_m: FloatOrArray
    e: FloatOrArray
    i_rad: FloatOrArray
    raan_rad: FloatOrArray
    argp_rad: FloatOrArray
    nu_rad: FloatOrArray

    def to_state(self, gm_m3_s2: float = WGS84_GM_M3_S2) -> tuple[np.ndarray, np.ndarray]:
        """(r_m, v_m_s) of these elements: :func:`elements_to_state`."""
        return elements_to_state(self.a_m, self.e, self.i_rad, self.raan_rad, self.argp_rad,
                                 self.nu_rad, gm_m3_s2)


def _gm(gm_m3_s2) -> float:
    gm = float(as_float_array("gm_m3_s2", gm_m3_s2))
    if not gm > 0.0:
        raise InputError(f"gm_m3_s2 must be positive; got {gm:g}", field="gm_m3_s2")
    return gm


def _dot(a, b):
    return np.einsum("...i,...i->...", a, b)


def _angle(a, b, normal):
    """Angle (rad, [0, 2 pi)) from direction a to direction b, counted about ``normal``."""
    ang = np.arctan2(_dot(normal, np.cross(a, b)), _dot(a, b))
    return np.where(ang < 0.0, ang + _TWO_PI, ang)


def _where_bad(mask) -> str:
    idx = first_index(mask)
    return "" if idx is None else f" at index {idx}"


def state_to_elements(r_m: ArrayLike, v_m_s: ArrayLike,
                      gm_m3_s2: float = WGS84_GM_M3_S2) -> KeplerElements:
    """Kepler elements of Cartesian states r (..., 3) m and v (..., 3) m/s (Vallado Alg. 9)."""
    gm = _gm(gm_m3_s2)
    r = as_vectors("r_m", r_m)
    v = as_vectors("v_m_s", v_m_s)
    try:
        r, v = np.broadcast_arrays(r, v)
    except ValueError:
        raise InputError(f"shapes do not broadcast together: r_m {r.shape}, v_m_s {v.shape}",
                         field="r_m") from None
    rmag = np.sqrt(_dot(r, r))
    if not rmag.all():
        raise InputError("r_m must be non-zero" + _where_bad(rmag == 0.0), field="r_m",
                         index=first_index(rmag == 0.0))
    h = np.cross(r, v)
    hmag = np.sqrt(_dot(h, h))
    degenerate = hmag <= 1e-12 * rmag * np.sqrt(_dot(v, v))
    if degenerate.any():
        raise InputError("r_m and v_m_s must not be parallel (rectilinear orbits have no Kepler "
                         "elements)" + _where_bad(degenerate), field="v_m_s",
                         index=first_index(degenerate))
    w = h / hmag[..., None]                                   # orbit normal
    v2 = _dot(v, v)
    e_vec = ((v2 - gm / rmag)[..., None] * r - _dot(r, v)[..., None] * v) / gm
    e = np.sqrt(_dot(e_vec, e_vec))
    with np.errstate(divide="ignore"):
        a = -gm / (v2 - 2.0 * gm / rmag)                      # vis-viva; inf for a parabola
    n_xy = np.sqrt(h[..., 0] ** 2 + h[..., 1] ** 2)
    inc = np.arctan2(n_xy, h[..., 2])
    equatorial = n_xy < SIN_I_EQUATORIAL * hmag
    circular = e < E_CIRCULAR
    # Node direction: k x h, or the x axis for equatorial orbits (raan = 0).
    node = np.stack([-h[..., 1], h[..., 0], np.zeros_like(hmag)], axis=-1)
    node = np.where(equatorial[..., None], np.array([1.0, 0.0, 0.0]),
                    node / np.where(equatorial, 1.0, n_xy)[..., None])
    # Periapsis direction: e_vec, or the node for circular orbits (argp = 0).
    peri = np.where(circular[..., None], node, e_vec / np.where(circular, 1.0, e)[..., None])
    raan = np.arctan2(node[..., 1], node[..., 0])
    raan = np.where(raan < 0.0, raan + _TWO_PI, raan)
    argp = np.where(circular, 0.0, _angle(node, peri, w))
    nu = _angle(peri, r, w)
    return KeplerElements(scalar_out(a), scalar_out(e), scalar_out(inc), scalar_out(raan),
                          scalar_out(argp), scalar_out(nu))


def elements_to_state(a_m: ArrayLike, e: ArrayLike, i_rad: ArrayLike, raan_rad: ArrayLike,
                      argp_rad: ArrayLike, nu_rad: ArrayLike,
                      gm_m3_s2: float = WGS84_GM_M3_S2) -> tuple[np.ndarray, np.ndarray]:
    """Cartesian state (r_m (..., 3), v_m_s (..., 3)) of Kepler elements (Vallado Alg. 10).

    Ellipses need a_m > 0 and 0 <= e < 1, hyperbolas a_m < 0, e > 1 and 1 + e cos(nu) > 0."""
    gm = _gm(gm_m3_s2)
    names = ("a_m", "e", "i_rad", "raan_rad", "argp_rad", "nu_rad")
    values = (a_m, e, i_rad, raan_rad, argp_rad, nu_rad)
    arrs = [as_float_array(n, x) for n, x in zip(names, values, strict=True)]
    try:
        a, ecc, inc, raan, argp, nu = np.broadcast_arrays(*arrs)
    except ValueError:
        shapes = ", ".join(f"{n} {x.shape}" for n, x in zip(names, arrs, strict=True))
        raise InputError(f"shapes do not broadcast together: {shapes}", field="a_m") from None
    check_range("e", ecc, 0.0, None)
    parabolic = ecc == 1.0
    if parabolic.any():
        raise OutOfDomainError("e = 1 (parabola) has no finite a_m; use e slightly off 1"
                               + _where_bad(parabolic), field="e", index=first_index(parabolic))
    wrong_sign = np.where(ecc < 1.0, a <= 0.0, a >= 0.0)
    if wrong_sign.any():
        raise OutOfDomainError("a_m must be > 0 for e < 1 and < 0 for e > 1" +
                               _where_bad(wrong_sign), field="a_m",
                               index=first_index(wrong_sign))
    cnu, snu = np.cos(nu), np.sin(nu)
    denom = 1.0 + ecc * cnu
    beyond = denom <= 0.0
    if beyond.any():
        raise OutOfDomainError("nu_rad is beyond the asymptote of the hyperbola "
                               "(needs 1 + e cos(nu) > 0)" + _where_bad(beyond),
                               field="nu_rad", index=first_index(beyond))
    p = a * (1.0 - ecc * ecc)                                 # semi-latus rectum, > 0
    rmag = p / denom
    sq = np.sqrt(gm / p)
    # Perifocal axes P (to periapsis) and Q in the inertial frame: R3(-raan) R1(-i) R3(-argp).
    co, so = np.cos(raan), np.sin(raan)
    cw, sw = np.cos(argp), np.sin(argp)
    ci, si = np.cos(inc), np.sin(inc)
    pvec = np.stack([co * cw - so * sw * ci, so * cw + co * sw * ci, sw * si], axis=-1)
    qvec = np.stack([-co * sw - so * cw * ci, -so * sw + co * cw * ci, cw * si], axis=-1)
    r = (rmag * cnu)[..., None] * pvec + (rmag * snu)[..., None] * qvec
    v = (-sq * snu)[..., None] * pvec + (sq * (ecc + cnu))[..., None] * qvec
    return r, v


# ----------------------------------------------------------------------- anomalies
def _anomaly_inputs(name, angle, e):
    ang = as_float_array(name, angle)
    ecc = as_float_array("e", e)
    check_range("e", ecc, 0.0, None)
    parabolic = ecc == 1.0
    if parabolic.any():
        raise OutOfDomainError("e = 1 (parabola) has no eccentric or mean anomaly here"
                               + _where_bad(parabolic), field="e", index=first_index(parabolic))
    try:
        return np.broadcast_arrays(ang, ecc)
    except ValueError:
        raise InputError(f"shapes do not broadcast together: {name} {ang.shape}, e "
                         f"{ecc.shape}", field=name) from None


def true_to_eccentric_anomaly(nu_rad: ArrayLike, e: ArrayLike) -> FloatOrArray:
    """Eccentric anomaly E (ellipse) or hyperbolic anomaly H (e > 1) of the true anomaly."""
    nu, ecc = _anomaly_inputs("nu_rad", nu_rad, e)
    ell = ecc < 1.0
    with np.errstate(invalid="ignore"):
        # tan(E/2) = sqrt((1-e)/(1+e)) tan(nu/2), written with atan2 to keep the revolution.
        big_e = 2.0 * np.arctan2(np.sqrt(np.abs(1.0 - ecc)) * np.sin(0.5 * nu),
                                 np.sqrt(1.0 + ecc) * np.cos(0.5 * nu))
        big_h = 2.0 * np.arctanh(np.sqrt((ecc - 1.0) / (ecc + 1.0)) * np.tan(0.5 * nu))
    hyp_bad = ~ell & ~np.isfinite(big_h)
    if hyp_bad.any():
        raise OutOfDomainError("nu_rad is beyond the asymptote of the hyperbola"
                               + _where_bad(hyp_bad), field="nu_rad",
                               index=first_index(hyp_bad))
    return scalar_out(np.where(ell, big_e, big_h))


def eccentric_to_true_anomaly(ecc_anomaly_rad: ArrayLike, e: ArrayLike) -> FloatOrArray:
    """True anomaly of the eccentric anomaly E (e < 1) or hyperbolic anomaly H (e > 1)."""
    big, ecc = _anomaly_inputs("ecc_anomaly_rad", ecc_anomaly_rad, e)
    ell = ecc < 1.0
    with np.errstate(invalid="ignore"):
        nu_e = 2.0 * np.arctan2(np.sqrt(1.0 + ecc) * np.sin(0.5 * big),
                                np.sqrt(np.abs(1.0 - ecc)) * np.cos(0.5 * big))
        nu_h = 2.0 * np.arctan(np.sqrt((ecc + 1.0) / np.abs(ecc - 1.0)) * np.tanh(0.5 * big))
    return scalar_out(np.where(ell, nu_e, nu_h))


def eccentric_to_mean_anomaly(ecc_anomaly_rad: ArrayLike, e: ArrayLike) -> FloatOrArray:
    """Kepler's equation: M = E - e sin E (e < 1), M = e sinh H - H (e > 1)."""
    big, ecc = _anomaly_inputs("ecc_anomaly_rad", ecc_anomaly_rad, e)
    return scalar_out(np.where(ecc < 1.0, big - ecc * np.sin(big),
                               ecc * np.sinh(np.where(ecc < 1.0, 0.0, big)) - big))


def mean_to_eccentric_anomaly(mean_anomaly_rad: ArrayLike, e: ArrayLike) -> FloatOrArray:
    """Solve Kepler's equation for E (e < 1) or H (e > 1) by Newton's method (Vallado Alg. 2
    and 4), vectorised, to ~1e-15 rad. The start is on the far side of the root (E0 = pi sign M
    after reducing M to [-pi, pi]; H0 = asinh(M / (e - 1))), where both equations are convex,
    so the iteration converges monotonically for every e, also near 1."""
    m, ecc = _anomaly_inputs("mean_anomaly_rad", mean_anomaly_rad, e)
    ell = ecc < 1.0
    turns = np.where(ell, np.round(m / _TWO_PI), 0.0)
    mr = m - _TWO_PI * turns
    with np.errstate(divide="ignore"):
        x = np.where(ell, np.pi * np.sign(mr), np.arcsinh(mr / np.where(ell, 1.0, ecc - 1.0)))
    for _ in range(_NEWTON_ITERATIONS):
        xh = np.where(ell, 0.0, x)               # keeps sinh/cosh finite on elliptic entries
        f = np.where(ell, x - ecc * np.sin(x), ecc * np.sinh(xh) - x) - mr
        fp = np.where(ell, 1.0 - ecc * np.cos(x), ecc * np.cosh(xh) - 1.0)
        step = f / fp
        x = x - step
        if np.all(np.abs(step) <= 1e-15 * np.maximum(1.0, np.abs(x))):
            break
    return scalar_out(x + _TWO_PI * turns)


def true_to_mean_anomaly(nu_rad: ArrayLike, e: ArrayLike) -> FloatOrArray:
    """Mean anomaly of the true anomaly (nu in [0, 2 pi) gives M in [0, 2 pi) for ellipses)."""
    return eccentric_to_mean_anomaly(true_to_eccentric_anomaly(nu_rad, e), e)


def mean_to_true_anomaly(mean_anomaly_rad: ArrayLike, e: ArrayLike) -> FloatOrArray:
    """True anomaly (rad, [0, 2 pi)) of the mean anomaly."""
    nu = np.asarray(eccentric_to_true_anomaly(mean_to_eccentric_anomaly(mean_anomaly_rad, e), e))
    return scalar_out(np.mod(nu, _TWO_PI))
