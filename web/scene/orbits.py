"""The orbits layer: TLE satellites and numerically propagated orbits (:mod:`web.orbits`), each
a marker, an orbit line and a label, at true scale in the world (GCRS) frame.

Nodes: ``/orbits``, ``/orbits/tle/<i>/{marker,line,label}`` and
``/orbits/numerical/<i>/{marker,line,label}``. The viser handles of an orbit are kept in its
``extra`` dict (``marker``, ``label``, ``line``) with its drawn ``position`` (scene units, None
without a state). A line is re-sent only when the orbit recomputed it (:meth:`SceneOrbit.
line_points`); the labels refresh at the label cadence.
"""
from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from envcore import Epoch, geodesy
from envcore.errors import EnvcoreError
from envcore.orbits.tle import TLE

from ..meshes import SCALE_M
from ..orbits import PALETTE, NumericalOrbit, Reseed, SceneOrbit, TLEOrbit
from .layer import Tick

TLE_MARKER_RADIUS = 0.15          # scene units
NUMERICAL_MARKER_RADIUS = 0.1
OLD_TLE_DAYS = 14.0               # a label names its TLE's epoch when the TLE is older than this


class OrbitsLayer:
    """Toggles: "TLE satellites", "Propagated orbits", "Labels" (the orbits' labels)."""

    def __init__(self, visible: dict[str, bool]):
        self.labels_on = visible["Labels"]
        self.orbits: list[SceneOrbit] = []
        self.server: Any = None
        self.orbits_node: Any = None           # viser handles (None until build())
        self.tle_node: Any = None
        self.num_node: Any = None

    def build(self, server: Any) -> None:
        self.server = server
        sc = server.scene
        self.orbits_node = sc.add_frame("/orbits", show_axes=False)
        self.tle_node = sc.add_frame("/orbits/tle", show_axes=False)
        self.num_node = sc.add_frame("/orbits/numerical", show_axes=False)

    # ------------------------------------------------------------------ adding orbits
    def next_color(self) -> tuple:
        return PALETTE[len(self.orbits) % len(PALETTE)]

    def add_tle(self, sat: TLE) -> TLEOrbit:
        orbit = TLEOrbit(sat, self.next_color())
        self.add(orbit)
        return orbit

    def add_numerical(self, name: str, r0_gcrs_m: ArrayLike, v0_gcrs_m_s: ArrayLike, t0: Epoch,
                      *, gravity: str = "j2", color: tuple[int, int, int] | None = None,
                      reseed: Reseed | None = None) -> NumericalOrbit:
        orbit = NumericalOrbit(name, r0_gcrs_m, v0_gcrs_m_s, t0, color or self.next_color(),
                               gravity=gravity, reseed=reseed)
        self.add(orbit)
        return orbit

    def add(self, orbit: SceneOrbit) -> None:
        """Draw ``orbit`` (its marker and label now, its line at the next update)."""
        sc = self.server.scene
        i = len(self.orbits)
        tle = orbit.kind == "tle"
        base = f"/orbits/{'tle' if tle else 'numerical'}/{i}"
        # a numerical orbit is drawn in its source's colour, paler
        color = orbit.color if tle else tuple(int(0.6 * c + 0.4 * 255) for c in orbit.color)
        orbit.extra["marker"] = sc.add_icosphere(
            f"{base}/marker", radius=TLE_MARKER_RADIUS if tle else NUMERICAL_MARKER_RADIUS,
            color=color, subdivisions=2, cast_shadow=False, receive_shadow=False)
        orbit.extra["label"] = sc.add_label(f"{base}/label", orbit.name, font_screen_scale=0.8,
                                            anchor="bottom-left" if tle else "top-left",
                                            visible=self.labels_on)
        orbit.extra["line"] = None
        orbit.extra["base"] = base
        orbit.extra["draw_color"] = color
        self.orbits.append(orbit)

    def find(self, name: str) -> SceneOrbit | None:
        return next((o for o in self.orbits if o.name == name), None)

    def position(self, name: str) -> np.ndarray | None:
        """Where the orbit ``name`` is drawn (world, scene units); None without a state."""
        orbit = self.find(name)
        return None if orbit is None else orbit.extra.get("position")

    # ------------------------------------------------------------------ the tick
    def update(self, tick: Tick) -> None:
        sc = self.server.scene
        t = tick.epoch
        for orbit in list(self.orbits):
            ex = orbit.extra
            try:
                r = orbit.positions(t)
            except EnvcoreError:
                r = np.full(3, np.nan)
            ok = bool(np.all(np.isfinite(r)))
            ex["position"] = r / SCALE_M if ok else None
            ex["marker"].visible = ok
            if ok:
                p = r / SCALE_M
                ex["marker"].position = p
                ex["label"].position = p
            pts = orbit.line_points(t, tick.generation)
            if pts is not None:
                seg = polyline_segments(pts / SCALE_M)
                if ex["line"] is not None:
                    ex["line"].remove()
                    ex["line"] = None
                if len(seg):
                    ex["line"] = sc.add_line_segments(
                        f"{ex['base']}/line", seg, colors=ex["draw_color"], thickness=2.0,
                        thickness_units="screen")
            if tick.label_due:
                ex["label"].text = orbit_label(orbit, t, r if ok else None,
                                               tick.sky.gcrs_to_itrs)
                ex["label"].visible = ok and self.labels_on

    def set_visible(self, name: str, on: bool) -> None:
        if name == "TLE satellites":
            self.tle_node.visible = on
        elif name == "Propagated orbits":
            self.num_node.visible = on
        elif name == "Labels":
            self.labels_on = bool(on)
            for orbit in self.orbits:
                orbit.extra["label"].visible = on and orbit.extra.get("position") is not None

    def remove(self) -> None:
        for orbit in self.orbits:
            for key in ("line", "label", "marker"):
                if orbit.extra.get(key) is not None:
                    orbit.extra[key].remove()
                    orbit.extra[key] = None
        for node in (self.num_node, self.tle_node, self.orbits_node):
            if node is not None:
                node.remove()
        self.orbits_node = self.tle_node = self.num_node = None


def orbit_label(orbit: SceneOrbit, t: Epoch, r_gcrs_m: np.ndarray | None,
                gcrs_to_itrs: np.ndarray) -> str:
    """Name, geodetic altitude, and the TLE's epoch when old (or the numerical orbit's
    gravity model); "[no state]" without a position."""
    txt = orbit.name
    if r_gcrs_m is not None:
        alt = float(geodesy.ecef_to_geodetic(gcrs_to_itrs @ r_gcrs_m)[2])
        txt += f"  {alt / 1000:,.0f} km"
    if isinstance(orbit, TLEOrbit):
        age = orbit.age_days(t)
        if abs(age) > OLD_TLE_DAYS:
            txt += f"  (TLE {orbit.tle.epoch.iso(0)[:10]}, {age:+,.0f} d)"
    elif isinstance(orbit, NumericalOrbit):
        txt += f"  ({orbit.gravity})"
    if r_gcrs_m is None:
        txt += "  [no state]"
    return txt


def polyline_segments(pts: np.ndarray) -> np.ndarray:
    """(n, 3) points (NaN where missing) -> (m, 2, 3) segments between finite neighbours."""
    ok = np.all(np.isfinite(pts), axis=1)
    keep = ok[:-1] & ok[1:]
    return np.stack([pts[:-1][keep], pts[1:][keep]], 1).astype(np.float32)
