"""Orbits of the scene: TLE satellites (SGP4 through ``envcore.orbits.tle``) and numerically
propagated orbits (``envcore.orbits.propagate``).

Every position here is GCRS (the scene's world frame), metres. An orbit line is one revolution
sampled around the scene's epoch, recomputed when the epoch leaves its middle half.
"""
from __future__ import annotations

import math
import threading
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike

from envcore import Epoch
from envcore.constants import WGS84_GM_M3_S2
from envcore.errors import InputError
from envcore.orbits import propagate as orbit_propagator
from envcore.orbits.propagate import Trajectory
from envcore.orbits.tle import TLE

SAMPLE_TLE = Path(__file__).parent / "data" / "sample.tle"
LINE_POINTS = 181
GM_EARTH_M3_S2 = WGS84_GM_M3_S2    # the Earth's GM: a bound orbit's period (Kepler's third law)

# a new state (r_m, v_m_s) in GCRS at an epoch: where a numerical orbit restarts after a jump
Reseed = Callable[[Epoch], tuple[np.ndarray, np.ndarray]]

PALETTE = [(255, 196, 0), (0, 220, 255), (255, 90, 160), (140, 255, 90), (200, 140, 255),
           (255, 140, 60), (90, 160, 255), (255, 255, 120)]


def read_tle_text(text: str) -> list[TLE]:
    """TLEs from a text (2- or 3-line format); lines starting with '#' are comments."""
    from envcore.orbits import tle
    lines = [ln for ln in str(text).splitlines() if not ln.lstrip().startswith("#")]
    return tle.parse_many("\n".join(lines))


def sample_tles() -> list[TLE]:
    return read_tle_text(SAMPLE_TLE.read_text())


@dataclass
class OrbitLine:
    center: Epoch
    points_m: np.ndarray           # (n, 3) GCRS
    generation: int


@dataclass
class SceneOrbit:
    """Something in orbit drawn by the scene: a marker, a label and an orbit line."""
    name: str
    kind: str                       # "tle" or "numerical"
    color: tuple
    period_s: float
    line: OrbitLine | None = None
    note: str = ""
    extra: dict = field(default_factory=dict)
    line_window: tuple[float, float] = (-0.5, 0.5)   # the orbit line, in periods around t

    def positions(self, t: Epoch) -> np.ndarray:      # pragma: no cover - abstract
        raise NotImplementedError

    def line_points(self, t: Epoch, generation: int) -> np.ndarray | None:
        """One revolution around ``t`` (recomputed when ``t`` leaves its middle half or the
        clock jumped); None when nothing changed."""
        ln = self.line
        if ln is not None and ln.generation == generation and \
                abs(float(t - ln.center)) < 0.25 * self.period_s:    # one epoch
            return None
        dt = np.linspace(*self.line_window, LINE_POINTS) * self.period_s
        pts = self.positions(t + dt)
        self.line = OrbitLine(t, pts, generation)
        return pts


class TLEOrbit(SceneOrbit):
    def __init__(self, sat: TLE, color: tuple):
        period = 86400.0 / max(sat.mean_motion_rev_day, 1e-3)
        super().__init__(name=sat.name or f"NORAD {sat.satnum}", kind="tle", color=color,
                         period_s=period)
        self.tle = sat

    def positions(self, t: Epoch) -> np.ndarray:
        from envcore.orbits import tle
        t = t if isinstance(t, Epoch) else Epoch(t)
        s = tle.propagate(self.tle, t, frame="gcrs")
        r = np.asarray(s.r_m)[0]
        r[np.asarray(s.error_code)[0] != 0] = np.nan
        return r if t.ndim else r[0]

    def age_days(self, t: Epoch) -> float:
        return float(t - self.tle.epoch) / 86400.0      # one epoch: seconds as a float


class NumericalOrbit(SceneOrbit):
    """An orbit integrated from a GCRS state with a gravity model of envcore.

    The trajectory is integrated in segments of ``span_s``; the next segment is integrated in a
    background thread when the scene's epoch enters the last quarter of the covered span (the
    marker waits, hidden, if the clock outruns it). When the epoch jumps outside the covered
    span by more than ``max_gap_s`` (a jump of the clock) and a ``reseed`` function is given,
    the orbit restarts from ``reseed(t)`` (its TLE's state at that epoch), as a user would
    re-initialise a propagation; without one, such epochs show no marker."""

    def __init__(self, name: str, r0_m: ArrayLike, v0_m_s: ArrayLike, t0: Epoch, color: tuple,
                 gravity: str = "j2", span_s: float | None = None,
                 reseed: Reseed | None = None, max_gap_s: float = 86400.0):
        r0, v0 = np.asarray(r0_m, float), np.asarray(v0_m_s, float)
        a = 1.0 / (2.0 / np.linalg.norm(r0) - np.dot(v0, v0) / GM_EARTH_M3_S2)
        if not a > 0:
            raise InputError("a numerically propagated orbit must be bound (elliptic)",
                             field="v0_m_s")
        period = 2 * math.pi * math.sqrt(a ** 3 / GM_EARTH_M3_S2)
        super().__init__(name=name, kind="numerical", color=color, period_s=period,
                         note=f"numerical, {gravity} gravity")
        self.line_window = (0.0, 1.0)       # one revolution ahead (integrated forwards)
        self.gravity = gravity
        self.span_s = span_s or max(4 * period, 6 * 3600.0)
        self.reseed = reseed
        self.max_gap_s = max_gap_s
        self._lock = threading.Lock()
        self._pending: threading.Thread | None = None
        self._seed(t0, r0, v0)

    def _seed(self, t0: Epoch, r0: np.ndarray, v0: np.ndarray) -> None:
        traj = propagate(r0, v0, t0, self.span_s, gravity=self.gravity)
        with self._lock:
            self.t0 = t0
            # segments (offset from t0 in s, trajectory), extended forwards
            self._segments = [(0.0, traj)]
            self.line = None

    @property
    def covered_s(self) -> tuple[float, float]:
        with self._lock:
            return self._segments[0][0], self._segments[-1][0] + self.span_s

    def _extend_async(self) -> None:
        if self._pending is not None and self._pending.is_alive():
            return
        with self._lock:
            off, traj = self._segments[-1]
            t0 = self.t0

        def work() -> None:
            r, v = traj.state(self.span_s)
            nxt = propagate(np.asarray(r), np.asarray(v), t0 + (off + self.span_s),
                            self.span_s, gravity=self.gravity)
            with self._lock:
                if self.t0 is t0 and self._segments[-1][0] == off:
                    self._segments.append((off + self.span_s, nxt))
                    self._segments = self._segments[-6:]

        self._pending = threading.Thread(target=work, name="orbit-extend", daemon=True)
        self._pending.start()

    def positions(self, t: Epoch) -> np.ndarray:
        """GCRS positions at ``t``; NaN outside the integrated span."""
        t = t if isinstance(t, Epoch) else Epoch(t)
        dt = np.atleast_1d(np.asarray(t - self.t0, float))
        lo, hi = self.covered_s
        mid = float(np.median(dt))
        if self.reseed is not None and (mid < lo or mid > hi + self.max_gap_s):
            r0, v0 = self.reseed(t if not t.ndim else t[len(dt) // 2])
            if np.all(np.isfinite(r0)) and np.all(np.isfinite(v0)):
                self._seed(t if not t.ndim else t[len(dt) // 2], r0, v0)
                dt = np.atleast_1d(np.asarray(t - self.t0, float))
                lo, hi = self.covered_s
        if dt.max() > hi - 0.25 * self.span_s:
            self._extend_async()
        out = np.full((dt.size, 3), np.nan)
        with self._lock:
            segments = list(self._segments)
        for off, traj in segments:
            m = (dt >= off) & (dt <= off + self.span_s)
            if m.any():
                out[m] = np.asarray(traj.state(dt[m] - off)[0]).reshape(-1, 3)
        return out if t.ndim else out[0]


# --------------------------------------------------------------------- numerical propagation
def propagate(r0_m: np.ndarray, v0_m_s: np.ndarray, t0: Epoch, span_s: float,
              gravity: str = "j2") -> Trajectory:
    """A trajectory with ``state(seconds since t0) -> (r, v)`` in GCRS, from envcore's
    propagator with the ``gravity`` model."""
    return orbit_propagator.propagate(np.asarray(r0_m), np.asarray(v0_m_s), t0, float(span_s),
                                      gravity=gravity)
