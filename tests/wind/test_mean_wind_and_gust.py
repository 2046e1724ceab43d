"""Mean wind (none, constant, log-profile, table) and the MIL-F-8785C 1-cosine gust."""
import math

import numpy as np
import pytest

from envcore import InputError, OutOfDomainError, UnknownModelError, wind


def test_log_profile():
    z0, href, vref = 0.03, 10.0, 8.0
    h = np.array([0.01, 0.03, 1.0, 10.0, 100.0, 1000.0])
    w = wind.evaluate("log-profile", h, speed_ref_m_s=vref, roughness_m=z0, height_ref_m=href,
                      direction_from_deg=270.0)
    want = np.where(h > z0, vref * np.log(np.maximum(h, z0) / z0) / math.log(href / z0), 0.0)
    np.testing.assert_allclose(w.speed_m_s, want, rtol=1e-14, atol=0)
    assert w.speed_m_s[3] == pytest.approx(vref, rel=1e-14)     # V_ref at the reference height
    # a westerly (from 270 deg) blows towards the east
    np.testing.assert_allclose(w.east_m_s[2:], want[2:], rtol=1e-14)
    np.testing.assert_allclose(w.north_m_s, 0.0, atol=1e-12)
    np.testing.assert_array_equal(w.down_m_s, 0.0)
    np.testing.assert_allclose(w.direction_from_deg[2:], 270.0, atol=1e-9)
    assert w.direction_from_deg[0] == 0.0 and w.wind_ned_m_s.shape == (6, 3)
    # ground altitude and cap at the top of the surface layer
    g = wind.evaluate("log-profile", [510.0, 5000.0], ground_alt_m=500.0, height_max_m=200.0)
    assert g.speed_m_s[0] == pytest.approx(5.0, rel=1e-14)     # 10 m above the ground
    assert g.speed_m_s[1] == pytest.approx(5.0 * math.log(200 / 0.03) / math.log(10 / 0.03))
    # from the north: blows towards the south
    s = wind.evaluate("log-profile", 10.0, direction_from_deg=0.0)
    np.testing.assert_allclose(s.wind_ned_m_s, [-5.0, 0.0, 0.0], atol=1e-12)
    with pytest.raises(InputError, match=r"height_ref_m \(0.01\) must be above roughness_m"):
        wind.evaluate("log-profile", 10.0, height_ref_m=0.01)
    with pytest.raises(InputError, match="roughness_m must be a finite number > 0; got 0"):
        wind.evaluate("log-profile", 10.0, roughness_m=0)


def test_table_wind():
    tab = {"alt_m": [0.0, 1000.0, 2000.0], "north_m_s": [0.0, 10.0, 10.0],
           "east_m_s": [5.0, 5.0, -5.0], "down_m_s": [0.0, 1.0, 0.0]}
    w = wind.evaluate("table", [500.0, 1500.0, 3000.0, -10.0], table=tab)
    np.testing.assert_allclose(w.wind_ned_m_s, [[5.0, 5.0, 0.5], [10.0, 0.0, 0.5],
                                                [10.0, -5.0, 0.0], [0.0, 5.0, 0.0]])
    z = wind.evaluate("table", 3000.0, table=tab, outside="zero")
    np.testing.assert_array_equal(z.wind_ned_m_s, [0.0, 0.0, 0.0])
    with pytest.raises(OutOfDomainError, match=r"within \[0, 2000\] for this wind table; got 3000"):
        wind.evaluate("table", 3000.0, table=tab, outside="error")
    # speed / direction rows: interpolated in NED components, so 350 -> 10 deg passes north
    sd = {"alt_m": [0.0, 100.0], "speed_m_s": [10.0, 10.0], "direction_from_deg": [350.0, 10.0]}
    m = wind.evaluate("table", 50.0, table=sd)
    assert m.direction_from_deg == pytest.approx(0.0, abs=1e-9) or \
        m.direction_from_deg == pytest.approx(360.0, abs=1e-9)
    assert m.speed_m_s == pytest.approx(10.0 * math.cos(math.radians(10.0)), rel=1e-12)
    with pytest.raises(InputError, match="table.alt_m must be strictly increasing; got 5 after "
                                         "10 at index 2"):
        wind.evaluate("table", 0.0, table={"alt_m": [0, 10, 5], "north_m_s": [0, 0, 0],
                                           "east_m_s": [0, 0, 0]})
    with pytest.raises(InputError, match="needs direction_from_deg"):
        wind.evaluate("table", 0.0, table={"alt_m": [0, 10], "speed_m_s": [1, 2]})
    with pytest.raises(InputError, match="outside must be 'hold', 'zero' or 'error'"):
        wind.evaluate("table", 0.0, table=tab, outside="clip")


def test_constant_none_registry_and_errors():
    c = wind.evaluate("constant", [0.0, 1e4], speed_m_s=10.0, direction_from_deg=90.0)
    np.testing.assert_allclose(c.wind_ned_m_s, [[0.0, -10.0, 0.0]] * 2, atol=1e-12)
    assert wind.evaluate("constant", 1.0, north_m_s=3.0, down_m_s=-1.0).to_dict() == {
        "wind_ned_m_s": [3.0, 0.0, -1.0], "speed_m_s": 3.0, "direction_from_deg": 180.0,
        "model": "constant"}
    n = wind.evaluate("none", np.zeros((2, 2)))
    assert n.wind_ned_m_s.shape == (2, 2, 3) and not n.wind_ned_m_s.any()
    assert n[1].wind_ned_m_s.shape == (2, 3)
    for name, info in wind.MODELS.items():
        assert info.to_dict()["name"] == name
    assert "dryden" in wind.TURBULENCE
    with pytest.raises(UnknownModelError, match="unknown wind model 'logprofile'; valid: none, "
                                                "constant, log-profile, table"):
        wind.evaluate("logprofile", 10.0)
    with pytest.raises(InputError, match="unknown option 'speed' for wind model 'log-profile'"):
        wind.evaluate("log-profile", 10.0, speed=3)
    with pytest.raises(InputError, match="alt_m must be finite; got nan at index 0"):
        wind.evaluate("log-profile", [np.nan])
    with pytest.raises(InputError, match=r"lat_deg must be within \[-90, 90\] deg"):
        wind.evaluate("none", 0.0, lat_deg=100.0)


def test_discrete_gust_shape():
    vm, dm = 10.0, 60.0
    x = np.array([-5.0, 0.0, 15.0, 30.0, 60.0, 90.0, 120.0, 500.0])
    ramp = wind.discrete_gust(x, vm, dm)
    # MIL-F-8785C: 0 before, (Vm/2)(1 - cos(pi x/dm)) on [0, dm], Vm after
    want = np.where(x < 0, 0.0, np.where(x > dm, vm, vm / 2 * (1 - np.cos(np.pi * x / dm))))
    np.testing.assert_allclose(ramp, want, atol=1e-12)
    assert ramp[3] == pytest.approx(vm / 2) and ramp[4] == pytest.approx(vm)
    pulse = wind.discrete_gust(x, vm, dm, shape="pulse")
    np.testing.assert_allclose(pulse[[1, 4, 6, 7]], [0.0, vm, 0.0, 0.0], atol=1e-12)
    # per-axis amplitudes and lengths, start offset, and the time form at constant airspeed
    g = wind.discrete_gust(np.array([[100.0], [130.0]]), [5.0, 0.0, -3.0], [60.0, 30.0, 120.0],
                           start_m=100.0)
    np.testing.assert_allclose(g[0], 0.0, atol=1e-12)
    np.testing.assert_allclose(g[1], [2.5, 0.0, -1.5 * (1 - math.cos(math.pi / 4))], atol=1e-12)
    t = wind.discrete_gust_time(2.0, 50.0, vm, dm, start_s=1.0)
    assert t == pytest.approx(wind.discrete_gust(50.0, vm, dm))
    with pytest.raises(InputError, match="length_m must be > 0"):
        wind.discrete_gust(1.0, 1.0, 0.0)
    with pytest.raises(InputError, match="shape must be 'ramp' or 'pulse'"):
        wind.discrete_gust(1.0, 1.0, 1.0, shape="sine")
