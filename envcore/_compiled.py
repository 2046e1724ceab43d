"""The compiled kernels in use: ``envcore._ckernels`` (envcore/_ckernels.c, built by setup.py)
when it is built and not disabled with ``ENVCORE_NO_CKERNELS=1``; else None, and every kernel
runs its numpy fallback (docs/CONVENTIONS.md, "Compiled kernels")."""
from __future__ import annotations

import os


def disabled() -> bool:
    """True when ``ENVCORE_NO_CKERNELS`` is set (to anything but "" or "0")."""
    return os.environ.get("ENVCORE_NO_CKERNELS", "").strip() not in ("", "0")


def load():
    """The ``envcore._ckernels`` module, or None (not built, or disabled)."""
    if disabled():
        return None
    try:
        from . import _ckernels
    except ImportError:
        return None
    return _ckernels
