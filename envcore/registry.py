"""The model registries' common entry type.

Every domain module keeps ``MODELS = {"name": ModelInfo(...), ...}``: plain dicts the server
turns into its enums and its ``/v1/models`` catalogue (parameters, units, validity, reference).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Callable

from .errors import UnknownModelError


@dataclass(frozen=True)
class Parameter:
    """An option a model takes, with its unit, default and (optional) valid range."""
    name: str
    unit: str = ""
    default: Any = None
    description: str = ""
    valid_range: tuple | None = None

    def to_dict(self) -> dict:
        return {"name": self.name, "unit": self.unit, "default": self.default,
                "description": self.description,
                "valid_range": list(self.valid_range) if self.valid_range else None}


@dataclass(frozen=True)
class ModelInfo:
    """One model of a domain: the function that evaluates it and what the catalogue says."""
    name: str
    function: Callable
    description: str
    reference: str
    validity: dict = field(default_factory=dict)     # input name -> (lo, hi, unit)
    parameters: tuple = ()                           # Parameter, ...
    outputs: tuple = ()                              # output field names (with units)

    def to_dict(self) -> dict:
        return {"name": self.name, "description": self.description,
                "reference": self.reference,
                "validity": {k: {"min": v[0], "max": v[1], "unit": v[2] if len(v) > 2 else ""}
                             for k, v in self.validity.items()},
                "parameters": [p.to_dict() for p in self.parameters],
                "outputs": list(self.outputs)}


def lookup(models: dict, name, domain: str, field: str = "model"):
    """``models[name]`` or an UnknownModelError (naming ``field``) listing the valid names."""
    try:
        return models[name]
    except (KeyError, TypeError):
        raise UnknownModelError(f"unknown {domain} model {name!r}; valid: "
                                f"{', '.join(models)}", field=field,
                                valid_range=list(models)) from None
