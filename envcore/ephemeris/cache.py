"""Cached Sun and Moon positions for one epoch at a time (the Environment's fast path: a flight
loop asks for one state per step, microseconds apart in time).

Sun and Moon (GCRS) from :func:`envcore.ephemeris.position` at nodes every ``BODY_GRID_S``
seconds (TT), 4-point Lagrange interpolation: the error is < 1 mm for the Moon at 10-min
spacing, far below the ephemerides' own accuracy; tests/ephemeris/test_ephemeris_cache.py checks
< 1 m against the direct function.
"""
from __future__ import annotations

import math
import threading

import numpy as np

from ..constants import J2000_JD as _J2000
from ..constants import SECONDS_PER_DAY as _DAY
from ..timescales import Epoch
from . import position

BODY_GRID_S = 600.0
_MAX_NODES = 256


class BodyCache:
    """Geocentric GCRS positions (m) of the Sun and the Moon at scalar epochs (and small
    batches), interpolated from cached nodes of the ephemeris ``source``."""

    def __init__(self, source: str = "analytic") -> None:
        self.source = source
        self._bodies: dict[int, np.ndarray] = {}
        self._blocks: dict[int, list] = {}       # k -> Sun/Moon nodes k-1..k+2 as floats
        self._lock = threading.Lock()

    def _body_nodes(self, k0: int) -> np.ndarray:
        """(2, 4, 3): Sun and Moon GCRS positions at nodes k0-1 .. k0+2."""
        out = np.empty((2, 4, 3))
        missing = [j for j in range(4) if (k0 - 1 + j) not in self._bodies]
        if missing:
            ks = np.array([k0 - 1 + j for j in missing], dtype=float)
            days = ks * BODY_GRID_S / _DAY
            whole = np.floor(days)
            t = Epoch.from_tt(_J2000 + whole, days - whole)
            sun = np.asarray(position("sun", t, source=self.source, frame="eci"))
            moon = np.asarray(position("moon", t, source=self.source, frame="eci"))
            with self._lock:
                if len(self._bodies) >= _MAX_NODES:
                    self._bodies.clear()
                for i, j in enumerate(missing):
                    self._bodies[k0 - 1 + j] = np.stack([sun[i], moon[i]])
        for j in range(4):
            out[:, j] = self._bodies[k0 - 1 + j]
        return out

    def _body_block(self, k: int):
        """Nodes k-1 .. k+2 of the Sun and the Moon as one flat list of floats (node-major:
        node j, then Sun x, y, z, Moon x, y, z), kept per k."""
        block = self._blocks.get(k)
        if block is None:
            block = self._body_nodes(k).transpose(1, 0, 2).ravel().tolist()
            with self._lock:
                if len(self._blocks) >= _MAX_NODES:
                    self._blocks.clear()
                self._blocks[k] = block
        return block

    def sun_moon_gcrs(self, t: Epoch) -> tuple[np.ndarray, np.ndarray]:
        """(sun (3,), moon (3,)) geocentric GCRS positions (m) at the scalar epoch ``t``."""
        tt1, tt2 = (float(a) for a in t.jd2("tt"))
        sec = ((tt1 - _J2000) + tt2) * _DAY
        k = math.floor(sec / BODY_GRID_S)
        u = sec / BODY_GRID_S - k
        n = self._body_block(k)
        # Lagrange weights on the nodes -1, 0, 1, 2 at u in [0, 1)
        wm = -u * (u - 1.0) * (u - 2.0) / 6.0
        w0 = (u + 1.0) * (u - 1.0) * (u - 2.0) / 2.0
        w1 = -(u + 1.0) * u * (u - 2.0) / 2.0
        w2 = (u + 1.0) * u * (u - 1.0) / 6.0
        pos = [wm * n[i] + w0 * n[6 + i] + w1 * n[12 + i] + w2 * n[18 + i] for i in range(6)]
        return np.array(pos[:3]), np.array(pos[3:])

    def sun_moon_gcrs_many(self, t: Epoch) -> tuple[np.ndarray, np.ndarray] | None:
        """(sun (..., 3), moon (..., 3)) from the cached nodes, or None (too many nodes)."""
        tt1, tt2 = t.jd2("tt")
        sec = ((np.asarray(tt1, float) - _J2000) + tt2) * _DAY
        k = np.floor(sec / BODY_GRID_S)
        u = (sec / BODY_GRID_S - k)[..., None]
        nodes = np.unique(k)
        if nodes.size > 16:
            return None
        lut = {int(n): self._body_nodes(int(n)) for n in nodes}
        ki = k.astype(np.int64).ravel()
        nd = np.array([lut[i] for i in ki]).reshape(k.shape + (2, 4, 3))
        wm = -u * (u - 1.0) * (u - 2.0) / 6.0
        w0 = (u + 1.0) * (u - 1.0) * (u - 2.0) / 2.0
        w1 = -(u + 1.0) * u * (u - 2.0) / 2.0
        w2 = (u + 1.0) * u * (u - 1.0) / 6.0
        sun = wm * nd[..., 0, 0, :] + w0 * nd[..., 0, 1, :] + w1 * nd[..., 0, 2, :] \
            + w2 * nd[..., 0, 3, :]
        moon = wm * nd[..., 1, 0, :] + w0 * nd[..., 1, 1, :] + w1 * nd[..., 1, 2, :] \
            + w2 * nd[..., 1, 3, :]
        return sun, moon
