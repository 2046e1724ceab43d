"""Fixtures of the service tests: an in-process app (TestClient) and a live uvicorn server."""
from __future__ import annotations

import warnings

import pytest

warnings.filterwarnings("ignore", message=".*httpx2.*")


@pytest.fixture
def settings(tmp_path):
    from server import Settings
    return Settings(data_dir=str(tmp_path / "store"))


@pytest.fixture
def app(settings):
    from server import create_app
    return create_app(settings)


@pytest.fixture
def client(app):
    from fastapi.testclient import TestClient
    with TestClient(app, raise_server_exceptions=False) as c:
        yield c


@pytest.fixture(scope="session")
def live(tmp_path_factory):
    from server.testing import LiveServer
    with LiveServer(tmp_path_factory.mktemp("live-store")) as srv:
        yield srv


def error_of(resp, status: int, type_: str | None = None, field: str | None = None) -> dict:
    """Assert the documented error shape and return the body."""
    assert resp.status_code == status, resp.text
    body = resp.json()
    assert set(body) == {"type", "detail", "field", "index", "valid_range"}, body
    assert "Traceback" not in body["detail"]
    if type_ is not None:
        assert body["type"] == type_, body
    if field is not None:
        assert body["field"] == field, body
    return body


@pytest.fixture
def expect_error():
    return error_of
