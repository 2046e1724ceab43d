"""Fixtures of the dashboard's tests: a paused scene, and the service with the dashboard live
(uvicorn in a thread of the test process, so the tests can read the scene's handles)."""
import socket
import threading
import time

import pytest

T0 = "2024-01-25T17:54:00Z"     # a full Moon (USNO: 2024 Jan 25 17:54 UT)


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture
def scene():
    """A started Dashboard without a service: paused clock at T0, the default environment's
    configuration, the sample TLEs, no tick thread (tests call update())."""
    pytest.importorskip("viser")
    from envcore.environment import validate_config
    from web.clock import SceneClock
    from web.feed import VehicleFeed
    from web.scene import Dashboard
    d = Dashboard(None, config=validate_config({}), clock=SceneClock(T0, playing=False),
                  feed=VehicleFeed(None), max_labels=10)
    d.start(loop=False)
    yield d
    d.stop()


class LiveDashboard:
    def __init__(self, app, port):
        self.app = app
        self.port = port
        self.url = f"http://127.0.0.1:{port}"
        self.ws_url = f"ws://127.0.0.1:{port}"

    @property
    def dashboard(self):
        return self.app.state.dashboard


@pytest.fixture(scope="module")
def live_dashboard(tmp_path_factory):
    """The service with the dashboard (no demo flights) on a free loopback port."""
    pytest.importorskip("viser")
    import uvicorn

    from server.settings import Settings
    from web.app import DashboardOptions, create_app
    port = _free_port()
    data = tmp_path_factory.mktemp("dash-store")
    settings = Settings(port=port, data_dir=str(data))
    app = create_app(settings, DashboardOptions(flights_dir=str(data / "flights")))
    config = uvicorn.Config(app, host="127.0.0.1", port=port, log_level="warning",
                            ws_per_message_deflate=False)
    server = uvicorn.Server(config)
    th = threading.Thread(target=server.run, daemon=True)
    th.start()
    deadline = time.monotonic() + 30
    import httpx
    while time.monotonic() < deadline:
        try:
            if httpx.get(f"http://127.0.0.1:{port}/healthz", timeout=1).status_code == 200 \
                    and getattr(app.state, "dashboard", None) is not None \
                    and app.state.dashboard.viser_port:
                break
        except httpx.HTTPError:
            pass
        time.sleep(0.1)
    else:
        server.should_exit = True
        raise RuntimeError("the service with the dashboard did not start")
    yield LiveDashboard(app, port)
    server.should_exit = True
    th.join(15)
