"""JPL development ephemerides (DE405, DE421) through ``jplephem``.

The kernels come from the PyPI packages ``de405`` (1600-2200, 54 MB; Standish 1998, JPL IOM
312.F-98-048) and ``de421`` (1900-2050, 27 MB; Folkner et al. 2008, JPL IOM 343R-08-003),
installed with the optional extras ``envcore[de405]`` / ``envcore[de421]``, and are read with
``jplephem.ephem.Ephemeris`` (Chebyshev segments, Rhodes). Nothing is downloaded at run time.

Axes: ICRF (the DE4xx frame), which is the GCRS orientation for geocentric vectors. Positions are
geometric (no light time, no aberration), geocentric:

    Moon = Moon - Earth                              (the kernel's geocentric 'moon' series)
    Sun  = Sun - EMB + Moon / (1 + EMRAT)            (Earth = EMB - Moon/(1 + EMRAT))

Time argument: TDB. From an Epoch it is TT + (TDB - TT) by the two-term series of the
Explanatory Supplement (1992), within 50 us of the full series over 1600-2200; the resulting
position error is below 5 cm for the Moon and 1.5 m for the Sun, far below the ephemeris' own. When the Epoch
already holds ERFA's TDB (``t.jd2("tdb")`` was called), that is used instead.
"""
from __future__ import annotations

import importlib
import threading

import numpy as np

from ..errors import DataUnavailableError
from .._validate import first_index

_KM = 1000.0
_DAY_S = 86400.0
_SOURCES = {"de405": "de405", "de421": "de421"}
_CACHE: dict = {}
_LOCK = threading.Lock()


def kernel(source: str):
    """The jplephem Ephemeris of ``source`` ("de405" or "de421"), loaded once."""
    with _LOCK:
        if source in _CACHE:
            return _CACHE[source]
        try:
            from jplephem.ephem import Ephemeris
            module = importlib.import_module(_SOURCES[source])
        except ImportError as exc:
            raise DataUnavailableError(
                f"ephemeris source {source!r} needs the optional packages jplephem and "
                f"{_SOURCES[source]}: pip install \"envcore[{source}]\" ({exc.name} is missing)",
                field="source") from None
        import warnings
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", DeprecationWarning)
            eph = Ephemeris(module)
        _CACHE[source] = eph
        return eph


_G0_RAD = np.radians(357.53)
_DEG_PER_DAY_RAD = np.radians(0.98560028)


def tdb_minus_tt_s(tt1, tt2):
    """TDB - TT (s) at the geocentre: 0.001657 sin g + 0.000014 sin 2g, g = 357.53 deg
    + 0.98560028 deg/day (JD - 2451545) (Explanatory Supplement to the Astronomical Almanac,
    1992, eq. 2.222-1; Moyer 1981). Error <= 50 us against ERFA dtdb (Fairhead & Bretagnon
    1990) over 1600-2200 (measured): below 1.5 m in the Sun's and 5 cm in the Moon's position."""
    g = (np.asarray(tt1) - 2451545.0) + tt2
    g *= _DEG_PER_DAY_RAD
    g += _G0_RAD
    sg = np.sin(g)
    return sg * (0.001657 + 0.000028 * np.cos(g))         # sin 2g = 2 sin g cos g


def _check_span(eph, source, tdb1, tdb2):
    jd = tdb1 + tdb2
    lo, hi = float(eph.jalpha), float(eph.jomega)
    if jd.size and (jd.min() < lo or jd.max() > hi):
        bad = (jd < lo) | (jd > hi)
        idx = first_index(bad)
        got = float(jd[idx] if idx is not None else jd)
        raise DataUnavailableError(
            f"epoch must be within the {source} kernel span, TDB JD [{lo}, {hi}] "
            f"(about {_year(lo)}-{_year(hi)}); got JD {got:.6f}"
            f"{'' if idx is None else f' at index {idx}'}. Use source='analytic' outside it.",
            field="epoch", index=idx, valid_range=(lo, hi))


def _year(jd: float) -> int:
    return int(round(2000.0 + (jd - 2451545.0) / 365.25))


def geocentric(body: str, source: str, tdb1, tdb2, velocity: bool = False, memo=None):
    """Geocentric position (n, 3) m (and velocity (n, 3) m/s) of ``body`` at TDB (two-part).

    ``memo``: an optional dict (the Epoch's private cache) that keeps the geocentric Moon
    series of these epochs, which the Sun needs too (Earth = EMB - Moon/(1 + EMRAT)), so
    that asking for the Sun and the Moon at the same Epoch evaluates it once."""
    eph = kernel(source)
    tdb1 = np.asarray(tdb1, float).ravel()
    tdb2 = np.asarray(tdb2, float).ravel()
    if memo is None or not memo.get(("ephemeris", source, "span_ok")):
        _check_span(eph, source, tdb1, tdb2)
        if memo is not None:
            memo[("ephemeris", source, "span_ok")] = True
    if not velocity:
        key = ("ephemeris", source, "moon_km")
        moon = memo.get(key) if memo is not None else None
        if moon is None:
            moon = eph.position("moon", tdb1, tdb2)
            if memo is not None:
                memo[key] = moon
        if body == "moon":
            out = moon                  # not modified: the conversion below makes a new array
        else:
            out = eph.position("sun", tdb1, tdb2)
            out -= eph.position("earthmoon", tdb1, tdb2)
            out += moon * eph.earth_share
        return out.T * _KM
    pm, vm = eph.position_and_velocity("moon", tdb1, tdb2)
    if body == "moon":
        p, v = pm, vm
    else:
        ps, vs = eph.position_and_velocity("sun", tdb1, tdb2)
        pb, vb = eph.position_and_velocity("earthmoon", tdb1, tdb2)
        p = ps - pb + pm * eph.earth_share
        v = vs - vb + vm * eph.earth_share
    return p.T * _KM, v.T * (_KM / _DAY_S)
