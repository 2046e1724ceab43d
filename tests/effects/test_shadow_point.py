"""shadow.factor_point / conical_point (plain floats, one point) equal the vectorised model."""
from __future__ import annotations

import numpy as np
import pytest

from envcore.effects import shadow

SUN = np.array([1.496e11, 2.0e9, -3.0e8])
MOON = np.array([-3.8e8, 1.0e7, 2.0e7])


def _near_the_shadows(n: int, seed: int = 1):
    """Points behind the Earth and the Moon within +-20% of their radius of the shadow axis:
    full light, penumbra, umbra and (far behind the Moon) annular eclipse."""
    rng = np.random.default_rng(seed)
    u = SUN / np.linalg.norm(SUN)
    out = []
    for k in range(n):
        body, radius = ((np.zeros(3), shadow.R_EARTH_M), (MOON, 1737400.0))[k % 2]
        perp = rng.normal(size=3)
        perp -= perp.dot(u) * u
        perp /= np.linalg.norm(perp)
        out.append(body - u * rng.uniform(1e6, 5e8) + perp * radius * rng.uniform(0.8, 1.2))
    return out


def test_factor_point_equals_factor():
    seen = set()
    for r in _near_the_shadows(4000):
        want = float(shadow.factor(r, r_sun_m=SUN, r_moon_m=MOON))
        got = shadow.factor_point(r, SUN, MOON)
        # the same operations in the same order, with numpy's arcsin/arccos: equal to the bit
        # here; 1e-12 allowed (the penumbra's overlap area amplifies an ulp of the separation
        # near the tangencies, should an operation ever round differently)
        assert got == pytest.approx(want, abs=1e-12)
        seen.add("umbra" if want == 0.0 else "light" if want == 1.0 else "partial")
    assert seen == {"umbra", "light", "partial"}


@pytest.mark.parametrize("occulters", [("earth",), ("moon",), ("earth", "moon")])
def test_occulters(occulters):
    for r in _near_the_shadows(200, seed=2):
        want = float(shadow.factor(r, r_sun_m=SUN, r_moon_m=MOON, occulters=occulters))
        assert shadow.factor_point(r, SUN, MOON, occulters=occulters) == pytest.approx(
            want, abs=1e-12)


def test_degenerate_point_is_handed_to_the_vectorised_model():
    # at the Moon's centre: d_body = 0 (the vectorised model's own answer, whatever it is)
    with np.errstate(all="ignore"):
        want = shadow.conical(MOON, SUN, MOON, 1737400.0)
        got = shadow.conical_point(MOON, SUN, MOON, 1737400.0)
    assert (np.isnan(want) and np.isnan(got)) or got == float(want)
