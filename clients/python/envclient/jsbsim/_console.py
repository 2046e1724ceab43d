"""Silencing JSBSim's console output (script ``<notify>`` lines) during a flight."""
from __future__ import annotations

import os
import sys
from collections.abc import Iterator
from contextlib import contextmanager, redirect_stdout


@contextmanager
def quiet_stdout(enabled: bool) -> Iterator[None]:
    """Silence JSBSim's console output: the ``jsbsim`` module writes C++ ``std::cout`` through
    Python's ``sys.stdout`` where it can, and the C library's stdout (file descriptor 1)
    otherwise; both are sent to the null device meanwhile."""
    if not enabled:
        yield
        return
    sys.stdout.flush()
    try:
        saved = os.dup(1)
    except OSError:
        saved = None
    if saved is not None:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, 1)
        os.close(devnull)
    sink = open(os.devnull, "w")
    try:
        with redirect_stdout(sink):
            yield
    finally:
        try:
            _flush_c_stdio()
        finally:
            sink.close()
            if saved is not None:
                os.dup2(saved, 1)
                os.close(saved)


def _flush_c_stdio() -> None:
    """fflush(NULL): C++ iostreams are synchronised with C stdio, so this empties JSBSim's
    pending console output into the silenced descriptor."""
    try:
        import ctypes
        ctypes.CDLL(None).fflush(None)
    except (OSError, AttributeError):
        pass
