"""The fast path's cached Sun and Moon equal the direct ephemeris within the stated
interpolation tolerance (envcore.ephemeris.cache)."""
from __future__ import annotations

import numpy as np

from envcore import Epoch, ephemeris
from envcore.ephemeris.cache import BodyCache

T0 = Epoch("2026-01-01T00:00:00Z")
SECONDS = np.random.default_rng(7).uniform(0, 365 * 86400, 30)


def test_sun_and_moon_within_1_m():
    bc = BodyCache("analytic")
    for s in SECONDS[:30]:
        t = T0 + float(s)
        sun, moon = bc.sun_moon_gcrs(t)
        # 4-point Lagrange on 10-min nodes: ~1e-2 m for the Sun at 1.5e11 m, < 1e-3 m Moon
        assert np.linalg.norm(sun - ephemeris.position("sun", t)) < 1.0
        assert np.linalg.norm(moon - ephemeris.position("moon", t)) < 1.0


def test_many_epochs_from_the_cache():
    bc = BodyCache("analytic")
    t = T0 + np.linspace(0.0, 7200.0, 40)
    sun, moon = bc.sun_moon_gcrs_many(t)
    assert np.linalg.norm(sun - ephemeris.position("sun", t), axis=-1).max() < 1.0
    assert np.linalg.norm(moon - ephemeris.position("moon", t), axis=-1).max() < 1.0
    # a year of epochs spans too many nodes: the caller goes to envcore.ephemeris directly
    assert bc.sun_moon_gcrs_many(T0 + np.random.default_rng(7).uniform(0, 365 * 86400, 60)) is None
