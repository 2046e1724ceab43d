"""Orbits: Kepler elements (:mod:`envcore.orbits.kepler`), TLE/SGP4 (:mod:`envcore.orbits.tle`)
and numerical propagation (:mod:`envcore.orbits.propagate`). Submodules load on first use so
that this package stays light."""
from __future__ import annotations

import importlib
from typing import Any

_SUBMODULES = {"kepler", "tle", "propagate"}
_KEPLER_NAMES = ("KeplerElements", "elements_to_state", "state_to_elements")


def __getattr__(name: str) -> Any:
    if name in _KEPLER_NAMES:
        return getattr(importlib.import_module(".kepler", __name__), name)
    if name in _SUBMODULES:
        return importlib.import_module(f".{name}", __name__)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
