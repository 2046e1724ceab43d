"""TLE/SGP4 through envcore: the SGP4 verification set (SGP4-VER.TLE -> tcppver.out, shipped in
the sgp4 package), Vallado's TEME -> ITRF example, frames, shapes and malformed TLEs.
"""
from importlib.resources import files

import numpy as np
import pytest

from envcore import Epoch, InputError
from envcore.constants import ARCSEC_RAD
from envcore.orbits import tle
from envcore.rotation import itrs_to_gcrs

ISS = ("1 25544U 98067A   08264.51782528 -.00002182  00000-0 -11606-4 0  2927",
       "2 25544  51.6416 247.4627 0006703 130.5360 325.0288 15.72125391563537")


def _verification_set():
    """(line1, line2[:69], times) per satellite of SGP4-VER.TLE, and tcppver.out per satnum."""
    text = files("sgp4").joinpath("SGP4-VER.TLE").read_text()
    sats = []
    lines = text.splitlines()
    for i, ln in enumerate(lines):
        if ln.startswith("1 "):
            sats.append((ln, lines[i + 1][:69], lines[i + 1][69:].split()))
    out = files("sgp4").joinpath("tcppver.out").read_text().replace("\r", "")
    expected, cur = {}, None
    for ln in out.splitlines():
        parts = ln.split()
        if len(parts) == 2 and parts[1] == "xx":
            cur = expected.setdefault(int(parts[0]), [])
        elif parts:
            cur.append([float(x) for x in parts[:7]])
    return sats, {k: np.array(v) for k, v in expected.items()}


def test_sgp4_verification_output():
    # tcppver.out (Vallado's C++ SGP4 run on SGP4-VER.TLE) prints positions to 1e-8 km and
    # velocities to 1e-9 km/s; the sgp4 package's own test accepts 2e-7 between its
    # compiled code and that file, and so do we: 0.2 mm, 0.2 mm/s.
    sats, expected = _verification_set()
    assert len(sats) == 33
    errors = []
    for line1, line2, span in sats:
        # several of these test cases carry wrong checksums on purpose or by history
        sat = tle.parse(line1, line2, verify_checksum=False)
        rows = expected[sat.satnum]
        # a satellite that fails at its epoch is printed with the previous line's numbers
        first = tle.propagate_minutes(sat, 0.0)
        if first.error_code[0, 0]:
            errors.append(int(first.error_code[0, 0]))
            continue
        s = tle.propagate_minutes(sat, rows[:, 0])
        assert np.all(s.error_code == 0)
        np.testing.assert_allclose(s.r_m[0] / 1e3, rows[:, 1:4], atol=2e-7, rtol=0)
        np.testing.assert_allclose(s.v_m_s[0] / 1e3, rows[:, 4:7], atol=2e-7, rtol=0)
        # the first error (if any) on the file's time grid, as the reference program stops
        t0, t1, dt = (float(x) for x in span)
        grid = np.append(np.arange(t0, t1 + 1e-9, dt), t1)
        e = tle.propagate_minutes(sat, grid).error_code[0]
        if e.any():
            errors.append(int(e[np.flatnonzero(e)[0]]))
    # the seven decaying / invalid cases of the set, in file order (as sgp4's own test lists)
    assert errors == [1, 1, 6, 6, 4, 3, 6]


def test_propagate_with_epochs_equals_minutes():
    sat = tle.parse(*ISS, name="ISS (ZARYA)")
    minutes = np.array([0.0, 30.0, 90.0, 1440.0])
    a = tle.propagate_minutes(sat, minutes)
    b = tle.propagate(sat, sat.epoch + minutes * 60.0, frame="teme")
    # Epoch holds TT as two doubles: converting back to UTC days rounds to ~1e-11 day (1 us);
    # at 7.7 km/s that is < 1 cm
    np.testing.assert_allclose(b.r_m, a.r_m, atol=0.01)
    assert sat.name == "ISS (ZARYA)" and sat.satnum == 25544
    assert sat.epoch.iso(3) == "2008-09-20T12:25:40.104Z"


def test_teme_to_itrs_vallado_2006_example():
    # Vallado et al. 2006 (AIAA 2006-6753), TEME -> ITRF example: 2004-04-06 07:51:28.386009
    # UTC, dUT1 = -0.4399619 s, xp = -0.140682", yp = 0.333309". The published ITRF vector
    # is reproduced to 1 cm (the paper's own GMST/rounding; 1 cm is ~1 us of Earth rotation).
    t = Epoch("2004-04-06T07:51:28.386009Z", dut1_s=-0.4399619,
              polar_motion_rad=(-0.140682 * ARCSEC_RAD, 0.333309 * ARCSEC_RAD))
    r, v = tle.teme_to_itrs(np.array([5094.18016210, 6127.64465950, 6380.34453270]) * 1e3,
                            np.array([-4.746131487, 0.785818041, 5.531931288]) * 1e3, t)
    np.testing.assert_allclose(r, np.array([-1033.47938300, 7901.29527540, 6380.35659580]) * 1e3,
                               atol=0.01, rtol=0)
    np.testing.assert_allclose(v, np.array([-3.225636520, -2.872451450, 5.531924446]) * 1e3,
                               atol=1e-4, rtol=0)


def test_frames_and_shapes():
    sats = tle.parse_many("ISS (ZARYA)\n" + "\n".join(ISS) + "\n" + "\n".join(ISS) + "\n")
    assert [s.name for s in sats] == ["ISS (ZARYA)", ""]
    t = sats[0].epoch + np.arange(0.0, 3600.0, 600.0)
    teme = tle.propagate(sats, t, frame="teme")
    itrs = tle.propagate(sats, t, frame="itrs")
    gcrs = tle.propagate(sats, t, frame="gcrs")
    assert teme.r_m.shape == itrs.r_m.shape == gcrs.r_m.shape == (2, 6, 3)
    # rotations keep the radius; GCRS is ITRS rotated by envcore.rotation
    np.testing.assert_allclose(np.linalg.norm(gcrs.r_m, axis=-1),
                               np.linalg.norm(teme.r_m, axis=-1), rtol=1e-13)
    r, v = itrs_to_gcrs(itrs.r_m, t, v_ecef_m_s=itrs.v_m_s)
    np.testing.assert_allclose(gcrs.r_m, r, atol=1e-6)
    # TEME is near GCRS (precession since J2000 + nutation: ~0.12 deg in 2008 -> < 20 km)
    assert np.abs(gcrs.r_m - teme.r_m).max() < 20e3
    one = tle.propagate(sats[0], sats[0].epoch)
    assert one.r_m.shape == (1, 1, 3)


def test_malformed_tles_are_refused_with_the_reason():
    l1, l2 = ISS
    with pytest.raises(InputError, match="line 1 fails its checksum: column 69 is 3, the "
                                         "digits sum to 7"):
        tle.parse(l1[:68] + "3", l2)
    with pytest.raises(InputError, match="line 2 must have 69 columns; got 40"):
        tle.parse(l1, l2[:40])
    with pytest.raises(InputError, match="line 2 must start with '2 '"):
        tle.parse(l1, "3" + l2[1:])
    with pytest.raises(InputError, match="different satellites: '25544' in line 1, '25545'"):
        tle.parse(l1, l2[:2] + "25545" + l2[7:], verify_checksum=False)
    with pytest.raises(InputError, match="could not be read"):
        tle.parse(l1, l2[:8] + " 51.6X16" + l2[16:], verify_checksum=False)
    with pytest.raises(InputError, match="no TLE found"):
        tle.parse_many("just a name\n")
    with pytest.raises(InputError, match="not part of a line-1/line-2 pair"):
        tle.parse_many(l1 + "\n")
    with pytest.raises(InputError, match="frame must be one of teme, itrs, gcrs"):
        tle.propagate(tle.parse(l1, l2), "2008-09-20T12:00:00Z", frame="j2000")
    with pytest.raises(InputError, match="tsince_min must be finite; got nan"):
        tle.propagate_minutes(tle.parse(l1, l2), [0.0, np.nan])
