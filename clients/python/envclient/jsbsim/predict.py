"""The state each step's values are evaluated at.

**Prediction.** JSBSim uses a value written after step k with the state of step k+1 (it propagates
first, then runs its models). So the values of step k+h are evaluated at the state predicted from
step k: ``r + v tau + a tau^2 / 2`` and ``v + a tau`` in JSBSim's ECI frame (``a`` =
``accelerations/{u,v,w}idot-ft_sec2``, JSBSim's inertial acceleration at step k), rotated to ECEF
with the Earth angle at ``t + tau``. With ``h = 1`` the position error is third order (jerk
dt^3 / 6: micrometres for J246), except at an acceleration jump da (hold-down release, SRB
jettison, MECO: 0.5 da dt^2, below 1 mm on J2461), far inside every tolerance. The gravity
correction uses ``g_jsbsim`` at the same predicted point, so the felt gravity differs from
``g_env`` at the true point only by (grad g_env - grad g_jsbsim) times that error.
"""
from __future__ import annotations

import math
from collections.abc import Callable, Iterable

from . import earth
from ._units import FT_M
from .properties import StateReaders
from .values import Horizon, Prediction

_OMEGA = earth.OMEGA_RAD_S

Predictor = Callable[[float, float, float], Prediction]


def horizons(steps: Iterable[int], dt_s: float) -> tuple[Horizon, ...]:
    """The :class:`Horizon` of each look-ahead ``h`` (steps of ``dt_s``)."""
    out = []
    for h in steps:
        tau = h * dt_s
        out.append(Horizon(tau, 0.5 * tau * tau, _OMEGA * tau))
    return tuple(out)


def make_predictor(state: StateReaders) -> Predictor:
    """``predict(*horizon)``: the state a :class:`~envclient.jsbsim.values.Horizon` ahead of the
    current one."""
    grx, gry, grz = state.r_eci_ft
    gvx, gvy, gvz = state.v_eci_ft_s
    gax, gay, gaz = state.a_eci_ft_s2
    gepa, sim_time = state.epa_rad, state.sim_time_s
    cos, sin = math.cos, math.sin
    om = _OMEGA

    def predict(tau: float, ht2: float, turn: float) -> Prediction:
        rx, ry, rz = grx(), gry(), grz()
        vx, vy, vz = gvx(), gvy(), gvz()
        ax, ay, az = gax(), gay(), gaz()
        px = rx + vx * tau + ax * ht2
        py = ry + vy * tau + ay * ht2
        pz = rz + vz * tau + az * ht2
        qx, qy, qz = vx + ax * tau, vy + ay * tau, vz + az * tau
        epa = gepa() + turn
        c, s = cos(epa), sin(epa)
        ex, ey = c * px + s * py, -s * px + c * py          # ECI -> ECEF
        # relative velocity in ECEF axes: R (v_eci) - omega x r_ecef
        ux, uy = c * qx + s * qy + om * ey, -s * qx + c * qy - om * ex
        return (sim_time() + tau, (ex * FT_M, ey * FT_M, pz * FT_M),
                (ux * FT_M, uy * FT_M, qz * FT_M), (ex, ey, pz), c, s)
    return predict
