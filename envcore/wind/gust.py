"""Discrete gust: the 1-cosine shape of MIL-F-8785C 3.7.4 (figure 13).

    v(x) = 0                                   x < 0
    v(x) = (V_m / 2) (1 - cos(pi x / d_m))     0 <= x <= d_m
    v(x) = V_m                                 x > d_m          (shape="ramp", the MIL form)

x is the distance flown into the gust (x = distance_m - start_m), d_m the gust length and V_m
its amplitude. MIL-F-8785C uses the ramp (several may be combined); shape="pulse" is the full
1-cosine that returns to zero at x = 2 d_m (the "1-cos" pulse of CS-25.341 / FAR 25.341 with
gradient distance d_m).
"""
from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from .._validate import as_float_array, scalar_out
from ..errors import InputError
from ..results import FloatOrArray


def discrete_gust(distance_m: ArrayLike, amplitude_m_s: ArrayLike, length_m: ArrayLike,
                  start_m: ArrayLike = 0.0, shape: str = "ramp") -> FloatOrArray:
    """The 1-cosine gust velocity (m/s) at ``distance_m`` along the flight path.

    Everything broadcasts: give ``amplitude_m_s`` and ``length_m`` shape (..., 3) for a gust
    per axis (u, v, w). ``length_m`` must be > 0."""
    if shape not in ("ramp", "pulse"):
        raise InputError(f"shape must be 'ramp' or 'pulse'; got {shape!r}", field="shape",
                         valid_range=["ramp", "pulse"])
    x = as_float_array("distance_m", distance_m) - as_float_array("start_m", start_m)
    vm = as_float_array("amplitude_m_s", amplitude_m_s)
    dm = as_float_array("length_m", length_m)
    if (dm <= 0).any():
        raise InputError(f"length_m must be > 0; got {dm.min():g}", field="length_m",
                         valid_range=(0.0, None))
    if shape == "ramp":
        xi = np.clip(x, 0.0, dm)
    else:
        xi = np.clip(x, 0.0, 2.0 * dm)
    return scalar_out(0.5 * vm * (1.0 - np.cos(np.pi * xi / dm)))


def discrete_gust_time(t_s: ArrayLike, airspeed_m_s: ArrayLike, amplitude_m_s: ArrayLike,
                       length_m: ArrayLike, start_s: ArrayLike = 0.0,
                       shape: str = "ramp") -> FloatOrArray:
    """The same gust met at constant ``airspeed_m_s`` from time ``start_s``: x = V (t - t0)."""
    t = as_float_array("t_s", t_s) - as_float_array("start_s", start_s)
    v = as_float_array("airspeed_m_s", airspeed_m_s)
    return discrete_gust(t * v, amplitude_m_s, length_m, 0.0, shape)
