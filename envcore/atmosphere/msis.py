"""NRLMSISE-00 and NRLMSIS 2.1 through pymsis (the NRL Fortran code; MIT-licensed binding).

Picone, Hedin, Drob, Aikin, "NRLMSISE-00 empirical model of the atmosphere", J. Geophys. Res.
107(A12), 1468 (2002); Emmert et al., "NRLMSIS 2.0", Earth Space Sci. 8 (2021) and the 2.1
release notes (NO density, revised).

Space weather is always passed explicitly (F10.7 of the previous day, its 81-day centred average
and the daily Ap, defaults 150 / 150 / 4, or the 7-element Ap history), so pymsis never reads or
downloads its index files. Altitudes are geodetic heights above the WGS84 ellipsoid.

Outputs: the number densities of N2, O2, O, He, H, Ar, N and anomalous oxygen (and NO for
MSIS 2.1), the neutral temperature, ``density_kg_m3`` = the total mass density of the species in
thermal equilibrium (NRLMSISE-00's ``gtd7`` d[5]) and ``effective_density_kg_m3`` = the mass
density including anomalous oxygen (``gtd7d`` d[5]: the one to use for satellite drag above
~500 km). pymsis returns the latter; the former subtracts 16 x 1.66e-27 kg per anomalous O atom,
the constant gtd7d itself uses. Pressure is n k T over the thermal species.

Thread safety: the Fortran keeps global state (its switch settings); pymsis guards its call with
one module lock and envcore adds its own around the whole call (options + run), so concurrent
requests in a multi-threaded server are serialised instead of corrupting each other.
"""
from __future__ import annotations

import threading

import numpy as np
from numpy.typing import ArrayLike

from .. import eop
from .._validate import as_float_array, check_range
from ..constants import (
    AMU_KG,
    AVOGADRO_US76_PER_KMOL,
    BOLTZMANN_J_K,
    GAMMA_AIR,
    MJD_OFFSET,
    R_STAR_J_KMOL_K,
    SECONDS_PER_DAY,
)
from ..errors import DataUnavailableError, InputError
from ..timescales import Epoch, EpochLike
from .state import sutherland_viscosity

LOCK = threading.Lock()
DEFAULT_F107 = 150.0
DEFAULT_F107A = 150.0
DEFAULT_AP = 4.0
F107_RANGE = (0.0, 1000.0)        # solar flux units (1e-22 W m^-2 Hz^-1)
AP_RANGE = (0.0, 400.0)           # the Ap scale ends at 400
_GTD7D_AMU_KG = 1.66e-27          # the amu gtd7d uses (1.66e-24 g)

# pymsis output columns
_RHO, _N2, _O2, _O, _HE, _H, _AR, _N, _AO, _NO, _T = range(11)
_SWITCH_NAMES = ("f107", "time_independent", "symmetrical_annual", "symmetrical_semiannual",
                 "asymmetrical_annual", "asymmetrical_semiannual", "diurnal", "semidiurnal",
                 "geomagnetic_activity", "all_ut_effects", "longitudinal", "mixed_ut_long",
                 "mixed_ap_ut_long", "terdiurnal")


def _pymsis():
    try:
        import pymsis
        import pymsis.msis  # noqa: F401  (create_options lives there)
    except ImportError:
        raise DataUnavailableError("the NRLMSIS models need the pymsis package: "
                                   "pip install pymsis", field="model") from None
    return pymsis


def _index_option(name, value, default, shape, lo_hi):
    v = as_float_array(name, default if value is None else value)
    check_range(name, v, lo_hi[0], lo_hi[1], error=InputError, unit="")
    try:
        if v.ndim == 0:                      # the usual case: a view, no copy
            return np.broadcast_to(v, (int(np.prod(shape)),))
        return np.broadcast_to(v, shape).ravel()
    except ValueError:
        raise InputError(f"{name} of shape {v.shape} does not broadcast with the points "
                         f"{shape}", field=name) from None


def _utc_dates(t: Epoch) -> np.ndarray:
    """UTC datetime64[ns] of ``t`` for MSIS (which reads day of year and UT seconds): TAI to
    UTC through the IERS leap-second table look-up (what Epoch uses for its own table
    look-ups) instead of ERFA's per-element conversion, 10x faster at 1e6 epochs; equal to
    Epoch.datetime64() except inside an inserted leap second. Before 1972 (drifting offsets)
    or with a TAI-UTC override, Epoch.datetime64() itself."""
    a1, a2 = t.jd2("tai")
    mjd_tai = (np.asarray(a1) - MJD_OFFSET) + np.asarray(a2)
    if getattr(t, "tai_utc_override", None) is not None or float(np.min(mjd_tai)) < 41318.0:
        return np.asarray(t.datetime64())
    dat_days = mjd_tai - eop.utc_mjd_from_tai_mjd(mjd_tai)      # TAI-UTC (days), whole s
    # whole days and the fraction apart, so that whole UTC seconds stay whole to the ns (MSIS
    # truncates to seconds)
    d = np.asarray(a1) - 2440587.5
    di = np.floor(d)
    frac = (d - di) + (np.asarray(a2) - np.round(dat_days * SECONDS_PER_DAY) / SECONDS_PER_DAY)
    ns = di.astype(np.int64) * 86_400_000_000_000 + np.round(frac * 86400e9).astype(np.int64)
    return ns.astype("datetime64[ns]")


def compute(version: float, alt_m: np.ndarray, lat_deg: np.ndarray, lon_deg: np.ndarray,
            epoch: EpochLike | None, shape: tuple[int, ...], *,
            f107: ArrayLike | None = None,
            f107a: ArrayLike | None = None, ap: ArrayLike | None = None,
            ap7: ArrayLike | None = None, switches: dict[str, float] | None = None,
            exospheric_temperature: bool = False) -> dict[str, np.ndarray]:
    """Run MSIS ``version`` (0 or 2.1) at flat geodetic points; ``shape`` is the result shape."""
    pymsis = _pymsis()
    if epoch is None:
        raise InputError("the NRLMSIS models need epoch (UTC), e.g. "
                         "epoch='2026-01-01T12:00:00Z'", field="epoch")
    t = epoch if isinstance(epoch, Epoch) else Epoch(epoch)
    try:
        full = np.broadcast_shapes(tuple(shape), t.shape)
    except ValueError:
        full = None
    if full != tuple(shape):
        raise InputError(f"epoch of shape {t.shape} does not broadcast with the points "
                         f"{tuple(shape)}", field="epoch")
    n = alt_m.size
    dates = np.broadcast_to(_utc_dates(t), shape).ravel()
    f107s = _index_option("f107", f107, DEFAULT_F107, shape, F107_RANGE)
    f107as = _index_option("f107a", f107a, DEFAULT_F107A, shape, F107_RANGE)
    if ap7 is not None:
        a7 = as_float_array("ap7", ap7)
        if a7.ndim == 0 or a7.shape[-1] != 7:
            raise InputError("ap7 must have 7 elements (daily Ap, 3-h ap now, -3 h, -6 h, -9 h, "
                             f"mean of -12..-33 h, mean of -36..-57 h); got shape {a7.shape}",
                             field="ap7")
        check_range("ap7", a7, AP_RANGE[0], AP_RANGE[1], error=InputError)
        try:
            aps = np.broadcast_to(a7, tuple(shape) + (7,)).reshape(n, 7)
        except ValueError:
            raise InputError(f"ap7 of shape {a7.shape} does not broadcast with the points "
                             f"{tuple(shape)}", field="ap7") from None
        if ap is not None:
            raise InputError("give either ap (daily) or ap7 (the 7-element history), not both",
                             field="ap")
    else:
        daily = _index_option("ap", ap, DEFAULT_AP, shape, AP_RANGE)
        aps = np.broadcast_to(daily[:, None], (n, 7))       # daily mode reads aps[:, 0]
    kwargs = {}
    if switches:
        if not isinstance(switches, dict):
            raise InputError("switches must be an object {name: 0 | 1 | 2}", field="switches")
        for k, v in switches.items():
            if k not in _SWITCH_NAMES:
                raise InputError(f"unknown MSIS switch {k!r}; valid: {', '.join(_SWITCH_NAMES)}",
                                 field="switches", valid_range=list(_SWITCH_NAMES))
            kwargs[k] = float(v)
    if ap7 is not None:
        kwargs["geomagnetic_activity"] = -1.0          # storm-time mode uses the 3-h history
    options = pymsis.msis.create_options(**kwargs)
    alt_km = alt_m * 1e-3
    # pymsis takes float32: a longitude of 1e300 deg (the same meridian as its remainder)
    # would overflow to inf there, so beyond one turn it gets the remainder (within one turn
    # the value itself, not perturbed by the arithmetic)
    lon_deg = np.asarray(lon_deg, float)
    if lon_deg.size and np.abs(lon_deg).max() > 360.0:
        lon_deg = np.where(np.abs(lon_deg) > 360.0, np.remainder(lon_deg, 360.0), lon_deg)
    tex = None
    if n == 0:              # pymsis rejects empty arrays; an empty batch has an empty answer
        out = np.empty((0, 11))
        tex = np.empty(0) if exospheric_temperature else None
    else:
        with LOCK:
            out = pymsis.calculate(dates, lon_deg, lat_deg, alt_km, f107s, f107as, aps,
                                   options=options, version=version)
            if exospheric_temperature:
                # the neutral temperature at 5000 km equals T_inf to < 1e-6 K (Bates profile)
                tex = pymsis.calculate(dates, lon_deg, lat_deg, np.full(n, 5000.0), f107s,
                                       f107as, aps, options=options, version=version)[:, _T]
    # float32 (n, 11) -> float64 (11, n) in one pass: contiguous rows, no later copies
    out = np.ascontiguousarray(np.asarray(out).reshape(n, 11).T, dtype=np.float64)
    t = out[_T]
    eff = out[_RHO]
    if not (np.isfinite(eff.sum()) and np.isfinite(t.sum())):
        bad = int(np.flatnonzero(~(np.isfinite(eff) & np.isfinite(t)))[0])
        raise InputError(f"MSIS {version} returned no value at index {bad} "
                         f"(alt_m {alt_m[bad]:g}); check the inputs", field="alt_m", index=bad)
    dens = out[:10]
    np.nan_to_num(dens, copy=False, nan=0.0)        # NO where MSIS does not compute it
    if version == 0:
        rho = eff - 16.0 * _GTD7D_AMU_KG * dens[_AO]
    else:
        rho = eff - 15.9994 * AMU_KG * dens[_AO]
    thermal = [_N2, _O2, _O, _HE, _H, _AR, _N] + ([_NO] if version != 0 else [])
    ntot = dens[thermal[0]].copy()
    for row in thermal[1:]:
        ntot += dens[row]
    mm = rho * AVOGADRO_US76_PER_KMOL / ntot
    mu = sutherland_viscosity(t)
    res = {"temperature_K": t, "pressure_Pa": ntot * BOLTZMANN_J_K * t, "density_kg_m3": rho,
           "speed_of_sound_m_s": np.sqrt(GAMMA_AIR * R_STAR_J_KMOL_K * t / mm),
           "dynamic_viscosity_Pa_s": mu, "kinematic_viscosity_m2_s": mu / rho,
           "mean_molar_mass_kg_kmol": mm, "number_density_m3": ntot,
           "number_density_N2_m3": dens[_N2], "number_density_O2_m3": dens[_O2],
           "number_density_O_m3": dens[_O], "number_density_Ar_m3": dens[_AR],
           "number_density_He_m3": dens[_HE], "number_density_H_m3": dens[_H],
           "number_density_N_m3": dens[_N],
           "number_density_anomalous_O_m3": dens[_AO], "effective_density_kg_m3": eff}
    if version != 0:
        res["number_density_NO_m3"] = dens[_NO]
    if tex is not None:
        res["exospheric_temperature_K"] = np.asarray(tex, dtype=np.float64)
    return res
