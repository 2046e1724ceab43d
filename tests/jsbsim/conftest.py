"""Fixtures of the JSBSim adapter tests (shortened flights keep the suite fast)."""
from __future__ import annotations

import pytest

jsbsim = pytest.importorskip("jsbsim", reason="the JSBSim adapter needs the jsbsim package")


@pytest.fixture(scope="session")
def live(tmp_path_factory):
    """A live service (uvicorn subprocess) shared by the adapter's remote tests."""
    pytest.importorskip("server")
    from server.testing import LiveServer
    with LiveServer(tmp_path_factory.mktemp("jsbsim-store")) as srv:
        yield srv


def pytest_configure(config):
    # jsbsim's get_Tec2b() answers a numpy.matrix (deprecated by numpy: a warning per call)
    config.addinivalue_line("filterwarnings",
                            "ignore:the matrix subclass:PendingDeprecationWarning")
