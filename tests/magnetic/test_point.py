"""magnetic.PointField (one point, compiled kernels, little Python): NOAA's test values, and
equal to magnetic.field bit for bit (the same kernels on the same numbers)."""
from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest

from envcore import magnetic

REF = Path(__file__).parents[1] / "reference"
DISABLED = os.environ.get("ENVCORE_NO_CKERNELS", "").strip() not in ("", "0")
needs_c = pytest.mark.skipif(DISABLED or magnetic._synth.BACKEND != "c",
                             reason="PointField uses envcore._ckernels")


def _table(name):
    lines = [ln for ln in (REF / name).read_text().splitlines() if ln and not ln.startswith("#")]
    header = lines[0].split(",")
    data = np.array([[float(x) for x in ln.split(",")] for ln in lines[1:]])
    return {k: data[:, i] for i, k in enumerate(header)}


@needs_c
def test_noaa_test_values():
    d = _table("wmm2025_test_values.csv")
    pf = magnetic.PointField("wmm2025")
    for i in range(d["date"].size):
        f = pf(float(d["lat"][i]), float(d["lon"][i]), float(d["alt"][i]) * 1000.0,
               float(d["date"][i]))
        # the published rounding: 0.1 nT and 0.01 deg (as tests/magnetic/test_wmm.py)
        for attr, col in (("north_nT", "x"), ("east_nT", "y"), ("down_nT", "z"),
                          ("horizontal_nT", "h"), ("total_nT", "f")):
            assert abs(getattr(f, attr) - d[col][i]) < 0.1, (i, attr)
        for attr, col in (("inclination_deg", "incl"), ("declination_deg", "decl")):
            assert abs((getattr(f, attr) - d[col][i] + 180.0) % 360.0 - 180.0) < 0.01, (i, attr)


@needs_c
@pytest.mark.parametrize("model,rates", [("wmm2025", True), ("wmm2025", False),
                                         ("wmm", True), ("wmm2020", True)])
def test_equals_field_bit_for_bit(model, rates):
    rng = np.random.default_rng(5)
    pf = magnetic.PointField(model, secular_variation=rates)
    span = {"wmm": (2010.0, 2030.0), "wmm2020": (2020.0, 2025.0)}.get(model, (2025.0, 2030.0))
    for k in range(150):
        lat = [90.0, -90.0, 0.0][k] if k < 3 else float(rng.uniform(-90, 90))
        lon, h = float(rng.uniform(-180, 180)), float(rng.uniform(-1000, 850e3))
        year = float(rng.uniform(*span))
        rot = np.linalg.qr(rng.normal(size=(3, 3)))[0]
        got = pf(lat, lon, h, year, rot=rot)
        want = magnetic.field(model, lat, lon, h, decimal_year=year, rotation=None,
                              secular_variation=rates)
        for name in magnetic.MagneticField.__dataclass_fields__:
            a, b = getattr(got, name), getattr(want, name)
            if name == "b_eci_nT":        # rot @ b_ecef in the C kernel vs numpy's matmul
                np.testing.assert_allclose(a, rot @ want.b_ecef_nT, rtol=1e-14, atol=1e-9)
            elif b is None or isinstance(b, str):
                assert a == b, name
            else:
                assert np.array_equal(np.asarray(a), np.asarray(b)), (k, name, a, b)


@needs_c
def test_outside_the_domain_is_none():
    pf = magnetic.PointField("wmm2025")
    assert pf(10.0, 20.0, 1e4, 2031.0) is None               # outside the 5-year span
    assert pf(10.0, 20.0, 900e3, 2026.0) is None             # above 850 km
    assert pf(91.0, 20.0, 1e4, 2026.0) is None
    up = pf(10.0, 20.0, 900e3, 2026.0, allow_extrapolation=True)
    want = magnetic.field("wmm2025", 10.0, 20.0, 900e3, decimal_year=2026.0,
                          allow_extrapolation=True, rotation=None)
    assert up.total_nT == float(want.total_nT)
    assert up.b_eci_nT is None                                # no rotation given


def test_without_the_compiled_kernels_is_none(monkeypatch):
    pf = magnetic.PointField("wmm2025")
    monkeypatch.setattr(pf, "_ck", None)
    assert pf(10.0, 20.0, 1e4, 2026.0) is None               # the caller calls field()
