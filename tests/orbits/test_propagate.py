"""Numerical propagation: two-body closure and energy, J2 nodal regression against the analytic
rate, the ISS TLE against a propagated orbit from the same state, the full force model, errors.
"""
import numpy as np
import pytest

from envcore import Epoch, InputError, UnknownModelError
from envcore.gravity import _simple
from envcore.orbits import propagate as prop
from envcore.orbits import tle
from envcore.rotation import gcrs_to_itrs

GM = _simple.GM
T0 = Epoch("2026-01-01T00:00:00Z")


def _ellipse(a=7000e3, e=0.1, inc=0.3):
    r0 = np.array([a * (1 - e), 0.0, 0.0])
    vp = np.sqrt(GM / a * (1 + e) / (1 - e))
    return r0, np.array([0.0, vp * np.cos(inc), vp * np.sin(inc)]), 2 * np.pi * np.sqrt(a**3 / GM)


def test_two_body_returns_after_one_period_within_1_mm():
    r0, v0, period = _ellipse()
    tr = prop.propagate(r0, v0, T0, period, gravity="point", rtol=1e-12, atol_m=1e-6)
    r, v = tr.state(period)
    assert np.linalg.norm(r - r0) < 1e-3          # the required bound: 1 mm
    assert np.linalg.norm(v - v0) < 1e-6
    # backwards works too
    tb = prop.propagate(r0, v0, T0, -period, gravity="point", rtol=1e-12, atol_m=1e-6)
    assert np.linalg.norm(tb.state(-period)[0] - r0) < 1e-3


def test_energy_is_conserved_with_point_gravity():
    # 10 revolutions at rtol 1e-12: the specific energy stays within 1e-10 relative (DOP853's
    # local errors are not symplectic, but at this tolerance the drift is ~1e-12 per orbit)
    r0, v0, period = _ellipse(a=8000e3, e=0.3)
    tr = prop.propagate(r0, v0, T0, 10 * period, gravity="point", rtol=1e-12, atol_m=1e-6)
    t = np.linspace(0.0, 10 * period, 400)
    r, v = tr.state(t)
    energy = 0.5 * np.sum(v * v, axis=-1) - GM / np.linalg.norm(r, axis=-1)
    assert np.abs(energy / energy[0] - 1).max() < 1e-10


def test_j2_nodal_regression_matches_the_analytic_rate():
    # dOmega/dt = -3/2 n J2 (R/p)^2 cos i (e.g. Vallado, Fundamentals, eq. 9-41). With the
    # "era" rotation the ITRS z axis is the GCRS z axis, so the node is measured in the frame
    # of the J2 field. The osculating node oscillates at twice the orbital rate; a line fitted
    # over 15 revolutions gives the secular rate. The formula holds for mean elements; the
    # osculating-mean difference of a is O(J2) ~ 1e-3, far inside the 1 % bound.
    a, inc = 7078e3, np.radians(50.0)
    v = np.sqrt(GM / a)
    r0 = np.array([a, 0.0, 0.0])
    v0 = np.array([0.0, v * np.cos(inc), v * np.sin(inc)])
    n = np.sqrt(GM / a**3)
    j2, re = _simple.J_EGM96[2], _simple.A
    want = -1.5 * n * j2 * (re / a) ** 2 * np.cos(inc)
    span = 15 * 2 * np.pi / n
    tr = prop.propagate(r0, v0, T0, span, gravity="j2", rotation="era", rtol=1e-11)
    t = np.linspace(0.0, span, 3000)
    r, vv = tr.state(t)
    h = np.cross(r, vv)
    node = np.unwrap(np.arctan2(h[:, 0], -h[:, 1]))
    rate = np.polyfit(t, node, 1)[0]
    assert abs(rate / want - 1) < 0.01


def test_iss_tle_against_numerical_orbit_over_one_revolution():
    # The SGP4 state at the TLE epoch, propagated with the zonal J2..J6 field, is compared with
    # SGP4 itself one revolution later, in ITRS. SGP4 is an analytic mean-element theory with
    # truncated short-period terms (and drag from B*): its positions differ from a full
    # numerical integration by some hundred metres per revolution in LEO (measured here:
    # 0.1-0.15 km); 1 km bounds that drift with margin.
    sat = tle.parse("1 25544U 98067A   08264.51782528 -.00002182  00000-0 -11606-4 0  2927",
                    "2 25544  51.6416 247.4627 0006703 130.5360 325.0288 15.72125391563537")
    s0 = tle.propagate(sat, sat.epoch, frame="gcrs")
    period = 86400.0 / sat.mean_motion_rev_day
    tr = prop.propagate(s0.r_m[0, 0], s0.v_m_s[0, 0], sat.epoch, period, gravity="zonal6")
    t = np.linspace(0.0, period, 7)
    r, _ = tr.state(t)
    r_itrs = gcrs_to_itrs(r, sat.epoch + t)
    sg = tle.propagate(sat, sat.epoch + t, frame="itrs")
    d = np.linalg.norm(r_itrs - sg.r_m[0], axis=-1)
    assert d[0] < 1e-6 and d.max() < 1000.0


def test_full_force_model_runs_and_perturbations_are_small():
    # gravity + Sun/Moon + drag + SRP for one ISS-like revolution: each perturbation moves the
    # orbit by less than the Earth's field itself would allow (< 1 km here) but not by zero
    r0 = np.array([6778e3, 0.0, 0.0])
    v0 = np.array([0.0, 4800.0, 5980.0])
    base = prop.propagate(r0, v0, T0, 5500.0, gravity="zonal6")
    full = prop.propagate(r0, v0, T0, 5500.0, gravity="zonal6", third_bodies=("sun", "moon"),
                          drag={"cd": 2.2, "area_m2": 20.0, "mass_kg": 1000.0,
                                "atmosphere": "us76"},
                          srp={"area_m2": 20.0, "cr": 1.3, "mass_kg": 1000.0},
                          progress=False)
    d = np.linalg.norm(full.state(5500.0)[0] - base.state(5500.0)[0])
    assert 1.0 < d < 1000.0
    # drag takes energy: the semi-major axis shrinks
    def sma(tr):
        r, v = tr.state(5500.0)
        return 1.0 / (2.0 / np.linalg.norm(r) - v @ v / GM)
    assert sma(full) < sma(base)
    r, v = full.state(T0 + 100.0)
    assert r.shape == (3,)


def test_propagation_errors():
    r0, v0, period = _ellipse()
    with pytest.raises(InputError, match="r0_eci_m must be finite; got nan at index 1"):
        prop.propagate([7e6, np.nan, 0.0], v0, T0, 60.0)
    with pytest.raises(InputError, match="must not be the origin"):
        prop.propagate([0.0, 0.0, 0.0], v0, T0, 60.0)
    with pytest.raises(UnknownModelError, match="unknown gravity model 'egm2020'"):
        prop.propagate(r0, v0, T0, 60.0, gravity="egm2020")
    with pytest.raises(InputError, match="unknown drag option.*cdd"):
        prop.propagate(r0, v0, T0, 60.0, drag={"cdd": 2.2, "mass_kg": 1.0})
    with pytest.raises(InputError, match="srp needs mass_kg"):
        prop.propagate(r0, v0, T0, 60.0, srp={"area_m2": 1.0})
    with pytest.raises(InputError, match="third_bodies must be among sun, moon"):
        prop.propagate(r0, v0, T0, 60.0, third_bodies=("jupiter",))
    tr = prop.propagate(r0, v0, T0, 60.0, gravity="point")
    with pytest.raises(InputError, match=r"t must be within the propagated span \[0, 60\]"):
        tr.state(61.0)
