"""Frames benchmark: geodetic <-> ECEF and ECI <-> ECEF (full IAU 2006 model) against peers.

- Geodesy, 200 000 random points from -10 km to 1000 km altitude: envcore vs pymap3d
  (vectorised numpy) and ERFA gd2gc / gc2gd (C loop). Max error against ERFA (round-trip
  residual for envcore's own direction is in tests/test_geodesy.py).
- GCRS -> ITRS, 100 000 epochs (one position each) spread over a day and over a year:
  envcore (a fresh Epoch from UTC Julian dates each run, so leap seconds, EOP look-up,
  interpolated precession-nutation, ERA and polar motion are all timed) vs ERFA c2t06a called
  directly with TT, UT1 and the pole already computed (timed on a subset and scaled) and vs
  astropy's GCRS -> ITRS (same IERS file, subset, scaled). Max error: angle of M D^T against
  direct c2t06a (from its antisymmetric part) in mas, and at the Earth's surface in mm.

Targets: geodesy >= 3x pymap3d; full-model rotation >= 50x c2t06a with < 0.1 mas.
Figures taken while other work runs on the 2 cores are provisional.
"""
from __future__ import annotations

import numpy as np

from bench._table import best_time, print_table

N_POINTS = 200_000
N_EPOCHS = 100_000
N_ERFA = 5_000        # c2t06a subset (about 0.3 s), scaled to N_EPOCHS
N_ASTROPY = 5_000     # astropy subset, scaled
MAS = np.pi / 180 / 3600e3
R_EARTH_M = 6378137.0


def _geodesy_tables():
    import erfa
    import pymap3d

    from envcore import geodesy

    rng = np.random.default_rng(1)
    lat = rng.uniform(-90, 90, N_POINTS)
    lon = rng.uniform(-180, 180, N_POINTS)
    h = rng.uniform(-10e3, 1e6, N_POINTS)
    lat_r, lon_r = np.radians(lat), np.radians(lon)
    ref_xyz = erfa.gd2gc(1, lon_r, lat_r, h)
    x, y, z = (ref_xyz[:, i].copy() for i in range(3))

    ours = geodesy.geodetic_to_ecef(lat, lon, h)
    pm = np.stack(pymap3d.geodetic2ecef(lat, lon, h), axis=-1)
    runs = [("envcore geodetic_to_ecef", lambda: geodesy.geodetic_to_ecef(lat, lon, h),
             np.abs(ours - ref_xyz).max()),
            ("pymap3d geodetic2ecef (numpy)", lambda: pymap3d.geodetic2ecef(lat, lon, h),
             np.abs(pm - ref_xyz).max()),
            ("erfa gd2gc", lambda: erfa.gd2gc(1, lon_r, lat_r, h), 0.0)]
    _print_runs("geodetic -> ECEF (WGS84), 200 000 points", runs, N_POINTS,
                "max error vs ERFA (m)")

    ref_lon, ref_lat, ref_h = erfa.gc2gd(1, ref_xyz)
    glat, glon, gh = geodesy.ecef_to_geodetic(ref_xyz)
    plat, plon, ph = pymap3d.ecef2geodetic(x, y, z)

    def err_m(la, hh):  # height error and latitude error as metres on the surface
        return max(np.abs(hh - ref_h).max(), (np.abs(np.radians(la) - ref_lat) * R_EARTH_M).max())
    runs = [("envcore ecef_to_geodetic", lambda: geodesy.ecef_to_geodetic(ref_xyz),
             err_m(glat, gh)),
            ("pymap3d ecef2geodetic (numpy)", lambda: pymap3d.ecef2geodetic(x, y, z),
             err_m(plat, ph)),
            ("erfa gc2gd", lambda: erfa.gc2gd(1, ref_xyz), 0.0)]
    _print_runs("ECEF -> geodetic (WGS84), 200 000 points", runs, N_POINTS,
                "max error vs ERFA (m)")


def _print_runs(title, runs, n, err_header, note=""):
    rates = [n / best_time(f, repeat=5) for _, f, _ in runs]
    rows = [[name, rate, rates[0] / rate, err]
            for (name, _, err), rate in zip(runs, rates, strict=True)]
    print_table(title, ["implementation", "points/s", "envcore speed-up", err_header], rows,
                note)


def _angle_rad(m, d):
    e = m @ np.swapaxes(d, -1, -2)
    a = 0.5 * (e - np.swapaxes(e, -1, -2))
    return np.sqrt(a[..., 0, 1] ** 2 + a[..., 0, 2] ** 2 + a[..., 1, 2] ** 2)


def _astropy_setup():
    """astropy with the same finals2000A.all, never downloading."""
    from astropy.utils import iers

    from envcore import eop
    iers.conf.auto_download = False
    iers.earth_orientation_table.set(iers.IERS_A.open(eop._iers_data_path("finals2000A.all")))


def _astropy_gcrs_to_itrs(jd_utc, r):
    import astropy.units as u
    from astropy.coordinates import GCRS, ITRS, CartesianRepresentation
    from astropy.time import Time
    t = Time(jd_utc, format="jd", scale="utc")
    g = GCRS(CartesianRepresentation(r.T * u.m), obstime=t)
    return g.transform_to(ITRS(obstime=t)).cartesian.xyz.to_value(u.m).T


def _rotation_table(span_days, label):
    import erfa

    from envcore import Epoch, rotation

    rng = np.random.default_rng(2)
    jd = 2461041.5 + np.sort(rng.uniform(0.0, span_days, N_EPOCHS))   # from 2026-01-01 UTC
    u = rng.normal(size=(N_EPOCHS, 3))
    r = 7.0e6 * u / np.linalg.norm(u, axis=1)[:, None]

    def ours():
        return rotation.gcrs_to_itrs(r, Epoch.from_jd(jd, scale="utc"))
    t = Epoch.from_jd(jd, scale="utc")
    tt1, tt2 = t.jd2("tt")
    u1, u2 = t.jd2("ut1")
    xp, yp = t.polar_motion_rad()
    sub = np.linspace(0, N_EPOCHS - 1, N_ERFA).astype(int)

    def direct():
        d = erfa.c2t06a(tt1[sub], tt2[sub], u1[sub], u2[sub], xp[sub], yp[sub])
        return np.einsum("nij,nj->ni", d, r[sub])
    d_sub = erfa.c2t06a(tt1[sub], tt2[sub], u1[sub], u2[sub], xp[sub], yp[sub])
    m = rotation.gcrs_to_itrs_matrix(t)
    err_ours = _angle_rad(m[sub], d_sub).max()

    t_ours = best_time(ours, repeat=5)
    t_erfa = best_time(direct, repeat=3) * N_EPOCHS / N_ERFA
    rows = [["envcore gcrs_to_itrs iau2006", N_EPOCHS / t_ours, 1.0, err_ours / MAS,
             err_ours * R_EARTH_M * 1e3],
            ["erfa c2t06a direct (scaled)", N_EPOCHS / t_erfa, t_erfa / t_ours, 0.0, 0.0]]
    try:
        _astropy_setup()
        asub = sub[:N_ASTROPY]
        ref = np.einsum("nij,nj->ni", d_sub[:N_ASTROPY], r[asub])
        got = _astropy_gcrs_to_itrs(jd[asub], r[asub])
        err_a = (np.linalg.norm(got - ref, axis=1) / 7.0e6).max()
        t_astropy = best_time(lambda: _astropy_gcrs_to_itrs(jd[asub], r[asub]), repeat=2) \
            * N_EPOCHS / asub.size
        rows.append(["astropy GCRS->ITRS (scaled)", N_EPOCHS / t_astropy, t_astropy / t_ours,
                     err_a / MAS, err_a * R_EARTH_M * 1e3])
    except ImportError as exc:
        rows.append([f"astropy: not installed ({exc.name})", "-", "-", "-", "-"])
    print_table(f"GCRS -> ITRS, full model, 100 000 epochs over {label}", [
        "implementation", "epochs/s", "envcore speed-up", "max error vs c2t06a (mas)",
        "at 6378 km (mm)"], rows,
        "envcore: UTC JD -> Epoch -> rotated vectors, all timed. c2t06a: TT, UT1 and the pole "
        "given, not timed. astropy: same IERS file (Bulletin B values, as envcore), same chain.")


def main():
    _geodesy_tables()
    _rotation_table(1.0, "a day")
    _rotation_table(365.25, "a year")


if __name__ == "__main__":
    main()
