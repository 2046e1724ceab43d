"""envcore: one consistent set of aerospace environment models.

Time scales and Earth rotation, frames and geodesy, gravity, atmosphere, wind and turbulence,
the geomagnetic field, Sun and Moon ephemerides and the effects built on them, in SI units,
vectorised with numpy. See docs/CONVENTIONS.md for the conventions.
"""
from typing import Any

from .errors import (
    DataUnavailableError,
    EnvcoreError,
    InputError,
    OutOfDomainError,
    UnknownModelError,
)
from .timescales import Epoch

__version__ = "0.1.0"

__all__ = ["Epoch", "EnvcoreError", "InputError", "OutOfDomainError", "DataUnavailableError",
           "UnknownModelError", "__version__"]


def __getattr__(name: str) -> Any:
    # Submodules load lazily so that `import envcore` stays fast and light.
    import importlib
    if name in {"rotation", "geodesy", "attitude", "eop", "timescales", "constants", "orbits",
                "gravity", "atmosphere", "wind", "magnetic", "ephemeris", "effects",
                "environment", "geoid"}:
        return importlib.import_module(f".{name}", __name__)
    if name == "Environment":
        from .environment import Environment
        return Environment
    raise AttributeError(f"module 'envcore' has no attribute {name!r}")
