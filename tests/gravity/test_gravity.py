"""Gravity: spherical harmonics against the closed-form J2 and zonal models, the potential's
gradient, WGS84 normal gravity (Somigliana), poles and axis, third bodies, the registry, the
ICGEM reader and bad input.

Every test runs on both spherical-harmonic kernels, the compiled one (``envcore._ckernels``)
and the numpy fallback (the ``sh_backend`` fixture); tests/gravity/test_gravity_kernels.py compares
the two directly.

Published values: tests/reference/gravity_ephemeris_reference.md.
"""
import gzip
import importlib
import math

import numpy as np
import pytest

from envcore import Epoch, InputError, OutOfDomainError, UnknownModelError, geodesy, gravity
from envcore.constants import EGM96_C20_NORMALIZED, EGM96_GM_M3_S2
from envcore.gravity import third_body

harmonics = importlib.import_module("envcore.gravity._harmonics")


@pytest.fixture(autouse=True, params=["c", "numpy"])
def sh_backend(request, monkeypatch):
    if request.param == "c":
        request.getfixturevalue("ckernels")
    monkeypatch.setattr(harmonics, "BACKEND", request.param)
    return request.param

# WGS84 normal gravity, NIMA TR8350.2 eq. 4-1 and table 3.4 (reference file).
GAMMA_E = 9.7803253359
GAMMA_P = 9.8321849378
K_SOMIGLIANA = 0.00193185265241
E2 = 6.69437999014e-3
J4_NORMAL = -0.00000237091222          # GRS80 (Moritz 1980)

RNG = np.random.default_rng(20261212)


def _random_points(n, r_lo=6.5e6, r_hi=4.5e7):
    v = RNG.normal(size=(n, 3))
    v /= np.linalg.norm(v, axis=1)[:, None]
    return v * RNG.uniform(r_lo, r_hi, n)[:, None]


def _rel(a, b):
    return np.max(np.abs(np.asarray(a) - b)) / np.max(np.abs(b))


# ---------------------------------------------------------------------------- coefficients
def test_shipped_coefficients_match_published_values():
    egm96 = gravity.get_field("egm96")
    # The shipped EGM96 copy has 11 significant digits (tools/extract_gravity.py): 1e-10 rel.
    for (n, m, c, s) in [(2, 0, -0.484165371736e-03, 0.0),
                         (2, 1, -0.186987635955e-09, 0.119528012031e-08),
                         (2, 2, 0.243914352398e-05, -0.140016683654e-05),
                         (6, 0, -0.149957994714e-06, 0.0)]:
        assert egm96.c[n, m] == pytest.approx(c, rel=1e-10)
        assert egm96.s[n, m] == pytest.approx(s, rel=1e-10, abs=1e-30)
    assert egm96.max_degree == 360 and egm96.gm_m3_s2 == 3986004.415e8
    egm08 = gravity.get_field("egm2008")
    assert egm08.max_degree == 120 and egm08.radius_m == 6378136.3
    assert egm08.c[2, 0] == -0.484165143790815e-03          # exact copy (15 digits)
    assert egm08.tide_system == "tide_free"


# ---------------------------------------------------------------------- SH vs closed forms
def test_sh_degree2_zonal_equals_j2_to_1e12():
    r = _random_points(200, 6.36e6, 4.3e7)
    # j2 uses the published C20 (12 digits); use the same value in the SH field so that the
    # comparison tests the algorithms, not the 11-digit rounding of the shipped EGM96 copy.
    f96 = gravity.get_field("egm96")
    c = np.zeros((3, 3))
    c[0, 0], c[2, 0] = 1.0, EGM96_C20_NORMALIZED
    field = gravity.SphericalHarmonicField("c20", f96.gm_m3_s2, f96.radius_m, c, np.zeros((3, 3)))
    a_sh = gravity.acceleration("spherical_harmonics", r, coefficients=field, degree=2)
    a_j2 = gravity.acceleration("j2", r)
    rel = np.linalg.norm(a_sh - a_j2, axis=1) / np.linalg.norm(a_j2, axis=1)
    assert rel.max() < 1e-12
    # and with the shipped set truncated to (2, 0): C20 differs by 4e-15 (rounding), 1e-12 still
    a_96 = gravity.acceleration("egm96", r, degree=2, order=0)
    assert (np.linalg.norm(a_96 - a_j2, axis=1) / np.linalg.norm(a_j2, axis=1)).max() < 1e-12


def test_zonal6_equals_sh_zonal_part():
    r = _random_points(200, 6.36e6, 4.3e7)
    a_sh = gravity.acceleration("spherical_harmonics", r, coefficients="egm96", degree=6,
                                order=0)
    a_z6 = gravity.acceleration("zonal6", r)
    # zonal6 holds the 12-digit published J2..J6, the SH copy 11 digits: the J3..J6 part is
    # ~1e-6 of |a|, so the rounding is < 1e-16 of |a|; 1e-12 bounds the arithmetic.
    rel = np.linalg.norm(a_sh - a_z6, axis=1) / np.linalg.norm(a_z6, axis=1)
    assert rel.max() < 1e-12


def test_degree0_is_point_mass():
    r = _random_points(50)
    a = gravity.acceleration("spherical_harmonics", r, degree=0)
    assert _rel(a, gravity.acceleration("point", r)) < 1e-14


@pytest.mark.parametrize("model,opts", [
    ("point", {}), ("j2", {}), ("zonal6", {}), ("uniform", {}),
    ("spherical_harmonics", {"degree": 20}), ("egm96", {"degree": 12, "order": 7}),
    ("j2", {"centrifugal": True}), ("spherical_harmonics", {"degree": 8, "centrifugal": True}),
])
def test_acceleration_is_gradient_of_potential(model, opts):
    r = _random_points(20, 6.4e6, 2e7)
    a = gravity.acceleration(model, r, **opts)
    h = 1.0
    grad = np.empty_like(r)
    for i in range(3):
        e = np.zeros(3)
        e[i] = h
        grad[:, i] = (gravity.potential(model, r + e, **opts)
                      - gravity.potential(model, r - e, **opts)) / (2 * h)
    # U ~ 6e7 m^2/s^2: rounding 1e-16 * 6e7 / (2 h) ~ 3e-9 m/s^2; truncation h^2 U'''/6 ~ 1e-13.
    assert np.max(np.abs(grad - a)) < 1e-7


def test_third_body_is_gradient_of_tidal_potential():
    t = Epoch("2026-12-12T12:00:00Z")
    r = _random_points(10, 7e6, 4.3e7)
    a = third_body.acceleration(r, t)
    h = 10.0
    grad = np.empty_like(r)
    for i in range(3):
        e = np.zeros(3)
        e[i] = h
        grad[:, i] = (third_body.acceleration(r + e, t, potential=True)[1]
                      - third_body.acceleration(r - e, t, potential=True)[1]) / (2 * h)
    # tidal U ~ 1e2 m^2/s^2 at GEO: rounding ~1e-14/20 m; the field varies on ~1e8 m scales.
    assert np.max(np.abs(grad - a)) < 1e-11


# ------------------------------------------------------------------- published normal gravity
def _somigliana(lat_deg):
    s2 = np.sin(np.radians(lat_deg)) ** 2
    return GAMMA_E * (1 + K_SOMIGLIANA * s2) / np.sqrt(1 - E2 * s2)


@pytest.mark.parametrize("model", ["j2", "zonal6"])
def test_normal_gravity_equator_and_pole(model):
    r = geodesy.geodetic_to_ecef(np.array([0.0, 90.0, -90.0]), 30.0, 0.0)
    g = np.linalg.norm(gravity.acceleration(model, r, centrifugal=True), axis=1)
    # Required bound 1e-4 m/s^2: EGM96 J2..J6 against the level-ellipsoid field (GM differs by
    # 8e-10, J2 by 3e-9 relative).
    assert abs(g[0] - GAMMA_E) < 1e-4
    if model == "zonal6":
        assert abs(g[1] - GAMMA_P) < 1e-4
        # The odd zonals (EGM96 J3, J5; the normal field has none) make the poles differ:
        # |g| changes by -/+ sum_odd GM J_n a^n (n+1)/b^(n+2) at the north/south pole
        # (a_z of a J_n term at u = +-1), 1.1e-4 m/s^2; the mean of the poles is within 1e-4.
        from envcore.gravity._simple import J_EGM96
        b = geodesy.ellipsoid().b_m
        odd = sum(EGM96_GM_M3_S2 * J_EGM96[n] * 6378136.3 ** n * (n + 1) / b ** (n + 2)
                  for n in (3, 5))
        assert abs(0.5 * (g[1] + g[2]) - GAMMA_P) < 1e-4
        assert abs((g[2] - g[1]) - 2 * odd) < 1e-9
    else:
        # J2 alone misses the normal field's J4 = -2.37e-6, which adds 5 GM |J4| a^4/b^6
        # = 1.19e-4 m/s^2 at the poles (a_z of a J4 term at u = 1); with it, 2e-5.
        b = geodesy.ellipsoid().b_m
        j4_pole = 5 * EGM96_GM_M3_S2 * abs(J4_NORMAL) * 6378136.3 ** 4 / b ** 6
        assert np.all(np.abs(g[1:] + j4_pole - GAMMA_P) < 2e-5)


def test_normal_gravity_all_latitudes_and_sh_anomaly_bound():
    lat = np.linspace(-90, 90, 37)
    r = geodesy.geodetic_to_ecef(lat, 77.0, 0.0)
    g6 = np.linalg.norm(gravity.acceleration("zonal6", r, centrifugal=True), axis=1)
    # The normal field is symmetric about the equator; the odd zonals J3, J5 are not (up to
    # 1.1e-4 m/s^2 at the poles, see above): compare the mean of latitudes +phi and -phi.
    even = 0.5 * (g6 + g6[::-1])
    assert np.max(np.abs(even - _somigliana(lat))) < 1e-4
    assert np.max(np.abs(g6 - _somigliana(lat))) < 2e-4
    # Full field: gravity anomalies (full field minus normal gravity) stay within a few
    # hundred mGal (a few 1e-3 m/s^2) everywhere on Earth, and are smaller at degree 120:
    # bound 5e-3 m/s^2 (a units or frame error would show as >= 1e-2).
    pts = geodesy.geodetic_to_ecef(RNG.uniform(-90, 90, 300), RNG.uniform(-180, 180, 300), 0.0)
    lat_p = geodesy.ecef_to_geodetic(pts)[0]
    g = np.linalg.norm(gravity.acceleration("spherical_harmonics", pts, degree=120,
                                            centrifugal=True), axis=1)
    assert np.max(np.abs(g - _somigliana(lat_p))) < 5e-3


def test_centrifugal_term_is_off_by_default_and_exact():
    r = np.array([6378137.0, 1e5, 3e5])
    a0 = gravity.acceleration("j2", r)
    a1 = gravity.acceleration("j2", r, centrifugal=True)
    w2 = gravity.OMEGA_RAD_S ** 2
    np.testing.assert_allclose(a1 - a0, [w2 * r[0], w2 * r[1], 0.0], rtol=0, atol=1e-15)


# ------------------------------------------------------------------------- poles, axis, shapes
@pytest.mark.parametrize("model,opts", [("j2", {}), ("zonal6", {}), ("point", {}),
                                        ("spherical_harmonics", {"degree": 120}),
                                        ("egm96", {"degree": 60}), ("egm96", {"degree": 360})])
def test_no_nan_on_the_axis(model, opts):
    z = geodesy.ellipsoid().b_m
    r = np.array([[0.0, 0.0, z], [0.0, 0.0, -z], [0.0, 0.0, 4e7], [1e-300, 0.0, z],
                  [1e-9, -1e-9, -z - 10.0]])
    a = gravity.acceleration(model, r, **opts)
    u = gravity.potential(model, r, **opts)
    assert np.all(np.isfinite(a)) and np.all(np.isfinite(u))
    # On the axis the field is along the axis up to the tesseral terms (< 1e-3 m/s^2 here)
    # and continuous: the point 1e-9 m off the axis agrees with the one on it.
    assert np.all(np.abs(a[:2, :2]) < 1e-3)
    np.testing.assert_allclose(a[3], a[0], rtol=0, atol=1e-12)


def test_arrays_equal_per_point_and_shapes():
    r = _random_points(12).reshape(3, 4, 3)
    a = gravity.acceleration("spherical_harmonics", r, degree=10)
    assert a.shape == (3, 4, 3)
    for idx in np.ndindex(3, 4):
        # equal up to the summation order of the matrix products (1 ulp)
        np.testing.assert_allclose(
            a[idx], gravity.acceleration("spherical_harmonics", r[idx], degree=10),
            rtol=1e-14, atol=1e-20)
    assert gravity.acceleration("j2", [7e6, 0, 0]).shape == (3,)
    assert np.ndim(gravity.potential("j2", [7e6, 0, 0])) == 0
    # chunked evaluation (> one chunk of 4096 points) equals the direct one
    big = _random_points(9000)
    a_big = gravity.acceleration("egm2008", big, degree=6)
    np.testing.assert_allclose(a_big[8990:], gravity.acceleration("egm2008", big[8990:],
                                                                   degree=6), rtol=1e-14)


def test_models_registry():
    expected = {"none", "uniform", "point", "j2", "zonal6", "spherical_harmonics"}
    assert expected <= set(gravity.MODELS)
    for name, info in gravity.MODELS.items():
        assert info.name == name and info.reference and info.description
        assert any(p.name == "centrifugal" for p in info.parameters)
        d = info.to_dict()
        assert d["name"] == name
    assert gravity.MODELS["spherical_harmonics"].validity["alt_m"][0] == -1000.0
    r = np.array([7e6, 1e6, 0.0])
    np.testing.assert_array_equal(gravity.MODELS["j2"].function(r), gravity.acceleration("j2", r))
    np.testing.assert_array_equal(gravity.acceleration("none", r), 0.0)
    np.testing.assert_array_equal(gravity.acceleration("uniform", r), [0, 0, -9.80665])


def test_egm2008_and_egm96_agree_at_low_degree():
    # Two independent fields: their degree-12 accelerations differ by the field differences,
    # a few 1e-8 relative (a few 1e-7 m/s^2, about 0.03 mGal)
    r = _random_points(100, 6.6e6, 7.5e6)
    a08 = gravity.acceleration("egm2008", r, degree=12)
    a96 = gravity.acceleration("egm96", r, degree=12)
    assert np.max(np.linalg.norm(a08 - a96, axis=1)) < 2e-6


# ------------------------------------------------------------------------------ third bodies
def test_third_body_on_geo_known_size_and_direct_difference():
    from envcore import ephemeris
    t = Epoch("2026-12-12T12:00:00Z")
    lon = np.radians(np.arange(0, 360, 5.0))
    geo = 42164e3 * np.stack([np.cos(lon), np.sin(lon), np.zeros_like(lon)], axis=1)
    for body, lo, hi in (("moon", 6.2e-6, 9.3e-6), ("sun", 3.1e-6, 3.6e-6)):
        a = third_body.acceleration(geo, t, bodies=(body,))
        mag = np.linalg.norm(a, axis=1)
        # Extreme over the ring: near-alignment with the body; bounds from the reference file
        # (lunar/solar distance range; the body's declination reduces the maximum < 10 %).
        assert lo * 0.85 < mag.max() < hi
        s = ephemeris.position(body, t, frame="ecef")
        d = third_body.direct(geo, s, third_body.GM[body])
        # the direct difference loses ~|s|/|r| (x1e4 for the Sun): agreement to 1e-10 relative
        assert np.max(np.linalg.norm(a - d, axis=1)) / mag.max() < 1e-10


def test_total_is_earth_plus_sun_plus_moon():
    t = Epoch(["2026-12-12T12:00:00Z", "2027-01-01T00:00:00Z"])
    r = np.array([[42164e3, 0, 0], [7e6, 0, 1e6]])
    tot = gravity.total("zonal6", r, t)
    parts = (gravity.acceleration("zonal6", r)
             + third_body.acceleration(r, t, bodies=("sun",))
             + third_body.acceleration(r, t, bodies=("moon",)))
    np.testing.assert_allclose(tot, parts, rtol=1e-15, atol=1e-20)   # summation order
    # per-point epochs broadcast against the points
    one = gravity.total("zonal6", r[1], t[1])
    np.testing.assert_allclose(one, tot[1], rtol=1e-15, atol=1e-20)


def test_third_body_with_de405_close_to_analytic():
    pytest.importorskip("de405")
    t = Epoch("2026-12-12T12:00:00Z")
    r = np.array([42164e3, 0.0, 0.0])
    a_an = third_body.acceleration(r, t, source="analytic")
    a_de = third_body.acceleration(r, t, source="de405")
    # the analytic Moon is within 1 arcmin and 0.1 % in distance: tidal term within ~1 %
    assert np.linalg.norm(a_an - a_de) < 0.01 * np.linalg.norm(a_de)


def test_eci_acceleration_rotates_consistently():
    t = Epoch("2026-06-01T00:00:00Z")
    r_eci = np.array([7e6, 1e6, 2e6])
    from envcore import rotation
    m = rotation.gcrs_to_itrs_matrix(t, "iau2006")
    a_eci = gravity.acceleration_eci("spherical_harmonics", r_eci, t, degree=8)
    a_ecef = gravity.acceleration("spherical_harmonics", m @ r_eci, t, degree=8)
    np.testing.assert_allclose(m @ a_eci, a_ecef, rtol=0, atol=1e-14)


# --------------------------------------------------------------------------------- ICGEM .gfc
GFC = """product_type gravity_field
modelname    TESTFIELD
earth_gravity_constant 3.986004415E+14
radius       6378136.3
max_degree   3
norm         {norm}
tide_system  tide_free
key  L M C S
end_of_head ==================
gfc 0 0 1.0D+00 0.0
gfc 2 0 {c20} 0.0
gfc 2 2 {c22} {s22}
gfc 3 1 2.03D-06 2.48D-07
"""


def test_load_gfc_normalised_and_unnormalised(tmp_path):
    p = tmp_path / "test.gfc"
    p.write_text(GFC.format(norm="fully_normalized", c20="-4.84165371736E-04",
                            c22="2.43914352398E-06", s22="-1.40016683654E-06"))
    f = gravity.load_gfc(p)
    assert f.name == "TESTFIELD" and f.max_degree == 3
    assert f.c[2, 0] == -4.84165371736e-04 and f.c[3, 1] == 2.03e-06
    # unnormalised C20 = sqrt(5) Cbar20, C22 = sqrt(5/12) Cbar22 (Heiskanen & Moritz eq. 1-73)
    q = tmp_path / "raw.gfc.gz"
    with gzip.open(q, "wt") as fh:
        fh.write(GFC.format(norm="unnormalized", c20=repr(-4.84165371736e-04 * math.sqrt(5)),
                            c22=repr(2.43914352398e-06 * math.sqrt(5 / 12)),
                            s22=repr(-1.40016683654e-06 * math.sqrt(5 / 12))))
    g = gravity.load_gfc(q)
    assert g.c[2, 0] == pytest.approx(-4.84165371736e-04, rel=1e-14)
    assert g.c[2, 2] == pytest.approx(2.43914352398e-06, rel=1e-14)
    r = _random_points(5)
    a1 = gravity.acceleration("spherical_harmonics", r, coefficients=str(p), degree=2)
    gravity.register_field("mytest", f)
    a2 = gravity.acceleration("spherical_harmonics", r, coefficients="mytest", degree=2)
    np.testing.assert_array_equal(a1, a2)


# --------------------------------------------------------------------------------- bad input
def test_bad_input_messages():
    with pytest.raises(OutOfDomainError, match=r"altitude >= -1000 m .* for j2; got altitude "
                                               r"-5\.37814e\+06 m"):
        gravity.acceleration("j2", [1e6, 0, 0])
    with pytest.raises(OutOfDomainError, match=r"spherical_harmonics \(egm2008\).*at index 1"):
        gravity.acceleration("spherical_harmonics", [[7e6, 0, 0], [6.37e6, 0, 0]])
    # just below the surface is allowed (to -1 km)
    gravity.acceleration("spherical_harmonics", [6378137.0 - 900.0, 0, 0])
    with pytest.raises(OutOfDomainError, match=r"degree must be within \[0, 120\] for egm2008; "
                                               r"got 121\. Load a larger field"):
        gravity.acceleration("spherical_harmonics", [7e6, 0, 0], degree=121)
    with pytest.raises(OutOfDomainError, match=r"order must be within \[0, degree=4\]; got 5"):
        gravity.acceleration("egm96", [7e6, 0, 0], degree=4, order=5)
    with pytest.raises(InputError, match=r"r_ecef_m must be finite; got nan at index \(1, 2\)"):
        gravity.acceleration("zonal6", [[7e6, 0, 0], [7e6, 0, np.nan]])
    with pytest.raises(InputError, match=r"shape \(\.\.\., 3\)"):
        gravity.acceleration("point", [7e6, 0])
    with pytest.raises(UnknownModelError, match=r"unknown gravity model 'egm84'; valid: none, "):
        gravity.acceleration("egm84", [7e6, 0, 0])
    with pytest.raises(UnknownModelError, match=r"unknown gravity coefficient set 'jgm3'"):
        gravity.acceleration("spherical_harmonics", [7e6, 0, 0], coefficients="jgm3")
    with pytest.raises(InputError,
                       match=r"unknown option 'degree' for gravity model 'j2'; valid: "):
        gravity.acceleration("j2", [7e6, 0, 0], degree=4)
    with pytest.raises(InputError, match=r"third_bodies need the epoch"):
        gravity.acceleration("j2", [7e6, 0, 0], third_bodies=("sun",))
    with pytest.raises(InputError, match=r"third body must be 'sun' or 'moon'; got 'mars'"):
        gravity.acceleration("j2", [7e6, 0, 0], Epoch("2026-01-01"), third_bodies=("mars",))
    with pytest.raises(OutOfDomainError, match=r"singular at the centre"):
        gravity.acceleration("point", [0.0, 0.0, 0.0])
    with pytest.raises(InputError, match=r"centrifugal=True applies to the rotating ECEF"):
        gravity.acceleration_eci("j2", [7e6, 0, 0], Epoch("2026-01-01"), centrifugal=True)
    err = None
    try:
        gravity.acceleration("j2", [[7e6, 0, 0], [1e3, 0, 0]])
    except OutOfDomainError as exc:
        err = exc.to_dict()
    assert err["field"] == "r_ecef_m" and err["index"] == 1 and err["valid_range"][0] == -1000.0
