"""The local source: an in-process ``envcore.Environment`` (fly without a server).

The only part of the client that imports ``envcore`` (shared/DESIGN.md section 2). Every point
goes through ``Environment.at``'s single-point fast path.
"""
from __future__ import annotations

import json
import os
from collections import deque
from pathlib import Path

from .sources import Batch, Source, SourceError, SourceInfo

INCLUDE = ("atmosphere", "wind", "gravity")


def store_path() -> Path:
    """The service's environment store (``$ENVCORE_DATA_DIR/environments.json``)."""
    return Path(os.environ.get("ENVCORE_DATA_DIR", "./var/envcore")) / "environments.json"


def load_environment(name: str = "default", config: dict | str | Path | None = None):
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
    """Environment values from an in-process ``envcore.Environment``."""

    kind = "local"
    schedule = (1, 0)     # one step per request: the exact one-step prediction

    def __init__(self, environment=None, *, config=None, vehicle_id: str = "J246"):
        from envcore.environment import Environment
        if isinstance(environment, Environment):
            self.env = environment
        else:
            self.env = load_environment(environment or "default", config)
        self.vehicle_id = vehicle_id
        self._out: deque = deque()
        from envcore._pointpath import flight_values
        self._flight_values = flight_values

    def open(self) -> SourceInfo:
        from envcore import rotation
        env = self.env
        missing = [d for d in ("atmosphere", "gravity") if d in env.unavailable]
        if missing:
            raise SourceError(f"environment {env.name!r} has no {' and no '.join(missing)} in "
                              "this build: " + "; ".join(env.unavailable[d] for d in missing))
        self._out.clear()
        return SourceInfo(environment=env.name, epoch=env.config["epoch"],
                          rotation=env.rotation_model,
                          earth_rotation_angle_rad=float(rotation.era_rad(env.epoch)),
                          description=env.config.get("description", ""), config=env.to_dict())

    def submit(self, t_s, r_ecef_m, v_ecef_m_s) -> None:
        """One point at a time, in time order (a vehicle's turbulence advances step by step),
        through ``envcore._pointpath.flight_values``: ``Environment.at``'s one-point values as
        plain floats (~8 us for the common models; ``Environment.at`` itself otherwise)."""
        from envcore._pointpath import flight_values
        env, vid = self.env, self.vehicle_id
        temp, pres, dens, sos, winds, gravs = [], [], [], [], [], []
        for t, r, v in zip(t_s, r_ecef_m, v_ecef_m_s):
            tk, p, rho, a, w, g = flight_values(env, t, r, v, vid)
            temp.append(tk)
            pres.append(p)
            dens.append(rho)
            sos.append(a)
            winds.append(w)
            gravs.append(g)
        self._out.append(Batch(temp, pres, dens, sos, winds, gravs))

    def values_one(self, t, r, v):
        """(T, p, rho, a, wind NED, gravity ECEF) at one point, plain floats (the runner's
        one-step loop)."""
        return self._flight_values(self.env, t, r, v, self.vehicle_id)

    def receive(self) -> Batch:
        return self._out.popleft()


def batch_from_sample(s, n: int) -> Batch:
    """A :class:`Batch` from a vectorised ``EnvironmentSample`` (or its dict form)."""
    import numpy as np
    get = (lambda k: s.get(k)) if isinstance(s, dict) else (lambda k: getattr(s, k))
    atm = get("atmosphere")
    aget = (lambda k: atm[k]) if isinstance(atm, dict) else (lambda k: getattr(atm, k))
    wind = np.zeros((n, 3))
    for key in ("wind_ned_m_s", "turbulence_ned_m_s"):
        w = get(key)
        if w is not None:
            wind = wind + np.asarray(w, float).reshape(n, 3)
    g = np.asarray(get("gravity_ecef_m_s2"), float).reshape(n, 3)

    def col(k):
        return np.broadcast_to(np.asarray(aget(k), float), (n,)).tolist()
    return Batch(col("temperature_K"), col("pressure_Pa"), col("density_kg_m3"),
                 col("speed_of_sound_m_s"), wind.tolist(), g.tolist())
