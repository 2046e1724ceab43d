"""The dashboard: the viser server, its layers and the tick loop that updates them.

``Dashboard`` wires the layers of :mod:`web.scene` (bodies, orbits, vehicles, camera, controls)
to the scene clock, the vehicle feed and the service's environment; each tick it computes the
sky once and hands every layer the same :class:`~web.scene.layer.Tick`.
"""
from __future__ import annotations

import contextlib
import io
import json
import logging
import threading
import time
import urllib.request
from collections.abc import Iterable
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike

from envcore import Epoch
from envcore.errors import EnvcoreError
from envcore.orbits.tle import TLE

from .. import sky as skymod
from ..clock import SceneClock
from ..feed import VehicleFeed
from ..orbits import (
    NumericalOrbit,
    Reseed,
    SceneOrbit,
    TLEOrbit,
    read_tle_text,
    sample_tles,
)
from .bodies import BodiesLayer
from .camera import CameraLayer
from .controls import ControlsLayer
from .layer import Cadence, Tick, initial_visibility
from .orbits import OrbitsLayer
from .vehicles import VehiclesLayer

if TYPE_CHECKING:
    from ..demo import DemoFlights

log = logging.getLogger("envcore.web")


class Dashboard:
    """The scene, its controls and its update loop. ``start()`` runs viser on 127.0.0.1 and
    the tick thread; ``update()`` is one tick (tests call it directly)."""

    def __init__(self, service_url: str | None = None, environment: str = "default", *,
                 config: dict | None = None, clock: SceneClock | None = None,
                 rate_hz: float = 10.0, label_hz: float = 2.0, trail_hz: float = 1.0,
                 max_labels: int = 50, max_trails: int = 100, tles: Iterable[TLE] | None = None,
                 numerical_demo: bool = True, viser_port: int = 0, feed: VehicleFeed | None = None,
                 flights: DemoFlights | None = None, plots_url: str = "/plots/") -> None:
        self.service_url = service_url.rstrip("/") if service_url else None
        self.environment = environment
        self.config = config
        self.rotation_model = (config or {}).get("rotation", "iau2006")
        self.ephemeris_source = ((config or {}).get("ephemeris") or {}).get("source",
                                                                            "analytic")
        self.clock = clock or SceneClock()
        self.rate_hz = rate_hz
        self.label_cadence = Cadence(label_hz)
        self.trail_cadence = Cadence(trail_hz)
        self.viser_port_wanted = viser_port
        self.flights = flights
        self.plots_url = plots_url
        if feed is None:
            ws = None
            if self.service_url:
                ws = self.service_url.replace("http", "ws", 1) + f"/v1/scene/{environment}"
            feed = VehicleFeed(ws)
        self.feed = feed
        self._initial_tles = sample_tles() if tles is None else list(tles)
        self._numerical_demo = numerical_demo
        self.server: Any = None                 # the viser server (None until start())
        self.sky: skymod.Sky | None = None
        self.layers = initial_visibility()
        # the layers, in build and update order
        self.camera = CameraLayer(self.target)
        self.bodies = BodiesLayer(self.layers)
        self.vehicles = VehiclesLayer(feed, self.layers, max_labels=max_labels,
                                      max_trails=max_trails)
        self.orbit_layer = OrbitsLayer(self.layers)
        self.controls = ControlsLayer(self)
        self.ticks = 0
        self.last_tick_s = 0.0
        self.tick_time_s = 0.0
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self._lock = threading.RLock()

    @property
    def orbits(self) -> list[SceneOrbit]:
        """The satellites and propagated orbits drawn, in the order they were added."""
        return self.orbit_layer.orbits

    @property
    def follow(self) -> str:
        """The object the camera follows: "(none)", "Earth", a vehicle id or an orbit's name."""
        return self.camera.follow

    def stats(self) -> dict[str, Any]:
        """Counters for monitoring and bench/scene.py (cumulative since start)."""
        return {"ticks": self.ticks, "tick_time_s": self.tick_time_s,
                "vehicle_updates": self.vehicles.updates, "vehicles": len(self.vehicles.ids),
                "feed_messages": self.feed.messages, "feed_states": self.feed.states,
                "feed_connected": self.feed.connected, "orbits": len(self.orbits),
                "clients": len(self.server.get_clients()) if self.server else 0}

    # ------------------------------------------------------------------ life cycle
    @property
    def viser_port(self) -> int | None:
        return self.server.get_port() if self.server is not None else None

    def start(self, loop: bool = True) -> Dashboard:
        import viser
        with contextlib.redirect_stdout(io.StringIO()):   # viser prints its own port's URLs
            self.server = viser.ViserServer(host="127.0.0.1", port=self.viser_port_wanted,
                                            label="envcore", verbose=False)
        # viser can open a public "share" tunnel on a client's request: never (the scene is
        # reached through the service's /dashboard proxy only)
        self.server.request_share_url = _refuse_share_url
        self._fetch_config()
        for layer in (self.camera, self.bodies, self.vehicles, self.orbit_layer, self.controls):
            layer.build(self.server)
        for sat in self._initial_tles:
            self.add_tle(sat)
        if self._numerical_demo and self.orbits:
            try:
                self.add_numerical_from(self.orbits[0])
            except EnvcoreError as exc:
                log.warning("numerical demo orbit: %s", exc)
        self.update()
        self.feed.start()
        if loop:
            self._thread = threading.Thread(target=self._run, name="dashboard-scene",
                                            daemon=True)
            self._thread.start()
        return self

    def stop(self) -> None:
        self._stop.set()
        if self._thread is not None:
            self._thread.join(5.0)
        self.feed.stop()
        if self.server is not None:
            self.server.stop()

    def _run(self) -> None:
        period = 1.0 / self.rate_hz
        next_t = time.monotonic()
        while not self._stop.is_set():
            try:
                if self.config is None:
                    self._fetch_config()
                self.update()
            except Exception:  # noqa: BLE001 - one bad tick must not stop the scene
                log.exception("dashboard tick failed")
            next_t += period
            delay = next_t - time.monotonic()
            if delay < 0:
                next_t = time.monotonic()
                delay = 0.0
            self._stop.wait(delay)

    def _fetch_config(self) -> None:
        if self.config is not None or not self.service_url:
            return
        try:
            with urllib.request.urlopen(
                    f"{self.service_url}/v1/environments/{self.environment}", timeout=2) as r:
                self.config = json.loads(r.read())
        except Exception as exc:  # noqa: BLE001 - the service may not be up yet: retried each tick
            log.debug("environment %r not fetched yet: %s", self.environment, exc)
            return
        self.rotation_model = self.config.get("rotation", self.rotation_model)
        self.ephemeris_source = (self.config.get("ephemeris") or {}).get(
            "source", self.ephemeris_source)

    # ------------------------------------------------------------------ orbits
    def add_tle(self, sat: TLE) -> TLEOrbit:
        with self._lock:
            orbit = self.orbit_layer.add_tle(sat)
            self._refresh_follow_options()
            return orbit

    def add_tle_text(self, text: str) -> list[TLEOrbit]:
        return [self.add_tle(s) for s in read_tle_text(text)]

    def add_numerical_from(self, orbit: SceneOrbit, gravity: str = "j2") -> NumericalOrbit:
        """Propagate numerically from another orbit's GCRS state at the scene's epoch."""
        t = self.clock.now()
        r0 = orbit.positions(t)
        v0 = (orbit.positions(t + 0.5) - orbit.positions(t - 0.5))
        if not np.all(np.isfinite(r0)) or not np.all(np.isfinite(v0)):
            raise EnvcoreError(f"{orbit.name} has no state at {t.iso(0)}")

        def reseed(te: Epoch, _o: SceneOrbit = orbit) -> tuple[np.ndarray, np.ndarray]:
            return _o.positions(te), _o.positions(te + 0.5) - _o.positions(te - 0.5)
        return self.add_numerical(f"{orbit.name} (numerical)", r0, v0, t, gravity=gravity,
                                  color=orbit.color, reseed=reseed)

    def add_numerical(self, name: str, r0_gcrs_m: ArrayLike, v0_gcrs_m_s: ArrayLike,
                      t0: Epoch | str | float, *, gravity: str = "j2",
                      color: tuple[int, int, int] | None = None, reseed: Reseed | None = None
                      ) -> NumericalOrbit:
        t0 = t0 if isinstance(t0, Epoch) else Epoch(t0)
        with self._lock:
            orbit = self.orbit_layer.add_numerical(name, r0_gcrs_m, v0_gcrs_m_s, t0,
                                                   gravity=gravity, color=color, reseed=reseed)
            self._refresh_follow_options()
            return orbit

    # ------------------------------------------------------------------ the tick
    def update(self, now_unix: float | None = None) -> dict:
        """One tick; returns timings. ``now_unix`` overrides the wall clock (for staleness)."""
        t_start = time.perf_counter()
        now_unix = time.time() if now_unix is None else now_unix
        with self._lock:
            t = self.clock.now()
            self.sky = sky = skymod.sky_at(t, self.rotation_model, self.ephemeris_source)
            mono = time.monotonic()
            tick = Tick(epoch=t, sky=sky, now_unix_s=now_unix, generation=self.clock.generation,
                        label_due=self.label_cadence.due(mono),
                        trail_due=self.trail_cadence.due(mono), follow=self.follow)
            with self.server.atomic():
                self.bodies.update(tick)
                self.orbit_layer.update(tick)
                if self.vehicles.update(tick):
                    self._refresh_follow_options()
                if tick.trail_due:
                    self.trail_cadence.done(mono)
                self.controls.update(tick)
                self.camera.update(tick)
            if tick.label_due:
                self.label_cadence.done(mono)
            self.ticks += 1
        self.last_tick_s = time.perf_counter() - t_start
        self.tick_time_s += self.last_tick_s
        return {"tick_s": self.last_tick_s}

    # ------------------------------------------------------------------ view
    def target(self, name: str) -> np.ndarray | None:
        """Where the object ``name`` is drawn (world, scene units); None if it is not."""
        if name == "Earth":
            return np.zeros(3)
        p = self.vehicles.world_position(name, self.sky) if self.sky is not None else None
        if p is not None:
            return p
        return self.orbit_layer.position(name)

    def set_follow(self, name: str) -> None:
        self.camera.set_follow(name)

    def set_layer(self, name: str, on: bool) -> None:
        """Show or hide one of the panel's toggles (:data:`web.scene.layer.LAYERS`)."""
        self.layers[name] = bool(on)
        for layer in (self.bodies, self.vehicles, self.orbit_layer):
            layer.set_visible(name, on)

    def _refresh_follow_options(self) -> None:
        self.controls.offer_follow(["(none)", "Earth"] + list(self.vehicles.ids)
                                   + [o.name for o in self.orbits])


def _refuse_share_url(*_args: object, **_kwargs: object) -> None:
    log.warning("a dashboard client asked for a viser share URL: refused (the dashboard is "
                "served through the service's /dashboard proxy only)")
    return None
