"""The local source: an in-process ``envcore.Environment`` (fly without a server).

The only part of the client that imports ``envcore``. Every point goes through
``envcore.environment.VehicleSession.flight_values``, ``Environment.at``'s values for one point as
plain floats.
"""
from __future__ import annotations

import json
import os
from collections import deque
from pathlib import Path
from typing import TYPE_CHECKING, cast

from .sources import Batch, PointFunction, Source, SourceError, SourceInfo

if TYPE_CHECKING:
    from envcore.environment import Environment, VehicleSession


def store_path() -> Path:
    """The service's environment store (``$ENVCORE_DATA_DIR/environments.json``)."""
    return Path(os.environ.get("ENVCORE_DATA_DIR", "./var/envcore")) / "environments.json"


def load_environment(name: str = "default",
                     config: dict | str | Path | None = None) -> Environment:
    """An ``envcore.Environment`` from a configuration (dict or JSON file), else by name: the
    built-in ``default`` or a configuration saved in the service's store file."""
    from envcore.environment import Environment
    if config is not None:
        if not isinstance(config, dict):
            config = json.loads(Path(config).read_text())
        config = dict(config)
        config.setdefault("name", name)
        return Environment(config)
    if name == "default":
        return Environment()
    path = store_path()
    configs = {}
    if path.is_file():
        configs = json.loads(path.read_text()).get("environments", {})
    if name not in configs:
        raise SourceError(f"no environment {name!r} for a local flight: give its configuration "
                          f"(--config FILE.json) or save it in the service's store ({path}); "
                          f"known: {', '.join(['default', *sorted(configs)])}")
    return Environment(configs[name])


class LocalSource(Source):
    """Environment values from an in-process ``envcore.Environment``: one
    ``envcore.environment.VehicleSession`` per flight (:meth:`open`), so that the vehicle's
    turbulence starts with the flight and belongs to it alone."""

    kind = "local"
    schedule = (1, 0)     # one step per request: the exact one-step prediction

    def __init__(self, environment: Environment | str | None = None, *,
                 config: dict | str | Path | None = None, vehicle_id: str = "J246"):
        from envcore.environment import Environment
        if isinstance(environment, Environment):
            self.env = environment
        else:
            self.env = load_environment(environment or "default", config)
        self.vehicle_id = vehicle_id
        self._session: VehicleSession | None = None
        self._out: deque[Batch] = deque()

    def open(self) -> SourceInfo:
        from envcore import rotation
        env = self.env
        self._session = env.session(self.vehicle_id)
        self._out.clear()
        return SourceInfo(environment=env.name, epoch=env.config["epoch"],
                          rotation=env.rotation_model,
                          earth_rotation_angle_rad=float(rotation.era_rad(env.epoch)),
                          description=env.config.get("description", ""), config=env.to_dict())

    def _values(self) -> PointFunction:
        if self._session is None:
            raise SourceError("the local source is not open")
        # FlightValues has the fields of PointValues, in their order
        return cast(PointFunction, self._session.flight_values)

    def point_function(self) -> PointFunction:
        """The session's ``flight_values(t, r, v) -> FlightValues``: ``Environment.at``'s
        atmosphere, wind (+ turbulence) and gravity at one point as plain floats (~8 us for the
        common models)."""
        return self._values()

    def submit(self, t_s: list, r_ecef_m: list, v_ecef_m_s: list) -> None:
        """One point at a time, in time order (a vehicle's turbulence advances step by step)."""
        values = self._values()
        self._out.append(Batch.from_points(
            [values(t, r, v) for t, r, v in zip(t_s, r_ecef_m, v_ecef_m_s, strict=True)]))

    def receive(self) -> Batch:
        return self._out.popleft()
