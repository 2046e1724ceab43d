"""JPL development ephemerides (DE405, DE421) through ``jplephem``.

The kernels come from the PyPI packages ``de405`` (1600-2200, 54 MB; Standish 1998, JPL IOM
312.F-98-048) and ``de421`` (1900-2050, 27 MB; Folkner et al. 2008, JPL IOM 343R-08-003),
installed with the optional extras ``envcore[de405]`` / ``envcore[de421]``, and are read with
``jplephem.ephem.Ephemeris`` (Chebyshev segments, Rhodes). Nothing is downloaded at run time.

Axes: ICRF (the DE4xx frame), which is the GCRS orientation for geocentric vectors. Positions are
geometric (no light time, no aberration), geocentric:

    Moon = Moon - Earth                              (the kernel's geocentric 'moon' series)
    Sun  = Sun - EMB + Moon / (1 + EMRAT)            (Earth = EMB - Moon/(1 + EMRAT))

Time argument: TDB. From an Epoch it is TT + (TDB - TT) by the seven-term series of
USNO Circular 179 (Kaplan 2005, eq. 2.6), within 10 us of the full series over 1600-2200; the
resulting position error is below 1 cm for the Moon and 0.3 m for the Sun, far below the
ephemeris' own. When the Epoch already holds ERFA's TDB (``t.jd2("tdb")`` was called), that is used.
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


def tdb_minus_tt_s(tt1, tt2):
    """TDB - TT (s) at the geocentre, USNO Circular 179 eq. 2.6 (Kaplan 2005); <= 10 us error."""
    t = ((np.asarray(tt1) - 2451545.0) + tt2) / 36525.0
    return (0.001657 * np.sin(628.3076 * t + 6.2401)
            + 0.000022 * np.sin(575.3385 * t + 4.2970)
            + 0.000014 * np.sin(1256.6152 * t + 6.1969)
            + 0.000005 * np.sin(606.9777 * t + 4.0212)
            + 0.000005 * np.sin(52.9691 * t + 0.4444)
            + 0.000002 * np.sin(21.3299 * t + 5.5431)
            + 0.000010 * t * np.sin(628.3076 * t + 4.2490))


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


def geocentric(body: str, source: str, tdb1, tdb2, velocity: bool = False):
    """Geocentric position (n, 3) m (and velocity (n, 3) m/s) of ``body`` at TDB (two-part)."""
    eph = kernel(source)
    tdb1 = np.asarray(tdb1, float).ravel()
    tdb2 = np.asarray(tdb2, float).ravel()
    _check_span(eph, source, tdb1, tdb2)
    if not velocity:
        moon = eph.position("moon", tdb1, tdb2)
        if body == "moon":
            out = moon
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
