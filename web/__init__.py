"""The dashboard: the viser 3D scene (Earth, Sun, Moon, orbits, vehicles) and the plots page.

    envcore dashboard            # the service with the dashboard on one port (make serve)

- :mod:`web.scene`: the viser scene, one module per layer (bodies, orbits, vehicles, camera,
  controls) and :class:`~web.scene.Dashboard`, which wires them and runs the update loop;
- :mod:`web.sky`, :mod:`web.meshes`: the Earth's orientation, Sun and Moon, the meshes;
- :mod:`web.orbits`: TLE satellites and numerically propagated orbits;
- :mod:`web.feed`: the vehicles of the service's scene stream;
- :mod:`web.proxy`: ``/dashboard/`` (viser proxied, viser on 127.0.0.1 only) and ``/plots/``;
- :mod:`web.app`: the service's app with all of it mounted; :mod:`web.demo`: demo flights.

``web`` imports ``envcore`` and talks to the service over its HTTP API and streams.
"""
