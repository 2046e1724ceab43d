"""Magnetic benchmark: WMM2025 at 100 000 random points against NOAA's wmm-calculator and pygeomag.

Points: latitude -90..90, longitude -180..180, height 0..850 km, one epoch (2026.5).
- envcore ``magnetic.field`` on both paths, the compiled one (``envcore._ckernels``: synthesis
  and derived elements; the default when built) and the numpy fallback
  (``ENVCORE_NO_CKERNELS=1``): (a) everything it returns (X, Y, Z, H, F, I, D, grid
  variation, the seven secular-variation rates, b_ned/b_ecef/b_eci), (b) without rates and
  ECI vector.
- wmm-calculator 1.4 (NOAA's vectorised Python package, geomaglib): (a) ``get_all()`` after
  ``setup_time``/``setup_env`` (field, elements and secular variation; it computes the base
  field twice inside), (b) ``forward_base()`` only (X, Y, Z). A fresh calculator per run.
- pygeomag 1.1 (port of NOAA's C code, per point): 2 000 points, scaled.
Like-for-like ratio: envcore (a) / wmm-calculator (a), envcore (b) / wmm-calculator (b);
pygeomag against (a); from the best wall time and, as a second view on shared cores, from the
best process (CPU) time. Error column: max |B - B_envcore| over X, Y, Z in nT (envcore's first
path, C when built).

A second table times the synthesis alone (geodetic NED field of one coefficient set, or two:
field and secular variation), C against numpy, and the C kernel in two threads (it releases
the GIL).

Target: envcore >= 10x wmm-calculator. Figures taken while other work runs on the 2
shared cores are provisional.
"""
from __future__ import annotations

import importlib
import time
import warnings
from concurrent.futures import ThreadPoolExecutor

import numpy as np

from bench._table import best_time, print_table

N = 100_000
N_PYGEOMAG = 2_000
YEAR = 2026.5


def _best(func, repeat):
    """Best wall time and best process (CPU) time of ``repeat`` calls (s)."""
    wall = cpu = float("inf")
    for _ in range(repeat):
        t0, c0 = time.perf_counter(), time.process_time()
        func()
        wall = min(wall, time.perf_counter() - t0)
        cpu = min(cpu, time.process_time() - c0)
    return wall, cpu


def main():
    from envcore import magnetic
    from envcore.geodesy import _sincos_deg
    synth = importlib.import_module("envcore.magnetic._synthesis")
    backends = [b for b in ("c", "numpy") if b in synth.BACKENDS]
    default = synth.BACKEND
    rng = np.random.default_rng(7)
    lat = rng.uniform(-90, 90, N)
    lon = rng.uniform(-180, 180, N)
    alt_m = rng.uniform(0.0, 850e3, N)

    def on(backend, func):
        def run():
            synth.BACKEND = backend
            try:
                return func()
            finally:
                synth.BACKEND = default
        return run

    def ours_all():
        return magnetic.field("wmm2025", lat, lon, alt_m, decimal_year=YEAR)

    def ours_lean():
        return magnetic.field("wmm2025", lat, lon, alt_m, decimal_year=YEAR,
                              secular_variation=False, rotation=None)

    label = {"c": "C kernel", "numpy": "numpy fallback"}
    ref = on(backends[0], ours_all)()
    b = ref.b_ned_nT
    runs = []          # (name, func, max |dB|, kind "all" | "lean", points)
    for be in backends:
        err = np.abs(on(be, ours_all)().b_ned_nT - b).max()
        runs += [(f"envcore field, {label[be]}: all outputs (elements, rates, ECEF, ECI)",
                  on(be, ours_all), err, "all", N),
                 (f"envcore field, {label[be]}: no rates, no ECI", on(be, ours_lean), err,
                  "lean", N)]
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
        runs += [("wmm-calculator get_all (field, elements, rates)", wmm_all, err, "all", N),
                 ("wmm-calculator forward_base (X, Y, Z)", wmm_base, err, "lean", N)]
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
                     np.abs(pb - b[:k]).max(), "all", k))
    wall, cpu = [], []
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for run in runs:
            tw, tc = _best(run[1], repeat=7 if run[4] == N else 2)
            wall.append(run[4] / tw)
            cpu.append(run[4] / tc)
    rows, notes = [], []
    peer = {r[3]: (w, c) for r, w, c in zip(runs, wall, cpu, strict=True)
            if r[0].startswith("wmm-calc")}
    for r, w, c in zip(runs, wall, cpu, strict=True):
        ratio = (w / peer[r[3]][0], c / peer[r[3]][1]) if peer else (float("nan"),) * 2
        rows.append([r[0], w, ratio[0], c, ratio[1], r[2]])
    if peer:
        for be in backends:
            i = 2 * backends.index(be)
            notes.append(f"{label[be]}: all outputs / get_all = {wall[i] / peer['all'][0]:.1f}x "
                         f"(CPU {cpu[i] / peer['all'][1]:.1f}x), no rates / forward_base = "
                         f"{wall[i + 1] / peer['lean'][0]:.1f}x (CPU "
                         f"{cpu[i + 1] / peer['lean'][1]:.1f}x)")
        notes = ["Like for like vs wmm-calculator (target 10x): " + "; ".join(notes) + "."]
    if "c" not in backends:
        notes.append("envcore._ckernels is not built here: numpy fallback only.")
    notes.append("Provisional: 2 shared cores, other sessions running. Wall: best of the runs; "
                 "CPU: best process time per run (less sensitive to the other sessions).")
    print_table(f"WMM2025 at {N:,} points, one epoch",
                ["implementation", "points/s", "x wmm-calc", "points/CPU-s", "x wmm-calc (CPU)",
                 "max |dB| nT vs envcore"], rows, "\n".join(notes))

    # --- the synthesis alone -----------------------------------------------------------------
    sphi, cphi = _sincos_deg(lat)
    slam, clam = _sincos_deg(lon)
    coefs = magnetic.coefficients("wmm2025")
    g, h = coefs.at(YEAR)
    timed = []                     # (name, points/s, kind)
    for be in backends:
        cls = synth.BACKENDS[be]
        for sets, what in (([(g, h)], "field"), ([(g, h), (coefs.gd, coefs.hd)],
                                                 "field + secular variation")):
            kern = cls(sets)
            rate = N / best_time(lambda: kern.evaluate(sphi, cphi, slam, clam, alt_m), repeat=5)
            timed.append((f"{label[be]}: {what}", rate, what, be))
            if be == "c" and len(sets) == 2:
                half = N // 2
                parts = [(sphi[i:i + half], cphi[i:i + half], slam[i:i + half],
                          clam[i:i + half], alt_m[i:i + half]) for i in (0, half)]
                with ThreadPoolExecutor(2) as pool:
                    def two_threads():
                        list(pool.map(lambda p: kern.evaluate(*p), parts))
                    two_threads()
                    rate2 = N / best_time(two_threads, repeat=5)
                timed.append((f"{label[be]}: {what}, 2 threads (GIL released)", rate2, what,
                              be))
    numpy_rate = {t[2]: t[1] for t in timed if t[3] == "numpy"}
    rows = [[t[0], t[1], t[1] / numpy_rate[t[2]] if numpy_rate else float("nan")]
            for t in timed]
    print_table(f"WMM2025 synthesis alone (NED field of degree 12) at {N:,} points",
                ["synthesis", "points/s", "x numpy (same sets, 1 thread)"], rows,
                "Provisional: 2 shared cores; the 2-thread row needs both cores free to "
                "show its ~2x.")


if __name__ == "__main__":
    main()
