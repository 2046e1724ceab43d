"""The composed Environment: configuration, defaults, fast path = vectorised path."""
from __future__ import annotations

import numpy as np
import pytest

from envcore import Environment, Epoch, InputError, UnknownModelError, geodesy
from envcore.effects import shadow
from envcore.environment import DEFAULTS, validate_config


def test_defaults_out_of_the_box():
    env = Environment()
    assert env.name == "default"
    assert env.config == validate_config(DEFAULTS)
    assert env.epoch.iso(0) == "2026-01-01T00:00:00Z"


def test_shorthands_and_sections_merge_with_defaults():
    cfg = validate_config({"name": "x", "rotation": "era", "atmosphere": {"geoid": True}})
    assert cfg["atmosphere"]["model"] == DEFAULTS["atmosphere"]["model"]
    assert cfg["atmosphere"]["geoid"] is True
    assert cfg["rotation"] == "era"


@pytest.mark.parametrize("config,field", [
    ({"name": "a/b"}, "name"),
    ({"colour": "red"}, "colour"),
    ({"planet": "mars"}, "planet"),
    ({"epoch": "tomorrow"}, "epoch"),
    ({"epoch": 12.0}, "epoch"),
    ({"ellipsoid": "potato"}, "ellipsoid"),
    ({"atmosphere": {"above_top": "maybe"}}, "atmosphere.above_top"),
    ({"atmosphere": {"geoid": "yes"}}, "atmosphere.geoid"),
    ({"gravity": {"third_bodies": ["jupiter"]}}, "gravity.third_bodies"),
    ({"wind": {"seed": -1}}, "wind.seed"),
    ({"atmosphere": 5}, "atmosphere"),
    ({"epoch": float("nan")}, "config"),
])
def test_invalid_configs_name_the_field(config, field):
    with pytest.raises(InputError) as exc:
        validate_config(config)
    assert exc.value.field == field, exc.value


def test_unknown_rotation_model_lists_valid_names():
    with pytest.raises(UnknownModelError) as exc:
        Environment({"rotation": "flat-earth"})
    assert exc.value.valid_range == ["era", "iau2006"]


@pytest.mark.parametrize("r", [[6378137.0 + 11e3, 0, 0], [1e6, -2e6, 6.2e6],
                               [-4e6, 3e6, -4.0e6], [0.0, 0.0, 6356752.0 + 100], [42164e3, 1, 0]])
def test_scalar_geodetic_equals_geodesy(r):
    phi, lam, h = geodesy.ecef_to_geodetic_point(*r)
    lat, lon, hh = geodesy.ecef_to_geodetic(np.array(r))
    # same algorithm, plain floats vs numpy: equal to rounding (1e-12 deg ~ 0.1 um)
    assert abs(np.degrees(phi) - lat) < 1e-12 and abs(np.degrees(lam) - lon) < 1e-12
    assert abs(h - hh) < 1e-7


def test_one_point_equals_the_batch():
    env = Environment()
    rs = np.array([[6378137.0 + 11e3, 0, 0], [1e6, -2e6, 6.2e6], [-4e6, 3e6, -4.0e6]])
    vs = np.array([[0, 100, 0], [1, 2, 3], [7e3, 0, 0]], float)
    ts = np.array([0.0, 10.0, 3600.0])
    batch = env.at(ts, rs, vs)
    for i in range(3):
        one = env.at(float(ts[i]), rs[i], vs[i])
        d1, d2 = one.to_dict(), batch[i].to_dict()
        assert d1.keys() == d2.keys()
        for k in d1:
            if isinstance(d1[k], float):
                assert d1[k] == pytest.approx(d2[k], rel=1e-13, abs=1e-9), k
            elif isinstance(d1[k], dict):
                for kk in d1[k]:
                    if isinstance(d1[k][kk], (float, list)):
                        # b_eci uses the fast path's interpolated rotation (< 1e-10 rad)
                        atol = 1e-6 if kk == "b_eci_nT" else 1e-12
                        np.testing.assert_allclose(d1[k][kk], d2[k][kk], rtol=1e-12, atol=atol,
                                                   err_msg=f"{k}.{kk}")
                    else:
                        assert d1[k][kk] == d2[k][kk], (k, kk)
            elif isinstance(d1[k], list):
                # Sun and Moon: the fast path interpolates cached nodes (envcore.ephemeris.cache)
                if k.startswith(("sun_", "moon_")):
                    diff = np.linalg.norm(np.subtract(d1[k], d2[k]))
                    assert diff < 1e-8 * np.linalg.norm(d2[k]), k
                else:
                    np.testing.assert_allclose(d1[k], d2[k], rtol=1e-12, atol=1e-12, err_msg=k)
            else:
                assert d1[k] == d2[k], k


def test_time_forms():
    env = Environment({"epoch": "2026-12-12T12:00:00Z"})
    a = env.at(60.0, [7e6, 0, 0])
    b = env.at(Epoch("2026-12-12T12:01:00Z"), [7e6, 0, 0])
    c = env.at("2026-12-12T12:01:00Z", [7e6, 0, 0])
    assert a.epoch - b.epoch == pytest.approx(0.0, abs=1e-6)
    assert b.epoch - c.epoch == 0.0


def test_shapes_and_errors():
    env = Environment()
    s = env.at(0.0, np.zeros((4, 2, 3)) + [7e6, 0, 0])
    assert np.shape(s.alt_m) == (4, 2)
    with pytest.raises(InputError) as exc:
        env.at(np.zeros(5), np.zeros((4, 3)) + 7e6)
    assert exc.value.field == "r_ecef_m"
    with pytest.raises(InputError) as exc:
        env.at(0.0, [7e6, np.nan, 0])
    assert exc.value.field == "r_ecef_m"
    with pytest.raises(InputError) as exc:
        env.at(0.0, [7e6, 0])
    with pytest.raises(InputError) as exc:
        env.at(0.0, [7e6, 0, 0], include=["colour"])
    assert exc.value.field == "include"


def test_include_limits_the_fields():
    s = Environment().at(0.0, [7e6, 0, 0], include=["geodetic"])
    assert s.atmosphere is None and s.gravity_ecef_m_s2 is None and s.sun_eci_m is None
    assert s.alt_m == pytest.approx(7e6 - 6378137.0)


def test_shadow_factor_behind_and_before_the_earth():
    env = Environment()
    sun = env.at(0.0, [7e6, 0, 0], include=["ephemeris"]).sun_ecef_m
    u = sun / np.linalg.norm(sun)
    s = env.at(np.zeros(2), np.array([-7e6 * u, 7e6 * u]), include=["shadow"])
    np.testing.assert_array_equal(s.shadow_factor, [0.0, 1.0])   # umbra / full sunlight
    assert s.sun_ecef_m is None                                    # not asked for


def test_sunlit_shortcut_equals_the_shadow_model():
    """The one-point path's shadow factor (shadow.factor_point, plain floats) is the shadow
    model's, to the bit (the same operations in the same order)."""
    env = Environment()
    rng = np.random.default_rng(3)
    dirs = rng.normal(size=(300, 3))
    dirs /= np.linalg.norm(dirs, axis=1)[:, None]
    radii = rng.uniform(6.38e6, 4.3e7, 300)
    for k, (d, rad) in enumerate(zip(dirs, radii, strict=True)):
        r = d * rad
        s = env.at(float(k) * 60.0, r, include=["shadow", "ephemeris"])
        want = shadow.factor(r, model="conical", r_sun_m=s.sun_ecef_m, r_moon_m=s.moon_ecef_m)
        assert s.shadow_factor == float(want), k


@pytest.mark.parametrize("config, field", [
    # found by schemathesis: an object where a model name belongs was a TypeError (500), and
    # an object as the third bodies' ephemeris was stored as if valid
    ({"rotation": {}}, "rotation"),
    ({"planet": ["earth"]}, "planet"),
    ({"ellipsoid": {"a": 1}}, "ellipsoid"),
    ({"gravity": {"ephemeris": {}}}, "gravity.ephemeris"),
    ({"gravity": {"ephemeris": "de999"}}, "gravity.ephemeris"),
])
def test_wrongly_typed_model_names_are_input_errors(config, field):
    with pytest.raises(InputError) as exc:
        validate_config({"name": "x", **config})
    assert exc.value.field == field


def test_to_arrays_holds_what_to_dict_holds():
    """The binary form of a sample (arrays kept) carries the same fields and values as its
    JSON form (lists): only the container types differ."""
    env = Environment()
    r = np.array([[7e6, 0.0, 0.0], [0.0, 7e6, 1e5]])
    s = env.at(np.array([0.0, 60.0]), r)
    plain, arrays = s.to_dict(), s.to_arrays()
    assert plain.keys() == arrays.keys()
    for k, v in plain.items():
        a = arrays[k]
        if isinstance(v, dict):
            assert v.keys() == a.keys(), k
            for kk, vv in v.items():
                assert np.asarray(a[kk]).tolist() == vv, (k, kk)
        else:
            assert (np.asarray(a).tolist() if isinstance(a, np.ndarray) else a) == v, k
