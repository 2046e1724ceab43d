"""The values a step is predicted, evaluated and flown with (the flight loop's named records)."""
from __future__ import annotations

from typing import NamedTuple

from .sources import PointValues


class Prediction(NamedTuple):
    """The state predicted for one step: what the source is asked about (SI, ECEF) and what
    the conversion needs (the position in ft, the Earth angle's cosine and sine)."""
    t_s: float                                 # seconds since the environment's epoch
    r_ecef_m: tuple[float, float, float]
    v_ecef_m_s: tuple[float, float, float]     # relative to the Earth, ECEF axes
    r_ecef_ft: tuple[float, float, float]
    cos_epa: float
    sin_epa: float


class StepValues(NamedTuple):
    """What one step is flown with: the overrides written into JSBSim (English units), the
    environment's values they come from (SI, logged) and where those were evaluated."""
    temperature_R: float          # a^2 / (1.4 R_jsbsim)
    pressure_psf: float
    density_slug_ft3: float
    wind_north_fps: float
    wind_east_fps: float
    wind_down_fps: float
    correction_x_ft_s2: float     # g_env - g_jsbsim in JSBSim's ECI axes
    correction_y_ft_s2: float
    correction_z_ft_s2: float
    environment: PointValues      # as the source answered (SI)
    evaluated_at_ecef_ft: tuple[float, float, float]   # the predicted position
