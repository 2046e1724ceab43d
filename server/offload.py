"""Heavy request work off the event loop, small requests on it.

The event loop of a worker serves every connection: a handler that computes on it for
milliseconds (a batch of 1000 points: decoding, validation, the models, encoding) delays every
other request of that worker by as much. Work whose cost grows with the input therefore runs in
a worker thread (``anyio.to_thread.run_sync``), at most ``ENVCORE_COMPUTE_THREADS`` at once
(a ``CapacityLimiter``; the others wait for a token without holding the loop). envcore's C
kernels release the GIL and numpy releases it in large operations, so these threads also use
more than one core.

Dispatching to a thread costs ~50-100 us, about what a whole single-point GET costs, so small
work stays on the loop: GETs (one point), POST bodies below ``OFFLOAD_BYTES``, WebSocket
messages below ``OFFLOAD_BYTES`` with fewer than ``OFFLOAD_POINTS`` points. Environment writes
(validation, a probe evaluation, an fsynced file under a lock) always go to a thread.

Everything that runs in a thread is plain computation on its own request's data: envcore's
models are thread-safe (their lazily loaded tables and the MSIS Fortran state are guarded by
locks; a vehicle's turbulence state by the environment's lock); the scene hub and the sockets
are touched on the loop only.
"""
from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING, TypeVar

import anyio.to_thread
from anyio import CapacityLimiter

if TYPE_CHECKING:
    pass

T = TypeVar("T")

OFFLOAD_BYTES = 8192      # bodies / messages from this size go to a thread (~400 JSON numbers)
OFFLOAD_POINTS = 256      # stream messages / scene batches with this many points or states


def default_threads() -> int:
    """ENVCORE_COMPUTE_THREADS' default: the cores this process may use, at most 8."""
    from envcore._chunks import usable_cores
    return max(1, min(8, usable_cores()))


class Offloader:
    """One per app: the limiter of its compute threads (created on first use, in the loop)."""

    def __init__(self, threads: int) -> None:
        self.threads = threads
        self._limiter: CapacityLimiter | None = None

    @property
    def limiter(self) -> CapacityLimiter:
        if self._limiter is None:
            self._limiter = CapacityLimiter(self.threads)
        return self._limiter

    async def run(self, func: Callable[[], T], heavy: bool = True) -> T:
        """``func()`` in a compute thread when ``heavy``, else right here on the loop."""
        if not heavy:
            return func()
        return await anyio.to_thread.run_sync(func, limiter=self.limiter)

