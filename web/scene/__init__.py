"""The dashboard's 3D scene (viser): Earth, Sun, Moon, orbits and the vehicles of the scene stream.

One module per layer, each a class with ``build(server)``, ``update(tick)``,
``set_visible(name, on)`` and ``remove()`` (:mod:`web.scene.layer`):

- :mod:`web.scene.bodies`: the Earth, the Sun and its light, the Moon, the axes;
- :mod:`web.scene.orbits`: TLE satellites and numerically propagated orbits;
- :mod:`web.scene.vehicles`: the scene stream's vehicles with their labels and trails;
- :mod:`web.scene.camera`: the initial view and following an object;
- :mod:`web.scene.controls`: the GUI panel;
- :mod:`web.scene.dashboard`: :class:`Dashboard`, which wires them to the clock, the feed
  and the service.

World frame: GCRS axes, 1 unit = 1000 km (:mod:`web.sky`, :mod:`web.meshes`). Nodes::

    /ecef                  rotation M(t)^T of the environment's rotation model (Earth-fixed)
    /ecef/earth            the textured WGS84 ellipsoid
    /ecef/axes             ITRS axes (layer "Axes")
    /ecef/vehicles/...     vehicles of the scene stream: one batched mesh of markers, labels
    /ecef/trails           every vehicle's trail, one line-segments node
    /sun, /sunlight        the self-lit Sun and the directional light from its direction
    /moon                  the Moon (lit by the same light: its phase is the true one)
    /orbits/tle/...        TLE satellites: marker, orbit line, label
    /orbits/numerical/...  numerically propagated orbits: marker, orbit line, label
    /gcrs_axes             GCRS axes (layer "Axes")

``Dashboard.update()`` is one tick (10 Hz by default, in a thread): the clock's epoch, the Earth's
orientation, the Sun and the Moon (sent only when they moved by more than 1e-4 rad), the orbit
markers, the vehicles (sent only when the feed changed), the labels (``label_hz``), the trails
(``trail_hz``) and the followed object's camera. viser runs on 127.0.0.1 only; the service
proxies it under ``/dashboard/`` (:mod:`web.proxy`).
"""
from .dashboard import Dashboard

__all__ = ["Dashboard"]
