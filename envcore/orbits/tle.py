"""Two-line elements and SGP4 (the ``sgp4`` package, Vallado's C++ code), to GCRS and ITRS.

    tles = tle.parse_many(text)                       # or tle.parse(line1, line2, name)
    s = tle.propagate(tles, epochs, frame="gcrs")     # -> TLEState, arrays (nsat, ntime, 3)

SGP4 gives positions and velocities in TEME (the True Equator, Mean Equinox frame of the
elements' epoch of date). Conversion, as Vallado et al. 2006 ("Revisiting Spacetrack Report #3",
AIAA 2006-6753, sec. "Coordinate frames" and appendix C):

    r_PEF = R3(GMST82(UT1)) r_TEME,        v_PEF = R3(GMST82) v_TEME - omega x r_PEF
    r_ITRS = W r_PEF,                      v_ITRS = W v_PEF

with GMST82 the IAU 1982 mean sidereal time (ERFA gmst82), omega = 7.292115146706979e-5 rad/s
and W = Rx(-yp) Ry(-xp) the polar-motion matrix (ERFA pom00 with s' = 0) from the IERS pole
coordinates of the epoch (envcore.eop, or the Epoch's overrides); then ITRS -> GCRS with
``envcore.rotation.itrs_to_gcrs`` (IAU 2006/2000A by default). UT1 and the pole come from the
Epoch as everywhere in envcore.

Elements are parsed with the WGS72 constants and the "improved" operation mode (opsmode 'i'),
the settings of the published verification output (SGP4-VER.TLE / tcppver.out).
"""
from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass
from typing import TYPE_CHECKING, TypeAlias

import numpy as np
from numpy.typing import ArrayLike

from .._validate import as_float_array
from ..constants import EARTH_ROTATION_RATE_RAD_S
from ..errors import InputError
from ..results import ResultMixin
from ..rotation import itrs_to_gcrs
from ..timescales import Epoch, EpochLike

if TYPE_CHECKING:
    from sgp4.api import Satrec

FRAMES = ("teme", "itrs", "gcrs")
_KM = 1000.0


@dataclass(frozen=True)
class TLE:
    """One parsed two-line element set."""
    name: str
    line1: str
    line2: str
    satnum: int
    epoch: Epoch                 # UTC epoch of the elements
    satrec: Satrec

    @property
    def inclination_deg(self) -> float:
        return float(np.degrees(self.satrec.inclo))

    @property
    def mean_motion_rev_day(self) -> float:
        return float(self.satrec.no_kozai * 1440.0 / (2.0 * np.pi))

    @property
    def eccentricity(self) -> float:
        return float(self.satrec.ecco)


def checksum(line: str) -> int:
    """TLE checksum: sum of the digits, with '-' counting 1, modulo 10 (Spacetrack Report #3)."""
    return sum(int(c) if c.isdigit() else (1 if c == "-" else 0) for c in line[:68]) % 10


def _check_line(line: str, number: int, verify_checksum: bool, where: str) -> str:
    if not isinstance(line, str):
        raise InputError(f"TLE line {number} must be a string; got {type(line).__name__}",
                         field=f"line{number}")
    line = line.rstrip("\r\n")
    if len(line) < 68:
        raise InputError(f"TLE line {number}{where} must have 69 columns; got {len(line)}: "
                         f"{line!r}", field=f"line{number}")
    if line[0] != str(number) or line[1] != " ":
        raise InputError(f"TLE line {number}{where} must start with '{number} '; got "
                         f"{line[:2]!r}", field=f"line{number}")
    if verify_checksum and len(line) >= 69 and line[68].isdigit():
        want = checksum(line)
        if int(line[68]) != want:
            raise InputError(f"TLE line {number}{where} fails its checksum: column 69 is "
                             f"{line[68]}, the digits sum to {want} (mod 10)",
                             field=f"line{number}")
    return line[:69]


def parse(line1: str, line2: str, name: str | None = None, *,
          verify_checksum: bool = True) -> TLE:
    """Parse and check one TLE; InputError naming the line and the problem if malformed."""
    from sgp4.api import WGS72, Satrec
    where = f" of {name!r}" if name else ""
    l1 = _check_line(line1, 1, verify_checksum, where)
    l2 = _check_line(line2, 2, verify_checksum, where)
    if l1[2:7] != l2[2:7]:
        raise InputError(f"TLE lines{where} are for different satellites: {l1[2:7]!r} in "
                         f"line 1, {l2[2:7]!r} in line 2", field="line2")
    try:
        for field_, cols in (("epoch", (18, 32)), ("inclination", (8, 16)),
                             ("mean motion", (52, 63))):
            float(l1[cols[0]:cols[1]] if field_ == "epoch" else l2[cols[0]:cols[1]])
        sat = Satrec.twoline2rv(l1, l2, WGS72)
    except (ValueError, RuntimeError) as exc:
        raise InputError(f"TLE{where} could not be read ({exc}): {l1!r} / {l2!r}",
                         field="line1") from None
    # Elements that SGP4 cannot initialise (sat.error != 0) still parse: propagation then
    # returns NaN states with the error code (sgp4.api.SGP4_ERRORS), as the reference code.
    epoch = Epoch.from_jd(sat.jdsatepoch, sat.jdsatepochF, scale="utc")
    return TLE(name or "", l1, l2, int(sat.satnum), epoch, sat)


def parse_many(text: str, *, verify_checksum: bool = True) -> list[TLE]:
    """Every TLE in a text in the 2-line or 3-line (name line first) format."""
    lines = [ln.rstrip() for ln in str(text).splitlines() if ln.strip()]
    out, name, i = [], None, 0
    while i < len(lines):
        ln = lines[i]
        if ln.startswith("1 ") and i + 1 < len(lines) and lines[i + 1].startswith("2 "):
            out.append(parse(ln, lines[i + 1], name, verify_checksum=verify_checksum))
            name, i = None, i + 2
        elif ln.startswith(("1 ", "2 ")):
            raise InputError(f"TLE text line {i + 1} is not part of a line-1/line-2 pair: "
                             f"{ln!r}", field="text", index=i)
        else:
            name = ln[2:].strip() if ln.startswith("0 ") else ln.strip()
            i += 1
    if not out:
        raise InputError("no TLE found in the text", field="text")
    return out


@dataclass(frozen=True)
class TLEState(ResultMixin):
    """SGP4 states: arrays (nsat, ntime, 3) (NaN where SGP4 failed) and error codes."""
    r_m: np.ndarray
    v_m_s: np.ndarray
    error_code: np.ndarray       # (nsat, ntime) uint8; sgp4.api.SGP4_ERRORS explains them
    frame: str


class TLESet:
    """Satellites held together for fast SGP4 (one ``sgp4.api.SatrecArray``)."""

    def __init__(self, tles: TLE | Iterable[TLE]) -> None:
        from sgp4.api import SatrecArray
        self.tles = [tles] if isinstance(tles, TLE) else list(tles)
        if not self.tles:
            raise InputError("no TLE given", field="tles")
        self.array = SatrecArray([t.satrec for t in self.tles])

    def __len__(self) -> int:
        return len(self.tles)


TLEs: TypeAlias = "TLE | Iterable[TLE] | TLESet"
"""One TLE, several (a list), or a :class:`TLESet`."""


def _as_set(tles) -> TLESet:
    return tles if isinstance(tles, TLESet) else TLESet(tles)


def _teme(tset: TLESet, jd1, jd2):
    e, r, v = tset.array.sgp4(jd1, jd2)
    r *= _KM
    v *= _KM
    return e, r, v


def propagate(tles: TLEs, t: EpochLike, frame: str = "gcrs", rotation: str = "iau2006") -> TLEState:
    """SGP4 states of ``tles`` (TLE, list of TLE or TLESet) at the epochs ``t`` (scalar or 1-d).

    ``frame``: "teme" (SGP4's own), "itrs" (ECEF) or "gcrs" (ECI, through ``rotation``)."""
    if frame not in FRAMES:
        raise InputError(f"frame must be one of {', '.join(FRAMES)}; got {frame!r}",
                         field="frame", valid_range=list(FRAMES))
    tset = _as_set(tles)
    t = t if isinstance(t, Epoch) else Epoch(t)
    if t.ndim > 1:
        raise InputError(f"epochs must be a scalar or 1-d; got shape {t.shape}", field="t")
    u1, u2 = t.jd2("utc")
    jd1 = np.atleast_1d(np.asarray(u1, float))
    jd2 = np.atleast_1d(np.asarray(u2, float))
    e, r, v = _teme(tset, jd1, jd2)
    if frame != "teme":
        tt = t if t.ndim else t.reshape(1)
        bad = e != 0
        if bad.any():                 # failed states are NaN: keep them out of the rotations
            r[bad] = 0.0
            v[bad] = 0.0
        r, v = teme_to_itrs(r, v, tt)
        if frame == "gcrs":
            r, v = itrs_to_gcrs(r, tt, rotation, v_ecef_m_s=v)
        if bad.any():
            r[bad] = np.nan
            v[bad] = np.nan
    return TLEState(r_m=r, v_m_s=v, error_code=e, frame=frame)


def propagate_minutes(tles: TLEs, tsince_min: ArrayLike) -> TLEState:
    """SGP4 TEME states at minutes since each TLE's own epoch (SGP4's native time argument),
    arrays (nsat, ntime, 3); the same minutes for every satellite."""
    tset = _as_set(tles)
    m = np.atleast_1d(as_float_array("tsince_min", tsince_min))
    days = m / 1440.0
    whole = np.floor(days)
    e_all, r_all, v_all = [], [], []
    for sat in tset.tles:      # each satellite has its own epoch
        jd1 = sat.satrec.jdsatepoch + whole
        jd2 = sat.satrec.jdsatepochF + (days - whole)
        e, r, v = sat.satrec.sgp4_array(jd1, jd2)
        e_all.append(e)
        r_all.append(r * _KM)
        v_all.append(v * _KM)
    return TLEState(r_m=np.stack(r_all), v_m_s=np.stack(v_all), error_code=np.stack(e_all),
                    frame="teme")


def teme_to_itrs(r_teme_m: ArrayLike, v_teme_m_s: ArrayLike,
                 t: EpochLike) -> tuple[np.ndarray, np.ndarray]:
    """TEME -> ITRS (Vallado et al. 2006): GMST82 about z, Earth rate, polar motion.

    ``t``: epochs broadcasting with the leading axes of r (e.g. (ntime,) for (nsat, ntime, 3))."""
    import erfa
    t = t if isinstance(t, Epoch) else Epoch(t)
    u1, u2 = t.jd2("ut1")
    gmst = erfa.gmst82(u1, u2)
    c, s = np.cos(gmst)[..., None], np.sin(gmst)[..., None]
    r = np.asarray(r_teme_m, float)
    v = np.asarray(v_teme_m_s, float)
    # R3(gmst): x' = c x + s y, y' = -s x + c y
    rp = np.stack([c[..., 0] * r[..., 0] + s[..., 0] * r[..., 1],
                   -s[..., 0] * r[..., 0] + c[..., 0] * r[..., 1], r[..., 2]], -1)
    vp = np.stack([c[..., 0] * v[..., 0] + s[..., 0] * v[..., 1],
                   -s[..., 0] * v[..., 0] + c[..., 0] * v[..., 1], v[..., 2]], -1)
    w = EARTH_ROTATION_RATE_RAD_S
    vp[..., 0] += w * rp[..., 1]          # - omega x r, omega = (0, 0, w)
    vp[..., 1] -= w * rp[..., 0]
    xp, yp = t.polar_motion_rad()
    pom = erfa.pom00(np.asarray(xp, float), np.asarray(yp, float), 0.0)
    return (np.einsum("...ij,...j->...i", pom, rp), np.einsum("...ij,...j->...i", pom, vp))


__all__ = ["TLE", "TLESet", "TLEState", "parse", "parse_many", "propagate",
           "propagate_minutes", "teme_to_itrs", "checksum", "FRAMES"]
