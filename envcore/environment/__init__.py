"""The environment: one named, composed configuration that every vehicle shares.

``Environment(config)`` is built from a plain JSON-able dict; every key has a default
(``DEFAULTS``), so ``Environment()`` works out of the box::

    {"name": "default", "planet": "earth", "epoch": "2026-01-01T00:00:00Z",
     "rotation": "iau2006", "ellipsoid": "wgs84",
     "gravity": {"model": "j2", "degree": null, "third_bodies": [], "ephemeris": "analytic"},
     "atmosphere": {"model": "us76", "geoid": false, "above_top": "vacuum"},
     "wind": {"mean": "none", "turbulence": "none", "seed": 0},
     "magnetic": {"model": "wmm2025", "above_top": "extrapolate"},
     "ephemeris": {"source": "analytic"}}

Shorthands: ``"magnetic": "wmm2020"``, ``"atmosphere": "isa3"``, ``"gravity": "zonal6"``. The
model-specific options of a section (``f107``, ``f107a``, ``ap`` of NRLMSISE-00; ``degree`` of
spherical harmonics) are the model's registry ``parameters`` and are checked against them
(``config``: :func:`validate_config`).

``env.at(t, r_ecef_m, v_ecef_m_s)`` answers an :class:`EnvironmentSample` (``sample``) with
every field a vehicle needs: geodetic position, atmosphere, mean wind and turbulence in NED,
gravity in ECEF and NED, magnetic field, Sun and Moon positions, shadow factor. ``t`` is
anything ``Epoch`` accepts, or a number: seconds since the environment's epoch. Vectorised over
points; a single point takes a fast path in plain floats (``core``: the domains' one-point
kernels, cached interpolated frames, < 3e-10 rad and < 1 m from the direct functions; the
sample's ISO epoch from ``timescales.iso_utc``). ``include=`` limits the sample to some fields
(the others are None), e.g. a flight loop asks for ``("atmosphere", "wind", "gravity")`` only;
``env.flight_values(t, r, v)`` answers those as plain floats (:class:`FlightValues`).

The policies at the models' edges (vacuum above the atmosphere's ceiling, the magnetic
field's upward continuation) are in ``policies``. ``b_eci_nT`` is rotated with the
environment's ``rotation`` (a ``magnetic.rotation`` option is superseded by it).

Turbulence is stateful per vehicle (``session``): ``env.session("id")`` is one vehicle's
:class:`VehicleSession`, with its own Dryden filter, and ``at(..., vehicle="id")`` uses the
environment's table of sessions; calls without a vehicle get ``turbulence_ned_m_s = None``.
Wind options are the mean model's and the turbulence model's registry parameters
(``speed_ref_m_s``, ``intensity``, ``dt_s``, ...).
"""
from __future__ import annotations

from .config import DEFAULTS, NAME_RE, PLANETS, SECTION_KEYS, validate_config
from .core import Environment, default_environment
from .sample import FIELDS, EnvironmentSample, check_include
from .session import FlightValues, VehicleSession

__all__ = ["Environment", "EnvironmentSample", "FlightValues", "VehicleSession", "DEFAULTS",
           "FIELDS", "NAME_RE", "PLANETS", "SECTION_KEYS", "check_include", "validate_config",
           "default_environment"]
