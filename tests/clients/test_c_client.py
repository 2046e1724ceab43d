"""The C client (clients/c): build it with the system compiler and libcurl, run it against a
live service, compare with envcore's direct results."""
from __future__ import annotations

import os
import shutil
import subprocess

import numpy as np
import pytest

from envcore import atmosphere, gravity


def _skip(reason: str):
    """Skip here; in CI (CI=true) a missing tool is a failure, never a silent skip."""
    if os.environ.get("CI") == "true":
        pytest.fail(reason)
    pytest.skip(reason)


ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
CDIR = os.path.join(ROOT, "clients", "c")


def _have_libcurl() -> bool:
    return any(os.path.exists(p) for p in ("/usr/include/curl/curl.h",
                                           "/usr/include/x86_64-linux-gnu/curl/curl.h",
                                           "/usr/include/aarch64-linux-gnu/curl/curl.h"))


@pytest.fixture(scope="module")
def envquery(tmp_path_factory):
    if shutil.which("cc") is None or shutil.which("make") is None:
        _skip("no C compiler/make on this machine")
    if not _have_libcurl():
        _skip("libcurl headers missing: apt-get install -y libcurl4-openssl-dev "
                    "(.ci/run installs them)")
    out = tmp_path_factory.mktemp("cbuild")
    subprocess.run(["make", "-s", "-C", CDIR, f"OUT={out}"], check=True)
    return str(out / "envquery")


def _parse(stdout: str) -> dict:
    lines = {}
    for line in stdout.splitlines():
        head, _, rest = line.partition(" ")
        lines[head] = rest
    return lines


def _kv(text: str) -> dict:
    out = {}
    for part in text.split(" "):
        if "=" in part:
            k, v = part.split("=", 1)
            out[k] = v
    return out


def test_c_client_against_live_service(envquery, live):
    proc = subprocess.run([envquery, live.url, "11000", "45", "7"], capture_output=True,
                          text=True, timeout=60)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    lines = _parse(proc.stdout)
    geo = _kv(lines["geodetic"])
    assert float(geo["lat_deg"]) == pytest.approx(45.0, abs=1e-9)
    assert float(geo["alt_m"]) == pytest.approx(11000.0, abs=1e-6)
    # the unknown model is the documented 404 with the valid names
    assert lines["unknown-model"].startswith("error=404")
    kv = _kv(lines["atmosphere"])
    state = atmosphere.evaluate("us76", 11000.0, 45.0, 7.0)
    for k in ("temperature_K", "pressure_Pa", "density_kg_m3", "speed_of_sound_m_s"):
        # %.17g round-trips a double exactly
        assert float(kv[k]) == float(getattr(state, k)), k
    kv = _kv(lines["gravity"])
    r = np.array([float(x) for x in kv["r_ecef_m"].split(",")])
    g = [float(x) for x in kv["acceleration_m_s2"].split(",")]
    assert g == list(np.asarray(gravity.acceleration("j2", r)))
