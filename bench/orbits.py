"""Orbits benchmark: SGP4 through envcore against sgp4's SatrecArray, and numerical propagation.

- SGP4: 100 satellites (ISS elements with the mean anomaly spread round the orbit) x 1 000
  epochs over a day = 100 000 states. Direct: ``SatrecArray.sgp4(jd, fr)`` with the Julian dates
  prepared beforehand (km, TEME). envcore: ``orbits.tle.propagate(TLESet, epochs,
  frame="teme")`` with the Epoch array made once (its UTC Julian dates are cached, as the
  direct call's are prepared), states in metres; also to ITRS and GCRS (the frame work added).
- Numerical: one ISS revolution (5 560 s) with zonal J2..J6, and with the full force model
  (zonal6 + Sun + Moon + drag (US76) + SRP): wall time and right-hand-side evaluations.

Target: SGP4 through envcore >= 0.8x direct. Figures taken while other work runs on the
2 shared cores are provisional.
"""
from __future__ import annotations

import time

import numpy as np

from bench._table import best_time, print_table

N_SAT = 100
N_T = 1_000


def _tles():
    """100 ISS-like TLEs (the ISS elements with the mean anomaly spread round the orbit)."""
    from envcore.orbits import tle
    l1 = "1 25544U 98067A   08264.51782528 -.00002182  00000-0 -11606-4 0  2927"
    l2 = "2 25544  51.6416 247.4627 0006703 130.5360 325.0288 15.72125391563537"
    out = []
    for i in range(N_SAT):
        m = f"{(325.0288 + 3.6 * i) % 360.0:8.4f}"
        line2 = l2[:43] + m + l2[51:68]
        out.append(tle.parse(l1, line2 + str(tle.checksum(line2))))
    return out


def main():
    from sgp4.api import SatrecArray

    from envcore.orbits import propagate as prop
    from envcore.orbits import tle
    sats = _tles()
    tset = tle.TLESet(sats)
    t = sats[0].epoch + np.linspace(0.0, 86400.0, N_T)
    jd1, jd2 = (np.asarray(x, float) for x in t.jd2("utc"))
    direct = SatrecArray([s.satrec for s in sats])
    n = N_SAT * N_T
    runs = [("sgp4 SatrecArray.sgp4 direct (km, TEME)", lambda: direct.sgp4(jd1, jd2)),
            ("envcore tle.propagate, frame=teme (m)",
             lambda: tle.propagate(tset, t, frame="teme")),
            ("envcore tle.propagate, frame=itrs", lambda: tle.propagate(tset, t, frame="itrs")),
            ("envcore tle.propagate, frame=gcrs", lambda: tle.propagate(tset, t, frame="gcrs"))]
    e, r, _ = direct.sgp4(jd1, jd2)
    ours = tle.propagate(tset, t, frame="teme")
    err = np.nanmax(np.abs(ours.r_m - r * 1000.0))
    rates = [n / best_time(f, repeat=5) for _, f in runs]
    rows = [[name, rate, rate / rates[0], err if i == 1 else ""]
            for i, ((name, _), rate) in enumerate(zip(runs, rates, strict=True))]
    print_table(f"SGP4, {N_SAT} satellites x {N_T} epochs over a day",
                ["implementation", "states/s", "ratio to direct", "max |dr| m (TEME)"], rows,
                f"envcore TEME / direct = {rates[1] / rates[0]:.2f} (target >= 0.8). "
                "Provisional: 2 shared cores, other sessions running.")

    iss = tle.parse("1 25544U 98067A   08264.51782528 -.00002182  00000-0 -11606-4 0  2927",
                    "2 25544  51.6416 247.4627 0006703 130.5360 325.0288 15.72125391563537")
    s0 = tle.propagate(iss, iss.epoch, frame="gcrs")
    r0, v0 = s0.r_m[0, 0], s0.v_m_s[0, 0]
    period = 86400.0 / iss.mean_motion_rev_day
    rows = []
    prop.propagate(r0, v0, iss.epoch, 600.0, gravity="zonal6", progress=False)   # warm-up
    for name, kw in (("zonal6", {}),
                     ("zonal6 + Sun + Moon + drag (us76) + SRP",
                      {"third_bodies": ("sun", "moon"),
                       "drag": {"cd": 2.2, "area_m2": 1000.0, "mass_kg": 4e5,
                                "atmosphere": "us76"},
                       "srp": {"area_m2": 1000.0, "cr": 1.3, "mass_kg": 4e5}})):
        t0 = time.perf_counter()
        tr = prop.propagate(r0, v0, iss.epoch, period, gravity="zonal6", progress=False, **kw)
        dt = time.perf_counter() - t0
        rows.append([name, dt, len(tr.t_s) - 1, tr.nfev, tr.nfev / dt])
    print_table("Numerical propagation, one ISS revolution (DOP853, rtol 1e-10)",
                ["force model", "wall s", "steps", "RHS evaluations", "RHS/s"], rows,
                "No peer run; for scale. Provisional.")


if __name__ == "__main__":
    main()
