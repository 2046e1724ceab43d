"""Service settings, read from ``ENVCORE_*`` environment variables (or given directly).

| variable                     | default                 | meaning                                 |
|------------------------------|-------------------------|-----------------------------------------|
| ENVCORE_HOST                 | 127.0.0.1               | bind address of ``envcore serve``       |
| ENVCORE_PORT                 | 8000                    | port                                    |
| ENVCORE_DATA_DIR             | ./var/envcore           | where the environment store lives       |
| ENVCORE_API_KEY              | (none)                  | if set, writes need header X-API-Key    |
| ENVCORE_CORS_ORIGINS         | (none: CORS closed)     | comma-separated origins, or ``*``       |
| ENVCORE_MAX_POINTS           | 1000000                 | points per request                      |
| ENVCORE_MAX_BODY_BYTES       | 67108864 (64 MiB)       | request body size (413 above)           |
| ENVCORE_MAX_WS_MESSAGE_BYTES | 1048576                 | one WebSocket message                   |
| ENVCORE_MAX_WS_CONNECTIONS   | 256                     | open WebSocket connections              |
| ENVCORE_MAX_ENVIRONMENTS     | 1000                    | stored environments                     |
| ENVCORE_MAX_ENVIRONMENT_BYTES| 1048576                 | one environment configuration (as JSON) |
| ENVCORE_MAX_TABLE_ROWS       | 10000                   | rows of a table (atmosphere, wind)      |
| ENVCORE_SCENE_STALE_S        | 10                      | a vehicle silent this long is "stale"   |
| ENVCORE_COMPUTE_THREADS      | 0 (= cores, at most 8)  | threads for large batches (offload.py)  |
"""
from __future__ import annotations

import os
from collections.abc import Mapping
from dataclasses import dataclass, field, fields, replace
from typing import Any


def _csv(text: str) -> tuple[str, ...]:
    return tuple(p.strip() for p in text.split(",") if p.strip())


@dataclass(frozen=True)
class Settings:
    host: str = "127.0.0.1"
    port: int = 8000
    data_dir: str = "var/envcore"
    api_key: str | None = None
    cors_origins: tuple[str, ...] = ()
    max_points: int = 1_000_000
    max_body_bytes: int = 64 * 1024 * 1024
    max_ws_message_bytes: int = 1024 * 1024
    max_ws_connections: int = 256
    max_environments: int = 1000
    max_environment_bytes: int = 1024 * 1024
    max_table_rows: int = 10000
    scene_stale_s: float = 10.0
    compute_threads: int = 0
    extra: dict[str, Any] = field(default_factory=dict)

    @classmethod
    def from_env(cls, environ: Mapping[str, str] | None = None, **overrides: Any) -> Settings:
        """Settings from ``ENVCORE_*`` variables; ``overrides`` win. Bad values raise
        ValueError naming the variable."""
        environ = os.environ if environ is None else environ
        values: dict[str, Any] = {}
        for f in fields(cls):
            if f.name == "extra":
                continue
            key = "ENVCORE_" + f.name.upper()
            if key not in environ or environ[key] == "":
                continue
            text = environ[key]
            try:
                if f.name == "cors_origins":
                    values[f.name] = _csv(text)
                elif f.type in ("int", int):
                    values[f.name] = int(text)
                elif f.type in ("float", float):
                    values[f.name] = float(text)
                else:
                    values[f.name] = text
            except ValueError:
                raise ValueError(f"{key} must be a {f.type}; got {text!r}") from None
        values.update(overrides)
        s = cls(**values)
        for name in ("max_points", "max_body_bytes", "max_ws_message_bytes",
                     "max_ws_connections", "max_environments", "max_environment_bytes",
                     "max_table_rows"):
            if getattr(s, name) <= 0:
                raise ValueError(f"ENVCORE_{name.upper()} must be positive")
        if s.compute_threads < 0:
            raise ValueError("ENVCORE_COMPUTE_THREADS must be 0 (one per core) or positive")
        return s

    def with_(self, **changes: Any) -> Settings:
        return replace(self, **changes)

    @property
    def is_loopback(self) -> bool:
        return self.host in ("127.0.0.1", "localhost", "::1") or self.host.startswith("127.")
