"""Orbits: Kepler elements (:mod:`envcore.orbits.kepler`); TLE/SGP4 and numerical propagation
join as their own modules. Submodules load on first use so that this package stays light."""
from __future__ import annotations

import importlib

_KEPLER_NAMES = ("KeplerElements", "elements_to_state", "state_to_elements")


def __getattr__(name):
    if name in _KEPLER_NAMES:
        return getattr(importlib.import_module(".kepler", __name__), name)
    if not name.startswith("_"):
        try:
            return importlib.import_module(f".{name}", __name__)
        except ModuleNotFoundError as exc:
            if exc.name != f"{__name__}.{name}":
                raise
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
