"""The progress bar of ``envcore fly`` and ``envcore fly-compare`` (tqdm, when installed)."""
from __future__ import annotations

import sys
from collections.abc import Callable

Progress = Callable[[float, float], None]


def progress_bar(enabled: bool, desc: str) -> tuple[Progress | None, Callable[[], None]]:
    """``(progress(t, t_end), done())`` of a bar labelled ``desc``; ``(None, no-op)`` when
    disabled or tqdm is absent."""
    if not enabled:
        return None, (lambda: None)
    try:
        from tqdm import tqdm
    except ImportError:
        return None, (lambda: None)
    bar = tqdm(total=1000, desc=desc, unit="‰", leave=True, file=sys.stderr,
               bar_format="{desc} {bar} {percentage:3.0f}% [{elapsed}<{remaining}{postfix}]")
    state = {"n": 0}

    def progress(t: float, t_end: float) -> None:
        n = int(1000 * min(1.0, t / t_end)) if t_end and t_end != float("inf") else 0
        bar.update(n - state["n"])
        state["n"] = n
        bar.set_postfix_str(f"t = {t:.1f} s", refresh=False)

    def done() -> None:
        bar.update(1000 - state["n"])
        bar.close()
    return progress, done
