"""Numerical orbit propagation with the environment's force models.

    traj = propagate(r0_eci_m, v0_eci_m_s, epoch0, duration_s, gravity="zonal6",
                     third_bodies=("sun", "moon"), drag={"cd": 2.2, "area_m2": 4.0,
                     "mass_kg": 500.0}, srp={"area_m2": 4.0, "cr": 1.3, "mass_kg": 500.0})
    r, v = traj.state(3600.0)        # dense output: any time in the span (s since epoch0)

Equations of motion in GCRS (ECI): a = a_gravity + a_third_bodies + a_drag + a_srp, with
- gravity: any ``envcore.gravity`` model, evaluated in ITRS at R(t) r and rotated back
  (R = envcore.rotation's GCRS -> ITRS matrix, "iau2006" default or "era");
- third bodies: the tidal (direct minus indirect) acceleration of the Sun and Moon
  (envcore.gravity.third_body.tidal) at positions from envcore.ephemeris;
- drag: -1/2 rho Cd A/m |v_rel| v_rel with v_rel relative to the co-rotating atmosphere and rho
  from any envcore.atmosphere model (NRLMSISE-00 by default) or given (envcore.effects.drag);
- SRP: cannonball with the conical Earth/Moon shadow (envcore.effects.srp / shadow).

Speed: R(t), the Sun and the Moon are tabulated once on a 600 s grid over the span. R is
rebuilt from the exact Earth rotation angle interpolated linearly (it is linear in UT1) times
the slowly varying rest R3(-ERA) R (precession-nutation, polar motion), interpolated linearly:
orientation error < 3e-10 rad. Sun and Moon use cubic splines (error < 1 cm).

Integrator: scipy's DOP853 (Dormand-Prince 8(5,3), adaptive) stepped explicitly so that a tqdm
progress bar follows a long run (shown after 2 s); the steps' dense outputs are kept
(scipy.integrate.OdeSolution).
"""
from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from .. import atmosphere
from .. import ephemeris as eph
from .. import gravity as grav
from .._validate import as_float_array, as_vectors
from ..constants import EARTH_ROTATION_RATE_RAD_S, GM_MOON_M3_S2, GM_SUN_M3_S2
from ..effects import shadow
from ..effects import srp as srp_force
from ..errors import InputError
from ..geodesy import ecef_to_geodetic
from ..gravity.third_body import tidal
from ..registry import lookup
from ..results import FloatOrArray
from ..rotation import era_rad, gcrs_to_itrs_matrix
from ..timescales import Epoch, EpochLike

if TYPE_CHECKING:
    from scipy.integrate import OdeSolution

_NODE_S = 600.0
_OMEGA = np.array([0.0, 0.0, EARTH_ROTATION_RATE_RAD_S])
_GM = {"sun": GM_SUN_M3_S2, "moon": GM_MOON_M3_S2}


class _Tables:
    """R(t) (GCRS -> ITRS), Sun and Moon (GCRS) on a grid of times t (s since epoch0)."""

    def __init__(self, epoch0: Epoch, t_lo: float, t_hi: float, rotation: str,
                 bodies, ephemeris: str):
        from scipy.interpolate import CubicSpline

        n = int(np.ceil((t_hi - t_lo) / _NODE_S)) + 1
        self.t0 = t_lo - _NODE_S
        self.nodes = self.t0 + _NODE_S * np.arange(n + 2)
        ep = epoch0 + self.nodes
        m = gcrs_to_itrs_matrix(ep, rotation)
        era = np.unwrap(np.asarray(era_rad(ep), float))
        c, s = np.cos(era), np.sin(era)
        # S = R3(-era) M  (slow part); M = R3(era) S
        self.slow = np.empty_like(m)
        self.slow[:, 0] = c[:, None] * m[:, 0] - s[:, None] * m[:, 1]
        self.slow[:, 1] = s[:, None] * m[:, 0] + c[:, None] * m[:, 1]
        self.slow[:, 2] = m[:, 2]
        self.era = era
        self.bodies = {}
        if bodies:
            for body in bodies:
                self.bodies[body] = CubicSpline(self.nodes,
                                                eph.position(body, ep, source=ephemeris))

    def matrix(self, t: float) -> np.ndarray:
        k = min(max(int((t - self.t0) // _NODE_S), 0), self.nodes.size - 2)
        f = (t - self.nodes[k]) / _NODE_S
        era = self.era[k] + f * (self.era[k + 1] - self.era[k])
        slow = self.slow[k] + f * (self.slow[k + 1] - self.slow[k])
        c, s = np.cos(era), np.sin(era)
        m = np.empty((3, 3))
        m[0] = c * slow[0] + s * slow[1]
        m[1] = -s * slow[0] + c * slow[1]
        m[2] = slow[2]
        return m


@dataclass
class ForceModel:
    """The accelerations of ``propagate`` (GCRS, m/s^2); see the module docstring."""
    epoch0: Epoch
    gravity: str = "j2"
    gravity_options: dict = field(default_factory=dict)
    third_bodies: tuple = ()
    ephemeris: str = "analytic"
    drag: dict | None = None
    srp: dict | None = None
    rotation: str = "iau2006"

    def prepare(self, t_lo: float, t_hi: float) -> None:
        lookup(grav.MODELS, self.gravity, "gravity")
        for body in self.third_bodies:
            if body not in _GM:
                raise InputError(f"third_bodies must be among sun, moon; got {body!r}",
                                 field="third_bodies")
        for name, opts, allowed in (
                ("drag", self.drag, {"cd", "area_m2", "mass_kg", "atmosphere",
                                     "atmosphere_options", "density_kg_m3"}),
                ("srp", self.srp, {"area_m2", "cr", "mass_kg", "shadow", "occulters"})):
            if opts is not None:
                bad = sorted(set(opts) - allowed)
                if bad:
                    raise InputError(f"unknown {name} option(s) {', '.join(bad)}; valid: "
                                     f"{', '.join(sorted(allowed))}", field=name)
                if "mass_kg" not in opts:
                    raise InputError(f"{name} needs mass_kg", field=name)
        bodies = set(self.third_bodies)
        if self.srp is not None:
            bodies |= {"sun", "moon"}
        self._earth_fixed = self.gravity not in ("none", "point") or self.drag is not None
        self.tables = _Tables(self.epoch0, t_lo, t_hi, self.rotation, sorted(bodies),
                              self.ephemeris)

    def acceleration(self, t: float, r: np.ndarray, v: np.ndarray) -> np.ndarray:
        tab = self.tables
        if self._earth_fixed:
            m = tab.matrix(t)
            r_ecef = m @ r
        if self.gravity in ("none", "point"):
            a = np.asarray(grav.acceleration(self.gravity, r, **self.gravity_options), float)
        else:
            a = m.T @ np.asarray(grav.acceleration(self.gravity, r_ecef,
                                                   **self.gravity_options), float)
        if self.third_bodies:
            for body in self.third_bodies:
                a = a + tidal(r, tab.bodies[body](t), _GM[body])
        if self.drag is not None:
            a = a + m.T @ self._drag_ecef(t, r_ecef, m @ v - np.cross(_OMEGA, r_ecef))
        if self.srp is not None:
            o = self.srp
            sun = tab.bodies["sun"](t)
            chi: FloatOrArray = 1.0
            if o.get("shadow", "conical") is not None:
                chi = shadow.factor(r, model=o.get("shadow", "conical"),
                                    occulters=o.get("occulters", ("earth", "moon")),
                                    r_sun_m=sun, r_moon_m=tab.bodies["moon"](t))
            a = a + srp_force.cannonball(r, sun, o.get("area_m2", 1.0), o.get("cr", 1.3),
                                   chi) / o["mass_kg"]
        return a

    def _drag_ecef(self, t, r_ecef, v_rel):
        o = self.drag
        rho = o.get("density_kg_m3")
        if rho is None:
            lat, lon, alt = ecef_to_geodetic(r_ecef)
            rho = atmosphere.evaluate(o.get("atmosphere", "nrlmsise00"), alt, lat, lon,
                                      self.epoch0 + t,
                                      **dict(o.get("atmosphere_options") or {})).density_kg_m3
        k = 0.5 * float(rho) * o.get("cd", 2.2) * o.get("area_m2", 1.0) / o["mass_kg"]
        return -k * np.linalg.norm(v_rel) * v_rel


@dataclass
class Trajectory:
    """A propagated orbit: the steps and the dense output over [0, duration_s] (or reverse)."""
    epoch0: Epoch
    t_s: np.ndarray              # step times, s since epoch0
    r_eci_m: np.ndarray          # (nsteps, 3) GCRS
    v_eci_m_s: np.ndarray
    solution: OdeSolution
    nfev: int

    def state(self, t: Epoch | ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        """(r (..., 3) m, v (..., 3) m/s) in GCRS at ``t`` (s since epoch0, or an Epoch)."""
        if isinstance(t, Epoch):
            t = np.asarray(t - self.epoch0, float)
        ts = as_float_array("t", t)
        lo, hi = sorted((self.t_s[0], self.t_s[-1]))
        if ts.size and (ts.min() < lo - 1e-6 or ts.max() > hi + 1e-6):
            raise InputError(f"t must be within the propagated span [{lo:g}, {hi:g}] s",
                             field="t", valid_range=(lo, hi))
        y = np.asarray(self.solution(ts.ravel()))
        y = y.T.reshape(ts.shape + (6,))
        return y[..., :3], y[..., 3:]


def propagate(r0_eci_m: ArrayLike, v0_eci_m_s: ArrayLike, epoch0: EpochLike, duration_s: float, *,
              gravity: str = "j2", gravity_options: dict | None = None,
              third_bodies: Iterable[str] = (), ephemeris: str = "analytic",
              drag: dict | None = None, srp: dict | None = None, rotation: str = "iau2006",
              rtol: float = 1e-10, atol_m: float = 1e-4, max_step_s: float = np.inf,
              progress: bool | None = None) -> Trajectory:
    """Propagate one GCRS state for ``duration_s`` seconds (negative: backwards).

    ``gravity`` with ``gravity_options`` as for ``envcore.gravity.acceleration`` (e.g.
    ``{"degree": 8}`` for spherical harmonics); ``third_bodies`` among "sun", "moon";
    ``drag``: {cd, area_m2, mass_kg, atmosphere, atmosphere_options | density_kg_m3};
    ``srp``: {area_m2, cr, mass_kg, shadow ("conical" | "cylindrical" | None), occulters}.
    ``rtol`` and ``atol_m`` (position; velocity gets atol_m / 1000 s) steer DOP853.
    ``progress``: True shows a tqdm bar, False never, None after 2 s of running."""
    from scipy.integrate import DOP853, OdeSolution
    r0 = as_vectors("r0_eci_m", r0_eci_m)
    v0 = as_vectors("v0_eci_m_s", v0_eci_m_s)
    if r0.shape != (3,) or v0.shape != (3,):
        raise InputError("propagate takes one state: r0_eci_m and v0_eci_m_s of shape (3,)",
                         field="r0_eci_m")
    if not np.linalg.norm(r0) > 0:
        raise InputError("r0_eci_m must not be the origin", field="r0_eci_m")
    dur = float(as_float_array("duration_s", duration_s))
    if dur == 0:
        raise InputError("duration_s must be non-zero", field="duration_s")
    t0 = epoch0 if isinstance(epoch0, Epoch) else Epoch(epoch0)
    fm = ForceModel(t0, gravity, dict(gravity_options or {}), tuple(third_bodies), ephemeris,
                    drag, srp, rotation)
    fm.prepare(min(0.0, dur), max(0.0, dur))

    def rhs(t, y):
        return np.concatenate([y[3:], fm.acceleration(t, y[:3], y[3:])])

    atol = np.array([atol_m] * 3 + [atol_m * 1e-3] * 3)
    solver = DOP853(rhs, 0.0, np.concatenate([r0, v0]), dur, rtol=rtol, atol=atol,
                    max_step=max_step_s)
    ts, ys, interps = [0.0], [solver.y.copy()], []
    from tqdm.auto import tqdm
    bar = tqdm(total=abs(dur), unit="s", delay=2.0, disable=progress is False,
               desc="propagate", leave=False) if progress is not False else None
    if progress and bar is not None:            # a bar exists whenever progress is asked
        bar.refresh()
    try:
        while solver.status == "running":
            msg = solver.step()
            if solver.status == "failed":
                raise InputError(f"the integration failed at t = {solver.t:g} s: {msg}",
                                 field="duration_s")
            interps.append(solver.dense_output())
            ts.append(solver.t)
            ys.append(solver.y.copy())
            if bar is not None:
                bar.update(abs(ts[-1] - ts[-2]))
    finally:
        if bar is not None:
            bar.close()
    y = np.array(ys)
    return Trajectory(t0, np.array(ts), y[:, :3], y[:, 3:], OdeSolution(np.array(ts), interps),
                      solver.nfev)


__all__ = ["propagate", "Trajectory", "ForceModel"]
