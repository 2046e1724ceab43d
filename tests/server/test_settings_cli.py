"""Settings from ENVCORE_* variables, CORS, option types, and `envcore serve`."""
from __future__ import annotations

import os
import subprocess
import sys

import httpx
import pytest

from server import Settings, create_app
from server.testing import free_port, wait_until_up


def test_settings_from_environment():
    s = Settings.from_env({"ENVCORE_PORT": "9001", "ENVCORE_MAX_POINTS": "10",
                           "ENVCORE_CORS_ORIGINS": "http://a.example, http://b.example",
                           "ENVCORE_API_KEY": "k", "ENVCORE_SCENE_STALE_S": "2.5"})
    assert (s.port, s.max_points, s.api_key, s.scene_stale_s) == (9001, 10, "k", 2.5)
    assert s.cors_origins == ("http://a.example", "http://b.example")
    assert Settings.from_env({}) == Settings()
    with pytest.raises(ValueError, match="ENVCORE_PORT"):
        Settings.from_env({"ENVCORE_PORT": "eighty"})
    with pytest.raises(ValueError, match="ENVCORE_MAX_POINTS"):
        Settings.from_env({"ENVCORE_MAX_POINTS": "0"})


def test_cors_closed_by_default_and_configurable(tmp_path):
    from fastapi.testclient import TestClient
    with TestClient(create_app(Settings(data_dir=str(tmp_path)))) as c:
        r = c.get("/healthz", headers={"origin": "http://evil.example"})
        assert "access-control-allow-origin" not in r.headers
    app = create_app(Settings(data_dir=str(tmp_path), cors_origins=("http://ok.example",)))
    with TestClient(app) as c:
        r = c.get("/healthz", headers={"origin": "http://ok.example"})
        assert r.headers["access-control-allow-origin"] == "http://ok.example"


def test_option_types_are_checked(client, expect_error):
    expect_error(client.post("/v1/gravity", json={
        "model": "spherical_harmonics", "r_ecef_m": [7e6, 0, 0], "options": {"degree": "x"}}),
        422, "InputError", "degree")


def test_envcore_serve(tmp_path):
    port = free_port()
    env = dict(os.environ, ENVCORE_DATA_DIR=str(tmp_path))
    proc = subprocess.Popen([sys.executable, "-m", "envcli", "serve", "--port", str(port),
                             "--log-level", "warning"], env=env, stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True)
    try:
        if not wait_until_up(f"http://127.0.0.1:{port}/healthz", 30, proc):
            pytest.fail("envcore serve did not answer")
        assert httpx.get(f"http://127.0.0.1:{port}/v1/environments").status_code == 200
    finally:
        proc.terminate()
        out, _ = proc.communicate(timeout=10)
    assert f"http://127.0.0.1:{port}" in out


def test_two_workers_share_the_store(tmp_path):
    """envcore serve --workers 2: each worker reads the other's writes (one JSON store)."""
    port = free_port()
    env = dict(os.environ, ENVCORE_DATA_DIR=str(tmp_path))
    proc = subprocess.Popen([sys.executable, "-m", "envcli", "serve", "--port", str(port),
                             "--workers", "2", "--log-level", "warning"], env=env,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    url = f"http://127.0.0.1:{port}"
    try:
        if not wait_until_up(url + "/healthz", 60, proc):
            pytest.fail("envcore serve --workers 2 did not answer")
        with httpx.Client(base_url=url, timeout=10) as c:
            for i in range(12):
                assert c.post("/v1/environments", json={"name": f"w{i}"}).status_code == 201
        for _ in range(3):      # new connections: the kernel spreads them over the workers
            for i in range(12):
                assert httpx.get(f"{url}/v1/environments/w{i}", timeout=10).status_code == 200
        names = [e["name"] for e in httpx.get(url + "/v1/environments").json()["environments"]]
        assert names == ["default"] + sorted(f"w{i}" for i in range(12))
    finally:
        proc.terminate()
        proc.wait(20)
