"""Run the benchmarks: ``python -m bench [name ...]`` (``make bench``).

Each module in bench/ with a ``main()`` prints its own table; a module whose optional peer
libraries are missing says so and is skipped. Without names every module runs except those in
``BY_NAME_ONLY``: the long fuzz (bench/fuzz.py, ~12 minutes) runs only when named
(``python -m bench fuzz``, ``make fuzz``).
"""
from __future__ import annotations

import importlib
import pkgutil
import sys
import time
from collections.abc import Sequence
from pathlib import Path

BY_NAME_ONLY = frozenset({"fuzz"})


def main(argv: Sequence[str] | None = None) -> int:
    """Run the named benchmark modules (default: all but ``BY_NAME_ONLY``); the exit status."""
    argv = sys.argv[1:] if argv is None else list(argv)
    here = Path(__file__).parent
    names = [m.name for m in pkgutil.iter_modules([str(here)]) if not m.name.startswith("_")]
    if argv:
        unknown = sorted(set(argv) - set(names))
        if unknown:
            print(f"unknown benchmark(s) {unknown}; available: {names}", file=sys.stderr)
            return 2
        names = [n for n in names if n in argv]
    else:
        names = [n for n in names if n not in BY_NAME_ONLY]
    failed = []
    for name in names:
        t0 = time.perf_counter()
        print(f"\n# bench/{name}.py")
        try:
            importlib.import_module(f"bench.{name}").main()
        except Exception as exc:  # noqa: BLE001 - report and go on with the others
            failed.append(name)
            print(f"FAILED: {type(exc).__name__}: {exc}")
        print(f"({time.perf_counter() - t0:.1f} s)")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
