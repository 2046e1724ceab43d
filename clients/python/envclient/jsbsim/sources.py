"""The interface every environment source of the flight runner implements.

A source answers, for a batch of predicted vehicle states (seconds since the environment's epoch,
ECEF position in m, ECEF velocity in m/s), the environment values the runner writes into JSBSim:
atmosphere (temperature, pressure, density, speed of sound), wind in NED (mean plus turbulence)
and gravity in ECEF. Requests are answered in order (first in, first out), so a source may keep
several in flight (the remote source pipelines them over the WebSocket); :meth:`Source.receive`
returns the oldest outstanding one.

Two implementations: :class:`envclient.jsbsim.local.LocalSource` (an in-process
``envcore.Environment``) and :class:`envclient.jsbsim.remote.RemoteSource` (the service's vehicle
stream ``/v1/stream/{environment}``).
"""
from __future__ import annotations

from collections import deque
from dataclasses import dataclass, field


class SourceError(RuntimeError):
    """The source cannot give the values of a step; the flight stops (never flies on stale
    values)."""


class ServiceLostError(SourceError):
    """The environment service stopped answering and did not come back within the retry
    budget."""


@dataclass
class Batch:
    """Environment values at n points, as plain Python floats (SI units)."""
    temperature_K: list
    pressure_Pa: list
    density_kg_m3: list
    speed_of_sound_m_s: list
    wind_ned_m_s: list            # n rows of (north, east, down), mean wind plus turbulence
    gravity_ecef_m_s2: list       # n rows of (x, y, z)

    def __len__(self) -> int:
        return len(self.temperature_K)


@dataclass
class SourceInfo:
    """What the runner needs to know about the environment before the flight."""
    environment: str               # the environment's name
    epoch: str                     # UTC ISO-8601 epoch of t = 0
    rotation: str                  # the environment's Earth rotation model
    earth_rotation_angle_rad: float | None   # ERA at the epoch (None: unknown, no alignment)
    description: str = ""
    config: dict = field(default_factory=dict)


class Source:
    """Base class: ``open()``, then ``submit``/``receive`` pairs, then ``close()``.

    ``schedule`` = (batch, lead): the runner's default steps per request and requests in flight
    for this kind of source (see :mod:`envclient.jsbsim.runner`)."""

    kind = "source"
    schedule = (1, 0)

    def open(self) -> SourceInfo:
        raise NotImplementedError

    def submit(self, t_s: list, r_ecef_m: list, v_ecef_m_s: list) -> None:
        raise NotImplementedError

    def receive(self) -> Batch:
        raise NotImplementedError

    def evaluate(self, t_s: list, r_ecef_m: list, v_ecef_m_s: list) -> Batch:
        """Submit one batch and wait for it (only when nothing else is in flight)."""
        self.submit(t_s, r_ecef_m, v_ecef_m_s)
        return self.receive()

    def close(self) -> None:
        pass

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


class CallableSource(Source):
    """A source from a plain function ``fn(t_s, r_ecef_m, v_ecef_m_s) -> Batch`` (numpy
    arrays of shape (n,), (n, 3), (n, 3) in; tests and user-defined environments)."""

    kind = "callable"

    def __init__(self, fn, info: SourceInfo | None = None):
        self.fn = fn
        self.info = info or SourceInfo(environment="callable", epoch="", rotation="none",
                                       earth_rotation_angle_rad=None)
        self._out = deque()

    def open(self) -> SourceInfo:
        self._out.clear()
        return self.info

    def submit(self, t_s, r_ecef_m, v_ecef_m_s) -> None:
        import numpy as np
        self._out.append(self.fn(np.asarray(t_s, float), np.asarray(r_ecef_m, float),
                                 np.asarray(v_ecef_m_s, float)))

    def receive(self) -> Batch:
        return self._out.popleft()
