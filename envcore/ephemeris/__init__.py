"""Sun and Moon ephemerides: geocentric positions and velocities in ECI or ECEF, metres.

    position(body, t, source="analytic", frame="eci") -> (..., 3) m
    state(body, t, source="analytic", frame="eci")    -> (r (..., 3) m, v (..., 3) m/s)

``body``: "sun" or "moon". ``t``: an Epoch or anything ``Epoch(...)`` accepts (scalar or array;
epochs before 1960 must be given as TT Julian dates, ``Epoch.from_jd(jd, scale="tt")``).
``source`` (``SOURCES``/``MODELS``):

- ``analytic``: van Flandern & Pulkkinen (1979) low-precision series (stated accuracy about
  1 arcmin; measured against DE405 over 1900-2100: Sun <= 0.25', Moon <= 0.47', distances
  <= 1.4e-4 relative); any epoch, accuracy degrading slowly outside 1900-2100. Module
  ``analytic``.
- ``de405`` / ``de421``: JPL DE405 (1600-2200) / DE421 (1900-2050) via jplephem, from the PyPI
  packages of the optional extras ``envcore[de405]`` / ``envcore[de421]``; DataUnavailableError
  naming the extra when missing or when an epoch is outside the kernel. TDB time argument.
  Module ``jpl``.

Frames: ``eci`` = GCRS axes (ICRF orientation; the analytic series are precessed to J2000, within
the 23 mas frame bias of GCRS), origin at the geocentre; ``ecef`` = ITRS through
``envcore.rotation.gcrs_to_itrs`` (``rotation`` = "iau2006" default, or "era"), where the
velocity is relative to the rotating Earth. Geometric positions (no light time or aberration).
"""
from __future__ import annotations

import numpy as np

from .. import rotation as rot
from ..constants import J2000_JD, SECONDS_PER_DAY
from ..errors import InputError
from ..registry import ModelInfo, Parameter, lookup
from ..timescales import Epoch, EpochLike
from . import analytic, jpl

BODIES = ("sun", "moon")
FRAMES = ("eci", "ecef")
_FD_STEP_S = 60.0          # central difference step for the analytic velocities


def _info(name, description, reference, validity):
    # the function is position() from this source (defined below; looked up when called)
    def function(body, t, frame="eci"):
        return position(body, t, source=name, frame=frame)
    return ModelInfo(name=name, function=function, description=description, reference=reference,
                     validity=validity,
                     parameters=(Parameter("body", "", "sun", "sun or moon"),
                                 Parameter("frame", "", "eci", "eci (GCRS) or ecef (ITRS)")),
                     outputs=("position_m", "velocity_m_s"))


SOURCES = {
    "analytic": _info("analytic", "low-precision Sun and Moon series (~1 arcmin)",
                      "van Flandern & Pulkkinen 1979, ApJS 41, 391",
                      {"epoch": (1900.0, 2100.0, "year (tested)")}),
    "de405": _info("de405", "JPL DE405 via jplephem (optional extra envcore[de405])",
                   "Standish 1998, JPL IOM 312.F-98-048", {"epoch": (1600.0, 2200.0, "year")}),
    "de421": _info("de421", "JPL DE421 via jplephem (optional extra envcore[de421])",
                   "Folkner, Williams & Boggs 2008, JPL IOM 343R-08-003",
                   {"epoch": (1900.0, 2050.0, "year")}),
}
MODELS = SOURCES


def _check(body, source, frame):
    if body not in BODIES:
        raise InputError(f"body must be one of {', '.join(BODIES)}; got {body!r}", field="body",
                         valid_range=list(BODIES))
    lookup(SOURCES, source, "ephemeris")
    if frame not in FRAMES:
        raise InputError(f"frame must be 'eci' or 'ecef'; got {frame!r}", field="frame",
                         valid_range=list(FRAMES))


def _eci(body, t: Epoch, source, velocity):
    tt1, tt2 = t.jd2("tt")
    shape = np.shape(tt1)
    if source == "analytic":
        days = ((np.asarray(tt1) - J2000_JD) + tt2).ravel()
        r = analytic.position_days(body, days)
        if not velocity:
            return r.reshape(shape + (3,)), None
        h = _FD_STEP_S / SECONDS_PER_DAY
        v = (analytic.position_days(body, days + h) - analytic.position_days(body, days - h)) \
            / (2.0 * _FD_STEP_S)
        return r.reshape(shape + (3,)), v.reshape(shape + (3,))
    memo = getattr(t, "_cache", None)
    memo = memo if isinstance(memo, dict) else None
    cached = memo.get("tdb") if memo is not None else None
    if cached is None and memo is not None:
        cached = memo.get(("ephemeris", "tdb_fast"))
    if cached is not None:
        b1, b2 = cached
    else:
        b1, b2 = np.asarray(tt1), np.asarray(tt2) + jpl.tdb_minus_tt_s(tt1, tt2) / SECONDS_PER_DAY
        if memo is not None:
            memo[("ephemeris", "tdb_fast")] = (b1, b2)
    out = jpl.geocentric(body, source, b1, b2, velocity, memo)
    if not velocity:
        return out.reshape(shape + (3,)), None
    return out[0].reshape(shape + (3,)), out[1].reshape(shape + (3,))


def _result(r, v, t, frame, rotation):
    if frame == "ecef":
        if v is None:
            r = rot.gcrs_to_itrs(r, t, rotation)
        else:
            r, v = rot.gcrs_to_itrs(r, t, rotation, v_eci_m_s=v)
    if r.ndim == 1:
        r = r.copy()
    return r, v


def position(body: str, t: EpochLike, source: str = "analytic", frame: str = "eci",
             rotation: str = "iau2006") -> np.ndarray:
    """Geocentric position (..., 3) in metres of the Sun or the Moon at the epochs ``t``.

    ``frame="eci"``: GCRS axes; ``"ecef"``: ITRS via ``envcore.rotation`` (``rotation`` model).
    ``source``: "analytic" (van Flandern & Pulkkinen 1979, ~1'), "de405", "de421" (TDB)."""
    _check(body, source, frame)
    t = t if isinstance(t, Epoch) else Epoch(t)
    r, _ = _eci(body, t, source, False)
    return _result(r, None, t, frame, rotation)[0]


def state(body: str, t: EpochLike, source: str = "analytic", frame: str = "eci",
          rotation: str = "iau2006") -> tuple[np.ndarray, np.ndarray]:
    """Geocentric position (..., 3) m and velocity (..., 3) m/s of the Sun or the Moon.

    DE405/DE421 velocities come from the Chebyshev derivatives; analytic ones from a central
    difference of the series (+-60 s; error < 1 mm/s). In ``ecef`` the velocity is relative to
    the rotating Earth (v_ecef = R v_eci - omega x r_ecef)."""
    _check(body, source, frame)
    t = t if isinstance(t, Epoch) else Epoch(t)
    r, v = _eci(body, t, source, True)
    return _result(r, v, t, frame, rotation)


__all__ = ["position", "state", "SOURCES", "MODELS", "BODIES", "FRAMES", "analytic", "jpl"]
