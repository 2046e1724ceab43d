"""The data of the plots page beyond the /v1 API.

- ``GET /plots/api/iss-track?revolutions=2&step_s=30``: the ISS ground track from the shipped
  sample TLE (:data:`web.orbits.SAMPLE_TLE`), propagated with SGP4 from its own epoch (where the
  elements are accurate): ``t_s``, ``epoch``, ``lat_deg``, ``lon_deg``, ``alt_m``, ``r_ecef_m``.
  The page sends these positions to ``POST /v1/gravity`` for each gravity model.
- ``GET /plots/api/flights/last``: the time histories of the newest flight log (``flight.csv``
  of ``envcore fly``) under the dashboard's flights folder: the columns that the page plots,
  thinned to at most ``max_rows`` rows, with the flight's summary when there is one.
"""
from __future__ import annotations

import json
import logging
from pathlib import Path
from typing import Any

import numpy as np
from fastapi import FastAPI, HTTPException, Query
from fastapi.responses import JSONResponse

log = logging.getLogger("envcore.web")

FLIGHT_COLUMNS = ("t_s", "alt_m", "lat_deg", "lon_deg", "mach", "qbar_Pa", "mass_kg",
                  "env_density_kg_m3", "jsb_density_kg_m3", "env_temperature_K",
                  "env_pressure_Pa", "v_ecef_x_m_s", "v_ecef_y_m_s", "v_ecef_z_m_s")


def iss_track(revolutions: float = 2.0, step_s: float = 30.0) -> dict[str, Any]:
    from envcore.orbits import tle as tlemod

    from .orbits import sample_tles
    sat = next((s for s in sample_tles() if s.satnum == 25544), None)
    if sat is None:
        raise HTTPException(404, "no ISS element set in the sample")
    period = 86400.0 / sat.mean_motion_rev_day
    t = np.arange(0.0, revolutions * period + step_s / 2, step_s)
    epochs = sat.epoch + t
    s = tlemod.propagate(sat, epochs, frame="itrs")
    r = np.asarray(s.r_m)[0]
    from envcore import geodesy
    lat, lon, alt = geodesy.ecef_to_geodetic(r)
    return {"name": sat.name, "epoch": sat.epoch.iso(3), "tle": [sat.line1, sat.line2],
            "t_s": t.tolist(), "epochs": [e.iso(3) for e in epochs],
            "lat_deg": np.asarray(lat).tolist(), "lon_deg": np.asarray(lon).tolist(),
            "alt_m": np.asarray(alt).tolist(), "r_ecef_m": r.tolist()}


def newest_flight(folder: str | Path | None) -> Path | None:
    if folder is None or not Path(folder).is_dir():
        return None
    logs = sorted(Path(folder).glob("*/flight.csv"), key=lambda p: p.stat().st_mtime)
    return logs[-1] if logs else None


def flight_data(path: Path, max_rows: int = 2000) -> dict[str, Any]:
    from envclient.jsbsim.log import FlightLog
    flight = FlightLog.read_csv(path)
    n = len(flight)
    step = max(1, int(np.ceil(n / max_rows)))
    out: dict[str, Any] = {"path": str(path), "rows": n, "meta": dict(flight.meta), "columns": {}}
    for c in FLIGHT_COLUMNS:
        if c in flight.columns:
            col = flight[c][::step]
            out["columns"][c] = [None if not np.isfinite(x) else float(x) for x in col]
    if all(f"v_ecef_{a}_m_s" in flight.columns for a in "xyz"):
        v = np.linalg.norm(flight.vector("v_ecef_"), axis=-1)[::step]
        out["columns"]["speed_m_s"] = [float(x) for x in v]
    summary = path.parent / "summary.json"
    if summary.exists():
        try:
            out["summary"] = json.loads(summary.read_text()).get("summary")
        except ValueError as exc:
            log.warning("flight summary %s is not JSON: %s", summary, exc)
    return out


def install(app: FastAPI, flights_dir: str | Path | None = None) -> None:
    # response_model=None on both: their annotations are no models (the data go out as they are)
    @app.get("/plots/api/iss-track", include_in_schema=False, response_model=None)
    async def plots_iss_track(revolutions: float = Query(2.0, gt=0, le=16),
                              step_s: float = Query(30.0, ge=1.0, le=600.0)) -> dict[str, Any]:
        return iss_track(revolutions, step_s)

    @app.get("/plots/api/flights/last", include_in_schema=False, response_model=None)
    async def plots_last_flight() -> JSONResponse | dict[str, Any]:
        path = newest_flight(flights_dir)
        if path is None:
            return JSONResponse({"type": "NotFound", "detail": "no flight yet: the demo flies "
                                 "the J246 every few minutes (or press 'Fly J246 now' on the "
                                 "dashboard)", "field": None, "index": None,
                                 "valid_range": None}, status_code=404)
        return flight_data(path)
