"""``envcore bench [name ...]``: the benchmarks in bench/ (a checkout of the repository only)."""
from __future__ import annotations

import argparse
import sys
from pathlib import Path


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser("bench", help="run the benchmarks in bench/ (from a checkout; "
                              "the long fuzz only by name: envcore bench fuzz)")
    p.add_argument("names", nargs="*", help="benchmark modules to run (default: all but fuzz)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    root = Path.cwd()
    if not (root / "bench" / "__main__.py").exists():
        print("envcore bench runs from a checkout of the repository (bench/ not found in "
              f"{root})", file=sys.stderr)
        return 2
    sys.path.insert(0, str(root))
    from bench.__main__ import main as bench_main
    return int(bench_main(args.names))
