"""The flight summary: maximum dynamic pressure, main-engine cut-off, apogee."""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from .log import FlightLog

from ._units import JSB_GM_M3_S2, JSB_OMEGA_RAD_S

MECO_FRACTION = 0.01   # "cut-off": propulsive force below 1 % of its maximum


@dataclass
class Summary:
    max_q_Pa: float
    max_q_t_s: float
    max_q_alt_m: float
    max_q_mach: float
    meco_t_s: float | None          # last time the propulsive force fell below 1 % of its max
    meco_alt_m: float | None
    meco_v_inertial_m_s: float | None
    meco_v_relative_m_s: float | None
    apogee_alt_m: float
    apogee_t_s: float | None         # None: still climbing at the end (apogee_alt_m predicted)
    apogee_reached: bool
    end_t_s: float
    end_alt_m: float
    end_v_inertial_m_s: float
    max_prediction_error_m: float

    def to_dict(self) -> dict:
        return asdict(self)

    def lines(self) -> list[str]:
        def km(x):
            return "n/a" if x is None else f"{x / 1000:.3f} km"
        out = [f"max q      {self.max_q_Pa / 1000:.2f} kPa at t = {self.max_q_t_s:.2f} s "
               f"(altitude {km(self.max_q_alt_m)}, Mach {self.max_q_mach:.2f})"]
        if self.meco_t_s is None:
            out.append("MECO       none before the end of the flight")
        else:
            out.append(f"MECO       t = {self.meco_t_s:.2f} s, altitude {km(self.meco_alt_m)}, "
                       f"velocity {self.meco_v_inertial_m_s:.1f} m/s inertial "
                       f"({self.meco_v_relative_m_s:.1f} m/s Earth-relative)")
        if self.apogee_reached:
            out.append(f"apogee     {km(self.apogee_alt_m)} at t = {self.apogee_t_s:.2f} s")
        else:
            out.append(f"apogee     {km(self.apogee_alt_m)} (predicted, Keplerian: still "
                       "climbing at the end)")
        out.append(f"end        t = {self.end_t_s:.2f} s, altitude {km(self.end_alt_m)}, "
                   f"velocity {self.end_v_inertial_m_s:.1f} m/s inertial")
        if self.max_prediction_error_m == self.max_prediction_error_m:
            out.append(f"prediction max |r_evaluated - r_flown| = "
                       f"{self.max_prediction_error_m * 1000:.3f} mm")
        return out


def _inertial_speed(log) -> np.ndarray:
    r = log.vector("r_ecef_")
    v = log.vector("v_ecef_")
    w = np.array([0.0, 0.0, JSB_OMEGA_RAD_S])
    return np.linalg.norm(v + np.cross(w, r), axis=1)


def summarize(log: FlightLog) -> Summary:
    t = log["t_s"]
    alt = log["alt_m"]
    q = log["qbar_Pa"]
    mach = log["mach"]
    i = int(np.nanargmax(q))
    vi = _inertial_speed(log)
    vr = np.linalg.norm(log.vector("v_ecef_"), axis=1)
    f = np.linalg.norm(log.vector("f_prop_"), axis=1)
    meco = None
    if f.size and np.nanmax(f) > 0:
        on = f > MECO_FRACTION * np.nanmax(f)
        cut = np.nonzero(on[:-1] & ~on[1:])[0]
        if cut.size:
            meco = int(cut[-1] + 1)
    j = int(np.nanargmax(alt))
    reached = j < len(alt) - 1 and alt[-1] < alt[j]
    if reached:
        apo_alt, apo_t = float(alt[j]), float(t[j])
    else:
        apo_alt, apo_t = _kepler_apogee_alt(log), None
    pe = log["prediction_error_m"]
    return Summary(
        max_q_Pa=float(q[i]), max_q_t_s=float(t[i]), max_q_alt_m=float(alt[i]),
        max_q_mach=float(mach[i]),
        meco_t_s=None if meco is None else float(t[meco]),
        meco_alt_m=None if meco is None else float(alt[meco]),
        meco_v_inertial_m_s=None if meco is None else float(vi[meco]),
        meco_v_relative_m_s=None if meco is None else float(vr[meco]),
        apogee_alt_m=apo_alt, apogee_t_s=apo_t, apogee_reached=bool(reached),
        end_t_s=float(t[-1]), end_alt_m=float(alt[-1]), end_v_inertial_m_s=float(vi[-1]),
        max_prediction_error_m=float(np.nanmax(pe)) if np.isfinite(pe).any() else float("nan"))


def _kepler_apogee_alt(log) -> float:
    """Apogee radius of the final osculating orbit (point mass, JSBSim's GM) minus the final
    geocentric radius plus the final altitude (a rough height; for a vehicle still climbing)."""
    r = log.vector("r_ecef_")[-1]
    v = log.vector("v_ecef_")[-1] + np.cross([0.0, 0.0, JSB_OMEGA_RAD_S], r)
    rn, vn = np.linalg.norm(r), np.linalg.norm(v)
    energy = vn * vn / 2 - JSB_GM_M3_S2 / rn
    h = np.linalg.norm(np.cross(r, v))
    if energy >= 0:
        return math.inf
    a = -JSB_GM_M3_S2 / (2 * energy)
    e = math.sqrt(max(0.0, 1 + 2 * energy * h * h / JSB_GM_M3_S2 ** 2))
    return float(a * (1 + e) - rn + log["alt_m"][-1])
