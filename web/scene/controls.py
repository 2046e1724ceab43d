"""The controls: viser's GUI panel (docked right) of the dashboard.

Folders: "Time" (play/pause, time warp, jump to now, go to an epoch), "View" (follow, the
layers' toggles), "Satellites" (add a TLE, propagate one numerically), "Vehicles" (the scene
stream's state, the demo flight), "Legend" (what the colours and distances mean, the Sun and
Moon of the moment). The panel acts on the :class:`~web.scene.dashboard.Dashboard` it is given
and shows its state; its texts are re-sent only when they changed.
"""
from __future__ import annotations

import logging
from typing import TYPE_CHECKING, Any

from envcore import Epoch
from envcore.errors import EnvcoreError

from .. import sky as skymod
from .camera import NOBODY
from .layer import LAYERS, Tick

if TYPE_CHECKING:
    from .dashboard import Dashboard

log = logging.getLogger("envcore.web")

WARPS = {"paused": 0.0, "1x": 1.0, "10x": 10.0, "60x": 60.0, "600x": 600.0, "3600x": 3600.0,
         "-600x": -600.0}
NO_CHOICE = "(choose)"

LEGEND = f"""**Legend**
- World axes: GCRS; the Earth turns with the environment's rotation model (ITRS).
- Sun (yellow) and Moon (grey) in their true directions; **distances compressed**: Sun drawn at
  {skymod.SUN_DRAW_DISTANCE * 1000:,.0f} km (true 1 AU = 149.6 million km), Moon at
  {skymod.MOON_DRAW_DISTANCE * 1000:,.0f} km (true ~384,400 km), radius x2. Sunlight is parallel
  from the Sun's direction: the Moon's lit side is its true phase.
- Orbits at true scale (1 unit = 1000 km). TLE satellites: SGP4; dashed colours: numerical.
- Vehicles: orange = live, grey = stale (silent > the service's stale time), dark = ended.
"""


class ControlsLayer:
    def __init__(self, dashboard: Dashboard):
        self.d = dashboard
        self.handles: list = []           # the panel's top-level elements (for remove())
        # viser GUI handles (None until build())
        self.time_md: Any = None
        self.play_btn: Any = None
        self.warp_dd: Any = None
        self.epoch_text: Any = None
        self.follow_dd: Any = None
        self.tle_text: Any = None
        self.num_dd: Any = None
        self.vehicles_md: Any = None
        self.flights_md: Any = None
        self.sky_md: Any = None
        self.layer_boxes: dict[str, Any] = {}
        self._time_text = ""
        self._vehicles_text: str | None = None
        self._flights_text: str | None = None
        self._sky_text: str | None = None

    def build(self, server: Any) -> None:
        d = self.d
        gui = server.gui
        gui.configure_theme(dark_mode=True, show_logo=False, show_share_button=False,
                            control_width="medium")
        panel = getattr(gui, "main_panel", None)
        if panel is not None and hasattr(panel, "dock_right"):
            panel.dock_right()
        self.time_md = gui.add_markdown("**UTC** -")
        self.handles.append(self.time_md)
        with self._folder(gui, "Time"):
            self.play_btn = gui.add_button("Pause", icon=None)
            self.play_btn.on_click(lambda _: self._toggle_play())
            self.warp_dd = gui.add_dropdown("Time warp", list(k for k in WARPS if k != "paused"),
                                            initial_value="1x")
            self.warp_dd.on_update(lambda _: d.clock.set_warp(WARPS[self.warp_dd.value]))
            now_btn = gui.add_button("Jump to now")
            now_btn.on_click(lambda _: d.clock.jump_to_now())
            self.epoch_text = gui.add_text("Epoch (UTC)", "")
            go_btn = gui.add_button("Go to epoch")
            go_btn.on_click(lambda ev: self._go_to_epoch(ev))
        with self._folder(gui, "View"):
            self.follow_dd = gui.add_dropdown("Follow", [NOBODY, "Earth"], initial_value=NOBODY)
            self.follow_dd.on_update(lambda _: d.set_follow(self.follow_dd.value))
            for name in LAYERS:
                box = gui.add_checkbox(name, d.layers[name])
                box.on_update(lambda _, n=name: d.set_layer(n, self.layer_boxes[n].value))
                self.layer_boxes[name] = box
        with self._folder(gui, "Satellites", expand_by_default=False):
            self.tle_text = gui.add_text("TLE (2 or 3 lines)", "", multiline=True)
            add_btn = gui.add_button("Add TLE")
            add_btn.on_click(lambda ev: self._add_tle(ev))
            self.num_dd = gui.add_dropdown("Propagate", [NO_CHOICE], initial_value=NO_CHOICE)
            prop_btn = gui.add_button("Propagate numerically (J2)")
            prop_btn.on_click(lambda ev: self._propagate(ev))
        with self._folder(gui, "Vehicles"):
            self.vehicles_md = gui.add_markdown("no vehicle yet")
            if d.flights is not None:
                fly_btn = gui.add_button("Fly J246 now")
                fly_btn.on_click(lambda _: d.flights.trigger())
                self.flights_md = gui.add_markdown("")
        with self._folder(gui, "Legend", expand_by_default=False):
            gui.add_markdown(LEGEND)
            self.sky_md = gui.add_markdown("")
        self.handles.append(gui.add_markdown(f"[Plots page]({d.plots_url}) · [API docs](/docs)"))

    def _folder(self, gui: Any, title: str, **kwargs: Any) -> Any:
        folder = gui.add_folder(title, **kwargs)
        self.handles.append(folder)
        return folder

    # ------------------------------------------------------------------ actions
    def _toggle_play(self) -> None:
        clock = self.d.clock
        if clock.playing:
            clock.pause()
            self.play_btn.label = "Play"
        else:
            clock.play()
            self.play_btn.label = "Pause"

    def _notify(self, ev: Any, title: str, body: str, color: str = "red") -> None:
        client = getattr(ev, "client", None)
        if client is not None:
            client.add_notification(title, body, auto_close_seconds=8.0, color=color)
        else:
            log.warning("%s: %s", title, body)

    def _go_to_epoch(self, ev: Any) -> None:
        text = self.epoch_text.value.strip()
        try:
            self.d.clock.set(Epoch(text))
        except (EnvcoreError, ValueError, TypeError) as exc:
            self._notify(ev, "Bad epoch", f"{text!r}: {exc}")

    def _add_tle(self, ev: Any) -> None:
        try:
            added = self.d.add_tle_text(self.tle_text.value)
        except EnvcoreError as exc:
            self._notify(ev, "TLE not added", str(exc))
            return
        self.tle_text.value = ""
        self._notify(ev, "TLE added", ", ".join(o.name for o in added), color="green")

    def _propagate(self, ev: Any) -> None:
        name = self.num_dd.value
        for orbit in self.d.orbits:
            if orbit.name == name and orbit.kind == "tle":
                try:
                    self.d.add_numerical_from(orbit)
                except EnvcoreError as exc:
                    self._notify(ev, "Not propagated", str(exc))
                return
        self._notify(ev, "Not propagated", "choose a TLE satellite first")

    def offer_follow(self, names: list[str]) -> None:
        """The follow list becomes ``names`` (duplicates dropped); if the followed object left
        it, nothing is followed."""
        dd = self.follow_dd
        if dd is None:
            return
        uniq = list(dict.fromkeys(names))
        if tuple(uniq) != tuple(dd.options):
            dd.options = uniq
            if self.d.follow not in uniq:
                self.d.set_follow(NOBODY)
                dd.value = NOBODY

    # ------------------------------------------------------------------ the tick
    def update(self, tick: Tick) -> None:
        d = self.d
        clock = d.clock
        text = f"**UTC** {tick.epoch.iso(0)}" + ("" if clock.playing else "  (paused)") + \
            f"  ·  warp {clock.warp:g}x"
        if text != self._time_text:
            self.time_md.content = text
            self._time_text = text
        if not tick.label_due:
            return
        feed = d.feed
        tracks = feed.snapshot()
        counts = {"live": 0, "stale": 0, "ended": 0}
        for tr in tracks:
            counts[feed.status(tr, tick.now_unix_s)] += 1
        conn = "connected" if feed.connected else (
            "not connected" + (f" ({feed.error})" if feed.error else ""))
        md = (f"scene stream `{d.environment}`: {conn}  \n"
              f"{counts['live']} live, {counts['stale']} stale, {counts['ended']} ended"
              + (f"  \nlabels: {len(d.vehicles.labelled)} of {len(tracks)}"
                 if len(tracks) > d.vehicles.max_labels else ""))
        if md != self._vehicles_text:
            self.vehicles_md.content = md
            self._vehicles_text = md
        if d.flights is not None:
            st = d.flights.status_text()
            if st != self._flights_text:
                self.flights_md.content = st
                self._flights_text = st
        sky = tick.sky
        lat, lon = sky.subsolar_point_deg()
        sm = (f"Sub-solar point {lat:+.1f} deg, {lon:+.1f} deg  \nMoon phase angle "
              f"{sky.moon_phase_angle_deg:.0f} deg, {100 * sky.moon_illuminated_fraction:.0f} % "
              f"lit  \nrotation `{d.rotation_model}`, ephemeris `{d.ephemeris_source}`")
        if sm != self._sky_text:
            self.sky_md.content = sm
            self._sky_text = sm
        names = [NO_CHOICE] + [o.name for o in d.orbits if o.kind == "tle"]
        if tuple(names) != tuple(self.num_dd.options):
            self.num_dd.options = names

    def set_visible(self, name: str, on: bool) -> None:
        """The panel has no toggle of its own."""

    def remove(self) -> None:
        for handle in reversed(self.handles):
            handle.remove()
        self.handles = []
        self.follow_dd = None
