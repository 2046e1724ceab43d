"""Magnetic benchmark: WMM2025 at 100 000 random points against NOAA's wmm-calculator and pygeomag.

Points: latitude -90..90, longitude -180..180, height 0..850 km, one epoch (2026.5).
- envcore ``magnetic.field``: (a) everything it returns (X, Y, Z, H, F, I, D, grid variation,
  the seven secular-variation rates, b_ned/b_ecef/b_eci), (b) without rates and ECI vector.
- wmm-calculator 1.4 (NOAA's vectorised Python package, geomaglib): (a) ``get_all()`` after
  ``setup_time``/``setup_env`` (field, elements and secular variation; it computes the base
  field twice inside), (b) ``forward_base()`` only (X, Y, Z). A fresh calculator per run.
- pygeomag 1.1 (port of NOAA's C code, per point): 2 000 points, scaled.
Error column: max |B_envcore - B_peer| over X, Y, Z in nT.

Target (issue 5): envcore >= 10x wmm-calculator. The like-for-like ratios are printed below the
table. Figures taken while other work runs on the 2 shared cores are provisional.
"""
from __future__ import annotations

import warnings

import numpy as np

from bench._table import best_time, print_table

N = 100_000
N_PYGEOMAG = 2_000
YEAR = 2026.5


def main():
    from envcore import magnetic
    rng = np.random.default_rng(7)
    lat = rng.uniform(-90, 90, N)
    lon = rng.uniform(-180, 180, N)
    alt_m = rng.uniform(0.0, 850e3, N)

    def ours_all():
        return magnetic.field("wmm2025", lat, lon, alt_m, decimal_year=YEAR)

    def ours_lean():
        return magnetic.field("wmm2025", lat, lon, alt_m, decimal_year=YEAR,
                              secular_variation=False, rotation=None)

    f = ours_all()
    b = np.stack([f.north_nT, f.east_nT, f.down_nT], -1)
    runs = [("envcore field: all outputs (elements, rates, ECEF, ECI)", ours_all, 0.0),
            ("envcore field: no rates, no ECI", ours_lean, 0.0)]
    try:
        from wmm import wmm_calc
    except ImportError:
        wmm_calc = None
    if wmm_calc is not None:
        def calc():
            m = wmm_calc()
            m.setup_time(dyear=YEAR)
            m.setup_env(lat, lon, alt_m / 1000.0, unit="km", msl=False)
            return m

        def wmm_all():
            return calc().get_all()

        def wmm_base():
            return calc().forward_base()

        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            x, y, z = wmm_base()
        err = np.abs(np.stack([x, y, z], -1) - b).max()
        runs += [("wmm-calculator get_all (field, elements, rates)", wmm_all, err),
                 ("wmm-calculator forward_base (X, Y, Z)", wmm_base, err)]
    try:
        from pygeomag import GeoMag
    except ImportError:
        GeoMag = None
    if GeoMag is not None:
        geo = GeoMag(coefficients_file="wmm/WMM_2025.COF")
        k = N_PYGEOMAG

        def pyg():
            return [geo.calculate(glat=lat[i], glon=lon[i], alt=alt_m[i] / 1000.0, time=YEAR,
                                  allow_date_outside_lifespan=True) for i in range(k)]

        res = pyg()
        pb = np.array([[r.x, r.y, r.z] for r in res])
        runs.append((f"pygeomag per point ({k} points, scaled)", pyg,
                     np.abs(pb - b[:k]).max(), k))
    rates = []
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for run in runs:
            n = run[3] if len(run) > 3 else N
            rates.append(n / best_time(run[1], repeat=3 if n == N else 2))
    rows = [[r[0], rate, rates[0] / rate, r[2]] for r, rate in zip(runs, rates)]
    note = "Provisional: 2 shared cores, other sessions running."
    if wmm_calc is not None:
        note = (f"Like for like: envcore all outputs / wmm-calculator get_all = "
                f"{rates[0] / rates[2]:.1f}x; envcore no rates / wmm-calculator forward_base "
                f"= {rates[1] / rates[3]:.1f}x (target 10x). " + note)
    print_table(f"WMM2025 at {N:,} points, one epoch", ["implementation", "points/s",
                                                       "envcore (all) speed-up",
                                                       "max |dB| nT"], rows, note)


if __name__ == "__main__":
    main()
