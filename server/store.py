"""The environment store: named configurations that survive a restart.

One JSON file ``<data_dir>/environments.json``. Every write is a read-modify-write under an
exclusive ``flock`` on ``environments.lock`` (safe with several worker processes), written to
a temporary file in the same directory, fsynced and moved over the old file with
``os.replace`` (atomic on POSIX): a crash at any moment leaves either the old or the new file,
never a half-written one. Readers re-read the file when its modification stamp changes, so
every worker sees the others' writes.

The ``default`` environment is built in (``Environment()``'s defaults), always present and
read-only.
"""
from __future__ import annotations

import fcntl
import json
import os
import tempfile
import threading
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any

from envcore.environment import Environment, validate_config

from .errors import NotFound, ServiceError

DEFAULT = "default"
_FILE = "environments.json"


def _probe(env: Environment) -> None:
    """Evaluate the environment once at its epoch, 1 km above the equator: a configuration
    that every evaluation would refuse (e.g. a table missing a column) is an InputError now,
    at creation; a point outside some model's validity (OutOfDomainError) is not the
    configuration's fault and is ignored."""
    from envcore.errors import InputError, OutOfDomainError
    try:
        env.at(env.epoch, [6379137.0, 0.0, 0.0])
    except OutOfDomainError:
        pass
    except InputError:
        raise


class EnvironmentStore:
    def __init__(self, data_dir: str, max_environments: int = 1000) -> None:
        self.dir = os.path.abspath(data_dir)
        os.makedirs(self.dir, exist_ok=True)
        self.path = os.path.join(self.dir, _FILE)
        self.lock_path = os.path.join(self.dir, "environments.lock")
        self.max_environments = max_environments
        self._mutex = threading.Lock()
        self._stamp: tuple[int, int, int] | None = None
        self._configs: dict[str, dict[str, Any]] = {}
        self._envs: dict[str, tuple[str, Environment]] = {}
        self._default = Environment()
        self._remove_leftovers()
        self._reload(force=True)

    # ------------------------------------------------------------------ file handling
    @contextmanager
    def _flock(self) -> Iterator[None]:
        with open(self.lock_path, "a+") as fh:
            fcntl.flock(fh, fcntl.LOCK_EX)
            try:
                yield
            finally:
                fcntl.flock(fh, fcntl.LOCK_UN)

    def _remove_leftovers(self) -> None:
        """Temporary files of writes that a crash interrupted (never the store itself; under
        the lock, so no other worker is writing one now)."""
        with self._flock():
            for name in os.listdir(self.dir):
                if name.startswith(".environments.") and name.endswith(".tmp"):
                    try:
                        os.unlink(os.path.join(self.dir, name))
                    except FileNotFoundError:
                        pass

    def _file_stamp(self) -> tuple[int, int, int] | None:
        try:
            st = os.stat(self.path)
        except FileNotFoundError:
            return None
        return (st.st_mtime_ns, st.st_size, st.st_ino)

    def _reload(self, force: bool = False) -> None:
        stamp = self._file_stamp()
        if not force and stamp == self._stamp:
            return
        configs: dict[str, dict[str, Any]] = {}
        if stamp is not None:
            with open(self.path, encoding="utf-8") as fh:
                doc = json.load(fh)
            configs = doc.get("environments", {})
        self._configs = configs
        self._stamp = stamp

    def _write(self, configs: dict[str, dict[str, Any]]) -> None:
        doc = {"format": "envcore-environments", "version": 1, "environments": configs}
        fd, tmp = tempfile.mkstemp(prefix=".environments.", suffix=".tmp", dir=self.dir)
        try:
            with os.fdopen(fd, "w", encoding="utf-8") as fh:
                json.dump(doc, fh, indent=1, sort_keys=True)
                fh.flush()
                os.fsync(fh.fileno())
            os.replace(tmp, self.path)
        except BaseException:
            try:
                os.unlink(tmp)
            except FileNotFoundError:
                pass
            raise
        dfd = os.open(self.dir, os.O_RDONLY)
        try:
            os.fsync(dfd)
        finally:
            os.close(dfd)

    # ------------------------------------------------------------------ API
    def names(self) -> list[str]:
        with self._mutex:
            self._reload()
            return [DEFAULT] + sorted(self._configs)

    def config(self, name: str) -> dict[str, Any]:
        if name == DEFAULT:
            return self._default.to_dict()
        with self._mutex:
            self._reload()
            try:
                return dict(self._configs[name])
            except KeyError:
                raise self._not_found(name) from None

    def get(self, name: str | None) -> Environment:
        """The Environment called ``name`` (None = default), built once and cached."""
        if name is None or name == DEFAULT:
            return self._default
        with self._mutex:
            self._reload()
            cfg = self._configs.get(name)
            if cfg is None:
                raise self._not_found(name)
            key = json.dumps(cfg, sort_keys=True)
            cached = self._envs.get(name)
            if cached is not None and cached[0] == key:
                return cached[1]
        env = Environment(cfg)
        with self._mutex:
            self._envs[name] = (key, env)
        return env

    def put(self, config: dict[str, Any], *, replace: bool = True
            ) -> tuple[dict[str, Any], bool]:
        """Validate and store; returns (stored config, created?)."""
        full = validate_config(config)
        _probe(Environment(full))  # what construction checks, and what only evaluation does
        name = full["name"]
        if name == DEFAULT:
            raise ServiceError(409, "Conflict", "the 'default' environment is built in and "
                               "read-only; give your environment another name", field="name")
        with self._mutex, self._flock():
            self._reload()
            configs = dict(self._configs)
            created = name not in configs
            if not created and not replace:
                raise ServiceError(409, "Conflict", f"environment {name!r} exists",
                                   field="name")
            if created and len(configs) >= self.max_environments:
                raise ServiceError(409, "StoreFull", "the store holds "
                                   f"{len(configs)} environments, the limit "
                                   "(ENVCORE_MAX_ENVIRONMENTS); delete some first",
                                   field="name", valid_range=[0, self.max_environments])
            configs[name] = full
            self._write(configs)
            self._configs = configs
            self._stamp = self._file_stamp()
        return full, created

    def delete(self, name: str) -> None:
        if name == DEFAULT:
            raise ServiceError(409, "Conflict", "the 'default' environment cannot be deleted",
                               field="name")
        with self._mutex, self._flock():
            self._reload()
            if name not in self._configs:
                raise self._not_found(name)
            configs = dict(self._configs)
            del configs[name]
            self._write(configs)
            self._configs = configs
            self._stamp = self._file_stamp()
            self._envs.pop(name, None)

    def _not_found(self, name: str) -> NotFound:
        names = [DEFAULT] + sorted(self._configs)
        shown = ", ".join(names[:50]) + (", ..." if len(names) > 50 else "")
        return NotFound(f"unknown environment {name!r}; valid: {shown}", field="environment",
                        valid=names[:1000])
