"""The camera: the initial view, and following an object ("Follow" in the controls panel).

While following, every client's camera looks at the object and keeps the offset the user gave
it (a drag moves the offset, the object carries the camera along). The first offset is the
current one at 30 units for the Earth; for anything else the camera sits above the object,
looking down past it at the limb.
"""
from __future__ import annotations

import logging
from collections.abc import Callable
from typing import Any

import numpy as np

from .layer import Tick

log = logging.getLogger("envcore.web")

NOBODY = "(none)"
INITIAL_POSITION = (27.0, -19.0, 10.0)      # scene units: the Earth from above the Atlantic
EARTH_VIEW_DISTANCE = 30.0                  # scene units
OBJECT_VIEW_DISTANCE = 5.0                  # scene units


class CameraLayer:
    """``locate(name)`` gives where a followed object is drawn (world, scene units) or None."""

    def __init__(self, locate: Callable[[str], np.ndarray | None]):
        self.locate = locate
        self.server: Any = None
        self.follow = NOBODY
        self._offset: dict[int, np.ndarray] = {}
        self._offset_target: dict[int, np.ndarray] = {}

    def build(self, server: Any) -> None:
        self.server = server
        server.scene.set_up_direction("+z")
        cam = server.initial_camera
        cam.position = INITIAL_POSITION
        cam.look_at = (0.0, 0.0, 0.0)
        cam.up = (0.0, 0.0, 1.0)
        cam.far = 5000.0          # scene units: the Sun is drawn at 250
        cam.near = 0.01

    def set_follow(self, name: str) -> None:
        self.follow = name
        self._offset = {}
        self._offset_target = {}

    def update(self, tick: Tick) -> None:
        if self.follow == NOBODY or self.server is None:
            return
        p = self.locate(self.follow)
        if p is None:
            return
        p = np.asarray(p, float)
        for cid, client in self.server.get_clients().items():
            cam = client.camera
            try:
                offset = self._offset.get(cid)
                if offset is None:
                    offset = self._first_offset(p, cam)
                else:
                    offset = np.asarray(cam.position) - self._offset_target[cid]
                with client.atomic():
                    cam.look_at = tuple(p)
                    cam.position = tuple(p + offset)
                self._offset[cid] = offset
                self._offset_target[cid] = p
            except Exception as exc:  # noqa: BLE001 - a client that just left
                log.debug("camera of dashboard client %s not moved: %s", cid, exc)
                continue

    def _first_offset(self, p: np.ndarray, cam: Any) -> np.ndarray:
        if self.follow == "Earth" or np.linalg.norm(p) == 0:
            offset = np.asarray(cam.position) - np.asarray(cam.look_at)
            n = np.linalg.norm(offset)
            return offset / n * EARTH_VIEW_DISTANCE if n > 0 else \
                np.array([EARTH_VIEW_DISTANCE, 0, 0])
        # above the object, looking down past it at the limb: radial out, tilted east and
        # north so the ground track shows
        up = p / np.linalg.norm(p)
        east = np.cross([0.0, 0.0, 1.0], up)
        east = east / np.linalg.norm(east) if np.linalg.norm(east) else np.array([1.0, 0, 0])
        north = np.cross(up, east)
        d = up + 0.6 * east + 0.4 * north
        return d / np.linalg.norm(d) * OBJECT_VIEW_DISTANCE

    def set_visible(self, name: str, on: bool) -> None:
        """The camera has no toggle."""

    def remove(self) -> None:
        """Stop following (the camera itself is the clients')."""
        self.set_follow(NOBODY)
