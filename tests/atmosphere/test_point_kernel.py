"""atmosphere.point_kernel: the one-altitude kernels (plain floats, the flight-loop fast path)
equal the vectorised models (to 1e-15 relative: numpy's exp/log/pow may differ from the C
library's by an ulp) over their domains; what no kernel covers is an explicit None, and an
error while building one propagates."""
from __future__ import annotations

import numpy as np
import pytest

from envcore import InputError, atmosphere
from envcore.atmosphere import simple, us76

RNG = np.random.default_rng(20261212)
US76_EDGES = [-5000.0, 0.0, 11000.0, 20000.0, 32000.0, 47000.0, 51000.0, 71000.0, 79999.9,
              80000.0, 80000.1, 84852.0, 85999.0, 86000.0, 86000.1, 91000.0, 110000.0,
              120000.0, 150000.0, 500000.0, 999999.0, 1e6]


def _same(a, b, rtol=1e-15):
    a, b = np.asarray(a, float), np.asarray(b, float)
    scale = np.maximum(np.abs(a), np.abs(b))
    ok = (a == b) | (np.abs(a - b) <= rtol * scale)
    return bool(ok.all())


def test_us76_kernel_equals_the_vectorised_model():
    z = np.concatenate([RNG.uniform(-5000.0, 1e6, 2000), US76_EDGES,
                        RNG.uniform(79000.0, 87000.0, 300)])
    kernel = atmosphere.point_kernel("us76", {})
    ref = atmosphere.evaluate("us76", z)
    states = [kernel(h) for h in z]
    for name in ("temperature_K", "pressure_Pa", "density_kg_m3", "speed_of_sound_m_s",
                 "dynamic_viscosity_Pa_s", "kinematic_viscosity_m2_s",
                 "mean_molar_mass_kg_kmol", "number_density_m3", "number_density_N2_m3",
                 "number_density_O2_m3", "number_density_O_m3", "number_density_Ar_m3",
                 "number_density_He_m3", "number_density_H_m3", "exospheric_temperature_K"):
        assert _same([getattr(s, name) for s in states], getattr(ref, name), 1e-15), name
    assert kernel(-5000.1) is None and kernel(1e6 + 1) is None   # outside: the full path
    assert us76.point(11000.0) == kernel.fields(11000.0)          # the module's own form


@pytest.mark.parametrize("model", ["isa2", "isa3", "constant"])
def test_simple_models_one_point(model):
    kernel = atmosphere.point_kernel(model, {})
    lo, hi = atmosphere.MODELS[model].validity.get("alt_m", (None, None))[:2]
    z = RNG.uniform(-5000.0 if lo is None else lo, 1e5 if hi is None else hi, 50)
    ref = atmosphere.evaluate(model, z)
    for i, h in enumerate(z):
        s = kernel(h)
        assert s.temperature_K == ref.temperature_K[i]
        assert s.pressure_Pa == ref.pressure_Pa[i] and s.density_kg_m3 == ref.density_kg_m3[i]


def test_not_covered_is_none():
    assert atmosphere.point_kernel("us76", {"geoid": True}) is None
    assert atmosphere.point_kernel("nrlmsise00", {}) is None
    assert atmosphere.point_kernel("table", {}) is None        # evaluate names the missing table


def test_an_error_while_building_a_kernel_propagates(monkeypatch):
    """Only "not covered" (None) falls back to the vectorised path: a kernel that fails to
    build raises, it is not silently replaced."""
    with pytest.raises(InputError, match="mean_molar_mass_kg_kmol"):
        atmosphere.point_kernel("constant", {"mean_molar_mass_kg_kmol": "heavy"})

    def broken(alt_m):
        raise ZeroDivisionError("a bug in a model")
    monkeypatch.setattr(simple, "compute_constant", broken)
    with pytest.raises(ZeroDivisionError, match="a bug in a model"):
        atmosphere.point_kernel("constant", {})
