"""The fast path's cached rotation equals the direct envcore functions within the stated
interpolation tolerances (envcore.rotation.cache; the Sun and Moon: envcore.ephemeris.cache)."""
from __future__ import annotations

import numpy as np
import pytest

from envcore import Environment, Epoch, rotation
from envcore.rotation.cache import FrameCache

T0 = Epoch("2026-01-01T00:00:00Z")
SECONDS = np.random.default_rng(7).uniform(0, 365 * 86400, 60)


@pytest.mark.parametrize("model", ["iau2006", "era"])
def test_rotation_within_3e_10_rad(model):
    fc = FrameCache(model)
    for s in SECONDS:
        t = T0 + float(s)
        # interpolation of Q, W and UT1-TT over 30 min (< 3e-11 rad) plus the kinks of the daily
        # EOP table (measured < 1.5e-10 rad): 3e-10 rad = 0.06 mas allowed
        assert np.abs(fc.gcrs_to_itrs(t) - rotation.gcrs_to_itrs_matrix(t, model)).max() < 3e-10


@pytest.mark.parametrize("iso", ["2026-01-01T00:00:00Z", "2026-07-01T12:00:00Z",
                                 "2026-12-31T23:59:59Z", "2027-01-01T00:00:01Z"])
def test_decimal_year_equals_epoch(iso):
    t = Epoch(iso)
    assert FrameCache("era").decimal_year(t) == pytest.approx(float(t.decimal_year()), abs=1e-12)


def test_fast_path_sample_equals_vectorised_within_tolerance():
    env = Environment()
    r = np.array([7e6, 1e6, -2e6])
    one = env.at(100.0, r)
    batch = env.at(np.array([100.0]), r[None])[0]
    if one.sun_ecef_m is not None:
        for a, b in ((one.sun_ecef_m, batch.sun_ecef_m), (one.moon_ecef_m, batch.moon_ecef_m)):
            assert np.linalg.norm(a - b) < 1e-8 * np.linalg.norm(b)
    if one.magnetic is not None:
        np.testing.assert_allclose(one.magnetic.b_eci_nT, batch.magnetic.b_eci_nT, atol=1e-6)


def test_many_epochs_from_the_cache():
    fc = FrameCache("iau2006")
    t = T0 + np.linspace(0.0, 7200.0, 40)
    assert np.abs(fc.gcrs_to_itrs_many(t) - rotation.gcrs_to_itrs_matrix(t)).max() < 3e-10
    # a year of epochs spans too many nodes: the caller goes to envcore.rotation directly
    assert fc.gcrs_to_itrs_many(T0 + SECONDS) is None
