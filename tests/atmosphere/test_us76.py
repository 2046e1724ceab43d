"""US76 against the published 1976 tables, continuity, hydrostatics, domain and shapes.

Published values: tests/reference/us76_table.csv (NOAA-S/T 76-1562 tables, verbatim, with
its provenance lines).
"""
from pathlib import Path

import numpy as np
import pytest

from envcore import OutOfDomainError, atmosphere
from envcore.atmosphere import us76

TABLE = Path(__file__).parents[1] / "reference" / "us76_table.csv"
R0 = 6356766.0
G0 = 9.80665

# The required bound. The table has 5 significant figures (rounding <= 5e-5) and above 86 km the
# 1976 document's own numerical integration of the diffusion equations differs from a converged
# one by up to ~1.5e-4 in density (independent implementations agree with it within 5e-4):
# 1e-3 relative holds everywhere with margin.
REL_TOL = 1e-3
# Below 86 km the model is closed-form: only the table's 5-figure rounding remains.
REL_TOL_LOWER = 1e-4


def _table():
    lines = [ln for ln in TABLE.read_text().splitlines() if ln and not ln.startswith("#")]
    assert lines[0] == "alt_m,temperature_K,pressure_Pa,density_kg_m3"
    data = np.array([[float(x) for x in ln.split(",")] for ln in lines[1:]])
    return data[:, 0], data[:, 1], data[:, 2], data[:, 3]


def test_against_1976_tables_to_1000_km():
    z, t, p, rho = _table()
    s = atmosphere.evaluate("us76", z)
    for name, got, want in (("T", s.temperature_K, t), ("p", s.pressure_Pa, p),
                            ("rho", s.density_kg_m3, rho)):
        rel = np.abs(got / want - 1.0)
        assert rel.max() < REL_TOL, (name, z[np.argmax(rel)], rel.max())
        low = z <= 86000.0
        assert rel[low].max() < REL_TOL_LOWER, (name, rel[low].max())


def test_sea_level_and_tropopause():
    s = atmosphere.evaluate("us76", 0.0)
    # the defining sea-level values (document table 2), exact by construction up to rounding
    assert s.temperature_K == pytest.approx(288.15, abs=1e-9)
    assert s.pressure_Pa == pytest.approx(101325.0, abs=1e-6)
    assert s.density_kg_m3 == pytest.approx(1.2250, rel=1e-5)
    assert s.speed_of_sound_m_s == pytest.approx(340.294, abs=1e-3)      # table I: 340.294 m/s
    assert s.dynamic_viscosity_Pa_s == pytest.approx(1.7894e-5, rel=1e-4)  # table I: 1.7894e-5
    # tropopause: geopotential 11 km; T_M = 216.65 K exactly, p = 22632.06 Pa (table 4)
    z11 = R0 * 11000.0 / (R0 - 11000.0)
    s = atmosphere.evaluate("us76", z11)
    assert s.temperature_K == pytest.approx(216.65, abs=1e-9)
    assert s.pressure_Pa == pytest.approx(22632.06, abs=0.01)


def _boundaries():
    # the lower layer bases (geopotential -> geometric) and the upper breakpoints
    h = np.array([11000.0, 20000.0, 32000.0, 47000.0, 51000.0, 71000.0])
    lower = R0 * h / (R0 - h)
    upper = np.array([91e3, 95e3, 97e3, 100e3, 110e3, 115e3, 120e3, 150e3, 500e3])
    return lower, upper


def test_continuity_at_layer_boundaries():
    lower, upper = _boundaries()
    for z in np.concatenate([lower, upper]):
        below = atmosphere.evaluate("us76", z - 1e-6)
        above = atmosphere.evaluate("us76", z + 1e-6)
        for f in ("temperature_K", "pressure_Pa", "density_kg_m3", "speed_of_sound_m_s"):
            a, b = getattr(below, f), getattr(above, f)
            # 2 micrometres apart: any jump larger than 1e-8 relative would be a seam
            assert abs(b / a - 1.0) < 1e-8, (z, f, a, b)
    # 86 km joins the closed form to the diffusion solution: the document's 86 km number
    # densities (7 figures) reproduce its p(86 km) to ~1e-5; T is the same number.
    a = atmosphere.evaluate("us76", 86000.0)
    b = atmosphere.evaluate("us76", 86000.0 + 1e-6)
    assert abs(b.temperature_K / a.temperature_K - 1) < 1e-6
    assert abs(b.pressure_Pa / a.pressure_Pa - 1) < 2e-5
    assert abs(b.density_kg_m3 / a.density_kg_m3 - 1) < 2e-5


def test_hydrostatic_between_breakpoints():
    # dp/dz = -rho g(z), g = g0 (r0/(r0+z))^2 (document eqs. 17, 33): an independent check of
    # every point between the tabulated ones. Below 86 km it holds exactly (1 m centred
    # differences: 1e-7). Above 200 km each species is in diffusive equilibrium with its own
    # mass, which sums to the same law except for the thermal-diffusion terms of He and H:
    # 5e-4. (Between 86 and 150 km the eddy mixing and flux terms break it by up to 1 %.)
    z = np.concatenate([np.linspace(-4990.0, 85990.0, 400), np.linspace(200e3, 999e3, 400)])
    s0 = atmosphere.evaluate("us76", z)
    sp = atmosphere.evaluate("us76", z + 1.0)
    sm = atmosphere.evaluate("us76", z - 1.0)
    g = G0 * (R0 / (R0 + z)) ** 2
    dev = (sp.pressure_Pa - sm.pressure_Pa) / 2.0 / (-s0.density_kg_m3 * g) - 1.0
    low = z < 86000.0
    assert np.abs(dev[low]).max() < 1e-7
    assert np.abs(dev[~low]).max() < 5e-4


def test_minus_5_km_and_domain():
    s = atmosphere.evaluate("us76", -5000.0)
    h = R0 * -5000.0 / (R0 - 5000.0)
    assert s.temperature_K == pytest.approx(288.15 - 0.0065 * h, abs=1e-9)
    assert s.pressure_Pa > 101325.0 and np.isfinite(s.density_kg_m3)
    s = atmosphere.evaluate("us76", 1000e3)
    assert s.temperature_K == pytest.approx(1000.0, abs=0.01)
    with pytest.raises(OutOfDomainError, match=r"alt_m must be within \[-5000, 1e\+06\] for us76; "
                                               r"got 1\.2e\+06 at index 2") as exc:
        atmosphere.evaluate("us76", [0.0, 1000.0, 1.2e6])
    assert exc.value.index == 2 and exc.value.valid_range == (-5000.0, 1e6)
    with pytest.raises(OutOfDomainError, match=r"got -5001"):
        atmosphere.evaluate("us76", -5001.0)


def test_species_and_composition():
    s = atmosphere.evaluate("us76", np.array([50e3, 120e3, 500e3, 1000e3]))
    n = s.number_densities()
    assert set(n) == {"N2", "O2", "O", "Ar", "He", "H"}
    total = sum(n.values())
    np.testing.assert_allclose(total[1:], s.number_density_m3[1:], rtol=1e-9)
    # below 86 km the four carried gases are 0.99966124 of the total (table 3: CO2, Ne, Kr, ...
    # make up the rest)
    assert total[0] / s.number_density_m3[0] == pytest.approx(
        0.78084 + 0.209476 + 0.00934 + 0.00000524, rel=1e-12)
    # p = n k T (document eq. 33c) and the mean molar mass from the species
    np.testing.assert_allclose(s.pressure_Pa[1:], total[1:] * 1.380622e-23
                               * s.temperature_K[1:], rtol=2e-5)
    masses = {"N2": 28.0134, "O2": 31.9988, "O": 15.9994, "Ar": 39.948, "He": 4.0026,
              "H": 1.00797}
    rho = sum(n[k] * masses[k] for k in n) / 6.022169e26
    np.testing.assert_allclose(rho[1:], s.density_kg_m3[1:], rtol=2e-5)
    # above ~ 600 km helium and hydrogen dominate (the document's figure 4)
    assert n["He"][3] + n["H"][3] > n["O"][3]
    assert n["H"][0] == 0.0 and n["O"][0] == 0.0 and n["H"][1] == 0.0


def test_upper_table_converged():
    # the table (25 m trapezoidal integration, linear interpolation every 50 m) against a 5 m
    # integration at points between the nodes: 1.2e-5 at worst (n_O at 91 km, all species at
    # 110 km where the elliptical temperature segment ends), so 2e-5; the requirement is < 1e-4
    z, t, n = us76.integrate_upper(step_m=5.0)
    sel = slice(0, None, 1237)
    zz = z[sel] + 37.0
    zz = zz[zz < 1e6]
    zf, nf = z, n
    s = atmosphere.evaluate("us76", zz)
    for name in ("N2", "O", "O2", "Ar", "He"):
        want = np.exp(np.interp(zz, zf, np.log(nf[name])))
        np.testing.assert_allclose(getattr(s, f"number_density_{name}_m3"), want, rtol=2e-5)


def test_arrays_equal_points_and_shapes():
    z = np.array([[-1000.0, 5000.0, 86000.0], [86000.5, 300e3, 999e3]])
    s = atmosphere.evaluate("us76", z)
    assert s.temperature_K.shape == (2, 3)
    for idx in np.ndindex(z.shape):
        p = atmosphere.evaluate("us76", float(z[idx]))
        assert np.ndim(p.pressure_Pa) == 0
        assert p.pressure_Pa == pytest.approx(s.pressure_Pa[idx], rel=1e-14)
        assert p.number_density_O_m3 == pytest.approx(s.number_density_O_m3[idx], rel=1e-14)
    # broadcasting with latitude/longitude (unused by us76 but part of the signature)
    s = atmosphere.evaluate("us76", np.array([0.0, 1e4]), lat_deg=np.zeros((3, 1)))
    assert s.density_kg_m3.shape == (3, 2)
    # large mixed input goes through the chunked kernel: same values as small calls
    big = np.linspace(-5000.0, 1e6, 50001)
    sb = atmosphere.evaluate("us76", big)
    pick = np.array([0, 4300, 4301, 17777, 50000])
    sp = atmosphere.evaluate("us76", big[pick])
    np.testing.assert_array_equal(sb.density_kg_m3[pick], sp.density_kg_m3)
    d = atmosphere.evaluate("us76", 1000.0).to_dict()
    assert d["model"] == "us76" and isinstance(d["temperature_K"], float)
    assert "number_density_N_m3" not in d
