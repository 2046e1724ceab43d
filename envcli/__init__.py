"""The ``envcore`` command: ``envcore serve | dashboard | fly | fly-compare | bench``.

This package sits above the layers it dispatches to: it imports the service (``server.cli``),
the dashboard (``web.cli``), the JSBSim adapter (``envclient.jsbsim.cli``, a separate
distribution, clients/python) and runs the benchmarks (``bench/``, a checkout only). The
physics package ``envcore`` imports none of them (tests/test_layering.py).

Every subcommand group is listed here explicitly. A group whose *optional distribution or
extra* is not installed still shows in ``--help``; running it prints one line naming what to
install and exits 2. Any other import failure is an error (the traceback), never a command that
silently vanishes.
"""
from __future__ import annotations

from .main import build_parser, main

__all__ = ["build_parser", "main"]
