"""Does a compiled kernel release the GIL? A deterministic probe (no timings compared).

The kernel fills its output in point order (envcore/_ckernels.c: every loop runs over blocks of
points, first to last). The output is set to NaN, the kernel runs in a worker thread, and this
thread keeps reading the output's first and last elements: seeing the first written and the
last still NaN means Python ran here in the middle of the call, impossible if the call held the
GIL (the interpreter switches threads only between bytecodes, so only before or after it).
The converse cannot happen by chance; under load the reader may miss a short call, so it
gets several attempts.
"""
from __future__ import annotations

import math
import threading
from collections.abc import Callable

import numpy as np


def seen_mid_call(run: Callable[[], None], out: np.ndarray, attempts: int = 5) -> bool:
    """True as soon as this thread saw ``out`` half filled while ``run()`` (which fills it)
    ran in another thread; False if no attempt did."""
    flat = out.reshape(-1)                      # a view: out is C-contiguous
    for _ in range(attempts):
        flat[:] = np.nan
        worker = threading.Thread(target=run)
        worker.start()
        seen = False
        while not seen and worker.is_alive():
            seen = math.isfinite(flat[0]) and math.isnan(flat[-1])
        worker.join()
        if seen:
            return True
    return False
