"""Probes into a running JSBSim flight, shared by the adapter tests."""
from __future__ import annotations

import numpy as np

FT = 0.3048


def felt_gravity_eci(flight) -> np.ndarray:
    """The inertial acceleration minus the non-gravitational forces per unit mass (ECI, m/s^2)
    of the step JSBSim just flew: ``accelerations/{u,v,w}idot`` (ECI components, despite the
    names) minus ``Tb2i (F_total - F_external) / m``; the adapter's correction force is the only
    external force of J246 (for the ball, the parachute and rocket are off), so what is left is
    gravitation as JSBSim integrates it."""
    fdm = flight.fdm
    a_i = np.array([fdm[f"accelerations/{c}idot-ft_sec2"] for c in "uvw"])
    f = np.array([fdm[f"forces/fb{c}-total-lbs"] - fdm[f"forces/fb{c}-external-lbs"]
                  for c in "xyz"])
    m = fdm["inertia/mass-slugs"]
    tec2b = np.asarray(fdm.get_propagate().get_Tec2b())
    epa = fdm["position/epa-rad"]
    c, s = np.cos(epa), np.sin(epa)
    ti2ec = np.array([[c, s, 0.0], [-s, c, 0.0], [0.0, 0.0, 1.0]])
    tb2i = (tec2b @ ti2ec).T
    return (a_i - tb2i @ (f / m)) * FT


def ecef_to_eci(v, epa):
    c, s = np.cos(epa), np.sin(epa)
    return np.array([c * v[0] - s * v[1], s * v[0] + c * v[1], v[2]])


def state_ecef_m(flight):
    fdm = flight.fdm
    return (np.array([fdm[f"position/ecef-{c}-ft"] for c in "xyz"]) * FT,
            np.array([fdm[f"velocities/ecef-{c}-fps"] for c in "xyz"]) * FT)
