"""The flight runner: a JSBSim flight whose atmosphere, wind and gravity come from an environment.

Every step (shared/DESIGN.md section 6; shared/notes/jsbsim.md):

- **Atmosphere**: ``atmosphere/override/{temperature,pressure,density}``. JSBSim always derives
  the speed of sound from temperature as ``sqrt(1.4 R T)`` with its own ``R = 1716.557 ft lbf/(slug
  R)``, so the override temperature is ``T = a^2 / (1.4 R)``: density, pressure and speed of sound
  (hence Mach and dynamic pressure) are exactly the environment's; the temperature JSBSim sees
  differs from the environment's by ``R_environment / R_jsbsim`` (1 + 1e-6 for US76), which only
  touches viscosity.
- **Wind**: ``atmosphere/wind-{north,east,down}-fps`` = the environment's mean wind plus
  turbulence (NED); JSBSim's own turbulence is switched off (``atmosphere/turb-type = 0``).
- **Gravity**: JSBSim keeps its own gravitation ``g_jsbsim`` (WGS84 J2 with its constants,
  reproduced in :mod:`envclient.jsbsim.earth`); an INERTIAL external force of magnitude
  ``inertia/mass-slugs`` whose direction components are ``Rz(-epa) (g_env - g_jsbsim)`` (ECI,
  ft/s^2) makes the felt gravitation the environment's (:mod:`envclient.jsbsim.aircraft`).

**Prediction.** JSBSim uses a value written after step k with the state of step k+1 (it propagates
first, then runs its models). So the values of step k+h are evaluated at the state predicted from
step k: ``r + v tau + a tau^2 / 2`` and ``v + a tau`` in JSBSim's ECI frame (``a`` =
``accelerations/{u,v,w}idot-ft_sec2``, JSBSim's inertial acceleration at step k), rotated to ECEF
with the Earth angle at ``t + tau``. With ``h = 1`` the position error is third order (jerk
dt^3 / 6: micrometres for J246), except at an acceleration jump da (hold-down release, SRB
jettison, MECO: 0.5 da dt^2, below 1 mm on J2461), far inside every tolerance. The gravity
correction uses ``g_jsbsim`` at the same predicted point, so the felt gravity differs from
``g_env`` at the true point only by (grad g_env - grad g_jsbsim) times that error.

**Batching and pipelining.** ``batch = N`` asks the source for N consecutive steps at once (from
the state at the start of the batch: horizons 1..N steps); ``lead = L`` keeps L further batches in
flight while JSBSim runs (horizons L N + 1 .. (L+1) N), which hides the service's round trip. Every
step is still overridden with values for its own predicted state; longer horizons only grow the
prediction error (about jerk tau^3 / 6, micrometres) except at an acceleration jump (hold-down
release, staging: 0.5 da tau^2). Hence the **refresh**: after every step the flown position is
compared with the one its values were evaluated at; beyond ``refresh_m`` (1 mm) the remaining
predictions are dropped and asked again from the current state, so no step is flown more than
~1.5 mm from its evaluation point (p and rho within 2.5e-7 of the environment at the flown
state on J2461, whatever the schedule; ``prediction_error_m`` in the log, ``refreshes`` in the
result). Defaults: one step per request in-process (exact), 16 per message remotely.

**Time and Earth rotation.** The flight's t = 0 is the environment's epoch (UTC); step k is at
``epoch + t_k``. JSBSim's Earth turns at the constant 7.292115e-5 rad/s with no date. At t = 0
the adapter sets JSBSim's Earth position angle to the environment's Earth rotation angle
ERA(t0) (IERS Conventions 2010 eq. 5.15; a version-2.0 initial-conditions file rebuilt from the
script's initial state), so JSBSim's ECI axes are the celestial intermediate frame (CIRS) of t0:
they differ from GCRS by the precession-nutation matrix at t0 (a 0.145 deg rotation at
2026-01-01, measured with ERFA c2i06a) and ignore polar motion (< 2e-6 rad). JSBSim's ECEF,
where the vehicle's position is integrated, is the environment's ITRS to that level; the rate
difference ERA - JSBSim (1.5e-13 rad/s) leaves 6e-11 rad after 420 s (0.4 mm at the
vehicle). All environment values are asked in ECEF at ``epoch + t_k``, so they are unaffected
by the choice of ECI axes; the rotation model enters only through the environment's own
Earth-fixed quantities (Sun/Moon for third bodies, local time for MSIS).
"""
from __future__ import annotations

import math
import os
import sys
import tempfile
import time
import warnings
from collections import deque
from contextlib import contextmanager, redirect_stdout
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from . import earth
from ._units import (FT_M, JSB_GAMMA, JSB_RENG, PSF_PA, RANKINE_PER_KELVIN, SLUG_FT3_KG_M3,
                     SLUG_KG)
from .aircraft import FORCE_NAME, default_root, prepare_aircraft, script_aircraft, write_ic_v2
from .log import COLUMNS, FlightLog
from .sources import Source, SourceError, SourceInfo

_GAMMA_R = JSB_GAMMA * JSB_RENG
_OMEGA = earth.OMEGA_RAD_S
_NAN = float("nan")


class _ZeroNode:
    @staticmethod
    def get_double_value() -> float:
        return 0.0


class FlightError(RuntimeError):
    """The flight could not be set up or had to stop."""


@contextmanager
def _quiet_stdout(enabled: bool):
    """Silence JSBSim's console output (script ``<notify>`` lines): the ``jsbsim`` module
    writes C++ ``std::cout`` through Python's ``sys.stdout`` where it can, and the C library's
    stdout (file descriptor 1) otherwise; both are sent to the null device meanwhile."""
    if not enabled:
        yield
        return
    sys.stdout.flush()
    try:
        saved = os.dup(1)
    except OSError:
        saved = None
    if saved is not None:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, 1)
        os.close(devnull)
    sink = open(os.devnull, "w")
    try:
        with redirect_stdout(sink):
            yield
    finally:
        try:
            _flush_c_stdio()
        finally:
            sink.close()
            if saved is not None:
                os.dup2(saved, 1)
                os.close(saved)


def _flush_c_stdio() -> None:
    """fflush(NULL): C++ iostreams are synchronised with C stdio, so this empties JSBSim's
    pending console output into the silenced descriptor."""
    try:
        import ctypes
        ctypes.CDLL(None).fflush(None)
    except (OSError, AttributeError):
        pass


def resolve_script(script: str, root: Path) -> Path:
    """``J2461`` -> ``<root>/scripts/J2461.xml``; relative paths are taken from the root."""
    p = Path(script)
    candidates = [p] if p.is_absolute() else [root / p, root / "scripts" / p, Path.cwd() / p]
    for c in list(candidates):
        candidates.append(c.with_suffix(".xml") if c.suffix != ".xml" else c)
    for c in candidates:
        if c.is_file():
            return c.resolve()
    raise FlightError(f"JSBSim script {script!r} not found (looked in {root / 'scripts'})")


@dataclass
class FlightResult:
    """What a flight leaves: the log, where and why it stopped, timings."""
    log: FlightLog
    steps: int
    sim_time_s: float
    wall_time_s: float
    completed: bool
    info: SourceInfo | None
    error: str | None = None
    epa0_rad: float = 0.0
    notes: list = field(default_factory=list)
    loop_time_s: float = 0.0          # the stepping loop alone (no loading, no set-up)
    refreshes: int = 0                # predictions dropped after an acceleration jump

    @property
    def steps_per_s(self) -> float:
        """Steps per second of the stepping loop (set-up excluded)."""
        wall = self.loop_time_s or self.wall_time_s
        return self.steps / wall if wall > 0 else float("inf")


class Flight:
    """One JSBSim flight with its environment from ``source`` (None: vanilla JSBSim).

    ``script`` names a JSBSim script (default the J246 ascent ``scripts/J2461.xml`` of the
    ``jsbsim`` wheel); the aircraft is the one the script uses. ``end_time_s`` stops earlier than
    the script's end. ``log_every`` logs every n-th step (0: no log). ``publisher`` (see
    :mod:`envclient.jsbsim.scene`) receives the state at its own rate. ``progress(t, t_end)`` is
    called about 200 times per flight. ``on_step(flight)`` is called after every step (tests).
    ``pace`` > 0 holds the flight to ``pace`` x real time (a live dashboard); None: full speed.
    ``refresh_m``: when a step was flown more than this far from the state its values were
    evaluated at (an acceleration jump: hold-down release, staging), the values predicted for
    the following steps are dropped and asked again from the current state (None: never).
    ``batch`` and ``lead``: see the module's notes (default: the source's ``schedule``: one
    step per request in-process; 16 steps per message remotely).
    """

    def __init__(self, source: Source | None = None, *, script: str = "scripts/J2461.xml",
                 root: str | Path | None = None, aircraft_root: str | Path | None = None,
                 end_time_s: float | None = None, batch: int | None = None,
                 lead: int | None = None,
                 log_every: int = 1, publisher=None, progress=None, on_step=None,
                 align_earth: bool = True, quiet: bool = True, vehicle_id: str = "J246",
                 pace: float | None = None, refresh_m: float | None = 1e-3):
        default = source.schedule if source is not None else (1, 0)
        batch = default[0] if batch is None else batch
        lead = default[1] if lead is None else lead
        if batch < 1 or lead < 0:
            raise ValueError("batch must be >= 1 and lead >= 0")
        self.source = source
        self.root = Path(root) if root else default_root()
        self.script_path = resolve_script(script, self.root)
        self.aircraft, _ = script_aircraft(self.script_path)
        self.aircraft_root = Path(aircraft_root) if aircraft_root else self.root / "aircraft"
        self.end_time_s = end_time_s
        self.batch, self.lead = int(batch), int(lead)
        self.log_every = int(log_every)
        self.publisher = publisher
        self.progress = progress
        self.on_step = on_step
        self.align_earth = align_earth
        self.quiet = quiet
        self.vehicle_id = vehicle_id
        self.pace = pace
        self.refresh_m = refresh_m
        self.refreshes = 0
        self.fdm = None
        self.info: SourceInfo | None = None
        self.notes: list[str] = []
        self._tmp = None

    # ------------------------------------------------------------------ set-up
    def _node(self, name: str, create: bool = False):
        node = self._pm.get_node(name, create)
        if node is None:
            raise FlightError(f"JSBSim property {name!r} does not exist for {self.aircraft}")
        return node

    def _load(self) -> None:
        import jsbsim
        fdm = jsbsim.FGFDMExec(str(self.root))
        fdm.set_debug_level(0)
        if self.source is not None:
            self._tmp = tempfile.TemporaryDirectory(prefix="envcore-jsbsim-")
            copy_root = prepare_aircraft(self.aircraft, Path(self._tmp.name), self.aircraft_root)
            fdm.set_aircraft_path(str(copy_root))
        elif self.aircraft_root != self.root / "aircraft":
            fdm.set_aircraft_path(str(self.aircraft_root))
        if not fdm.load_script(str(self.script_path)):
            raise FlightError(f"JSBSim could not load {self.script_path}")
        fdm.disable_output()
        self.fdm = fdm
        self._pm = fdm.get_property_manager()
        self.dt = fdm.get_delta_t()
        fdm.run_ic()

    def _state_nodes(self) -> None:
        n = self._node
        self._r_eci = [n(f"position/eci-{c}-ft") for c in "xyz"]
        self._v_eci = [n(f"velocities/eci-{c}-fps") for c in "xyz"]
        self._a_eci = [n(f"accelerations/{c}idot-ft_sec2") for c in "uvw"]
        self._r_ecef = [n(f"position/ecef-{c}-ft") for c in "xyz"]
        self._v_ecef = [n(f"velocities/ecef-{c}-fps") for c in "xyz"]
        self._epa = n("position/epa-rad")
        self._log_nodes = [n(p) for p in (
            "position/lat-geod-deg", "position/long-gc-deg", "position/geod-alt-ft",
            "inertia/mass-slugs", "velocities/mach", "aero/qbar-psf",
            "atmosphere/T-R", "atmosphere/P-psf", "atmosphere/rho-slugs_ft3", "atmosphere/a-fps")]
        # a model without propulsion (the ball) has no propulsive force: logged as 0
        self._log_nodes += [self._pm.get_node(f"forces/fb{c}-prop-lbs", False) or _ZeroNode()
                            for c in "xyz"]
        self._gravity_model = int(self.fdm["simulation/gravity-model"])

    def _override_nodes(self) -> None:
        n = self._node
        self._w_T = n("atmosphere/override/temperature", True)
        self._w_p = n("atmosphere/override/pressure", True)
        self._w_rho = n("atmosphere/override/density", True)
        self._w_wind = [n(f"atmosphere/wind-{c}-fps") for c in ("north", "east", "down")]
        base = f"external_reactions/{FORCE_NAME}"
        self._w_dir = [n(f"{base}/{c}") for c in "xyz"]
        self._w_loc = [n(f"{base}/location-{c}-in") for c in "xyz"]
        self._cg = [n(f"inertia/cg-{c}-in") for c in "xyz"]
        self.fdm["atmosphere/turb-type"] = 0

    def _check_gravity_replica(self) -> None:
        """JSBSim's gravitation must be the one :mod:`earth` reproduces (default planet)."""
        if self._gravity_model not in (earth.GRAVITY_J2, earth.GRAVITY_SPHERICAL):
            raise FlightError(f"unsupported simulation/gravity-model {self._gravity_model}")
        x, y, z = (nd.get_double_value() for nd in self._r_ecef)
        g = earth.gravity_ecef_ft_s2(x, y, z, self._gravity_model)
        mine = math.sqrt(g[0] ** 2 + g[1] ** 2 + g[2] ** 2)
        theirs = self.fdm["accelerations/gravity-ft_sec2"]
        if abs(mine / theirs - 1.0) > 1e-12:
            raise FlightError(
                f"JSBSim's gravity here ({theirs!r} ft/s^2) is not the default WGS84 planet "
                f"({mine!r} ft/s^2): a script or aircraft that loads its own <planet> is not "
                "supported by the gravity correction")

    def _align_earth(self, era_rad: float) -> None:
        """Restart from the same state with JSBSim's Earth position angle = ``era_rad``."""
        fdm = self.fdm
        rates = [fdm[f"velocities/{c}-rad_sec"] for c in "pqr"]
        if any(abs(w) > 0.0 for w in rates):
            self.notes.append("Earth angle not aligned: the initial state has body rates, "
                              "which a version-2.0 initial-conditions file cannot carry; "
                              "JSBSim's ECI starts aligned with ECEF (epa = 0)")
            return
        r = [nd.get_double_value() for nd in self._r_ecef]
        v = [nd.get_double_value() for nd in self._v_ecef]
        with warnings.catch_warnings():   # jsbsim answers a numpy.matrix
            warnings.simplefilter("ignore", PendingDeprecationWarning)
            t = np.array(fdm.get_propagate().get_Tec2b(), dtype=float)   # body <- ECEF
        euler = (math.atan2(t[1, 2], t[2, 2]), -math.asin(max(-1.0, min(1.0, t[0, 2]))),
                 math.atan2(t[0, 1], t[0, 0]))
        era = math.fmod(era_rad, 2.0 * math.pi)
        path = write_ic_v2(Path(self._tmp.name) / "envcore_ic.xml", epa_rad=era, r_ecef_ft=r,
                           v_ecef_fps=v, euler_ecef_rad=euler)
        if not fdm.get_ic().load(str(path), False):
            raise FlightError("JSBSim rejected the aligned initial conditions")
        fdm.run_ic()
        if abs(fdm["position/epa-rad"] - era) > 1e-12:
            raise FlightError("JSBSim did not take the Earth position angle")

    # ------------------------------------------------------------------ prediction
    def _predict(self, horizons):
        """Predicted (t_s, r_ecef_m, v_ecef_m_s, r_ecef_ft, epa) for the given step horizons."""
        rx, ry, rz = (nd.get_double_value() for nd in self._r_eci)
        vx, vy, vz = (nd.get_double_value() for nd in self._v_eci)
        ax, ay, az = (nd.get_double_value() for nd in self._a_eci)
        epa0 = self._epa.get_double_value()
        t0 = self.fdm.get_sim_time()
        dt = self.dt
        ts, rs, vs, rft, epas = [], [], [], [], []
        for h in horizons:
            tau = h * dt
            ht2 = 0.5 * tau * tau
            px = rx + vx * tau + ax * ht2
            py = ry + vy * tau + ay * ht2
            pz = rz + vz * tau + az * ht2
            qx, qy, qz = vx + ax * tau, vy + ay * tau, vz + az * tau
            epa = epa0 + _OMEGA * tau
            c, s = math.cos(epa), math.sin(epa)
            ex, ey = c * px + s * py, -s * px + c * py          # ECI -> ECEF
            # relative velocity in ECEF axes: R (v_eci) - omega x r_ecef
            ux, uy = c * qx + s * qy + _OMEGA * ey, -s * qx + c * qy - _OMEGA * ex
            ts.append(t0 + tau)
            rs.append((ex * FT_M, ey * FT_M, pz * FT_M))
            vs.append((ux * FT_M, uy * FT_M, qz * FT_M))
            rft.append((ex, ey, pz))
            epas.append(epa)
        return ts, rs, vs, rft, epas

    def _convert(self, batch, rft, epas):
        """Source values -> rows written into JSBSim (English units) and logged (SI).

        Row: T (R), p (psf), rho (slug/ft^3), wind N, E, D (ft/s), gravity correction in ECI
        (ft/s^2), then the SI values as received (for the log)."""
        rows = []
        grav = earth.gravity_ecef_ft_s2
        gm = self._gravity_model
        k_a = 1.0 / (FT_M * FT_M * _GAMMA_R)
        k_p = 1.0 / PSF_PA
        k_rho = 1.0 / SLUG_FT3_KG_M3
        k_l = 1.0 / FT_M
        temp, pres, dens, sos = (batch.temperature_K, batch.pressure_Pa, batch.density_kg_m3,
                                 batch.speed_of_sound_m_s)
        winds, gravs = batch.wind_ned_m_s, batch.gravity_ecef_m_s2
        cos, sin = math.cos, math.sin
        for i in range(len(rft)):
            a = sos[i]
            wn, we, wd = winds[i]
            gx, gy, gz = gravs[i]
            jx, jy, jz = grav(*rft[i], gm)
            dx, dy = gx * k_l - jx, gy * k_l - jy
            c, s = cos(epas[i]), sin(epas[i])
            rows.append((a * a * k_a, pres[i] * k_p, dens[i] * k_rho,
                         wn * k_l, we * k_l, wd * k_l, c * dx - s * dy, s * dx + c * dy,
                         gz * k_l - jz,
                         temp[i], pres[i], dens[i], a, wn, we, wd, gx, gy, gz, *rft[i]))
        return rows

    def _request(self, horizons) -> None:
        ts, rs, vs, rft, epas = self._predict(horizons)
        self._pending.append((rft, epas, ts[0], rs[0]))
        try:
            self.source.submit(ts, rs, vs)
        except SourceError:
            raise
        except Exception as exc:  # noqa: BLE001 - e.g. a model outside its domain
            raise self._source_failed(exc, ts[0], rs[0]) from exc

    def _source_failed(self, exc, t, r) -> SourceError:
        h = math.sqrt(r[0] ** 2 + r[1] ** 2 + r[2] ** 2) - 6371e3
        return SourceError(f"the environment could not be evaluated for the state predicted at "
                           f"t = {t:.3f} s (about {h / 1000:.1f} km up): "
                           f"{type(exc).__name__}: {exc}")

    def _take(self):
        rft, epas, t0, r0 = self._pending.popleft()
        try:
            batch = self.source.receive()
        except SourceError:
            raise
        except Exception as exc:  # noqa: BLE001
            raise self._source_failed(exc, t0, r0) from exc
        if len(batch) != len(rft):
            raise SourceError(f"the source answered {len(batch)} points for {len(rft)}")
        return self._convert(batch, rft, epas)

    def _writer(self):
        """A function writing one converted row into JSBSim (bound methods, for speed)."""
        sets = [nd.set_double_value for nd in (self._w_T, self._w_p, self._w_rho,
                                               *self._w_wind, *self._w_dir)]
        sT, sp, sr, swn, swe, swd, sdx, sdy, sdz = sets
        lx, ly, lz = (nd.set_double_value for nd in self._w_loc)
        cx, cy, cz = (nd.get_double_value for nd in self._cg)

        def write(row):
            sT(row[0])
            sp(row[1])
            sr(row[2])
            swn(row[3])
            swe(row[4])
            swd(row[5])
            sdx(row[6])
            sdy(row[7])
            sdz(row[8])
            lx(cx())
            ly(cy())
            lz(cz())
        return write

    def _write(self, row) -> None:
        self._writer()(row)

    # ------------------------------------------------------------------ logging
    def _log_row(self, k: int, env_row) -> tuple:
        """The raw values of one logged step (converted to the log's SI columns at the end)."""
        return (self._sim_time(), k, [get() for get in self._log_getters], env_row)

    def _make_log_getters(self) -> None:
        # 13 model values, ECEF position and velocity, ECI position, Earth angle: 23 values
        nodes = [*self._log_nodes, *self._r_ecef, *self._v_ecef, *self._r_eci, self._epa]
        self._log_getters = [nd.get_double_value for nd in nodes]
        self._sim_time = self.fdm.get_sim_time

    def _finish_log(self, log: FlightLog) -> None:
        """Raw rows -> the SI columns of ``COLUMNS`` (vectorised, once)."""
        raw = getattr(self, "_raw", None)
        if raw is None or log.rows:
            return
        n = len(raw)
        if n == 0:
            return
        v = np.array([row[2] for row in raw], dtype=float).reshape(n, 23)
        nan = (_NAN,) * 13
        e = np.array([row[3][9:22] if row[3] is not None else nan for row in raw], dtype=float)
        r_ft = v[:, 13:16]
        jg = earth.gravity_ecef_ft_s2_array(r_ft, self._gravity_model) * FT_M
        pred = np.linalg.norm(r_ft - e[:, 10:13], axis=1) * FT_M
        lbf = SLUG_KG * FT_M       # one pound-force in newtons
        cols = np.column_stack([
            [row[0] for row in raw], [row[1] for row in raw],
            r_ft * FT_M, v[:, 16:19] * FT_M, v[:, 19:22] * FT_M, v[:, 22],
            v[:, 0], v[:, 1], v[:, 2] * FT_M, v[:, 3] * SLUG_KG, v[:, 4], v[:, 5] * PSF_PA,
            v[:, 10:13] * lbf,
            e[:, :10],
            v[:, 6] / RANKINE_PER_KELVIN, v[:, 7] * PSF_PA, v[:, 8] * SLUG_FT3_KG_M3,
            v[:, 9] * FT_M, jg, pred])
        log.set_array(cols)
        self._raw = None

    # ------------------------------------------------------------------ the flight
    def run(self) -> FlightResult:
        """Fly to the script's end (or ``end_time_s``); returns the :class:`FlightResult`.

        A :class:`~envclient.jsbsim.sources.SourceError` (a lost service) stops the flight:
        the partial log is kept on the result and the error is re-raised with it attached as
        ``err.result``."""
        wall0 = time.perf_counter()
        log = FlightLog(COLUMNS)
        k = 0
        completed = False
        error = None
        src = self.source
        try:
            with _quiet_stdout(self.quiet):
                self._load()
                self._state_nodes()
                self.epa0 = 0.0
                env_row = None
                if src is not None:
                    self.info = src.open()
                    self._override_nodes()
                    self._check_gravity_replica()
                    if self.align_earth and self.info.earth_rotation_angle_rad is not None:
                        self._align_earth(self.info.earth_rotation_angle_rad)
                    self.epa0 = self._epa.get_double_value()
                    self._pending = deque()
                    # Step 0: the values at the initial state, then re-initialise with them.
                    self._request([0])
                    env_row = self._take()[0]
                    self._write(env_row)
                    self.fdm.run_ic()
                    self._write(env_row)          # run_ic() resets the wind
                    for b in range(self.lead):    # prime the pipeline
                        self._request(range(b * self.batch + 1, (b + 1) * self.batch + 1))
                self._loop_t = [time.perf_counter(), None]
                completed = self._loop(log, env_row, wall0)
                self._loop_t[1] = time.perf_counter()
                k = self._k
                if self.publisher is not None and self._last_pub != self.fdm.get_sim_time():
                    self._publish(self.fdm.get_sim_time())      # where the flight ended
        except SourceError as exc:
            error = f"{type(exc).__name__}: {exc}"
            k = getattr(self, "_k", 0)
            result = self._result(log, k, wall0, False, error)
            exc.result = result
            raise
        finally:
            if self.publisher is not None:
                self.publisher.flush()
            if src is not None:
                src.close()
        return self._result(log, k, wall0, completed, error)

    def _result(self, log, k, wall0, completed, error):
        self._finish_log(log)
        t = self.fdm.get_sim_time() if self.fdm is not None else 0.0
        loop = getattr(self, "_loop_t", None)
        loop_s = (loop[1] or time.perf_counter()) - loop[0] if loop else 0.0
        return FlightResult(log=log, steps=k, sim_time_s=t,
                            wall_time_s=time.perf_counter() - wall0, completed=completed,
                            info=self.info, error=error, epa0_rad=getattr(self, "epa0", 0.0),
                            notes=self.notes, loop_time_s=loop_s, refreshes=self.refreshes)

    def _loop(self, log, env_row, wall0) -> bool:
        if (self.batch == 1 and self.lead == 0 and self.source is not None
                and hasattr(self.source, "values_one") and self.on_step is None):
            return self._loop_one(log, env_row)
        fdm = self.fdm
        run = fdm.run
        src = self.source
        write = self._writer() if src is not None else None
        n_batch, lead = self.batch, self.lead
        horizons = range(lead * n_batch + 1, (lead + 1) * n_batch + 1)
        request, take = self._request, self._take
        log_every = self.log_every
        self._make_log_getters()
        rows = self._raw = []
        log_row = self._log_row
        pub = self.publisher
        on_step = self.on_step
        end = self.end_time_s
        t_end = end if end is not None else _script_end(self.script_path)
        progress = self.progress
        prog_every = max(1, int(round(min(t_end, 1e6) / self.dt / 200))) if progress else 0
        pub_dt = 1.0 / pub.rate_hz if pub is not None and pub.rate_hz else 0.0
        next_pub = float("inf")
        if pub is not None:
            self._publish(fdm.get_sim_time())
            next_pub = fdm.get_sim_time() + pub_dt - 1e-9
        stop = (end - 0.5 * self.dt) if end is not None else float("inf")
        dt = self.dt
        pace = self.pace
        wall0 = time.perf_counter()
        t = fdm.get_sim_time()
        batch_rows = None
        k = 0
        j = 0
        self._k = 0
        # the refresh check (see refresh_m) matters only with horizons of more than one step
        tol_ft = (self.refresh_m / FT_M if self.refresh_m is not None and write is not None
                  and (n_batch > 1 or lead > 0) else None)
        rx, ry, rz = (nd.get_double_value for nd in self._r_ecef)
        if log_every:
            rows.append(log_row(0, env_row))
        while True:
            if write is not None:
                if j == 0:
                    request(horizons)
                    batch_rows = take()
                env_row = batch_rows[j]
                write(env_row)
                j += 1
                if j == n_batch:
                    j = 0
            going = run()      # False at the script's end, after flying that last step
            k += 1
            t += dt            # for control only; the log has JSBSim's own clock
            self._k = k
            if tol_ft is not None and (j or lead):
                ex, ey, ez = rx() - env_row[19], ry() - env_row[20], rz() - env_row[21]
                if ex * ex + ey * ey + ez * ez > tol_ft * tol_ft:
                    j = 0
                    self._refresh()
            if log_every and k % log_every == 0:
                rows.append(log_row(k, env_row))
            if t >= next_pub:
                next_pub = t + pub_dt - 1e-9
                self._publish(t)
            if on_step is not None:
                on_step(self)
            if prog_every and k % prog_every == 0:
                progress(t, t_end)
            if pace and k % 12 == 0:
                ahead = t / pace - (time.perf_counter() - wall0)
                if ahead > 0:
                    time.sleep(ahead)
            if t >= stop or not going:
                return True

    def _loop_one(self, log, env_row) -> bool:
        """The loop for one step per request from a source with ``values_one(t, r, v) -> (T,
        p, rho, a, wind, g)`` (the local source): the same prediction, conversion and writes as
        :meth:`_predict`, :meth:`_convert` and :meth:`_writer`, inlined (the flight loop's
        Python cost is what limits an in-process flight); an ``on_step`` callback takes the
        general loop."""
        fdm = self.fdm
        run = fdm.run
        one = self.source.values_one
        write = self._writer()
        gravity = earth.gravity_ecef_ft_s2
        gm = self._gravity_model
        gr = [nd.get_double_value for nd in (*self._r_eci, *self._v_eci, *self._a_eci,
                                             self._epa)]
        grx, gry, grz, gvx, gvy, gvz, gax, gay, gaz, gepa = gr
        sim_time = fdm.get_sim_time
        dt = self.dt
        tau, ht2 = dt, 0.5 * dt * dt
        om = _OMEGA
        epa_step = _OMEGA * dt
        cos, sin = math.cos, math.sin
        k_a = 1.0 / (FT_M * FT_M * _GAMMA_R)
        k_p, k_rho, k_l = 1.0 / PSF_PA, 1.0 / SLUG_FT3_KG_M3, 1.0 / FT_M
        log_every = self.log_every
        self._make_log_getters()
        rows = self._raw = []
        log_row = self._log_row
        end = self.end_time_s
        stop = (end - 0.5 * dt) if end is not None else float("inf")
        t_end = end if end is not None else _script_end(self.script_path)
        progress = self.progress
        prog_every = max(1, int(round(min(t_end, 1e6) / dt / 200))) if progress else 0
        pub = self.publisher
        pub_dt = 1.0 / pub.rate_hz if pub is not None and pub.rate_hz else 0.0
        next_pub = float("inf")
        if pub is not None:
            self._publish(sim_time())
            next_pub = sim_time() + pub_dt - 1e-9
        pace = self.pace
        wall0 = time.perf_counter()
        t = sim_time()
        k = 0
        self._k = 0
        if log_every:
            rows.append(log_row(0, env_row))
        while True:
            rx, ry, rz = grx(), gry(), grz()
            vx, vy, vz = gvx(), gvy(), gvz()
            ax, ay, az = gax(), gay(), gaz()
            epa = gepa() + epa_step
            px = rx + vx * tau + ax * ht2
            py = ry + vy * tau + ay * ht2
            pz = rz + vz * tau + az * ht2
            qx, qy, qz = vx + ax * tau, vy + ay * tau, vz + az * tau
            c, s = cos(epa), sin(epa)
            ex, ey = c * px + s * py, -s * px + c * py
            ux, uy = c * qx + s * qy + om * ey, -s * qx + c * qy - om * ex
            try:
                tk, p, rho, a, w, g = one(sim_time() + tau, (ex * FT_M, ey * FT_M, pz * FT_M),
                                          (ux * FT_M, uy * FT_M, qz * FT_M))
            except SourceError:
                raise
            except Exception as exc:  # noqa: BLE001
                raise self._source_failed(exc, t + tau, (ex * FT_M, ey * FT_M, pz * FT_M)) from exc
            wn, we, wd = w
            gx, gy, gz = g
            jx, jy, jz = gravity(ex, ey, pz, gm)
            dx, dy = gx * k_l - jx, gy * k_l - jy
            env_row = (a * a * k_a, p * k_p, rho * k_rho, wn * k_l, we * k_l, wd * k_l,
                       c * dx - s * dy, s * dx + c * dy, gz * k_l - jz,
                       tk, p, rho, a, wn, we, wd, gx, gy, gz, ex, ey, pz)
            write(env_row)
            going = run()
            k += 1
            t += dt
            self._k = k
            if log_every and k % log_every == 0:
                rows.append(log_row(k, env_row))
            if t >= next_pub:
                next_pub = t + pub_dt - 1e-9
                self._publish(t)
            if prog_every and k % prog_every == 0:
                progress(t, t_end)
            if pace and k % 12 == 0:
                ahead = t / pace - (time.perf_counter() - wall0)
                if ahead > 0:
                    time.sleep(ahead)
            if t >= stop or not going:
                return True

    def _refresh(self) -> None:
        """Drop the values predicted from an older state: the answers in flight are received
        and discarded (the source answers in order), and the pipeline is primed again from the
        current state."""
        self.refreshes += 1
        while self._pending:
            self._take()
        for b in range(self.lead):
            self._request(range(b * self.batch + 1, (b + 1) * self.batch + 1))

    def _publish(self, t: float) -> None:
        self._last_pub = t
        r = [nd.get_double_value() * FT_M for nd in self._r_ecef]
        v = [nd.get_double_value() * FT_M for nd in self._v_ecef]
        self.publisher.publish(self.vehicle_id, t, r, v, {
            "alt_m": self.fdm["position/geod-alt-ft"] * FT_M,
            "mach": self.fdm["velocities/mach"],
            "qbar_Pa": self.fdm["aero/qbar-psf"] * PSF_PA})

    def close(self) -> None:
        if self._tmp is not None:
            self._tmp.cleanup()
            self._tmp = None


def _script_end(path: Path) -> float:
    import xml.etree.ElementTree as ET
    run = ET.parse(path).getroot().find("run")
    try:
        return float(run.get("end"))
    except (AttributeError, TypeError, ValueError):
        return float("inf")


def fly(source: Source | None = None, **kwargs) -> FlightResult:
    """Run one :class:`Flight` and clean up its working copy."""
    flight = Flight(source, **kwargs)
    try:
        return flight.run()
    finally:
        flight.close()
