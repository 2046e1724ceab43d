"""Where things are in the scene: the Earth's orientation, the Sun and the Moon.

The scene's world frame is GCRS (ECI, envcore's ``eci``) in units of ``SCALE_M``. The node
``/ecef`` carries the ITRS axes: its rotation is ``M(t)^T``, with ``M(t) =
envcore.rotation.gcrs_to_itrs_matrix(t, model)`` of the environment's rotation model, so a point
drawn at ``r_ecef`` inside ``/ecef`` appears at ``M^T r_ecef = r_gcrs`` in the world.

The Sun and the Moon are drawn in their true directions from the environment's ephemeris
(``envcore.ephemeris.position(body, t, source, frame="eci")``) at compressed distances
(``SUN_DRAW_DISTANCE``, ``MOON_DRAW_DISTANCE``, stated in the dashboard's legend); the
directional light shines from the Sun's direction, so the lit half of the Moon faces the Sun
and its phase, seen from near the Earth, is the true one.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from envcore import Epoch, ephemeris, rotation

from .meshes import SCALE_M

SUN_DRAW_DISTANCE = 250.0      # scene units (250,000 km; the true distance is ~149.6e6 km)
SUN_DRAW_RADIUS = 9.0          # scene units (true radius 696,000 km would be 696 units)
MOON_DRAW_DISTANCE = 80.0      # scene units (80,000 km; the true distance is ~384,400 km)
MOON_DRAW_RADIUS = 1.737 * 2.0  # scene units: the Moon's radius (1737 km) doubled


def matrix_to_wxyz(m: np.ndarray) -> np.ndarray:
    """Unit quaternion (w, x, y, z) of a rotation matrix (Shepperd's method, numerically
    robust for every rotation; Markley & Crassidis 2014, sec. 2.9.3)."""
    m = np.asarray(m, float)
    tr = np.trace(m)
    cands = np.array([tr, m[0, 0], m[1, 1], m[2, 2]])
    k = int(np.argmax(cands))
    if k == 0:
        w = 0.5 * np.sqrt(1.0 + tr)
        q = np.array([w, (m[2, 1] - m[1, 2]) / (4 * w), (m[0, 2] - m[2, 0]) / (4 * w),
                      (m[1, 0] - m[0, 1]) / (4 * w)])
    elif k == 1:
        x = 0.5 * np.sqrt(1.0 + 2 * m[0, 0] - tr)
        q = np.array([(m[2, 1] - m[1, 2]) / (4 * x), x, (m[0, 1] + m[1, 0]) / (4 * x),
                      (m[0, 2] + m[2, 0]) / (4 * x)])
    elif k == 2:
        y = 0.5 * np.sqrt(1.0 + 2 * m[1, 1] - tr)
        q = np.array([(m[0, 2] - m[2, 0]) / (4 * y), (m[0, 1] + m[1, 0]) / (4 * y), y,
                      (m[1, 2] + m[2, 1]) / (4 * y)])
    else:
        z = 0.5 * np.sqrt(1.0 + 2 * m[2, 2] - tr)
        q = np.array([(m[1, 0] - m[0, 1]) / (4 * z), (m[0, 2] + m[2, 0]) / (4 * z),
                      (m[1, 2] + m[2, 1]) / (4 * z), z])
    q /= np.linalg.norm(q)
    return q if q[0] >= 0 else -q


def wxyz_to_matrix(q: np.ndarray | tuple[float, float, float, float]) -> np.ndarray:
    w, x, y, z = (float(c) for c in q)
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                     [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                     [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])


@dataclass(frozen=True)
class Sky:
    """The scene's geometry at one epoch."""
    epoch: Epoch
    gcrs_to_itrs: np.ndarray        # (3, 3) M(t)
    ecef_wxyz: np.ndarray           # quaternion of M^T: the /ecef node's rotation
    sun_eci_m: np.ndarray
    moon_eci_m: np.ndarray

    @property
    def sun_dir(self) -> np.ndarray:
        return self.sun_eci_m / np.linalg.norm(self.sun_eci_m)

    @property
    def moon_dir(self) -> np.ndarray:
        return self.moon_eci_m / np.linalg.norm(self.moon_eci_m)

    @property
    def sun_position(self) -> np.ndarray:
        """Where the Sun is drawn (scene units, world = GCRS axes)."""
        return self.sun_dir * SUN_DRAW_DISTANCE

    @property
    def moon_position(self) -> np.ndarray:
        return self.moon_dir * MOON_DRAW_DISTANCE

    @property
    def moon_phase_angle_deg(self) -> float:
        """Sun-Moon-Earth angle: 0 = full Moon, 180 = new Moon (geocentric)."""
        to_sun = self.sun_eci_m - self.moon_eci_m
        to_earth = -self.moon_eci_m
        c = np.dot(to_sun, to_earth) / (np.linalg.norm(to_sun) * np.linalg.norm(to_earth))
        return float(np.degrees(np.arccos(np.clip(c, -1.0, 1.0))))

    @property
    def moon_illuminated_fraction(self) -> float:
        """Illuminated fraction of the Moon's disc, (1 + cos i) / 2 (Meeus, Astronomical
        Algorithms, eq. 48.1)."""
        return 0.5 * (1.0 + np.cos(np.radians(self.moon_phase_angle_deg)))

    def ecef_to_world(self, r_ecef_m: ArrayLike) -> np.ndarray:
        """ECEF metres -> world (GCRS) scene units."""
        return np.asarray(r_ecef_m, float) @ self.gcrs_to_itrs / SCALE_M

    def subsolar_point_deg(self) -> tuple[float, float]:
        """Geocentric latitude and longitude of the sub-solar point (degrees)."""
        s = self.gcrs_to_itrs @ self.sun_dir
        return float(np.degrees(np.arcsin(s[2]))), float(np.degrees(np.arctan2(s[1], s[0])))


def sky_at(t: Epoch | str, rotation_model: str = "iau2006",
           ephemeris_source: str = "analytic") -> Sky:
    t = t if isinstance(t, Epoch) else Epoch(t)
    m = np.asarray(rotation.gcrs_to_itrs_matrix(t, rotation_model), float)
    sun = np.asarray(ephemeris.position("sun", t, source=ephemeris_source, frame="eci"), float)
    moon = np.asarray(ephemeris.position("moon", t, source=ephemeris_source, frame="eci"),
                      float)
    return Sky(epoch=t, gcrs_to_itrs=m, ecef_wxyz=matrix_to_wxyz(m.T), sun_eci_m=sun,
               moon_eci_m=moon)
