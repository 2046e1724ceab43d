"""The dashboard's scene checked without a browser: viser's handles hold what was sent, and
that must be the environment's geometry and the vehicles' published states."""
import csv
import time
from pathlib import Path

import numpy as np
import pytest

from envcore import Environment, Epoch, rotation
from envcore.orbits import tle as tlemod

pytest.importorskip("viser")

from web import meshes  # noqa: E402
from web import sky as skymod
from web.clock import SceneClock  # noqa: E402
from web.feed import VehicleFeed  # noqa: E402
from web.meshes import SCALE_M  # noqa: E402

T0 = "2024-01-25T17:54:00Z"     # as in conftest.py

REF = Path(__file__).parents[1] / "reference"


def _unit(v):
    v = np.asarray(v, float)
    return v / np.linalg.norm(v)


def _angle(a, b) -> float:
    return float(np.arccos(np.clip(np.dot(_unit(a), _unit(b)), -1, 1)))


# ------------------------------------------------------------------------------ geometry
def test_sun_moon_and_light_are_at_the_environments_directions(scene):
    scene.update()
    env = Environment()
    s = env.at(Epoch(T0), np.array([7.0e6, 0.0, 0.0]), include=("ephemeris",))
    # viser keeps (and sends) positions as float32: 6e-8 relative per component, so the
    # directions agree to a few 1e-8 rad; 3e-7 rad (0.06 arcsec) bounds that with margin
    assert _angle(scene.bodies.sun.position, s.sun_eci_m) < 3e-7
    assert _angle(scene.bodies.sunlight.position, s.sun_eci_m) < 3e-7
    assert _angle(scene.bodies.moon.position, s.moon_eci_m) < 3e-7
    assert np.linalg.norm(scene.bodies.sun.position) == pytest.approx(skymod.SUN_DRAW_DISTANCE)
    assert np.linalg.norm(scene.bodies.moon.position) == pytest.approx(skymod.MOON_DRAW_DISTANCE)


def test_the_earth_frame_turns_with_the_environments_rotation_model(scene):
    scene.update()
    m = rotation.gcrs_to_itrs_matrix(Epoch(T0), "iau2006")
    r_node = skymod.wxyz_to_matrix(scene.bodies.ecef.wxyz)
    # the node carries ITRS -> GCRS = M^T: 1e-12 is the round-off of the quaternion
    assert np.abs(r_node - m.T).max() < 1e-12
    # a point drawn in /ecef lands where envcore puts it in GCRS
    r_ecef = np.array([1.2e6, -6.1e6, 2.0e6])
    world = r_node @ (r_ecef / SCALE_M)
    assert np.linalg.norm(world * SCALE_M - rotation.itrs_to_gcrs(r_ecef, Epoch(T0))) < 1e-3


def test_sun_moves_with_the_clock(scene):
    scene.update()
    before = np.array(scene.bodies.sun.position)
    scene.clock.set(Epoch(T0) + 86400.0 * 30)
    scene.update()
    # about 30 deg of solar longitude in 30 days (0.9856 deg/day)
    assert np.degrees(_angle(before, scene.bodies.sun.position)) == pytest.approx(29.6, abs=1.0)


@pytest.mark.parametrize("row", list(csv.DictReader(
    ln for ln in (REF / "moon_phases_2024.csv").read_text().splitlines()
    if not ln.startswith("#"))), ids=lambda r: f"{r['phase']}-{r['utc'][:10]}")
def test_moon_phase_at_published_new_and_full_moons(row):
    sky = skymod.sky_at(row["utc"])
    # at the published instant the phase angle is the Moon's ecliptic latitude (<= 5.15 deg)
    # plus the analytic series' error (0.5 arcmin): 5.5 deg bounds both
    if row["phase"] == "full":
        assert sky.moon_phase_angle_deg < 5.5
        assert sky.moon_illuminated_fraction > 0.997
    else:
        assert sky.moon_phase_angle_deg > 174.5
        assert sky.moon_illuminated_fraction < 0.003


def test_earth_texture_sits_on_its_longitudes():
    verts, faces, uv, lat, lon = meshes.ellipsoid_grid(90, 180)
    i = np.argmin(np.abs(lat) + np.abs(lon))                 # lat 0, lon 0
    assert np.allclose(verts[i], [6378137.0, 0.0, 0.0])
    assert np.allclose(uv[i], [0.5, 0.5])
    # the Sahara (23 N, 10 E) is sand, the central Pacific (0, 150 W) is ocean, through the
    # mesh's own UV mapping: red > blue on land, blue dominant (and dark) at sea
    r, g, b = meshes.texture_rgb_at(23.0, 10.0)
    assert r > b + 30
    r, g, b = meshes.texture_rgb_at(0.0, -150.0)
    assert b > 2 * r and b > g and r + g + b < 150
    # Antarctica is white
    assert min(meshes.texture_rgb_at(-85.0, 0.0)) > 180
    # faces point outwards (a counter-clockwise triangle's normal along the radius)
    tri = verts[faces[1000]]
    n = np.cross(tri[1] - tri[0], tri[2] - tri[0])
    assert np.dot(n, tri.mean(0)) > 0


# ------------------------------------------------------------------------------ orbits
def test_tle_markers_are_at_their_sgp4_positions(scene):
    scene.update()
    t = Epoch(T0)
    for orbit in scene.orbits:
        if orbit.kind != "tle":
            continue
        want = np.asarray(tlemod.propagate(orbit.tle, t, frame="gcrs").r_m)[0, 0] / SCALE_M
        assert np.linalg.norm(np.asarray(orbit.extra["marker"].position) - want) < 1e-9
        assert orbit.extra["marker"].visible
        line = orbit.extra["line"].points
        assert line.shape[1:] == (2, 3) and len(line) > 100
        # the orbit line passes through the marker (the middle sample is the scene's epoch)
        d = np.linalg.norm(line.reshape(-1, 3) - want, axis=1).min()
        assert d < 1e-4
    names = [o.name for o in scene.orbits]
    assert "ISS (ZARYA)" in names and "GOES 16" in names
    assert any(o.kind == "numerical" for o in scene.orbits)


def test_geo_satellite_is_geostationary_distance(scene):
    scene.update()
    geo = next(o for o in scene.orbits if o.name == "GOES 16")
    assert np.linalg.norm(geo.extra["marker"].position) == pytest.approx(42.16, abs=0.1)


def test_numerical_orbit_starts_on_its_tle_state(scene):
    scene.update()
    num = next(o for o in scene.orbits if o.kind == "numerical")
    iss = next(o for o in scene.orbits if o.name == "ISS (ZARYA)")
    # same state at the start: the markers coincide to the finite-difference velocity's
    # effect (< 1 m after 0 s)
    assert np.linalg.norm(np.asarray(num.extra["marker"].position)
                          - np.asarray(iss.extra["marker"].position)) * SCALE_M < 1.0
    # 10 minutes later they still agree within 10 km (J2 only vs SGP4's drag and its other
    # terms: measured ~0.5 km after 10 min)
    scene.clock.set(Epoch(T0) + 600.0)
    scene.update()
    gap = np.linalg.norm(np.asarray(num.extra["marker"].position)
                         - np.asarray(iss.extra["marker"].position)) * SCALE_M
    assert gap < 10e3


def test_user_tle_is_added(scene):
    text = """ISS (ZARYA)
1 25544U 98067A   08264.51782528 -.00002182  00000-0 -11606-4 0  2927
2 25544  51.6416 247.4627 0006703 130.5360 325.0288 15.72125391563537"""
    n = len(scene.orbits)
    scene.add_tle_text(text)
    assert len(scene.orbits) == n + 1
    from envcore.errors import InputError
    with pytest.raises(InputError):
        scene.add_tle_text("1 25544U garbage")


# ------------------------------------------------------------------------------ vehicles
def _state(vid, r, v, received, t=1.0):
    return {"id": vid, "r_ecef_m": list(r), "v_ecef_m_s": list(v), "received_unix_s": received,
            "t": t, "seq": 1}


def test_vehicles_are_drawn_at_their_published_states(scene):
    now = time.time()
    states = [_state("A", [6.40e6, 0, 1e5], [0, 100, 1000], now),
              _state("B", [0, 6.5e6, 2e5], [7500, 0, 0], now),
              _state("C", [0, 0, 6.5e6], [0, 10, 0], now)]
    scene.feed.handle({"type": "snapshot", "stale_after_s": 10.0, "server_unix_s": now,
                       "states": states})
    scene.update(now)
    pos = scene.vehicles.markers.batched_positions
    for st in states:
        i = scene.vehicles.index[st["id"]]
        # float32 on the wire: 1e-7 relative of 6.5 units is ~0.6 m
        assert np.allclose(pos[i], np.array(st["r_ecef_m"]) / SCALE_M, rtol=0, atol=2e-6)
    # labels: name, altitude (km) and speed (km/s)
    texts = {s.text.split()[0]: s.text for s in scene.vehicles.label_slots if s.visible}
    assert set(texts) == {"A", "B", "C"}
    from envcore import geodesy
    alt_b = float(geodesy.ecef_to_geodetic(np.array([0, 6.5e6, 2e5]))[2])
    assert f"{alt_b / 1000:.1f} km" in texts["B"] and "7.50 km/s" in texts["B"]
    # a new state moves the marker
    scene.feed.handle({"type": "states", "states": [_state("B", [0, 6.6e6, 2e5], [7500, 0, 0],
                                                           now + 0.1, t=1.1)]})
    scene.update(now + 0.1)
    assert np.allclose(scene.vehicles.markers.batched_positions[scene.vehicles.index["B"]],
                       [0, 6.6, 0.2], atol=2e-6)
    # the trail holds both states
    tr = scene.feed.tracks["B"]
    assert len(tr.trail) == 2


def test_silent_vehicle_turns_stale_then_ended_vehicle_goes(scene):
    now = time.time()
    scene.feed.handle({"type": "snapshot", "stale_after_s": 10.0, "server_unix_s": now,
                       "states": [_state("A", [6.4e6, 0, 0], [0, 0, 0], now),
                                  _state("B", [6.5e6, 0, 0], [0, 0, 0], now)]})
    scene.update(now)
    live = np.array(scene.vehicles.markers.batched_colors)
    assert (live == np.array([255, 90, 40])).all()
    # B keeps publishing, A falls silent for longer than the service's stale time
    scene.feed.handle({"type": "states", "states": [_state("B", [6.5e6, 0, 0], [0, 0, 0],
                                                           now + 11)]})
    scene.update(now + 11)
    scene.label_cadence.force()
    scene.update(now + 11)
    colors = np.array(scene.vehicles.markers.batched_colors)
    assert tuple(colors[scene.vehicles.index["A"]]) == (150, 150, 150)
    assert tuple(colors[scene.vehicles.index["B"]]) == (255, 90, 40)
    assert any("[stale]" in s.text and s.text.startswith("A") for s in scene.vehicles.label_slots)
    # B's stream closes: drawn as ended, then removed after keep_ended_s
    scene.feed.handle({"type": "gone", "id": "B"})
    scene.update(now + 12)
    assert scene.feed.status(scene.feed.tracks["B"], now + 12) == "ended"
    scene.update(now + 12 + scene.feed.keep_ended_s + 1)
    assert "B" not in scene.vehicles.index


def test_a_thousand_vehicles_are_one_batched_mesh(scene):
    now = time.time()
    rng = np.random.default_rng(1)
    r = rng.normal(size=(1000, 3))
    r = r / np.linalg.norm(r, axis=1, keepdims=True) * 7.0e6
    scene.feed.handle({"type": "snapshot", "stale_after_s": 10.0, "server_unix_s": now,
                       "states": [_state(f"v{i:04d}", r[i], [0, 0, 0], now)
                                  for i in range(1000)]})
    scene.update(now)
    pos = scene.vehicles.markers.batched_positions
    assert pos.shape == (1000, 3)
    order = np.array([int(v[1:]) for v in scene.vehicles.ids])
    assert np.allclose(pos, r[order] / SCALE_M, atol=2e-6)
    # labels are capped (max_labels = 10 in the fixture)
    assert sum(s.visible for s in scene.vehicles.label_slots) == 10


def test_follow_keeps_the_camera_on_the_vehicle(scene):
    now = time.time()
    scene.feed.handle({"type": "snapshot", "stale_after_s": 10.0, "server_unix_s": now,
                       "states": [_state("J246", [6.4e6, 0, 0], [0, 0, 0], now)]})
    scene.update(now)
    assert "J246" in scene.controls.follow_dd.options
    scene.set_follow("J246")
    assert np.allclose(scene.target("J246"),
                       scene.sky.ecef_to_world(np.array([6.4e6, 0, 0])))


# ------------------------------------------------------------------------------ clock
def test_clock_plays_pauses_and_warps():
    wall = [0.0]
    c = SceneClock("2026-01-01T00:00:00Z", warp=1.0, playing=True, wall=lambda: wall[0])
    wall[0] = 10.0
    assert c.now() - Epoch("2026-01-01T00:00:00Z") == pytest.approx(10.0)
    c.set_warp(60.0)
    wall[0] = 11.0
    assert c.now() - Epoch("2026-01-01T00:00:00Z") == pytest.approx(70.0)
    c.pause()
    wall[0] = 100.0
    assert c.now() - Epoch("2026-01-01T00:00:00Z") == pytest.approx(70.0)
    c.play()
    wall[0] = 101.0
    assert c.now() - Epoch("2026-01-01T00:00:00Z") == pytest.approx(130.0)
    g = c.generation
    c.jump_to_now()
    assert c.generation == g + 1
    assert abs(c.now() - Epoch(np.datetime64("now"))) < 5.0


def test_feed_ignores_malformed_states():
    f = VehicleFeed(None)
    f.handle({"type": "states", "states": [{"id": 3, "r_ecef_m": [1, 2, 3]},
                                           {"id": "x", "r_ecef_m": "nope"},
                                           {"id": "ok", "r_ecef_m": [7e6, 0, 0]}]})
    assert list(f.tracks) == ["ok"]


def test_every_layer_removes_its_nodes(scene):
    now = time.time()
    scene.feed.handle({"type": "snapshot", "stale_after_s": 10.0, "server_unix_s": now,
                       "states": [_state("A", [6.4e6, 0, 1e5], [0, 100, 1000], now)]})
    scene.update(now)
    assert scene.vehicles.markers is not None and scene.vehicles.label_slots
    # the vehicles draw inside the bodies' /ecef: they go first, then the rest
    for layer in (scene.controls, scene.orbit_layer, scene.vehicles, scene.bodies,
                  scene.camera):
        layer.remove()
    assert scene.vehicles.markers is None and scene.vehicles.label_slots == []
    assert scene.vehicles.trails is None and scene.vehicles.ids == []
    assert scene.bodies.earth is None and scene.bodies.sun is None and scene.bodies.ecef is None
    assert all(o.extra["marker"] is None and o.extra["line"] is None for o in scene.orbits)
    assert scene.controls.handles == [] and scene.follow == "(none)"
