"""The ``envcore`` command: ``envcore serve | query | fly | bench``.

Subcommands live with the code they run; this module only parses and dispatches.
"""
from __future__ import annotations

import argparse
import sys


def _cmd_bench(args) -> int:
    from pathlib import Path
    root = Path.cwd()
    if not (root / "bench" / "__main__.py").exists():
        print("envcore bench runs from a checkout of the repository (bench/ not found here)",
              file=sys.stderr)
        return 2
    sys.path.insert(0, str(root))
    from bench.__main__ import main as bench_main
    return bench_main(args.names)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="envcore", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("bench", help="run the benchmarks in bench/ (from a checkout)")
    p.add_argument("names", nargs="*", help="benchmark modules to run (default: all)")
    p.set_defaults(func=_cmd_bench)
    for register in _plugins():
        register(sub)
    return parser


def _plugins():
    """Subcommand registrars of the optional parts (server, JSBSim adapter, ...)."""
    import importlib
    out = []
    for mod, attr in (("server.cli", "register"), ("envcore.query_cli", "register"),
                      ("envclient.jsbsim.cli", "register"), ("web.cli", "register")):
        try:
            out.append(getattr(importlib.import_module(mod), attr))
        except ImportError:
            continue
    return out


def main(argv=None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except KeyboardInterrupt:
        return 130


if __name__ == "__main__":
    sys.exit(main())
