"""Small helpers for benchmarks: best-of timing and a printed table with ratios."""
from __future__ import annotations

import time


def best_time(func, repeat: int = 5, number: int = 1, min_time: float = 0.0) -> float:
    """Best wall time (s) of ``number`` calls of ``func`` over ``repeat`` rounds."""
    best = float("inf")
    total = 0.0
    rounds = 0
    while rounds < repeat or total < min_time:
        t0 = time.perf_counter()
        for _ in range(number):
            func()
        dt = (time.perf_counter() - t0) / number
        best = min(best, dt)
        total += dt * number
        rounds += 1
        if rounds >= 50:
            break
    return best


def print_table(title: str, header: list[str], rows: list[list], note: str = "") -> None:
    """Print a plain-text table (also valid Markdown)."""
    cells = [[str(c) for c in header]] + [[_fmt(c) for c in row] for row in rows]
    widths = [max(len(r[i]) for r in cells) for i in range(len(header))]
    print(f"\n## {title}\n")

    def line(r: list[str]) -> str:
        return "| " + " | ".join(c.rjust(w) if i else c.ljust(w)
                                 for i, (c, w) in enumerate(zip(r, widths, strict=False))) + " |"

    print(line(cells[0]))
    print("|" + "|".join("-" * (w + 2) for w in widths) + "|")
    for r in cells[1:]:
        print(line(r))
    if note:
        print(f"\n{note}")


def _fmt(c) -> str:
    if isinstance(c, float):
        if c == 0:
            return "0"
        if abs(c) >= 1e5 or abs(c) < 1e-2:
            return f"{c:.3g}"
        return f"{c:.3g}" if abs(c) < 100 else f"{c:,.0f}"
    return str(c)
