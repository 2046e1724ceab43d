"""The state each step's values are evaluated at, and those values in JSBSim's terms.

**Prediction.** JSBSim uses a value written after step k with the state of step k+1 (it propagates
first, then runs its models). So the values of step k+h are evaluated at the state predicted from
step k: ``r + v tau + a tau^2 / 2`` and ``v + a tau`` in JSBSim's ECI frame (``a`` =
``accelerations/{u,v,w}idot-ft_sec2``, JSBSim's inertial acceleration at step k), rotated to ECEF
with the Earth angle at ``t + tau``. With ``h = 1`` the position error is third order (jerk
dt^3 / 6: micrometres for J246), except at an acceleration jump da (hold-down release, SRB
jettison, MECO: 0.5 da dt^2, below 1 mm on J2461), far inside every tolerance. The gravity
correction uses ``g_jsbsim`` at the same predicted point, so the felt gravity differs from
``g_env`` at the true point only by (grad g_env - grad g_jsbsim) times that error.

**Conversion** (:func:`make_converter`): the environment's SI values become what is written into
JSBSim (:class:`StepValues`): the override temperature ``T = a^2 / (1.4 R_jsbsim)`` (so that
JSBSim's speed of sound is the environment's), pressure, density and wind in English units, and
the gravity correction ``Rz(-epa) (g_env - g_jsbsim)`` in JSBSim's ECI axes (ft/s^2).
"""
from __future__ import annotations

import math
from collections.abc import Callable, Iterable

from . import earth
from ._units import FT_M, JSB_GAMMA, JSB_RENG, PSF_PA, SLUG_FT3_KG_M3
from .properties import StateReaders
from .sources import PointValues
from .values import Prediction, StepValues

_OMEGA = earth.OMEGA_RAD_S


Predictor = Callable[[Iterable[int]], list[Prediction]]
Converter = Callable[[PointValues, Prediction], StepValues]


def make_predictor(state: StateReaders, dt_s: float) -> Predictor:
    """``predict(horizons)``: the states ``h`` steps ahead of the current one, for each ``h``
    (the current state is read once per call)."""
    grx, gry, grz = state.r_eci_ft
    gvx, gvy, gvz = state.v_eci_ft_s
    gax, gay, gaz = state.a_eci_ft_s2
    gepa, sim_time = state.epa_rad, state.sim_time_s
    cos, sin = math.cos, math.sin
    om = _OMEGA

    def predict(horizons: Iterable[int]) -> list[Prediction]:
        rx, ry, rz = grx(), gry(), grz()
        vx, vy, vz = gvx(), gvy(), gvz()
        ax, ay, az = gax(), gay(), gaz()
        epa0 = gepa()
        t0 = sim_time()
        out = []
        for h in horizons:
            tau = h * dt_s
            ht2 = 0.5 * tau * tau
            px = rx + vx * tau + ax * ht2
            py = ry + vy * tau + ay * ht2
            pz = rz + vz * tau + az * ht2
            qx, qy, qz = vx + ax * tau, vy + ay * tau, vz + az * tau
            epa = epa0 + om * tau
            c, s = cos(epa), sin(epa)
            ex, ey = c * px + s * py, -s * px + c * py          # ECI -> ECEF
            # relative velocity in ECEF axes: R (v_eci) - omega x r_ecef
            ux, uy = c * qx + s * qy + om * ey, -s * qx + c * qy - om * ex
            out.append(Prediction(t0 + tau, (ex * FT_M, ey * FT_M, pz * FT_M),
                                  (ux * FT_M, uy * FT_M, qz * FT_M), (ex, ey, pz), c, s))
        return out
    return predict


def make_converter(gravity_model: int) -> Converter:
    """``convert(values, prediction)``: the :class:`StepValues` of the environment's
    ``values`` at ``prediction`` (JSBSim's gravitation of ``gravity_model`` subtracted)."""
    gravity = earth.gravity_ecef_ft_s2
    k_a = 1.0 / (FT_M * FT_M * (JSB_GAMMA * JSB_RENG))
    k_p, k_rho, k_l = 1.0 / PSF_PA, 1.0 / SLUG_FT3_KG_M3, 1.0 / FT_M

    def convert(values: PointValues, p: Prediction) -> StepValues:
        a = values.speed_of_sound_m_s
        wn, we, wd = values.wind_ned_m_s
        gx, gy, gz = values.gravity_ecef_m_s2
        r_ft = p.r_ecef_ft
        jx, jy, jz = gravity(r_ft[0], r_ft[1], r_ft[2], gravity_model)
        dx, dy = gx * k_l - jx, gy * k_l - jy
        c, s = p.cos_epa, p.sin_epa
        return StepValues(a * a * k_a, values.pressure_Pa * k_p, values.density_kg_m3 * k_rho,
                          wn * k_l, we * k_l, wd * k_l, c * dx - s * dy, s * dx + c * dy,
                          gz * k_l - jz, values, r_ft)
    return convert
