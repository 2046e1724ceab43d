"""Large batches are computed in a compute thread, small ones on the event loop
(server/offload.py), with the same answers either way."""
from __future__ import annotations

import threading

import numpy as np
import pytest

from envcore import atmosphere


@pytest.fixture
def threads_used(monkeypatch):
    """The names of the threads that ran each offloaded job."""
    import anyio.to_thread
    used: list[str] = []
    real = anyio.to_thread.run_sync

    async def spy(func, *args, **kwargs):
        def wrapped():
            used.append(threading.current_thread().name)
            return func(*args)
        return await real(wrapped, **kwargs)
    monkeypatch.setattr("server.offload.anyio.to_thread.run_sync", spy)
    return used


def test_small_body_on_the_loop_large_body_in_a_thread(client, threads_used):
    from server.offload import OFFLOAD_BYTES
    small = {"alt_m": [1000.0, 2000.0], "model": "us76"}
    assert client.post("/v1/atmosphere", json=small).status_code == 200
    assert threads_used == []
    alt = np.linspace(0.0, 80e3, 2000)
    large = {"alt_m": alt.tolist(), "model": "us76"}
    import json
    assert len(json.dumps(large)) >= OFFLOAD_BYTES
    r = client.post("/v1/atmosphere", json=large)
    assert r.status_code == 200
    assert len(threads_used) == 1 and threads_used[0] != threading.main_thread().name
    # the thread's answer is envcore's own, to the bit (JSON keeps shortest round-trip floats)
    direct = atmosphere.evaluate("us76", alt)
    np.testing.assert_array_equal(r.json()["density_kg_m3"], direct.density_kg_m3)
    np.testing.assert_array_equal(r.json()["temperature_K"], direct.temperature_K)


def test_errors_from_a_thread_are_the_documented_4xx(client, expect_error, threads_used):
    alt = [1000.0] * 1500 + [5e6]    # one point above us76's ceiling, at index 1500
    body = expect_error(client.post("/v1/atmosphere", json={"alt_m": alt, "model": "us76"}),
                        422, "OutOfDomainError", "alt_m")
    assert body["index"] == 1500
    assert len(threads_used) == 1


def test_compute_threads_setting(monkeypatch):
    from server import Settings
    from server.offload import default_threads
    monkeypatch.setenv("ENVCORE_COMPUTE_THREADS", "3")
    assert Settings.from_env().compute_threads == 3
    monkeypatch.setenv("ENVCORE_COMPUTE_THREADS", "-1")
    with pytest.raises(ValueError, match="ENVCORE_COMPUTE_THREADS"):
        Settings.from_env()
    assert 1 <= default_threads() <= 8
