"""The dashboard's 3D scene (viser): Earth, Sun, Moon, orbits and the vehicles of the scene stream.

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
from __future__ import annotations

import json
import logging
import math
import threading
import time
import urllib.request

import numpy as np

from envcore import Epoch
from envcore.errors import EnvcoreError

from . import meshes, sky as skymod
from .clock import SceneClock
from .feed import VehicleFeed, describe
from .meshes import SCALE_M
from .orbits import PALETTE, NumericalOrbit, TLEOrbit, read_tle_text, sample_tles

log = logging.getLogger("envcore.web")

WARPS = {"paused": 0.0, "1x": 1.0, "10x": 10.0, "60x": 60.0, "600x": 600.0, "3600x": 3600.0,
         "-600x": -600.0}
COLOR_LIVE = (255, 90, 40)
COLOR_STALE = (150, 150, 150)
COLOR_ENDED = (90, 90, 120)
_STATUS_COLOR = {"live": COLOR_LIVE, "stale": COLOR_STALE, "ended": COLOR_ENDED}
LAYERS = ("Earth", "Sun & Moon", "TLE satellites", "Propagated orbits", "Vehicles", "Trails",
          "Labels", "Axes")

LEGEND = f"""**Legend**
- World axes: GCRS; the Earth turns with the environment's rotation model (ITRS).
- Sun (yellow) and Moon (grey) in their true directions; **distances compressed**: Sun drawn at
  {skymod.SUN_DRAW_DISTANCE * 1000:,.0f} km (true 1 AU = 149.6 million km), Moon at
  {skymod.MOON_DRAW_DISTANCE * 1000:,.0f} km (true ~384,400 km), radius x2. Sunlight is parallel
  from the Sun's direction: the Moon's lit side is its true phase.
- Orbits at true scale (1 unit = 1000 km). TLE satellites: SGP4; dashed colours: numerical.
- Vehicles: orange = live, grey = stale (silent > the service's stale time), dark = ended.
"""


def _rgb(c):
    return tuple(int(x) for x in c)


class Dashboard:
    """The scene, its controls and its update loop. ``start()`` runs viser on 127.0.0.1 and
    the tick thread; ``update()`` is one tick (tests call it directly)."""

    def __init__(self, service_url: str | None = None, environment: str = "default", *,
                 config: dict | None = None, clock: SceneClock | None = None,
                 rate_hz: float = 10.0, label_hz: float = 2.0, trail_hz: float = 1.0,
                 max_labels: int = 50, max_trails: int = 100, tles=None,
                 numerical_demo: bool = True, viser_port: int = 0, feed: VehicleFeed | None = None,
                 flights=None, plots_url: str = "/plots/"):
        self.service_url = service_url.rstrip("/") if service_url else None
        self.environment = environment
        self.config = config
        self.rotation_model = (config or {}).get("rotation", "iau2006")
        self.ephemeris_source = ((config or {}).get("ephemeris") or {}).get("source",
                                                                            "analytic")
        self.clock = clock or SceneClock()
        self.rate_hz, self.label_hz, self.trail_hz = rate_hz, label_hz, trail_hz
        self.max_labels, self.max_trails = max_labels, max_trails
        self.viser_port_wanted = viser_port
        self.flights = flights
        self.plots_url = plots_url
        if feed is None:
            ws = None
            if self.service_url:
                ws = self.service_url.replace("http", "ws", 1) + f"/v1/scene/{environment}"
            feed = VehicleFeed(ws)
        self.feed = feed
        self.orbits: list = []
        self._initial_tles = sample_tles() if tles is None else list(tles)
        self._numerical_demo = numerical_demo
        self.server = None
        self.sky = None
        self.follow = "(none)"
        self.layers = {name: name not in ("Axes",) for name in LAYERS}
        self.ticks = 0
        self.vehicle_updates = 0
        self.last_tick_s = 0.0
        self.tick_time_s = 0.0
        self.vehicle_ids: list[str] = []
        self.vehicle_index: dict[str, int] = {}
        self.vehicle_markers = None
        self.label_slots: list = []
        self.labelled: list[str] = []
        self.trails = None
        self._trail_count = -1
        self._trail_version = -1
        self._feed_version = -1
        self._colors_key = None
        self._last_label_t = 0.0
        self._last_trail_t = 0.0
        self._last_sun = None
        self._last_moon = None
        self._time_text = ""
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self._lock = threading.RLock()
        self._follow_offset: dict[int, np.ndarray] = {}

    def stats(self) -> dict:
        """Counters for monitoring and bench/scene.py (cumulative since start)."""
        return {"ticks": self.ticks, "tick_time_s": self.tick_time_s,
                "vehicle_updates": self.vehicle_updates, "vehicles": len(self.vehicle_ids),
                "feed_messages": self.feed.messages, "feed_states": self.feed.states,
                "feed_connected": self.feed.connected, "orbits": len(self.orbits),
                "clients": len(self.server.get_clients()) if self.server else 0}

    # ------------------------------------------------------------------ life cycle
    @property
    def viser_port(self) -> int | None:
        return self.server.get_port() if self.server is not None else None

    def start(self, loop: bool = True) -> "Dashboard":
        import contextlib
        import io

        import viser
        with contextlib.redirect_stdout(io.StringIO()):   # viser prints its own port's URLs
            self.server = viser.ViserServer(host="127.0.0.1", port=self.viser_port_wanted,
                                            label="envcore", verbose=False)
        # viser can open a public "share" tunnel on a client's request: never (the scene is
        # reached through the service's /dashboard proxy only, shared/notes/viser.md)
        self.server.request_share_url = _refuse_share_url
        self._fetch_config()
        self._build_scene()
        self._build_gui()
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
        except Exception:  # noqa: BLE001 - the service may not be up yet: retried each tick
            return
        self.rotation_model = self.config.get("rotation", self.rotation_model)
        self.ephemeris_source = (self.config.get("ephemeris") or {}).get(
            "source", self.ephemeris_source)

    # ------------------------------------------------------------------ scene
    def _build_scene(self) -> None:
        sc = self.server.scene
        sc.set_up_direction("+z")
        sc.configure_default_lights(enabled=False)
        sc.configure_environment_map(hdri=None)
        sc.set_background_image(np.full((4, 4, 3), 4, np.uint8))
        self.server.initial_camera.position = (27.0, -19.0, 10.0)
        self.server.initial_camera.look_at = (0.0, 0.0, 0.0)
        self.server.initial_camera.up = (0.0, 0.0, 1.0)
        try:
            self.server.initial_camera.far = 5000.0
            self.server.initial_camera.near = 0.01
        except AttributeError:
            pass
        self.gcrs_axes = sc.add_frame("/gcrs_axes", axes_length=10.0, axes_radius=0.03,
                                      visible=self.layers["Axes"])
        self.ecef = sc.add_frame("/ecef", show_axes=False)
        self.earth = sc.add_mesh_trimesh("/ecef/earth", meshes.earth_mesh(),
                                         cast_shadow=False, receive_shadow=False)
        self.ecef_axes = sc.add_frame("/ecef/axes", axes_length=9.0, axes_radius=0.04,
                                      visible=self.layers["Axes"])
        self.vehicles_node = sc.add_frame("/ecef/vehicles", show_axes=False)
        self.labels_node = sc.add_frame("/ecef/vehicles/labels", show_axes=False)
        self.trails_node = sc.add_frame("/ecef/trails", show_axes=False)
        self.sunlight = sc.add_light_directional("/sunlight", intensity=4.0, cast_shadow=False)
        self.ambient = sc.add_light_ambient("/ambient", intensity=0.12)
        self.sun = sc.add_mesh_trimesh("/sun", meshes.sun_mesh(skymod.SUN_DRAW_RADIUS),
                                       cast_shadow=False, receive_shadow=False)
        self.moon = sc.add_icosphere("/moon", radius=skymod.MOON_DRAW_RADIUS,
                                     color=(205, 205, 200), subdivisions=4, cast_shadow=False,
                                     receive_shadow=False)
        self.orbits_node = sc.add_frame("/orbits", show_axes=False)
        self.tle_node = sc.add_frame("/orbits/tle", show_axes=False)
        self.num_node = sc.add_frame("/orbits/numerical", show_axes=False)
        self._marker_v, self._marker_f = meshes.octahedron(0.12)

    # ------------------------------------------------------------------ orbits
    def add_tle(self, sat) -> TLEOrbit:
        with self._lock:
            orbit = TLEOrbit(sat, PALETTE[len(self.orbits) % len(PALETTE)])
            self._add_orbit(orbit)
            return orbit

    def add_tle_text(self, text: str) -> list:
        return [self.add_tle(s) for s in read_tle_text(text)]

    def add_numerical_from(self, orbit, gravity: str = "j2") -> NumericalOrbit:
        """Propagate numerically from another orbit's GCRS state at the scene's epoch."""
        t = self.clock.now()
        r0 = orbit.positions(t)
        v0 = (orbit.positions(t + 0.5) - orbit.positions(t - 0.5))
        if not np.all(np.isfinite(r0)) or not np.all(np.isfinite(v0)):
            raise EnvcoreError(f"{orbit.name} has no state at {t.iso(0)}")
        def reseed(te, _o=orbit):
            return _o.positions(te), _o.positions(te + 0.5) - _o.positions(te - 0.5)
        return self.add_numerical(f"{orbit.name} (numerical)", r0, v0, t, gravity=gravity,
                                  color=orbit.color, reseed=reseed)

    def add_numerical(self, name, r0_gcrs_m, v0_gcrs_m_s, t0, *, gravity: str = "j2",
                      color=None, reseed=None) -> NumericalOrbit:
        t0 = t0 if isinstance(t0, Epoch) else Epoch(t0)
        with self._lock:
            orbit = NumericalOrbit(name, r0_gcrs_m, v0_gcrs_m_s, t0,
                                   color or PALETTE[len(self.orbits) % len(PALETTE)],
                                   gravity=gravity, reseed=reseed)
            self._add_orbit(orbit)
            return orbit

    def _add_orbit(self, orbit) -> None:
        sc = self.server.scene
        i = len(self.orbits)
        group = "tle" if orbit.kind == "tle" else "numerical"
        base = f"/orbits/{group}/{i}"
        radius = 0.15 if orbit.kind == "tle" else 0.1
        color = orbit.color if orbit.kind == "tle" else tuple(
            int(0.6 * c + 0.4 * 255) for c in orbit.color)
        orbit.extra["marker"] = sc.add_icosphere(f"{base}/marker", radius=radius, color=color,
                                                 subdivisions=2, cast_shadow=False,
                                                 receive_shadow=False)
        orbit.extra["label"] = sc.add_label(f"{base}/label", orbit.name, font_screen_scale=0.8,
                                            anchor="bottom-left" if orbit.kind == "tle"
                                            else "top-left",
                                            visible=self.layers["Labels"])
        orbit.extra["line"] = None
        orbit.extra["base"] = base
        orbit.extra["draw_color"] = color
        self.orbits.append(orbit)
        self._refresh_follow_options()

    def _update_orbits(self, t: Epoch) -> None:
        sc = self.server.scene
        gen = self.clock.generation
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
            pts = orbit.line_points(t, gen)
            if pts is not None:
                seg = _polyline_segments(pts / SCALE_M)
                if ex["line"] is not None:
                    ex["line"].remove()
                    ex["line"] = None
                if len(seg):
                    ex["line"] = sc.add_line_segments(
                        f"{ex['base']}/line", seg, colors=ex["draw_color"], thickness=2.0,
                        thickness_units="screen")
            if self._label_due:
                ex["label"].text = self._orbit_label(orbit, t, r if ok else None)
                ex["label"].visible = ok and self.layers["Labels"]

    def _orbit_label(self, orbit, t: Epoch, r) -> str:
        txt = orbit.name
        if r is not None:
            from envcore import geodesy
            m = self.sky.gcrs_to_itrs
            alt = float(geodesy.ecef_to_geodetic(m @ r)[2])
            txt += f"  {alt / 1000:,.0f} km"
        if orbit.kind == "tle":
            age = orbit.age_days(t)
            if abs(age) > 14:
                txt += f"  (TLE {orbit.tle.epoch.iso(0)[:10]}, {age:+,.0f} d)"
        else:
            txt += f"  ({orbit.gravity})"
        if r is None:
            txt += "  [no state]"
        return txt

    # ------------------------------------------------------------------ vehicles
    def _update_vehicles(self, now_unix: float) -> None:
        feed = self.feed
        changed_set = feed.prune(now_unix)
        tracks = feed.snapshot()
        tracks.sort(key=lambda tr: tr.id)
        ids = [tr.id for tr in tracks]
        sc = self.server.scene
        statuses = [feed.status(tr, now_unix) for tr in tracks]
        if ids != self.vehicle_ids or changed_set:
            self.vehicle_ids = ids
            self.vehicle_index = {vid: i for i, vid in enumerate(ids)}
            if self.vehicle_markers is not None:
                self.vehicle_markers.remove()
                self.vehicle_markers = None
            self._feed_version = -1
            self._colors_key = None
            self._refresh_follow_options()
        if not tracks:
            self._hide_labels(0)
            return
        pos = np.array([tr.r_ecef_m for tr in tracks], np.float32) / SCALE_M
        colors = np.array([_STATUS_COLOR[s] for s in statuses], np.uint8)
        if self.vehicle_markers is None:
            n = len(tracks)
            self.vehicle_markers = sc.add_batched_meshes_simple(
                "/ecef/vehicles/markers", self._marker_v, self._marker_f,
                batched_wxyzs=np.tile(np.array([1.0, 0, 0, 0], np.float32), (n, 1)),
                batched_positions=pos, batched_colors=colors, cast_shadow=False,
                receive_shadow=False, lod="off")
            self._feed_version = feed.version
            self._colors_key = tuple(statuses)
            self.vehicle_updates += 1
        else:
            if feed.version != self._feed_version:
                self.vehicle_markers.batched_positions = pos
                self._feed_version = feed.version
                self.vehicle_updates += 1
            key = tuple(statuses)
            if key != self._colors_key:
                self.vehicle_markers.batched_colors = colors
                self._colors_key = key
        self._update_labels(tracks, statuses, pos)

    def _choose_labelled(self, tracks, statuses) -> list[int]:
        order = sorted(range(len(tracks)), key=lambda i: (
            tracks[i].id != self.follow, statuses[i] != "live", -tracks[i].received_unix_s))
        return order[: self.max_labels]

    def _update_labels(self, tracks, statuses, pos) -> None:
        sc = self.server.scene
        chosen = self._choose_labelled(tracks, statuses)
        ids = [tracks[i].id for i in chosen]
        relabel = ids != self.labelled
        while len(self.label_slots) < len(chosen):
            k = len(self.label_slots)
            self.label_slots.append(sc.add_label(
                f"/ecef/vehicles/labels/{k}", "", font_screen_scale=0.8, anchor="bottom-left",
                visible=False))
        for slot, i in zip(self.label_slots, chosen):
            tr = tracks[i]
            slot.position = tuple(float(c) for c in pos[i])
            if relabel or self._label_due:
                slot.text = describe(tr, statuses[i])
                slot.visible = True
        self._hide_labels(len(chosen))
        self.labelled = ids

    def _hide_labels(self, start: int) -> None:
        for slot in self.label_slots[start:]:
            if slot.visible:
                slot.visible = False
        if start == 0:
            self.labelled = []

    def _update_trails(self, now_unix: float) -> None:
        """Every trail in one line-segments node, sent only when the feed changed; the
        segment array is padded (zero-length segments) to a power-of-two capacity so that a
        growing trail updates the node instead of re-creating it."""
        if not self.layers["Trails"] or self.feed.version == self._trail_version:
            return
        self._trail_version = self.feed.version
        tracks = self.feed.snapshot()
        tracks.sort(key=lambda tr: (tr.id != self.follow, -tr.received_unix_s))
        segs, cols = [], []
        for tr in tracks[: self.max_trails]:
            pts = [p for _, p in tr.trail]
            if not pts or np.linalg.norm(pts[-1] - tr.r_ecef_m) > 0:
                pts.append(tr.r_ecef_m)
            if len(pts) < 2:
                continue
            a = np.asarray(pts, np.float32) / SCALE_M
            s = np.stack([a[:-1], a[1:]], 1)
            segs.append(s)
            c = np.array(_STATUS_COLOR[self.feed.status(tr, now_unix)], np.uint8)
            cols.append(np.broadcast_to(c, s.shape))
        if not segs:
            if self.trails is not None:
                self.trails.remove()
                self.trails = None
                self._trail_count = -1
            return
        seg = np.concatenate(segs)
        col = np.concatenate(cols)
        cap = max(256, 1 << int(np.ceil(np.log2(len(seg)))))
        pad = cap - len(seg)
        if pad:
            seg = np.concatenate([seg, np.broadcast_to(seg[-1:, 1:2], (pad, 2, 3))])
            col = np.concatenate([col, np.broadcast_to(col[-1:], (pad, 2, 3))])
        seg = np.ascontiguousarray(seg, np.float32)
        col = np.ascontiguousarray(col, np.uint8)
        if self.trails is not None and cap == self._trail_count:
            self.trails.points = seg
            self.trails.colors = col
        else:
            if self.trails is not None:
                self.trails.remove()
            self.trails = self.server.scene.add_line_segments(
                "/ecef/trails/all", seg, colors=col, thickness=2.0, thickness_units="screen")
            self._trail_count = cap

    # ------------------------------------------------------------------ the tick
    def update(self, now_unix: float | None = None) -> dict:
        """One tick; returns timings. ``now_unix`` overrides the wall clock (for staleness)."""
        t_start = time.perf_counter()
        now_unix = time.time() if now_unix is None else now_unix
        with self._lock:
            t = self.clock.now()
            self.sky = sky = skymod.sky_at(t, self.rotation_model, self.ephemeris_source)
            mono = time.monotonic()
            self._label_due = mono - self._last_label_t >= 1.0 / self.label_hz
            trail_due = mono - self._last_trail_t >= 1.0 / self.trail_hz
            with self.server.atomic():
                self.ecef.wxyz = sky.ecef_wxyz
                self._update_sun_moon(sky)
                self._update_orbits(t)
                self._update_vehicles(now_unix)
                if trail_due:
                    self._update_trails(now_unix)
                    self._last_trail_t = mono
                self._update_gui(t, now_unix)
                self._update_follow()
            if self._label_due:
                self._last_label_t = mono
            self.ticks += 1
        self.last_tick_s = time.perf_counter() - t_start
        self.tick_time_s += self.last_tick_s
        return {"tick_s": self.last_tick_s}

    def _update_sun_moon(self, sky) -> None:
        if self._last_sun is None or np.dot(self._last_sun, sky.sun_dir) < math.cos(1e-4):
            p = tuple(float(c) for c in sky.sun_position)
            self.sun.position = p
            self.sunlight.position = p
            self._last_sun = sky.sun_dir
        if self._last_moon is None or np.dot(self._last_moon, sky.moon_dir) < math.cos(1e-4):
            self.moon.position = tuple(float(c) for c in sky.moon_position)
            self._last_moon = sky.moon_dir

    # ------------------------------------------------------------------ follow
    def _target(self, name: str):
        if name == "Earth":
            return np.zeros(3)
        if name in self.vehicle_index:
            tr = self.feed.tracks.get(name)
            if tr is not None:
                return self.sky.ecef_to_world(tr.r_ecef_m)
        for orbit in self.orbits:
            if orbit.name == name:
                return orbit.extra.get("position")
        return None

    def _update_follow(self) -> None:
        if self.follow == "(none)" or self.server is None:
            return
        p = self._target(self.follow)
        if p is None:
            return
        p = np.asarray(p, float)
        for cid, client in self.server.get_clients().items():
            cam = client.camera
            try:
                offset = self._follow_offset.get(cid)
                if offset is None:
                    if self.follow == "Earth" or np.linalg.norm(p) == 0:
                        offset = np.asarray(cam.position) - np.asarray(cam.look_at)
                        n = np.linalg.norm(offset)
                        offset = offset / n * 30.0 if n > 0 else np.array([30.0, 0, 0])
                    else:
                        # above the object, looking down past it at the limb: radial out,
                        # tilted east and north so the ground track shows
                        up = p / np.linalg.norm(p)
                        east = np.cross([0.0, 0.0, 1.0], up)
                        east = east / np.linalg.norm(east) if np.linalg.norm(east) else \
                            np.array([1.0, 0, 0])
                        north = np.cross(up, east)
                        d = up + 0.6 * east + 0.4 * north
                        offset = d / np.linalg.norm(d) * 5.0
                else:
                    offset = np.asarray(cam.position) - self._follow_offset_target[cid]
                with client.atomic():
                    cam.look_at = tuple(p)
                    cam.position = tuple(p + offset)
                self._follow_offset[cid] = offset
                self._follow_offset_target[cid] = p
            except Exception:  # noqa: BLE001 - a client that just left
                continue

    def set_follow(self, name: str) -> None:
        self.follow = name
        self._follow_offset = {}
        self._follow_offset_target = {}

    def _refresh_follow_options(self) -> None:
        dd = getattr(self, "follow_dd", None)
        if dd is None:
            return
        opts = ["(none)", "Earth"] + list(self.vehicle_ids) + [o.name for o in self.orbits]
        seen, uniq = set(), []
        for o in opts:
            if o not in seen:
                seen.add(o)
                uniq.append(o)
        if tuple(uniq) != tuple(dd.options):
            dd.options = uniq
            if self.follow not in uniq:
                self.set_follow("(none)")
                dd.value = "(none)"

    # ------------------------------------------------------------------ GUI
    def _build_gui(self) -> None:
        gui = self.server.gui
        gui.configure_theme(dark_mode=True, show_logo=False, show_share_button=False,
                            control_width="medium")
        panel = getattr(gui, "main_panel", None)
        if panel is not None and hasattr(panel, "dock_right"):
            panel.dock_right()
        self._follow_offset_target = {}
        self.time_md = gui.add_markdown("**UTC** -")
        with gui.add_folder("Time"):
            self.play_btn = gui.add_button("Pause", icon=None)
            self.play_btn.on_click(lambda _: self._toggle_play())
            self.warp_dd = gui.add_dropdown("Time warp", list(k for k in WARPS if k != "paused"),
                                            initial_value="1x")
            self.warp_dd.on_update(lambda _: self.clock.set_warp(WARPS[self.warp_dd.value]))
            now_btn = gui.add_button("Jump to now")
            now_btn.on_click(lambda _: self.clock.jump_to_now())
            self.epoch_text = gui.add_text("Epoch (UTC)", "")
            go_btn = gui.add_button("Go to epoch")
            go_btn.on_click(lambda ev: self._go_to_epoch(ev))
        with gui.add_folder("View"):
            self.follow_dd = gui.add_dropdown("Follow", ["(none)", "Earth"],
                                              initial_value="(none)")
            self.follow_dd.on_update(lambda _: self.set_follow(self.follow_dd.value))
            self.layer_boxes = {}
            for name in LAYERS:
                box = gui.add_checkbox(name, self.layers[name])
                box.on_update(lambda _, n=name: self.set_layer(n, self.layer_boxes[n].value))
                self.layer_boxes[name] = box
        with gui.add_folder("Satellites", expand_by_default=False):
            self.tle_text = gui.add_text("TLE (2 or 3 lines)", "", multiline=True)
            add_btn = gui.add_button("Add TLE")
            add_btn.on_click(lambda ev: self._gui_add_tle(ev))
            self.num_dd = gui.add_dropdown("Propagate", ["(choose)"], initial_value="(choose)")
            prop_btn = gui.add_button("Propagate numerically (J2)")
            prop_btn.on_click(lambda ev: self._gui_propagate(ev))
        with gui.add_folder("Vehicles"):
            self.vehicles_md = gui.add_markdown("no vehicle yet")
            if self.flights is not None:
                fly_btn = gui.add_button("Fly J246 now")
                fly_btn.on_click(lambda _: self.flights.trigger())
                self.flights_md = gui.add_markdown("")
        with gui.add_folder("Legend", expand_by_default=False):
            gui.add_markdown(LEGEND)
            self.sky_md = gui.add_markdown("")
        gui.add_markdown(f"[Plots page]({self.plots_url}) · [API docs](/docs)")

    def _toggle_play(self) -> None:
        if self.clock.playing:
            self.clock.pause()
            self.play_btn.label = "Play"
        else:
            self.clock.play()
            self.play_btn.label = "Pause"

    def _notify(self, ev, title, body, color="red") -> None:
        client = getattr(ev, "client", None)
        if client is not None:
            client.add_notification(title, body, auto_close_seconds=8.0, color=color)
        else:
            log.warning("%s: %s", title, body)

    def _go_to_epoch(self, ev) -> None:
        text = self.epoch_text.value.strip()
        try:
            self.clock.set(Epoch(text))
        except (EnvcoreError, ValueError, TypeError) as exc:
            self._notify(ev, "Bad epoch", f"{text!r}: {exc}")

    def _gui_add_tle(self, ev) -> None:
        try:
            added = self.add_tle_text(self.tle_text.value)
        except EnvcoreError as exc:
            self._notify(ev, "TLE not added", str(exc))
            return
        self.tle_text.value = ""
        self._notify(ev, "TLE added", ", ".join(o.name for o in added), color="green")

    def _gui_propagate(self, ev) -> None:
        name = self.num_dd.value
        for orbit in self.orbits:
            if orbit.name == name and orbit.kind == "tle":
                try:
                    self.add_numerical_from(orbit)
                except EnvcoreError as exc:
                    self._notify(ev, "Not propagated", str(exc))
                return
        self._notify(ev, "Not propagated", "choose a TLE satellite first")

    def set_layer(self, name: str, on: bool) -> None:
        self.layers[name] = bool(on)
        nodes = {"Earth": [self.earth], "Sun & Moon": [self.sun, self.moon],
                 "TLE satellites": [self.tle_node], "Propagated orbits": [self.num_node],
                 "Vehicles": [self.vehicles_node], "Trails": [self.trails_node],
                 "Axes": [self.gcrs_axes, self.ecef_axes]}
        if name == "Labels":
            self.labels_node.visible = on
            for orbit in self.orbits:
                orbit.extra["label"].visible = on and orbit.extra.get("position") is not None
            return
        for node in nodes.get(name, ()):
            node.visible = on

    def _update_gui(self, t: Epoch, now_unix: float) -> None:
        text = f"**UTC** {t.iso(0)}" + ("" if self.clock.playing else "  (paused)") + \
            f"  ·  warp {self.clock.warp:g}x"
        if text != self._time_text:
            self.time_md.content = text
            self._time_text = text
        if not self._label_due:
            return
        tracks = self.feed.snapshot()
        counts = {"live": 0, "stale": 0, "ended": 0}
        for tr in tracks:
            counts[self.feed.status(tr, now_unix)] += 1
        conn = "connected" if self.feed.connected else (
            "not connected" + (f" ({self.feed.error})" if self.feed.error else ""))
        md = (f"scene stream `{self.environment}`: {conn}  \n"
              f"{counts['live']} live, {counts['stale']} stale, {counts['ended']} ended"
              + (f"  \nlabels: {len(self.labelled)} of {len(tracks)}"
                 if len(tracks) > self.max_labels else ""))
        if md != getattr(self, "_vehicles_md_text", None):
            self.vehicles_md.content = md
            self._vehicles_md_text = md
        if self.flights is not None:
            st = self.flights.status_text()
            if st != getattr(self, "_flights_md_text", None):
                self.flights_md.content = st
                self._flights_md_text = st
        sky = self.sky
        lat, lon = sky.subsolar_point_deg()
        sm = (f"Sub-solar point {lat:+.1f} deg, {lon:+.1f} deg  \nMoon phase angle "
              f"{sky.moon_phase_angle_deg:.0f} deg, {100 * sky.moon_illuminated_fraction:.0f} % "
              f"lit  \nrotation `{self.rotation_model}`, ephemeris `{self.ephemeris_source}`")
        if sm != getattr(self, "_sky_md_text", None):
            self.sky_md.content = sm
            self._sky_md_text = sm
        names = ["(choose)"] + [o.name for o in self.orbits if o.kind == "tle"]
        if tuple(names) != tuple(self.num_dd.options):
            self.num_dd.options = names


def _refuse_share_url(*_args, **_kwargs):
    log.warning("a dashboard client asked for a viser share URL: refused (the dashboard is "
                "served through the service's /dashboard proxy only)")
    return None


def _polyline_segments(pts: np.ndarray) -> np.ndarray:
    """(n, 3) points (NaN where missing) -> (m, 2, 3) segments between finite neighbours."""
    ok = np.all(np.isfinite(pts), axis=1)
    keep = ok[:-1] & ok[1:]
    return np.stack([pts[:-1][keep], pts[1:][keep]], 1).astype(np.float32)
