"""The bodies layer: the Earth (turning with the environment's rotation model), the Sun, its
light and the Moon, and the GCRS and ITRS axes.

Nodes: ``/gcrs_axes``; ``/ecef`` (rotation M(t)^T, the Earth-fixed frame the vehicles layer
draws in), ``/ecef/earth``, ``/ecef/axes``; ``/sunlight``, ``/ambient``, ``/sun``, ``/moon``.
The Sun and the Moon are sent only when they moved by more than ``MIN_TURN_RAD``.
"""
from __future__ import annotations

import math
from typing import Any

import numpy as np

from .. import meshes
from .. import sky as skymod
from .layer import Tick

MIN_TURN_RAD = 1e-4      # the Sun and the Moon are re-sent when their direction turned more
MOON_COLOR = (205, 205, 200)


class BodiesLayer:
    """Toggles: "Earth", "Sun & Moon", "Axes"."""

    def __init__(self, visible: dict[str, bool]):
        self.axes_on = visible["Axes"]
        # viser handles (None until build())
        self.gcrs_axes: Any = None
        self.ecef: Any = None
        self.earth: Any = None
        self.ecef_axes: Any = None
        self.sunlight: Any = None
        self.ambient: Any = None
        self.sun: Any = None
        self.moon: Any = None
        self._last_sun: np.ndarray | None = None
        self._last_moon: np.ndarray | None = None

    def build(self, server: Any) -> None:
        sc = server.scene
        # space: no default lights or environment map (the Sun lights the scene), near-black
        sc.configure_default_lights(enabled=False)
        sc.configure_environment_map(hdri=None)
        sc.set_background_image(np.full((4, 4, 3), 4, np.uint8))
        self.gcrs_axes = sc.add_frame("/gcrs_axes", axes_length=10.0, axes_radius=0.03,
                                      visible=self.axes_on)
        self.ecef = sc.add_frame("/ecef", show_axes=False)
        self.earth = sc.add_mesh_trimesh("/ecef/earth", meshes.earth_mesh(),
                                         cast_shadow=False, receive_shadow=False)
        self.ecef_axes = sc.add_frame("/ecef/axes", axes_length=9.0, axes_radius=0.04,
                                      visible=self.axes_on)
        self.sunlight = sc.add_light_directional("/sunlight", intensity=4.0, cast_shadow=False)
        self.ambient = sc.add_light_ambient("/ambient", intensity=0.12)
        self.sun = sc.add_mesh_trimesh("/sun", meshes.sun_mesh(skymod.SUN_DRAW_RADIUS),
                                       cast_shadow=False, receive_shadow=False)
        self.moon = sc.add_icosphere("/moon", radius=skymod.MOON_DRAW_RADIUS, color=MOON_COLOR,
                                     subdivisions=4, cast_shadow=False, receive_shadow=False)

    def update(self, tick: Tick) -> None:
        sky = tick.sky
        self.ecef.wxyz = sky.ecef_wxyz
        cos_min = math.cos(MIN_TURN_RAD)
        if self._last_sun is None or np.dot(self._last_sun, sky.sun_dir) < cos_min:
            p = tuple(float(c) for c in sky.sun_position)
            self.sun.position = p
            self.sunlight.position = p
            self._last_sun = sky.sun_dir
        if self._last_moon is None or np.dot(self._last_moon, sky.moon_dir) < cos_min:
            self.moon.position = tuple(float(c) for c in sky.moon_position)
            self._last_moon = sky.moon_dir

    def set_visible(self, name: str, on: bool) -> None:
        nodes = {"Earth": (self.earth,), "Sun & Moon": (self.sun, self.moon),
                 "Axes": (self.gcrs_axes, self.ecef_axes)}
        if name == "Axes":
            self.axes_on = bool(on)
        for node in nodes.get(name, ()):
            node.visible = on

    def remove(self) -> None:
        """Remove the nodes (``/ecef`` with them: remove the vehicles layer first)."""
        for node in (self.moon, self.sun, self.ambient, self.sunlight, self.ecef_axes,
                     self.earth, self.ecef, self.gcrs_axes):
            if node is not None:
                node.remove()
        self.gcrs_axes = self.ecef = self.earth = self.ecef_axes = None
        self.sunlight = self.ambient = self.sun = self.moon = None
        self._last_sun = self._last_moon = None
