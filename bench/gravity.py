"""Gravity and Sun/Moon ephemeris throughput against peer libraries, measured in the same run.

    python -m bench gravity

Peers (the ``bench`` extra): gravitas (EGM96 ``earth_acceleration``, C++), brahe 1.8
(``GravityModel.compute_spherical_harmonics``: one point per call, so it is timed on fewer
points), jplephem called directly on the DE405 kernel (the ``de405`` extra). A missing peer is
reported and skipped. Figures from a shared 2-core machine are provisional.

Spherical harmonics run on both kernels of ``envcore.gravity._harmonics``: the compiled one
(``envcore._ckernels``, the default when built) and the numpy fallback (what
``ENVCORE_NO_CKERNELS=1`` runs), each through the public ``gravity.acceleration``.
"""
from __future__ import annotations

import time

import numpy as np

from bench._table import best_time, print_table

N_POINTS = 100_000
N_EPOCHS = 100_000


def _points(n, seed=3):
    rng = np.random.default_rng(seed)
    v = rng.normal(size=(n, 3))
    v /= np.linalg.norm(v, axis=1)[:, None]
    return v * rng.uniform(6.6e6, 4.3e7, n)[:, None]


def _rate(func, n, repeat=3, min_time=0.5):
    """n / best wall time: at least ``repeat`` rounds and 0.5 s of rounds (best-of filters
    out the other users of the shared machine)."""
    return n / best_time(func, repeat=repeat, min_time=min_time)


def _paired_rates(funcs, n, rounds=15):
    """n / best time of each function, timed in alternation (round robin), so that a burst of
    load from the machine's other users hits them alike."""
    best = [float("inf")] * len(funcs)
    for _ in range(rounds):
        for i, f in enumerate(funcs):
            t0 = time.perf_counter()
            f()
            best[i] = min(best[i], time.perf_counter() - t0)
    return [n / b for b in best]


def _gravity_rows():
    from envcore import gravity
    pts = _points(N_POINTS)
    rows = []
    gravity.acceleration("spherical_harmonics", pts[:10], degree=120)   # load data, tables
    gravity.acceleration("egm96", pts[:10], degree=120)
    for name, opts in (("none", {}), ("uniform", {}), ("point", {}), ("j2", {}),
                       ("zonal6", {})):
        rows.append([name, _rate(lambda: gravity.acceleration(name, pts, **opts), N_POINTS),
                     "", "", "", ""])
    try:
        import gravitas
    except ImportError:
        gravitas = None
    try:
        import brahe
        bmodel = brahe.GravityModel.from_model_type(brahe.GravityModelType.EGM2008_120)
    except ImportError:
        brahe = None
    pts_km = pts / 1e3
    notes = []
    from envcore.gravity import _harmonics
    label = {"c": "C kernel", "numpy": "numpy kernel"}
    for deg in (8, 70, 120):
        peer = None
        if gravitas is not None:
            n_peer = N_POINTS if deg == 8 else 20_000
            sub = np.ascontiguousarray(pts_km[:n_peer])
            peer = _rate(lambda: gravitas.earth_acceleration(sub, deg), n_peer, repeat=2)
            a_peer = gravitas.earth_acceleration(sub[:2000], deg) * 1e3
            a_ours = gravity.acceleration("egm96", pts[:2000], degree=deg)
            diff = np.max(np.linalg.norm(a_ours - a_peer, axis=1)
                          / np.linalg.norm(a_peer, axis=1))
            notes.append(f"egm96 n={deg}: max |envcore - gravitas|/|a| = {diff:.1e}")
        for backend in _harmonics.BACKENDS:
            # the public call (validation, domain check) on the chosen kernel
            def run(backend=backend):
                _harmonics.BACKEND = backend
                try:
                    gravity.acceleration("egm96", pts, degree=deg)
                finally:
                    _harmonics.BACKEND = _harmonics.BACKENDS[0]
            ours = _rate(run, N_POINTS, repeat=2 if deg > 8 else 3)
            target = ">= 10x" if deg == 70 and backend == _harmonics.BACKENDS[0] else ""
            rows.append([f"spherical_harmonics egm96 n=m={deg}, {label[backend]}", ours,
                         "gravitas" if peer else "gravitas missing", peer or "",
                         ours / peer if peer else "", target])
        if brahe is not None:
            n_b = 2000
            sub = pts[:n_b]

            def run_brahe():
                for p in sub:
                    bmodel.compute_spherical_harmonics(p, deg, deg)
            ours = _rate(lambda: gravity.acceleration("spherical_harmonics", pts, degree=deg),
                         N_POINTS, repeat=2 if deg > 8 else 3)
            peer_b = _rate(run_brahe, n_b, repeat=2)
            rows.append([f"spherical_harmonics egm2008 n=m={deg}, "
                         f"{label[_harmonics.BACKENDS[0]]}", ours, "brahe (per point)", peer_b,
                         ours / peer_b, ""])
            a_b = np.array([bmodel.compute_spherical_harmonics(p, deg, deg) for p in sub[:200]])
            a_o = gravity.acceleration("spherical_harmonics", sub[:200], degree=deg)
            diff = np.max(np.linalg.norm(a_o - a_b, axis=1) / np.linalg.norm(a_b, axis=1))
            notes.append(f"egm2008 n={deg}: max |envcore - brahe|/|a| = {diff:.1e}")
        else:
            rows.append([f"spherical_harmonics egm2008 n=m={deg}", "", "brahe missing", "",
                         "", ""])
    return rows, notes


def _ephemeris_rows():
    """Sun + Moon geocentric GCRS positions in metres, (n, 3), at 1e5 epochs: envcore (public
    ``ephemeris.position``, from an Epoch) on each kernel against jplephem's own evaluation of
    the same DE405 kernel, timed in alternation."""
    from envcore import Epoch, ephemeris
    from envcore.ephemeris import analytic as an_mod
    from envcore.ephemeris import jpl
    rng = np.random.default_rng(5)
    dense = Epoch.from_jd(2461000.5 + np.arange(N_EPOCHS) / 86400.0, scale="tt")
    sparse = Epoch.from_jd(rng.uniform(2415020.5, 2488069.5, N_EPOCHS), scale="tt")
    rows = []
    try:
        eph = jpl.kernel("de405")
    except Exception as exc:  # noqa: BLE001
        eph = None
        rows.append(["DE405", "", f"unavailable: {exc}", "", "", ""])
    label = {"c": "C kernel", "numpy": "numpy kernel"}
    default = an_mod.BACKENDS[0]
    for case, t in (("1e5 epochs at 1 s steps", dense), ("1e5 random epochs 1900-2100", sparse)):
        def analytic(backend):
            def run():
                an_mod.BACKEND = backend
                try:
                    t._cache.clear()
                    return ephemeris.position("sun", t), ephemeris.position("moon", t)
                finally:
                    an_mod.BACKEND = default
            return run

        funcs = {f"analytic {b}": analytic(b) for b in an_mod.BACKENDS}
        if eph is not None:
            tt1, tt2 = t.jd2("tt")
            b1 = np.asarray(tt1)                # TDB prepared outside the timing
            b2 = np.asarray(tt2) + jpl.tdb_minus_tt_s(tt1, tt2) / 86400.0

            def direct():
                # what envcore returns: geocentric Sun and Moon, GCRS, metres, (n, 3)
                moon = eph.position("moon", b1, b2)
                sun = eph.position("sun", b1, b2) - eph.position("earthmoon", b1, b2) \
                    + moon * eph.earth_share
                return sun.T * 1e3, moon.T * 1e3

            def de405(backend):
                def run():
                    jpl.BACKEND = backend
                    try:
                        t._cache.clear()  # nothing kept from an earlier round: TDB, series
                        return (ephemeris.position("sun", t, source="de405"),
                                ephemeris.position("moon", t, source="de405"))
                    finally:
                        jpl.BACKEND = default
                return run

            funcs["direct"] = direct
            funcs.update({f"de405 {b}": de405(b) for b in jpl.BACKENDS})
            ref = direct()
            for b in jpl.BACKENDS:        # the same vectors (to the kernel's rounding)
                got = funcs[f"de405 {b}"]()
                assert max(np.abs(g - r).max() for g, r in zip(got, ref, strict=True)) < 1.0
        for f in funcs.values():
            f()
        rates = dict(zip(funcs, _paired_rates(list(funcs.values()), N_EPOCHS), strict=True))
        peer = rates.get("direct")
        for b in an_mod.BACKENDS:
            r = rates[f"analytic {b}"]
            rows.append([f"analytic Sun+Moon, {case}, {label[b]}", r,
                         "jplephem DE405 direct" if peer else "", peer or "",
                         r / peer if peer else "", ">= 10x" if b == default else ""])
        if peer:
            for b in jpl.BACKENDS:
                r = rates[f"de405 {b}"]
                rows.append([f"envcore de405 Sun+Moon, {case}, {label[b]}", r,
                             "jplephem DE405 direct", peer, r / peer,
                             ">= 0.8x" if b == default else ""])
    return rows


_EPHEMERIS_NOTE = """\
Every row computes the same thing: the geocentric Sun and Moon, GCRS axes, metres, as (n, 3)
arrays, at the same 1e5 TT epochs. jplephem direct: jplephem's Ephemeris.position on the DE405
kernel for its three series (moon, sun, earthmoon; the Moon computed once and reused for the
Sun, Sun - Earth = Sun - EMB + Moon/(1 + EMRAT)), km -> m, from TDB arrays prepared outside
the timing. envcore: the public ephemeris.position("sun"/"moon", epoch) from an Epoch, with
TT -> TDB, checks and the span test inside the timing and nothing cached between rounds
(the Moon's series is shared by the Sun and Moon calls on one Epoch, as jplephem direct
shares it). envcore's DE405 evaluates two series per epoch (Sun - EMB formed once per kernel,
and the Moon) with its own Chebyshev kernel; its results equal jplephem's within 4 cm (Sun)
and 1.5 mm (Moon), the rounding of the one-part date inside jplephem (checked in this run to
< 1 m; tests/ephemeris/test_ephemeris.py). Rows time in alternation, best of 15 rounds.
Analytic (van Flandern & Pulkkinen, ~1'): dense epochs are interpolated between series nodes
every 1/16 day (error < 2 m; the kernel only evaluates the nodes, so both kernels run alike);
random epochs evaluate the series at every epoch by angle addition (sin/cos of the fundamental
arguments once, each term's angle by complex products).
The 10x target is out of reach on random epochs: per epoch the Sun and Moon cost ~2200
floating-point operations (110 complex products, 137 accumulations, 27 sine/cosine pairs for
the arguments, longitude, latitude, obliquity and precession) against ~200 for a Chebyshev
lookup of both bodies. jplephem's ~0.5-0.7 us per epoch is numpy overhead on those ~200
(gathered coefficient copies, temporaries); 10x would need ~50-70 ns per epoch, 12-17 flops
per cycle at 2.6 GHz, at the peak of this core's vector units (two 4-wide multiply and two
4-wide add pipes: 16 per cycle, no FMA contraction in envcore's build) with no time left for
loads and stores. The compiled series sustain about a third of that peak; the same machine's
Chebyshev lookup (envcore de405, C) is as fast or faster, so for random epochs the JPL kernel
is the faster and more accurate source, and the analytic series earns its place on dense
epochs and where no kernel is installed."""


def main():
    t0 = time.perf_counter()
    rows, notes = _gravity_rows()
    from envcore.gravity import _harmonics
    kernel = ("C, envcore._ckernels" if _harmonics.BACKEND == "c"
              else "numpy (envcore._ckernels not built or disabled)")
    print_table(f"Gravity acceleration, 1e5 ECEF points (LEO to GEO), points/s "
                f"(default spherical-harmonic kernel: {kernel})",
                ["case", "envcore /s", "peer", "peer /s", "ratio", "target"], rows,
                "Peers: gravitas on 2e4 points (1e5 at n=8), brahe on 2000 points (one point "
                "per call). " + "; ".join(notes) + ".\nProvisional: shared 2-core machine.")
    erows = _ephemeris_rows()
    print_table("Sun + Moon geocentric positions (GCRS, m), epochs/s", ["case", "envcore /s",
                "peer", "peer /s", "ratio", "target"], erows,
                _EPHEMERIS_NOTE + f"\nProvisional: shared 2-core machine. "
                f"({time.perf_counter() - t0:.0f} s)")


if __name__ == "__main__":
    main()
