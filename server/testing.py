"""A live service for tests: uvicorn in a subprocess on a free loopback port.

    with LiveServer(data_dir=tmp) as srv:
        httpx.get(srv.url + "/healthz")
"""
from __future__ import annotations

import os
import socket
import subprocess
import sys
import threading
import time
from collections.abc import Callable, Iterable, Iterator
from contextlib import contextmanager
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    import uvicorn
    from starlette.types import ASGIApp


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def wait_until_up(url: str, timeout_s: float, proc: subprocess.Popen[bytes] | None = None,
                  ready: Callable[[], bool] | None = None) -> bool:
    """Poll ``GET url`` until it answers 200 (and ``ready()``, when given, is true): True;
    False when ``timeout_s`` passes; RuntimeError when ``proc`` (a Popen) exits first."""
    import httpx
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if proc is not None and proc.poll() is not None:
            raise RuntimeError(f"the service exited at start-up (code {proc.returncode})")
        try:
            if httpx.get(url, timeout=1.0).status_code == 200 and (ready is None or ready()):
                return True
        except httpx.HTTPError:
            pass
        time.sleep(0.05)
    return False


@contextmanager
def serve_in_thread(app: ASGIApp, port: int, ready: Callable[[], bool] | None = None,
                    timeout_s: float = 30.0) -> Iterator[uvicorn.Server]:
    """``app`` on uvicorn in a daemon thread on 127.0.0.1:``port`` until the block ends, once
    /healthz answers (and ``ready()``)."""
    import uvicorn
    server = uvicorn.Server(uvicorn.Config(app, host="127.0.0.1", port=port,
                                           log_level="warning", ws_per_message_deflate=False))
    th = threading.Thread(target=server.run, daemon=True)
    th.start()
    try:
        if not wait_until_up(f"http://127.0.0.1:{port}/healthz", timeout_s, ready=ready):
            raise RuntimeError(f"the service on port {port} did not start in {timeout_s} s")
        yield server
    finally:
        server.should_exit = True
        th.join(15)


class LiveServer:
    def __init__(self, data_dir: str | os.PathLike[str], port: int | None = None,
                 env: dict[str, str] | None = None, app: str = "server.app:create_app",
                 timeout_s: float = 30.0, access_log: bool = False,
                 args: Iterable[str] = ()) -> None:
        self.data_dir = str(data_dir)
        self.port = port or free_port()
        self.url = f"http://127.0.0.1:{self.port}"
        self.ws_url = f"ws://127.0.0.1:{self.port}"
        self.extra_env = env or {}
        self.app = app
        self.timeout_s = timeout_s
        self.access_log = access_log          # uvicorn's access log into log() (fuzz counts)
        self.args = tuple(args)               # more uvicorn options (e.g. --ws-max-size)
        self.proc: subprocess.Popen[bytes] | None = None

    def start(self) -> LiveServer:
        env = dict(os.environ)
        env.update({"ENVCORE_DATA_DIR": self.data_dir, "ENVCORE_PORT": str(self.port)})
        env.update(self.extra_env)
        root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
        env["PYTHONPATH"] = root + os.pathsep + env.get("PYTHONPATH", "")
        import tempfile
        self._log = tempfile.TemporaryFile()      # a file, not a pipe: a chatty server never
        self.proc = subprocess.Popen(              # blocks on a full pipe
            [sys.executable, "-m", "uvicorn", self.app, "--factory", "--host", "127.0.0.1",
             "--port", str(self.port),
             *(("--log-level", "info") if self.access_log else
               ("--log-level", "warning", "--no-access-log")),
             "--ws-per-message-deflate", "false", *self.args],
            env=env, stdout=self._log if self.access_log else subprocess.DEVNULL,
            stderr=self._log)
        try:
            if wait_until_up(self.url + "/healthz", self.timeout_s, self.proc):
                return self
        except RuntimeError:
            raise RuntimeError(f"the service exited at start-up:\n{self.log()[-2000:]}") from None
        self.stop()
        raise RuntimeError(f"the service did not answer on {self.url} within {self.timeout_s} s")

    def stop(self) -> None:
        if self.proc is not None and self.proc.poll() is None:
            self.proc.terminate()
            try:
                self.proc.wait(10)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait(5)
        self.proc = None

    def log(self) -> str:
        """What the server wrote to stderr so far."""
        self._log.seek(0)
        return self._log.read().decode(errors="replace")

    def kill(self) -> None:
        if self.proc is not None:
            self.proc.kill()
            self.proc.wait(5)

    def __enter__(self) -> LiveServer:
        return self.start()

    def __exit__(self, *exc: object) -> None:
        self.stop()
