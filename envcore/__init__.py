"""envcore: one consistent set of aerospace environment models.

Time scales and Earth rotation, frames and geodesy, gravity, atmosphere, wind and turbulence,
the geomagnetic field, Sun and Moon ephemerides and the effects built on them, in SI units,
vectorised with numpy. See docs/ARCHITECTURE.md for the layout and docs/CONVENTIONS.md for the
conventions.

The domains load on first use (``envcore.gravity``, ``from envcore import atmosphere``), so
that ``import envcore`` stays fast and light; editors and type checkers see them through the
``TYPE_CHECKING`` imports below, so go-to-definition lands on the modules.
"""
from typing import TYPE_CHECKING, Any

from .errors import (
    DataUnavailableError,
    EnvcoreError,
    InputError,
    OutOfDomainError,
    UnknownModelError,
)
from .timescales import Epoch

if TYPE_CHECKING:   # re-exports: `X as X`
    from . import atmosphere as atmosphere
    from . import attitude as attitude
    from . import constants as constants
    from . import effects as effects
    from . import environment as environment
    from . import eop as eop
    from . import ephemeris as ephemeris
    from . import geodesy as geodesy
    from . import geoid as geoid
    from . import gravity as gravity
    from . import magnetic as magnetic
    from . import orbits as orbits
    from . import rotation as rotation
    from . import timescales as timescales
    from . import wind as wind
    from .environment import Environment as Environment

__version__ = "0.1.0"

__all__ = ["Epoch", "EnvcoreError", "InputError", "OutOfDomainError", "DataUnavailableError",
           "UnknownModelError", "__version__"]


def __getattr__(name: str) -> Any:
    import importlib
    if name in {"rotation", "geodesy", "attitude", "eop", "timescales", "constants", "orbits",
                "gravity", "atmosphere", "wind", "magnetic", "ephemeris", "effects",
                "environment", "geoid"}:
        return importlib.import_module(f".{name}", __name__)
    if name == "Environment":
        from .environment import Environment
        return Environment
    raise AttributeError(f"module 'envcore' has no attribute {name!r}")
