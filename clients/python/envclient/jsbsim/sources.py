"""The interface every environment source of the flight runner implements.

A source answers, for a batch of predicted vehicle states (seconds since the environment's epoch,
ECEF position in m, ECEF velocity in m/s), the environment values the runner writes into JSBSim:
atmosphere (temperature, pressure, density, speed of sound), wind in NED (mean plus turbulence)
and gravity in ECEF. Requests are answered in order (first in, first out), so a source may keep
several in flight (the remote source pipelines them over the WebSocket); :meth:`Source.receive`
returns the oldest outstanding one. A source that can answer one point at once, in-process,
also offers :meth:`Source.point_function` (the runner's one-step schedule calls it directly).

Two implementations: :class:`envclient.jsbsim.local.LocalSource` (an in-process
``envcore.Environment``) and :class:`envclient.jsbsim.remote.RemoteSource` (the service's vehicle
stream ``/v1/stream/{environment}``).
"""
from __future__ import annotations

from collections import deque
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, NamedTuple

if TYPE_CHECKING:
    from numpy.typing import ArrayLike


class SourceError(RuntimeError):
    """The source cannot give the values of a step; the flight stops (never flies on stale
    values). ``result``: the stopped flight's partial ``FlightResult`` (set by the runner)."""

    result: Any = None


class ServiceLostError(SourceError):
    """The environment service stopped answering and did not come back within the retry
    budget."""


class PointValues(NamedTuple):
    """Environment values at one point, as plain Python floats (SI units). The fields, in
    order, of ``envcore.environment.FlightValues``, which the local source hands over as is."""
    temperature_K: float
    pressure_Pa: float
    density_kg_m3: float
    speed_of_sound_m_s: float
    wind_ned_m_s: Sequence[float]       # (north, east, down), mean wind plus turbulence
    gravity_ecef_m_s2: Sequence[float]  # (x, y, z)


PointFunction = Callable[[float, Sequence[float], Sequence[float]], PointValues]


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

    def points(self) -> list[PointValues]:
        """The n points' values, one :class:`PointValues` each."""
        return list(map(PointValues._make, zip(
            self.temperature_K, self.pressure_Pa, self.density_kg_m3, self.speed_of_sound_m_s,
            self.wind_ned_m_s, self.gravity_ecef_m_s2, strict=True)))

    @classmethod
    def from_points(cls, points: Sequence[PointValues]) -> Batch:
        """The batch of ``points`` (each with the fields of :class:`PointValues`)."""
        return cls([p.temperature_K for p in points], [p.pressure_Pa for p in points],
                   [p.density_kg_m3 for p in points], [p.speed_of_sound_m_s for p in points],
                   [p.wind_ned_m_s for p in points], [p.gravity_ecef_m_s2 for p in points])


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

    def point_function(self) -> PointFunction | None:
        """``values(t_s, r_ecef_m, v_ecef_m_s) -> PointValues`` for one point at a time, in time
        order, answered at once (an in-process source, after :meth:`open`); None: this source
        answers batches only (``submit``/``receive``). The runner decides once, at set-up."""
        return None

    def evaluate(self, t_s: list, r_ecef_m: list, v_ecef_m_s: list) -> Batch:
        """Submit one batch and wait for it (only when nothing else is in flight)."""
        self.submit(t_s, r_ecef_m, v_ecef_m_s)
        return self.receive()

    def close(self) -> None:
        pass

    def __enter__(self) -> Source:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


class CallableSource(Source):
    """A source from a plain function ``fn(t_s, r_ecef_m, v_ecef_m_s) -> Batch`` (numpy
    arrays of shape (n,), (n, 3), (n, 3) in; tests and user-defined environments)."""

    kind = "callable"

    def __init__(self, fn: Callable[..., Batch], info: SourceInfo | None = None):
        self.fn = fn
        self.info = info or SourceInfo(environment="callable", epoch="", rotation="none",
                                       earth_rotation_angle_rad=None)
        self._out: deque[Batch] = deque()

    def open(self) -> SourceInfo:
        self._out.clear()
        return self.info

    def submit(self, t_s: ArrayLike, r_ecef_m: ArrayLike, v_ecef_m_s: ArrayLike) -> None:
        import numpy as np
        self._out.append(self.fn(np.asarray(t_s, float), np.asarray(r_ecef_m, float),
                                 np.asarray(v_ecef_m_s, float)))

    def receive(self) -> Batch:
        return self._out.popleft()
