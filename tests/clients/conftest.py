import pytest


@pytest.fixture(scope="session")
def live(tmp_path_factory):
    from server.testing import LiveServer
    with LiveServer(tmp_path_factory.mktemp("client-store")) as srv:
        yield srv
