"""What the flight records at each logged step, and how the records become the log's columns.

During the flight a logged step costs one list of raw JSBSim readings (English units) and
references to the step's prediction and environment values; after the flight
:func:`log_array` converts all of them at once (vectorised) into the SI columns of
:data:`envclient.jsbsim.log.COLUMNS`.
"""
from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any, NamedTuple

import numpy as np

from . import earth
from ._units import FT_M, PSF_PA, RANKINE_PER_KELVIN, SLUG_FT3_KG_M3, SLUG_KG
from .log import COLUMNS
from .properties import Getter, node
from .sources import PointValues
from .values import Prediction


def _ft(x: np.ndarray) -> np.ndarray:
    return x * FT_M


def _slug(x: np.ndarray) -> np.ndarray:
    return x * SLUG_KG


def _psf(x: np.ndarray) -> np.ndarray:
    return x * PSF_PA


def _lbf(x: np.ndarray) -> np.ndarray:
    return x * (SLUG_KG * FT_M)        # one pound-force in newtons


def _rankine(x: np.ndarray) -> np.ndarray:
    return x / RANKINE_PER_KELVIN


def _slug_ft3(x: np.ndarray) -> np.ndarray:
    return x * SLUG_FT3_KG_M3


# (log column, JSBSim property, conversion to SI or None, optional): the readings of a logged
# step, in this order. An optional property absent from the model (a model without
# propulsion, the ball, has no propulsive force) is read as 0.
READINGS: tuple[tuple[str, str, Callable | None, bool], ...] = (
    *((f"r_ecef_{c}_m", f"position/ecef-{c}-ft", _ft, False) for c in "xyz"),
    *((f"v_ecef_{c}_m_s", f"velocities/ecef-{c}-fps", _ft, False) for c in "xyz"),
    *((f"r_eci_{c}_m", f"position/eci-{c}-ft", _ft, False) for c in "xyz"),
    ("earth_angle_rad", "position/epa-rad", None, False),
    ("lat_deg", "position/lat-geod-deg", None, False),
    ("lon_deg", "position/long-gc-deg", None, False),
    ("alt_m", "position/geod-alt-ft", _ft, False),
    ("mass_kg", "inertia/mass-slugs", _slug, False),
    ("mach", "velocities/mach", None, False),
    ("qbar_Pa", "aero/qbar-psf", _psf, False),
    *((f"f_prop_{c}_N", f"forces/fb{c}-prop-lbs", _lbf, True) for c in "xyz"),
    ("jsb_temperature_K", "atmosphere/T-R", _rankine, False),
    ("jsb_pressure_Pa", "atmosphere/P-psf", _psf, False),
    ("jsb_density_kg_m3", "atmosphere/rho-slugs_ft3", _slug_ft3, False),
    ("jsb_speed_of_sound_m_s", "atmosphere/a-fps", _ft, False),
)

# the environment's values of the step (NaN in a vanilla flight), in this order
ENV_COLUMNS = ("env_temperature_K", "env_pressure_Pa", "env_density_kg_m3",
               "env_speed_of_sound_m_s", "env_wind_north_m_s", "env_wind_east_m_s",
               "env_wind_down_m_s", "env_gravity_x_m_s2", "env_gravity_y_m_s2",
               "env_gravity_z_m_s2")


class Record(NamedTuple):
    """One logged step as recorded during the flight."""
    t_s: float                        # JSBSim's clock
    step: int
    readings: list[float]             # READINGS' properties, JSBSim units
    prediction: Prediction | None     # where the step's values were evaluated (None: vanilla)
    values: PointValues | None        # the environment's values the step was flown with


def _zero() -> float:
    return 0.0


def log_readers(fdm: Any, aircraft: str) -> list[Getter]:
    """The getters of :data:`READINGS` for a loaded ``fdm``."""
    pm = fdm.get_property_manager()
    out = []
    for _, prop, _, optional in READINGS:
        if optional:
            nd = pm.get_node(prop, False)
            out.append(nd.get_double_value if nd is not None else _zero)
        else:
            out.append(node(fdm, prop, aircraft).get_double_value)
    return out


_PREDICTED_FT = slice(len(ENV_COLUMNS), len(ENV_COLUMNS) + 3)   # in _env_row


def _env_row(r: Record) -> tuple[float, ...]:
    """The environment's values (ENV_COLUMNS) and the predicted position (ft) of a step."""
    e, p = r.values, r.prediction
    if e is None or p is None:
        return (np.nan,) * (len(ENV_COLUMNS) + 3)
    _, _, _, r_ecef_ft, _, _ = p
    return (e.temperature_K, e.pressure_Pa, e.density_kg_m3, e.speed_of_sound_m_s,
            *e.wind_ned_m_s, *e.gravity_ecef_m_s2, *r_ecef_ft)


def log_array(records: Sequence[Record], gravity_model: int) -> np.ndarray:
    """The (n, len(COLUMNS)) SI array of ``records``: JSBSim's readings converted, the
    environment's values, JSBSim's own gravitation at the flown position (``jsb_gravity``) and
    the distance from the predicted position (``prediction_error_m``)."""
    n = len(records)
    raw = np.array([r.readings for r in records], dtype=float).reshape(n, len(READINGS))
    cols: dict[str, np.ndarray] = {
        "t_s": np.array([r.t_s for r in records], dtype=float),
        "step": np.array([r.step for r in records], dtype=float)}
    for i, (name, _, to_si, _) in enumerate(READINGS):
        cols[name] = raw[:, i] if to_si is None else to_si(raw[:, i])
    env = np.array([_env_row(r) for r in records], dtype=float).reshape(
        n, len(ENV_COLUMNS) + 3)
    for i, name in enumerate(ENV_COLUMNS):
        cols[name] = env[:, i]
    at = {name: i for i, (name, *_rest) in enumerate(READINGS)}
    r_ft = raw[:, [at["r_ecef_x_m"], at["r_ecef_y_m"], at["r_ecef_z_m"]]]
    jg = earth.gravity_ecef_ft_s2_array(r_ft, gravity_model) * FT_M
    for i, c in enumerate("xyz"):
        cols[f"jsb_gravity_{c}_m_s2"] = jg[:, i]
    cols["prediction_error_m"] = np.linalg.norm(r_ft - env[:, _PREDICTED_FT], axis=1) * FT_M
    return np.column_stack([cols[name] for name in COLUMNS])
