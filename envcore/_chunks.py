"""Run a vectorised numpy kernel over large inputs in cache-sized chunks.

A kernel of a dozen numpy operations on 10^5-10^6 points spends much of its time allocating
and page-faulting megabyte temporaries and streaming them through memory. Evaluating it on
chunks of ``CHUNK`` points keeps the temporaries in cache and reuses their memory; measured
here (bench/frames.py) it makes geodetic<->ECEF 2-3x faster at 2e5 points. This is a loop over
chunks, not points: each pass is still fully vectorised.
"""
from __future__ import annotations

from functools import lru_cache

import numpy as np

CHUNK = 16384


@lru_cache(maxsize=1)
def usable_cores() -> int:
    """The cores this process may run on (its CPU affinity), at least 1."""
    import os
    try:
        return len(os.sched_getaffinity(0))
    except (AttributeError, OSError):
        return os.cpu_count() or 1


def map_chunks(kernel, *arrays: np.ndarray, chunk: int = CHUNK):
    """Apply ``kernel(*slices) -> tuple of arrays`` to 1-d (or (n, k)) ``arrays`` of equal
    length n, chunk by chunk, and return the concatenated outputs as a tuple."""
    n = arrays[0].shape[0]
    if n <= chunk:
        out = kernel(*arrays)
        return out if isinstance(out, tuple) else (out,)
    outs = None
    for start in range(0, n, chunk):
        stop = min(start + chunk, n)
        part = kernel(*(a[start:stop] for a in arrays))
        if not isinstance(part, tuple):
            part = (part,)
        if outs is None:
            outs = tuple(np.empty((n,) + np.shape(p)[1:], dtype=np.result_type(p))
                         for p in part)
        for o, p in zip(outs, part, strict=True):
            o[start:stop] = p
    return outs
