"""gravity.point_kernel: the one-position kernels (plain floats, the flight-loop fast path)
equal the vectorised models (to 1e-15 relative); what no kernel covers is an explicit None."""
from __future__ import annotations

import numpy as np
import pytest

from envcore import gravity

RNG = np.random.default_rng(20261212)


@pytest.mark.parametrize("model,opts", [
    ("point", {}), ("j2", {}), ("zonal6", {}), ("zonal6", {"centrifugal": True}),
    ("j2", {"gm_m3_s2": 3.986004418e14, "j2": 1.08262982e-3, "radius_m": 6378137.0})])
def test_gravity_kernels_equal_the_vectorised_models(model, opts):
    kernel = gravity.point_kernel(model, opts)
    d = RNG.normal(size=(1000, 3))
    r = d / np.linalg.norm(d, axis=1)[:, None] * RNG.uniform(6.378e6, 4.3e7, 1000)[:, None]
    ref = gravity.acceleration(model, r, **opts)
    got = np.array([kernel(p) for p in r])
    assert np.abs(got - ref).max() <= 1e-15 * np.abs(ref).max()
    if model != "point":
        assert kernel([1e6, 0.0, 0.0]) is None          # inside the Earth: the full path raises


def test_not_covered_is_none():
    assert gravity.point_kernel("j2", {"third_bodies": ("sun",)}) is None
    assert gravity.point_kernel("spherical_harmonics", {"degree": 4}) is None
