"""Base for result types: small frozen dataclasses of arrays that serialise to JSON.

Field names carry their units (``density_kg_m3``), so the JSON is self-describing.
"""
from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from typing import Any, ClassVar, Self, TypeAlias

import numpy as np

FloatOrArray: TypeAlias = float | np.ndarray
"""A float for scalar inputs, an array of the broadcast shape otherwise (scalar in, scalar
out: the float is a numpy float64)."""

Vector3: TypeAlias = Sequence[float] | np.ndarray
"""One 3-vector: a tuple or list of three floats, or a (3,) array (the one-point forms)."""


def to_jsonable(value: Any) -> Any:
    """numpy arrays/scalars -> lists/floats; nested dataclasses and dicts recursively."""
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return {f.name: to_jsonable(getattr(value, f.name)) for f in dataclasses.fields(value)}
    if isinstance(value, dict):
        return {k: to_jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [to_jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    return value


class ResultMixin:
    """Mixin for frozen result dataclasses: ``to_dict()`` and indexing of every field."""

    # set by @dataclass on each subclass (declared so that a type checker sees a dataclass)
    __dataclass_fields__: ClassVar[dict[str, dataclasses.Field[Any]]]

    def to_dict(self) -> dict:
        return to_jsonable(self)

    def fields(self) -> tuple:
        return tuple(f.name for f in dataclasses.fields(self))

    def __getitem__(self, key: Any) -> Self:
        """The result at an index/slice of the points (every array field indexed alike)."""
        kwargs = {}
        for f in dataclasses.fields(self):
            v = getattr(self, f.name)
            kwargs[f.name] = v[key] if isinstance(v, np.ndarray) and v.ndim > 0 else v
        return type(self)(**kwargs)
