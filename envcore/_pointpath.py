"""Plain-float kernels for ``Environment.at`` at one point (the flight-loop fast path).

A flight loop (the JSBSim adapter, issue 7) samples the environment once per step for one point;
the vectorised models cost 40-130 us per call on one point (numpy overhead), which is the whole
step budget. These kernels compute the same formulas with Python floats for the models where
that is simple, built once per Environment (options checked once):

- atmosphere ``us76`` (the document's layers below 86 km; above, the same linear interpolation
  in ``us76``'s integrated table), with every output of the vectorised model; the other models
  (``isa2``, ``isa3``, ``constant``, ``table`` with its table parsed once) call their compute
  function on a one-element array without the per-call validation; ``nrlmsise00``/``nrlmsis21``
  and ``geoid=True`` keep the full path.
- gravity ``point``, ``j2`` (with its options), ``zonal6`` (the same Legendre recursion as
  ``gravity._simple.zonal``), with ``centrifugal``; third bodies and spherical harmonics keep
  the full path.

A kernel answers None where it does not apply (outside its model's validity, where the full path
raises or applies the vacuum policy), and the caller then takes the full path. Results equal the
vectorised path to within one or two units in the last place (numpy's exp/log may differ from
the C library's by an ulp): tests/test_pointpath.py checks 1e-15 relative over the models'
domains. If a model's internals change so that a kernel cannot be built, ``None`` is returned and
the full path is used.
"""
from __future__ import annotations

import math
from bisect import bisect_right

import numpy as np


# ------------------------------------------------------------------------------ gravity
def gravity_kernel(model: str, options: dict):
    """f((x, y, z)) -> np.ndarray (3,) m/s^2 ECEF, or None when not covered."""
    try:
        from . import gravity
        from .gravity import _simple
    except ImportError:
        return None
    opts = dict(options)
    centrifugal = bool(opts.pop("centrifugal", False))
    if opts.pop("third_bodies", ()) or opts.pop("coefficients", None) is not None:
        return None
    opts.pop("ephemeris", None)
    opts.pop("rotation", None)
    gm, a = _simple.GM, _simple.A
    if model == "point":
        gm = float(opts.pop("gm_m3_s2", gm))
        jn = {}
    elif model == "j2":
        gm = float(opts.pop("gm_m3_s2", gm))
        a = float(opts.pop("radius_m", a))
        jn = {2: float(opts.pop("j2", _simple.J_EGM96[2]))}
    elif model == "zonal6":
        jn = dict(_simple.J_EGM96)
    else:
        return None
    if opts or not (gm > 0 and a > 0):
        return None                       # unknown options or bad values: the full path says so
    terms = sorted(jn.items())
    nmax = max(jn) + 1 if jn else 0
    w2 = gravity.OMEGA_RAD_S ** 2
    a2, b2 = gravity._A2, gravity._B2
    min_alt = gravity.MIN_ALT_M
    check = model != "point"
    sqrt = math.sqrt

    def kernel(r):
        x, y, z = float(r[0]), float(r[1]), float(r[2])
        r2 = x * x + y * y + z * z
        if check:   # gravity._check_outside for one point
            z2 = z * z
            den = b2 * (r2 - z2) + a2 * z2
            if not (r2 > 0 and den > 0) or sqrt(r2) - sqrt(a2 * b2 * r2 / den) < min_alt:
                return None
        elif r2 == 0.0:
            return None
        inv_r = 1.0 / sqrt(r2)
        if not terms:                        # gravity._simple.point
            k = -gm * inv_r ** 3
            gx, gy, gz = k * x, k * y, k * z
        else:                                # gravity._simple.zonal, term by term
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
        if centrifugal:
            gx, gy = gx + w2 * x, gy + w2 * y
        return np.array([gx, gy, gz])
    return kernel


# --------------------------------------------------------------------------- atmosphere
def atmosphere_kernel(model: str, options: dict):
    """f(alt_m) -> AtmosphereState, or None when not covered (then also per call: None
    outside the model's validity)."""
    try:
        from . import atmosphere
        from .atmosphere.state import AtmosphereState
    except ImportError:
        return None
    opts = dict(options)
    if opts.pop("geoid", False):
        return None
    info = atmosphere.MODELS.get(model)
    if info is None:
        return None
    try:
        if model == "us76":
            if opts:
                return None
            fields = _us76_kernel()
            lo, hi = info.validity["alt_m"][:2]
        elif model in ("isa2", "isa3", "constant"):
            from .atmosphere import simple
            fn = {"isa2": simple.compute_isa2, "isa3": simple.compute_isa3}.get(model)
            if model == "constant":
                fn = (lambda alt, _o=opts: simple.compute_constant(alt, **_o))
            elif opts:
                return None
            fn(np.array([0.0]))                            # options checked once
            fields = _one_point(fn)
            lo, hi = info.validity["alt_m"][:2]
        elif model == "table":
            from .atmosphere import table
            if opts.get("table") is None:
                return None
            nodes = table.parse_table(opts["table"],
                                      mean_molar_mass_kg_kmol=opts.get(
                                          "mean_molar_mass_kg_kmol", 28.9644),
                                      base_pressure_Pa=opts.get("base_pressure_Pa"))
            fields = _one_point(lambda alt: table.compute_table(alt, nodes))
            lo, hi = float(nodes[0][0]), float(nodes[0][-1])
        else:
            return None
    except Exception:  # noqa: BLE001 - anything unexpected: keep the full path
        return None

    lo = -math.inf if lo is None else float(lo)
    hi = math.inf if hi is None else float(hi)

    def kernel(alt):
        h = float(alt)
        if not lo <= h <= hi:
            return None
        return AtmosphereState(model=model, **fields(h))
    kernel.fields, kernel.lo, kernel.hi = fields, lo, hi
    return kernel


# ------------------------------------------------------------------ flight-loop values
def flight_values(env, t, r, v, vehicle=None):
    """``env.flight_values(t, r, v, vehicle=vehicle)`` (kept for callers of this name)."""
    return env.flight_values(t, r, v, vehicle=vehicle)


def _one_point(fn):
    def fields(h):
        res = fn(np.array([h]))
        return {k: v[0] for k, v in res.items()}
    return fields


def _us76_kernel():
    """Plain-float US76 (the formulas and tables of envcore.atmosphere.us76)."""
    from .atmosphere import us76 as m
    from .atmosphere.state import SUTHERLAND_BETA, SUTHERLAND_S_K
    r0, z86 = float(m.R0), float(m.Z86_M)
    coef = [tuple(float(c) for c in row) for row in m._LAYER_COEF]
    lut = [int(i) for i in m._LUT]
    lut_offset = float(m._LUT_OFFSET)
    mz = [float(v) for v in m._MRATIO_Z]
    mr = [float(v) for v in m._MRATIO]
    rho_per_p_t, sound = float(m._RHO_PER_P_T), float(m._SOUND)
    m0, k_b, na = float(m.M0), float(m.K_B), float(m.NA)
    f_n2, f_o2, f_ar, f_he = float(m.F_N2), float(m.F_O2), float(m.F_AR), float(m.F_HE)
    gamma_rstar = float(m.GAMMA_AIR * m.RSTAR)
    tinf = float(m._TINF)
    step = float(m.TABLE_STEP_M)
    beta, s_k = float(SUTHERLAND_BETA), float(SUTHERLAND_S_K)
    rows = m.ROWS
    if rows != ("temperature_K", "pressure_Pa", "density_kg_m3", "number_density_N2_m3",
                "number_density_O2_m3", "number_density_O_m3", "number_density_Ar_m3",
                "number_density_He_m3", "number_density_H_m3", "speed_of_sound_m_s",
                "dynamic_viscosity_Pa_s", "kinematic_viscosity_m2_s",
                "mean_molar_mass_kg_kmol", "number_density_m3"):
        raise RuntimeError("us76 outputs changed")
    table = {}
    exp, log, sqrt = math.exp, math.log, math.sqrt

    def upper_table():
        if not table:
            _, base, delta = m._upper_table()
            table["base"] = [row.tolist() for row in base]
            table["delta"] = [row.tolist() for row in delta]
            table["last"] = base.shape[1] - 1
        return table["base"], table["delta"], table["last"]

    def fields(z):
        if z <= z86:
            h = z * r0 / (r0 + z)
            c0, c1, c2, c3, c4 = coef[lut[int((h + lut_offset) * 1e-3)]]
            tm = c0 + c1 * h
            p = exp(log(tm) * c3 + c2 + c4 * h)
            rho = p * rho_per_p_t / tm
            a = sqrt(tm * sound)
            if z > 80000.0:
                j = min(bisect_right(mz, z) - 1, len(mz) - 2)
                ratio = (mr[j + 1] - mr[j]) / (mz[j + 1] - mz[j]) * (z - mz[j]) + mr[j]
                if z == mz[-1]:
                    ratio = mr[-1]
                t = tm * ratio
                mm = ratio * m0
            else:
                t, mm = tm, m0
            n = p / t * (1.0 / k_b)
            dens = (n * f_n2, n * f_o2, 0.0, n * f_ar, n * f_he, 0.0)
        else:
            base, delta, last = upper_table()
            u = (z - z86) * (1.0 / step)
            i = min(int(u), last)
            f = u - i
            v = [base[k][i] + delta[k][i] * f for k in range(9)]
            t = v[0]
            p, rho = exp(v[1]), exp(v[2])
            dens = tuple(exp(x) for x in v[3:9])
            n = p / t * (1.0 / k_b)
            mm = rho / n * na
            a = sqrt(t / mm * gamma_rstar)
        mu = sqrt(t) * t * beta / (t + s_k)
        return {"temperature_K": t, "pressure_Pa": p, "density_kg_m3": rho,
                "number_density_N2_m3": dens[0], "number_density_O2_m3": dens[1],
                "number_density_O_m3": dens[2], "number_density_Ar_m3": dens[3],
                "number_density_He_m3": dens[4], "number_density_H_m3": dens[5],
                "speed_of_sound_m_s": a, "dynamic_viscosity_Pa_s": mu,
                "kinematic_viscosity_m2_s": mu / rho, "mean_molar_mass_kg_kmol": mm,
                "number_density_m3": n, "exospheric_temperature_K": tinf}
    return fields
