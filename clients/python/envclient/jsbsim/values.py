"""The records of the flight loop: how far ahead a prediction looks, and the predicted state.

A :data:`Prediction` is a fixed-length tuple, unpacked into named variables where it is used
(mypy checks each unpacking against the type): the loop makes one per step, and as a NamedTuple
(built with ``tuple.__new__``, unpacked by the generic iterator) it cost 2,400 more instructions
per step (1.6 % of the local flight; measured with valgrind).
"""
from __future__ import annotations

from typing import NamedTuple

Vector3 = tuple[float, float, float]

# The state predicted for one step: what the source is asked about (SI, ECEF) and what the
# conversion needs:
#     (t_s, r_ecef_m, v_ecef_m_s, r_ecef_ft, cos_epa, sin_epa)
# t_s: seconds since the environment's epoch; v_ecef_m_s: relative to the Earth, in ECEF axes;
# r_ecef_ft: the same position in ft; cos_epa, sin_epa: of JSBSim's Earth angle at t_s.
Prediction = tuple[float, Vector3, Vector3, Vector3, float, float]


class Horizon(NamedTuple):
    """A prediction's look-ahead ``tau = h dt`` and what the prediction uses of it (computed
    once per feed)."""
    tau_s: float
    half_tau2_s2: float           # tau^2 / 2
    earth_turn_rad: float         # omega tau: how far JSBSim's Earth turns meanwhile
