"""Every public function has type hints: ``python tools/check_public_hints.py [PATH ...]``.

Public means a module-level function, or a method of a module-level class, whose own name, its
class's name and every part of its module path do not start with ``_`` (dunder methods such as
``__init__`` count as public; ``self``/``cls`` need no hint). Each parameter and the return
value must be annotated. ruff's flake8-annotations rules cannot tell public from private
parameters, so this small check is run by ``make lint`` beside ruff and mypy. Exits 1 listing
``path:line: name`` for each function without hints.
"""
from __future__ import annotations

import ast
import sys
from pathlib import Path

DEFAULT_ROOTS = ("envcore", "server", "web", "envcli", "clients/python/envclient")


def _private(name: str) -> bool:
    return name.startswith("_") and not (name.startswith("__") and name.endswith("__"))


def _missing(fn: ast.FunctionDef | ast.AsyncFunctionDef, method: bool) -> list[str]:
    a = fn.args
    params = [*a.posonlyargs, *a.args, *a.kwonlyargs]
    if method and params and params[0].arg in ("self", "cls") and not any(
            isinstance(d, ast.Name) and d.id == "staticmethod" for d in fn.decorator_list):
        params = params[1:]
    if a.vararg is not None:
        params.append(a.vararg)
    if a.kwarg is not None:
        params.append(a.kwarg)
    out = [p.arg for p in params if p.annotation is None]
    if fn.returns is None and fn.name != "__init__":
        out.append("return")
    return out


def check_file(path: Path) -> list[str]:
    """``path:line: name (missing: ...)`` for each public function of ``path`` without hints."""
    tree = ast.parse(path.read_text(), filename=str(path))
    problems = []

    def visit(body: list[ast.stmt], owner: str | None) -> None:
        for node in body:
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                if _private(node.name):
                    continue
                missing = _missing(node, owner is not None)
                if missing:
                    name = f"{owner}.{node.name}" if owner else node.name
                    problems.append(f"{path}:{node.lineno}: {name} (missing: "
                                    f"{', '.join(missing)})")
            elif isinstance(node, ast.ClassDef) and owner is None and not _private(node.name):
                visit(node.body, node.name)
    visit(tree.body, None)
    return problems


def public_modules(root: Path) -> list[Path]:
    """The ``.py`` files below ``root`` none of whose path parts is private (``_x``)."""
    files = [root] if root.is_file() else sorted(root.rglob("*.py"))
    return [f for f in files
            if not any(_private(part.removesuffix(".py")) for part in f.parts)
            and "build" not in f.parts]


def main(argv: list[str] | None = None) -> int:
    roots = [Path(p) for p in (argv if argv else DEFAULT_ROOTS)]
    problems = [p for root in roots for f in public_modules(root) for p in check_file(f)]
    for line in problems:
        print(line)
    if problems:
        print(f"{len(problems)} public functions without type hints", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
