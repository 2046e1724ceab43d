"""U.S. Standard Atmosphere 1976, -5 km to 1000 km geometric altitude, vectorised.

Reference: U.S. Standard Atmosphere, 1976, NOAA-S/T 76-1562 / NASA-TM-X-74335 (the
"document"; equation and table numbers below are its own).

Below 86 km (geometric; 84 852 m geopotential) the seven layers of linear molecular-scale
temperature T_M in geopotential height H = r0 Z / (r0 + Z) (eq. 18, r0 = 6 356 766 m), with the
hydrostatic pressure in closed form (eqs. 33a, 33b), rho = P M0 / (R* T_M) (eq. 42), the kinetic
temperature T = T_M M/M0 with the M/M0 ratio of table 8 between 80 and 86 km (linear between
its 0.5 km entries), a = sqrt(gamma R* T_M / M0) (eq. 50) and Sutherland's viscosity (eq. 51).
The composition is the sea-level one of table 3 (N2, O2, Ar, He; O and H are zero), so the
species step by 2.5e-4 (and O from 0 to 8.6e16 m^-3) at 86 km onto the document's 86 km values;
T, P and rho join there to 1e-5.

From 86 to 1000 km the kinetic temperature is the document's four segments (eqs. 25-31:
isothermal, elliptical, linear, exponential towards T_inf = 1000 K) and the number densities of
N2, O, O2, Ar, He and H follow from its diffusion equations (eqs. 32-40), with the constants of
tables 6 and 7 and the 86 km / 500 km boundary values. Those equations are integrals over
altitude, so instead of integrating per point (as ``ussa1976`` does, on a coarse grid, which
costs it 3-7 % at 200-500 km) they are integrated once, at first use, on a 25 m grid split at
every breakpoint (86, 91, 95, 97, 100, 110, 115, 120, 150, 500 km) by the trapezoidal rule
(within 5e-7 of a 5 m integration), and tabulated every 50 m as T, ln P, ln rho and ln n_i
(18 281 nodes, 2.6 MB with the per-cell differences). A query is a linear interpolation in
that table: its error is at most 1.2e-5 relative (n_O near 91 km, every species near the end
of the elliptical temperature segment at 110 km; 3e-6 elsewhere, measured against the 5 m
integration), far inside the document's own 5 significant figures. P = sum(n_i) k T and
rho = sum(n_i m_i) / N_A (eqs. 33c, 42c); the document gives no speed of sound or viscosity
above 86 km: the same formulas are applied with the kinetic temperature and the local mean
molar mass (continuum quantities lose meaning there).

The mean molar mass in the eddy-diffusion term is M0 below 100 km and the mean of the
background gases above (N2 for O and O2; N2+O+O2 for Ar and He), and the molecular diffusion
coefficient is D_i = a_i (T/273.15)^b_i / n_background (eq. 34), the reading that reproduces the
document's tables (e.g. n_O(100 km) = 4.298e17 m^-3; Pietrobon's reproduction of the tables).

:func:`point` is the same model for one altitude in plain Python floats (the flight-loop fast
path of envcore.environment), beside :func:`compute` so that both read the same layer
coefficients and table; the module is over 400 lines because the model, its integration and its
two evaluation forms belong together.
"""
from __future__ import annotations

import math
import threading
from bisect import bisect_right
from collections.abc import Callable

import numpy as np
from numpy.typing import ArrayLike

from .._chunks import CHUNK
from ..constants import AVOGADRO_US76_PER_KMOL as NA
from ..constants import BOLTZMANN_US76_J_K as K_B
from ..constants import G0_M_S2 as G0
from ..constants import GAMMA_AIR, P0_PA, T0_K
from ..constants import M0_KG_KMOL as M0
from ..constants import R0_US76_M as R0
from ..constants import R_STAR_J_KMOL_K as RSTAR
from .state import SUTHERLAND_BETA, SUTHERLAND_S_K

ALT_MIN_M = -5000.0
ALT_MAX_M = 1000000.0
Z86_M = 86000.0

# ------------------------------------------------------------------------- lower (< 86 km)
# Table 4: base geopotential heights (m') and molecular-scale temperature gradients (K/m').
_HB = np.array([0.0, 11000.0, 20000.0, 32000.0, 47000.0, 51000.0, 71000.0, 84852.0])
_LM = np.array([-0.0065, 0.0, 0.0010, 0.0028, 0.0, -0.0028, -0.0020])
_GMR = G0 * M0 / RSTAR           # g0' M0 / R* = 0.034163... K/m'


def _layer_bases():
    tb = [T0_K]
    pb = [P0_PA]
    for i in range(6):
        dh = _HB[i + 1] - _HB[i]
        t1 = tb[i] + _LM[i] * dh
        if _LM[i] == 0.0:
            p1 = pb[i] * np.exp(-_GMR * dh / tb[i])                       # eq. 33b
        else:
            p1 = pb[i] * (tb[i] / t1) ** (_GMR / _LM[i])                   # eq. 33a
        tb.append(t1)
        pb.append(p1)
    return np.array(tb), np.array(pb)


_TB, _PB = _layer_bases()
# Per layer: T_M = a0 + L H ;  ln P = c0 + A ln T_M + B H  (A = 0 in isothermal layers, B = 0
# in the others), so one kernel serves every layer without branches (_A below: a row index).
_A_LNT = np.where(_LM != 0.0, -_GMR / np.where(_LM != 0.0, _LM, 1.0), 0.0)
_B = np.where(_LM == 0.0, -_GMR / _TB[:7], 0.0)
_C0 = np.log(_PB[:7]) - _A_LNT * np.log(_TB[:7]) - _B * _HB[:7]
_LAYER_COEF = np.stack([_TB[:7] - _LM * _HB[:7], _LM, _C0, _A_LNT, _B], axis=1)   # (7, 5)
# Layer of each 1000 m' cell of geopotential height from -6000 m' (every base is a multiple).
_LUT_OFFSET = 6000.0
_LUT = np.searchsorted(_HB[1:7], np.arange(-6000.0, 86000.0, 1000.0), side="right")

# Table 8: M/M0 from 80 to 86 km geometric altitude, every 0.5 km.
_MRATIO_Z = np.arange(80000.0, 86001.0, 500.0)
_MRATIO = np.array([1.000000, 0.999996, 0.999988, 0.999969, 0.999938, 0.999904, 0.999864,
                    0.999822, 0.999778, 0.999731, 0.999681, 0.999629, 0.999579])

# Table 3: sea-level volume fractions (the gases the upper atmosphere carries on).
F_N2, F_O2, F_AR, F_HE = 0.78084, 0.209476, 0.00934, 0.00000524

_SOUND = GAMMA_AIR * RSTAR / M0
_RHO_PER_P_T = M0 / RSTAR


# Rows of the (14, n) output block every kernel writes into (no temporaries to copy).
ROWS = ("temperature_K", "pressure_Pa", "density_kg_m3", "number_density_N2_m3",
        "number_density_O2_m3", "number_density_O_m3", "number_density_Ar_m3",
        "number_density_He_m3", "number_density_H_m3", "speed_of_sound_m_s",
        "dynamic_viscosity_Pa_s", "kinematic_viscosity_m2_s", "mean_molar_mass_kg_kmol",
        "number_density_m3")
_T, _P, _RHO, _N2, _O2, _O, _AR, _HE, _H, _A, _MU, _NU, _MM, _N = range(14)


def _transport(out):
    """Viscosity (eq. 51) and kinematic viscosity from T and rho already in ``out``."""
    t = out[_T]
    mu = out[_MU]
    np.sqrt(t, out=mu)
    mu *= t
    mu *= SUTHERLAND_BETA
    mu /= t + SUTHERLAND_S_K
    np.divide(mu, out[_RHO], out=out[_NU])


def _lower(z, out):
    """Write the 14 outputs for geometric altitudes z <= 86 km (m) into ``out`` (14, n)."""
    h = z * R0 / (R0 + z)                                     # eq. 18, geopotential height
    cell = ((h + _LUT_OFFSET) * 1e-3).astype(np.intp)
    coef = np.take(_LAYER_COEF, np.take(_LUT, cell), axis=0)  # (n, 5)
    tm = coef[:, 0] + coef[:, 1] * h
    p = out[_P]
    np.log(tm, out=p)
    p *= coef[:, 3]
    p += coef[:, 2]
    p += coef[:, 4] * h
    np.exp(p, out=p)
    np.multiply(p, _RHO_PER_P_T, out=out[_RHO])
    out[_RHO] /= tm
    np.multiply(tm, _SOUND, out=out[_A])
    np.sqrt(out[_A], out=out[_A])
    top = z > 80000.0
    if top.any():
        ratio = np.ones_like(z)
        ratio[top] = np.interp(z[top], _MRATIO_Z, _MRATIO)
        np.multiply(tm, ratio, out=out[_T])
        np.multiply(ratio, M0, out=out[_MM])
    else:
        out[_T] = tm
        out[_MM] = M0
    n = out[_N]
    np.divide(p, out[_T], out=n)
    n *= 1.0 / K_B
    np.multiply(n, F_N2, out=out[_N2])
    np.multiply(n, F_O2, out=out[_O2])
    np.multiply(n, F_AR, out=out[_AR])
    np.multiply(n, F_HE, out=out[_HE])
    out[_O] = 0.0
    out[_H] = 0.0
    _transport(out)


# ------------------------------------------------------------------------- upper (> 86 km)
# Table 5 / eqs. 25-31: kinetic temperature segments.
_T7 = 186.8673
_Z8, _Z9, _Z10 = 91000.0, 110000.0, 120000.0
_TC, _A_ELL, _a_ELL = 263.1905, -76.3232, -19942.9
_T9, _LK9, _T10, _TINF, _LAMBDA = 240.0, 0.012, 360.0, 1000.0, 1.875e-5
# Molar masses (kg/kmol), table 3.
_MASS = {"N2": 28.0134, "O2": 31.9988, "O": 15.9994, "Ar": 39.948, "He": 4.0026,
         "H": 1.00797}
# Table 6 (thermal diffusion alpha, molecular diffusion a, b), table 7 (flux terms), and the
# number densities at 86 km (p. 13 and table 9) and of H at 500 km.
_ALPHA = {"N2": 0.0, "O": 0.0, "O2": 0.0, "Ar": 0.0, "He": -0.40, "H": -0.25}
_DA = {"O": 6.986e20, "O2": 4.863e20, "Ar": 4.487e20, "He": 1.700e21, "H": 3.305e21}
_DB = {"O": 0.750, "O2": 0.750, "Ar": 0.870, "He": 0.691, "H": 0.500}
_Q = {"O": -5.809644e-13, "O2": 1.366212e-13, "Ar": 9.434079e-14, "He": -2.457369e-13}
_U = {"O": 56903.11, "O2": 86000.0, "Ar": 86000.0, "He": 86000.0}
_W = {"O": 2.706240e-14, "O2": 8.333333e-14, "Ar": 8.333333e-14, "He": 6.666667e-13}
_Q_O2, _U_O2, _W_O2 = -3.416248e-12, 97000.0, 5.008765e-13     # the second O term (< 97 km)
_N86 = {"N2": 1.129794e20, "O": 8.6e16, "O2": 3.030898e19, "Ar": 1.351400e18,
        "He": 7.5817e14}
_NH500, _PHI_H = 8.0e10, 7.2e11
_BREAKS = (86e3, 91e3, 95e3, 97e3, 100e3, 110e3, 115e3, 120e3, 150e3, 500e3, 1000e3)
_SPECIES = ("N2", "O2", "O", "Ar", "He", "H")           # column order of the table
_INT_STEP_M = 25.0
TABLE_STEP_M = 50.0
_LN_ZERO = -800.0                                      # ln n for "no hydrogen" (< 150 km)

_table = None
_table_lock = threading.Lock()


def upper_temperature(z: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    """Kinetic temperature (K) and its gradient (K/m) for 86 km <= z <= 1000 km (eqs. 25-31).
    Each breakpoint belongs to the segment below it."""
    z = np.asarray(z, dtype=np.float64)
    t = np.empty_like(z)
    dt = np.empty_like(z)
    s = z <= _Z8
    t[s], dt[s] = _T7, 0.0
    s = (z > _Z8) & (z <= _Z9)
    x = (z[s] - _Z8) / _a_ELL
    r = np.sqrt(1.0 - x * x)
    t[s] = _TC + _A_ELL * r
    dt[s] = -_A_ELL / _a_ELL * x / r
    s = (z > _Z9) & (z <= _Z10)
    t[s], dt[s] = _T9 + _LK9 * (z[s] - _Z9), _LK9
    s = z > _Z10
    b = (R0 + _Z10) / (R0 + z[s])
    e = (_TINF - _T10) * np.exp(-_LAMBDA * (z[s] - _Z10) * b)
    t[s], dt[s] = _TINF - e, _LAMBDA * b * b * e
    return t, dt


def _flux(z, s):
    """Vertical transport term nu_i / (D_i + K) (eq. 37, table 7), zero above 150 km."""
    out = np.zeros_like(z)
    m = z <= 150e3
    d = z[m] - _U[s]
    out[m] = _Q[s] * d * d * np.exp(-_W[s] * d * d * d)
    if s == "O":
        m = z < _U_O2
        d = _U_O2 - z[m]
        out[m] += _Q_O2 * d * d * np.exp(-_W_O2 * d * d * d)
    return out


def _eddy(z):
    """Eddy diffusion coefficient K (m^2/s), eqs. 7a-7c: 120 below 95 km, 0 from 115 km."""
    k = np.where(z < 95e3, 120.0, 0.0)
    m = (z >= 95e3) & (z < 115e3)
    k[m] = 120.0 * np.exp(1.0 - 4e8 / (4e8 - (z[m] - 95e3) ** 2))
    return k


def _cumtrapz(y, z):
    out = np.empty_like(y)
    out[0] = 0.0
    np.cumsum(0.5 * (y[1:] + y[:-1]) * np.diff(z), out=out[1:])
    return out


def integrate_upper(step_m: float = _INT_STEP_M
                    ) -> tuple[np.ndarray, np.ndarray, dict[str, np.ndarray]]:
    """Integrate the document's diffusion equations from 86 to 1000 km.

    Returns (z_m, T_K, {species: n_m3}) on a grid of ``step_m`` that contains every breakpoint.
    Each segment between breakpoints is integrated with its own one-sided values, so the jumps
    of the integrands at 100 km (mean molar mass) and 115 km are exact."""
    zs: list[np.ndarray] = []
    ts: list[np.ndarray] = []
    ns: dict[str, list[np.ndarray]] = {s: [] for s in ("N2", "O", "O2", "Ar", "He")}
    acc = {s: 0.0 for s in ns}
    nseg = len(_BREAKS) - 1
    for iseg, (za, zb) in enumerate(zip(_BREAKS[:-1], _BREAKS[1:], strict=True)):
        z = np.linspace(za, zb, int(round((zb - za) / step_m)) + 1)
        mid = 0.5 * (za + zb)
        t, dt = upper_temperature(z)        # T and dT/dz are continuous at every breakpoint
        g = G0 * (R0 / (R0 + z)) ** 2
        below100 = mid < 100e3
        mixing = mid < 115e3
        k = _eddy(z) if mixing else np.zeros_like(z)
        gr = g / (RSTAR * t)
        n = {}
        ints = {}
        # N2 (eq. 33 with M = M0 below 100 km and M(N2) above): no diffusion coefficient.
        y = (M0 if below100 else _MASS["N2"]) * gr
        ints["N2"] = acc["N2"] + _cumtrapz(y, z)
        n["N2"] = _N86["N2"] * _T7 / t * np.exp(-ints["N2"])
        for s in ("O", "O2", "Ar", "He"):
            if s in ("O", "O2"):
                nb = n["N2"]
                mb = M0 if below100 else _MASS["N2"]
            else:
                nb = n["N2"] + n["O"] + n["O2"]
                mb = M0 if below100 else (n["N2"] * _MASS["N2"] + n["O"] * _MASS["O"]
                                          + n["O2"] * _MASS["O2"]) / nb
            if mixing:
                d = _DA[s] * (t / 273.15) ** _DB[s] / nb                         # eq. 34
                f = gr * d / (d + k) * (_MASS[s] + mb * k / d + _ALPHA[s] * RSTAR * dt / g)
            else:
                f = gr * (_MASS[s] + _ALPHA[s] * RSTAR * dt / g)                   # eq. 36
            y = f + _flux(z, s)
            ints[s] = acc[s] + _cumtrapz(y, z)
            n[s] = _N86[s] * _T7 / t * np.exp(-ints[s])                           # eq. 35
        last = iseg == nseg - 1
        cut = slice(None) if last else slice(None, -1)
        zs.append(z[cut])
        ts.append(t[cut])
        for s in ns:
            ns[s].append(n[s][cut])
            acc[s] = ints[s][-1]
    z = np.concatenate(zs)
    t = np.concatenate(ts)
    n = {s: np.concatenate(v) for s, v in ns.items()}
    # Hydrogen (eqs. 38-40): from 150 km, with the flux phi and n_H(500 km) as boundary value.
    m = z >= 150e3
    zh, th = z[m], t[m]
    gh = G0 * (R0 / (R0 + zh)) ** 2
    tau = _cumtrapz(_MASS["H"] * gh / (RSTAR * th), zh)
    i500 = int(np.argmin(np.abs(zh - 500e3)))
    tau -= tau[i500]
    t11 = th[i500]
    nb = n["N2"][m] + n["O"][m] + n["O2"][m] + n["Ar"][m] + n["He"][m]
    d = _DA["H"] * (th / 273.15) ** _DB["H"] / nb
    ex = 1.0 + _ALPHA["H"]
    y = np.where(zh <= 500e3, _PHI_H / d * (th / t11) ** ex * np.exp(tau), 0.0)
    cum = _cumtrapz(y, zh)
    j = np.where(zh <= 500e3, cum[i500] - cum, 0.0)               # integral from z to 500 km
    nh = np.zeros_like(z)
    nh[m] = (_NH500 + j) * (t11 / th) ** ex * np.exp(-tau)
    n["H"] = nh
    return z, t, n


def _build_table():
    z, t, n = integrate_upper()
    every = int(round(TABLE_STEP_M / _INT_STEP_M))
    z, t = z[::every], t[::every]
    n = {s: v[::every] for s, v in n.items()}
    total = sum(n[s] for s in _SPECIES)
    rho = sum(n[s] * _MASS[s] for s in _SPECIES) / NA
    p = total * K_B * t
    with np.errstate(divide="ignore"):
        cols = [t, np.log(p), np.log(rho)] + [np.where(n[s] > 0, np.log(n[s]), _LN_ZERO)
                                             for s in _SPECIES]
    vals = np.stack(cols)                                           # (9, nodes)
    # Per column and cell: the value at its lower node and the difference to the upper node,
    # one contiguous row per column (a gather from a 146 kB row stays in cache).
    return (z, np.ascontiguousarray(vals[:, :-1]), np.ascontiguousarray(np.diff(vals, axis=1)))


def _upper_table():
    global _table
    if _table is None:
        with _table_lock:
            if _table is None:
                _table = _build_table()
    return _table


_MASS_COL = np.array([_MASS[s] for s in _SPECIES])


def _upper(z, out):
    """Write the 14 outputs for 86 km < z <= 1000 km into ``out`` (14, n): linear
    interpolation of T, ln p, ln rho, ln n_i in the table, column by column."""
    _, base, delta = _upper_table()
    u = (z - Z86_M) * (1.0 / TABLE_STEP_M)
    i = u.astype(np.intp)
    np.minimum(i, base.shape[1] - 1, out=i)
    f = u - i
    tmp = np.empty(z.size)
    for k in range(9):                  # rows 0..8 of out are the table's 9 columns
        np.take(delta[k], i, out=tmp)
        tmp *= f
        np.take(base[k], i, out=out[k])
        out[k] += tmp
    np.exp(out[1:9], out=out[1:9])
    t = out[_T]
    n = out[_N]
    np.divide(out[_P], t, out=n)
    n *= 1.0 / K_B                                              # n = p / (k T)
    mm = out[_MM]
    np.divide(out[_RHO], n, out=mm)
    mm *= NA                                                    # M = rho N_A / n
    a = out[_A]
    np.divide(t, mm, out=a)
    a *= GAMMA_AIR * RSTAR
    np.sqrt(a, out=a)                                           # a = sqrt(gamma R* T / M)
    _transport(out)


def _kernel(z, out):
    low = z <= Z86_M
    nlow = int(np.count_nonzero(low))
    if nlow == z.size:
        _lower(z, out)
    elif nlow == 0:
        _upper(z, out)
    else:
        for mask, fn in ((low, _lower), (~low, _upper)):
            part = np.empty((14, int(np.count_nonzero(mask))))
            fn(z[mask], part)
            out[:, mask] = part


OUTPUTS = ROWS


def compute(alt_m: np.ndarray) -> dict:
    """US76 at geometric altitudes ``alt_m`` (flat float64 array, already range-checked).

    The kernels run over cache-sized chunks (as envcore._chunks.map_chunks does) and write
    straight into one (14, n) block whose rows are the returned arrays."""
    n = alt_m.size
    out = np.empty((14, n))
    for start in range(0, n, CHUNK):
        stop = min(start + CHUNK, n)
        _kernel(alt_m[start:stop], out[:, start:stop])
    res = dict(zip(ROWS, out, strict=True))
    res["exospheric_temperature_K"] = np.full(n, _TINF)
    return res


# ------------------------------------------------------------------------- one point, floats
def _point_function() -> Callable[[float], dict]:
    """:func:`point`: the formulas of ``_lower`` and ``_upper`` for one altitude in plain
    floats, every constant bound once as a local (the per-call cost is the interpreter's)."""
    r0, z86 = float(R0), float(Z86_M)
    coef = [tuple(float(c) for c in row) for row in _LAYER_COEF]
    lut = [int(i) for i in _LUT]
    lut_offset = float(_LUT_OFFSET)
    mz = [float(v) for v in _MRATIO_Z]
    mr = [float(v) for v in _MRATIO]
    rho_per_p_t, sound = float(_RHO_PER_P_T), float(_SOUND)
    m0, k_b, na = float(M0), float(K_B), float(NA)
    f_n2, f_o2, f_ar, f_he = float(F_N2), float(F_O2), float(F_AR), float(F_HE)
    gamma_rstar = float(GAMMA_AIR * RSTAR)
    tinf = float(_TINF)
    step = float(TABLE_STEP_M)
    beta, s_k = float(SUTHERLAND_BETA), float(SUTHERLAND_S_K)
    table: dict = {}
    exp, log, sqrt = math.exp, math.log, math.sqrt

    def upper_table():
        if not table:
            _, base, delta = _upper_table()
            table["base"] = [row.tolist() for row in base]
            table["delta"] = [row.tolist() for row in delta]
            table["last"] = base.shape[1] - 1
        return table["base"], table["delta"], table["last"]

    def point(z: float) -> dict:
        """US76 at one geometric altitude ``z`` (m, within [ALT_MIN_M, ALT_MAX_M], not
        checked): the outputs of :func:`compute` as floats."""
        if z <= z86:
            h = z * r0 / (r0 + z)                                 # eq. 18
            c0, c1, c2, c3, c4 = coef[lut[int((h + lut_offset) * 1e-3)]]
            tm = c0 + c1 * h
            p = exp(log(tm) * c3 + c2 + c4 * h)                   # eqs. 33a, 33b
            rho = p * rho_per_p_t / tm                            # eq. 42
            a = sqrt(tm * sound)                                  # eq. 50
            if z > 80000.0:                                       # table 8
                j = min(bisect_right(mz, z) - 1, len(mz) - 2)
                ratio = (mr[j + 1] - mr[j]) / (mz[j + 1] - mz[j]) * (z - mz[j]) + mr[j]
                if z == mz[-1]:
                    ratio = mr[-1]
                t = tm * ratio
                mm = ratio * m0
            else:
                t, mm = tm, m0
            n = p / t * (1.0 / k_b)
            dens: tuple[float, ...] = (n * f_n2, n * f_o2, 0.0, n * f_ar, n * f_he, 0.0)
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
        mu = sqrt(t) * t * beta / (t + s_k)                       # eq. 51
        return {"temperature_K": t, "pressure_Pa": p, "density_kg_m3": rho,
                "number_density_N2_m3": dens[0], "number_density_O2_m3": dens[1],
                "number_density_O_m3": dens[2], "number_density_Ar_m3": dens[3],
                "number_density_He_m3": dens[4], "number_density_H_m3": dens[5],
                "speed_of_sound_m_s": a, "dynamic_viscosity_Pa_s": mu,
                "kinematic_viscosity_m2_s": mu / rho, "mean_molar_mass_kg_kmol": mm,
                "number_density_m3": n, "exospheric_temperature_K": tinf}
    return point


point = _point_function()
