"""The scene hub: the latest state of every vehicle per environment, fanned out to the
subscribers of ``/v1/scene/{environment}`` (server/routers/scene.py).

Each subscriber has a bounded mailbox holding the newest state per vehicle: a slow subscriber
skips intermediate states (newest wins) and never slows the publishers. Every state is
serialised once, at publication, however many subscribers receive it. The hub lives in the
process and is touched on the event loop only.
"""
from __future__ import annotations

import asyncio
import time
from collections.abc import Iterable
from typing import Any

import msgspec
from fastapi import WebSocket

from envcore.errors import InputError

from . import codec

_msgspec_json = msgspec.json.Encoder()
MAX_VEHICLES_PER_ENVIRONMENT = 10000

class Subscriber:
    """One scene subscriber's mailbox: the newest serialised state per vehicle (bounded by the
    number of vehicles), the vehicles gone, and those reported stale."""

    def __init__(self, ws: WebSocket) -> None:
        self.ws = ws
        self.pending: dict[str, bytes] = {}
        self.gone: dict[str, None] = {}      # ordered set: sent after the pending states
        self.stale: set[str] = set()
        self.event = asyncio.Event()
        self.dropped = 0

    def offer(self, vid: str, frag: bytes) -> None:
        if vid in self.pending:
            self.dropped += 1          # newest wins
        self.pending[vid] = frag
        self.gone.pop(vid, None)       # back again (a new flight under the same id)
        self.stale.discard(vid)
        self.event.set()

    def offer_gone(self, vid: str) -> None:
        # the vehicle's last state (if still pending) goes out first, then "gone"
        self.stale.discard(vid)
        self.gone[vid] = None
        if len(self.gone) > MAX_VEHICLES_PER_ENVIRONMENT:
            self.gone.pop(next(iter(self.gone)))
        self.event.set()


class SceneHub:
    """Latest state of every vehicle per environment, fanned out to subscribers. Each state is
    kept with its JSON serialisation, made once at publication."""

    def __init__(self) -> None:
        self.vehicles: dict[str, dict[str, tuple[dict[str, Any], bytes]]] = {}
        self.subscribers: dict[str, set[Subscriber]] = {}

    def publish(self, env: str, state: dict[str, Any], frag: bytes | None = None) -> None:
        """Publish one state (``frag``: its serialisation, when already made)."""
        vehicles = self.vehicles.setdefault(env, {})
        vid = state["id"]
        if vid not in vehicles and len(vehicles) >= MAX_VEHICLES_PER_ENVIRONMENT:
            raise InputError(f"environment {env!r} already has {len(vehicles)} vehicles on "
                             "its scene (the limit)", field="id",
                             valid_range=[0, MAX_VEHICLES_PER_ENVIRONMENT])
        if frag is None:
            frag = encode_state(state)
        vehicles[vid] = (state, frag)
        for sub in self.subscribers.get(env, ()):
            sub.offer(vid, frag)

    def remove(self, env: str, vid: str) -> None:
        if self.vehicles.get(env, {}).pop(vid, None) is not None:
            for sub in self.subscribers.get(env, ()):
                sub.offer_gone(vid)

    def snapshot_fragments(self, env: str) -> list[bytes]:
        return [frag for _, frag in self.vehicles.get(env, {}).values()]

    def stale_ids(self, env: str, stale_after_s: float, now: float | None = None) -> list[str]:
        """Vehicles whose newest state is older than ``stale_after_s`` (still connected)."""
        now = time.time() if now is None else now
        limit = now - stale_after_s
        return [vid for vid, (st, _) in self.vehicles.get(env, {}).items()
                if st["received_unix_s"] < limit]

    def subscribe(self, env: str, sub: Subscriber) -> None:
        self.subscribers.setdefault(env, set()).add(sub)

    def unsubscribe(self, env: str, sub: Subscriber) -> None:
        self.subscribers.get(env, set()).discard(sub)



def encode_state(state: dict[str, Any]) -> bytes:
    """A scene state as JSON (its values are plain: validated numbers, strings, ``extra``)."""
    try:
        return _msgspec_json.encode(state)
    except (TypeError, ValueError, OverflowError):  # an odd ``extra``: the general path
        return codec.dumps_json(state)


def states_message(frags: Iterable[bytes]) -> bytes:
    """One ``{"type": "states"}`` message of serialised states."""
    return b'{"type":"states","states":[' + b",".join(frags) + b"]}"
