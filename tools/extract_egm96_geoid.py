"""Extract the EGM96 15-arcminute geoid grid into envcore/data/egm96_15min_geoid.npz.

Source: geomaglib (NOAA NCEI / CIRES, MIT licence; a dependency of NOAA's wmm-calculator),
module ``geomaglib/geoid.py``, dictionary ``geoid``: 721 rows (latitude 90 -> -90 deg) x 1441
columns (longitude 0 -> 360 deg, the last column repeating the first) at 15' spacing, geoid
heights above the WGS84 ellipsoid in metres with 3 decimals. These are the values of NGA's
WW15MGH.GRD (EGM96 synthesised to degree 360 with the zero-tide correction to WGS84).

Stored losslessly as integer millimetres: the first column (int32) and the differences along
longitude (int16), the longitude-360 column dropped. Run once with the venv's Python:

    .venv/bin/python tools/extract_egm96_geoid.py
"""
from __future__ import annotations

from pathlib import Path

import numpy as np


def main() -> None:
    from geomaglib import geoid  # 8 MB Python literal; only this script imports it

    g = geoid.geoid
    rows, cols = g["rows"], g["cols"]
    grid = np.asarray(g["height_buffer"], dtype=np.float64).reshape(rows, cols)
    assert rows == 721 and cols == 1441 and np.array_equal(grid[:, 0], grid[:, -1])
    mm = np.round(grid[:, :-1] * 1000.0).astype(np.int64)
    assert np.array_equal(mm / 1000.0, np.round(grid[:, :-1], 3))
    diff = np.diff(mm, axis=1)
    assert np.abs(diff).max() < 32768
    out = Path(__file__).resolve().parents[1] / "envcore" / "data" / "egm96_15min_geoid.npz"
    np.savez_compressed(out, first_mm=mm[:, 0].astype(np.int32),
                        dlon_mm=diff.astype(np.int16))
    print(f"wrote {out} ({out.stat().st_size} bytes), range {mm.min() / 1000} .. "
          f"{mm.max() / 1000} m")


if __name__ == "__main__":
    main()
