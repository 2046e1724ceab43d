"""Physical effects on a vehicle built on the environment models: gravity-gradient torque
(``gravity_gradient``), solar radiation pressure (``srp``), drag (``drag``) and the
Earth's and Moon's shadow (``shadow``).

Submodules load lazily so that importing one effect does not import the others."""
from __future__ import annotations

import importlib
from types import ModuleType

_SUBMODULES = {"gravity_gradient", "srp", "shadow", "drag"}


def __getattr__(name: str) -> ModuleType:
    if name in _SUBMODULES:
        return importlib.import_module(f".{name}", __name__)
    raise AttributeError(f"module 'envcore.effects' has no attribute {name!r}")
