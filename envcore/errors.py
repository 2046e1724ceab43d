"""Errors raised by envcore.

Every error carries, besides its message, the machine-readable parts the service puts into its
JSON error body: the offending ``field``, the ``index`` of the first bad element (a flat index,
or a tuple for multi-dimensional input) and the ``valid_range`` where one applies.
"""
from __future__ import annotations

from typing import Any


class EnvcoreError(Exception):
    """Base of all envcore errors."""

    def __init__(self, message: str, *, field: str | None = None,
                 index: int | tuple[int, ...] | list[int] | None = None,
                 valid_range: tuple[Any, ...] | list[Any] | None = None) -> None:
        super().__init__(message)
        self.message = message
        self.field = field
        self.index = index
        self.valid_range = valid_range

    def to_dict(self) -> dict:
        """The error as the service's JSON error body."""
        index: Any = self.index
        if isinstance(index, tuple):
            index = list(index)
        valid: Any = self.valid_range
        if isinstance(valid, tuple):
            valid = list(valid)
        return {"type": type(self).__name__, "detail": self.message, "field": self.field,
                "index": index, "valid_range": valid}


class InputError(EnvcoreError, ValueError):
    """The input is malformed: NaN, wrong shape, wrong type, bad string, unknown option."""


class OutOfDomainError(InputError):
    """The input is well formed but outside the model's domain of validity."""


class DataUnavailableError(EnvcoreError, LookupError):
    """Data needed for the request is not available (optional package missing, table span)."""


class UnknownModelError(InputError, KeyError):
    """A model name that is not in the domain's registry."""

    def __str__(self) -> str:  # KeyError would otherwise quote the message
        return self.message
