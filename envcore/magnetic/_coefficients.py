"""World Magnetic Model coefficient sets, read once (lazily) from envcore/data/wmm/*.COF.

See envcore/data/wmm/SOURCE.txt for the files' origin and format.
"""
from __future__ import annotations

import functools
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import DataUnavailableError

DATA_DIR = Path(__file__).resolve().parent.parent / "data" / "wmm"
NMAX = 12
SPAN_YEARS = 5.0

# model name -> file name (the WMM2015 file is the original December 2014 release, for which
# NOAA's published test values hold; the 2019 out-of-cycle WMM2015v2 is not shipped).
FILES = {"wmm2010": "WMM_2010.COF", "wmm2015": "WMM_2015.COF", "wmm2020": "WMM_2020.COF",
         "wmm2025": "WMM_2025.COF"}


@dataclass(frozen=True)
class WMMCoefficients:
    """One WMM: Gauss coefficients g, h (nT) and their rates gd, hd (nT/yr), indexed [n, m]."""
    name: str              # "wmm2025"
    title: str             # as in the file header, "WMM-2025"
    epoch_year: float      # decimal year of the main-field coefficients
    release_date: str
    g: np.ndarray
    h: np.ndarray
    gd: np.ndarray
    hd: np.ndarray

    @property
    def span(self) -> tuple[float, float]:
        """Validity span [start, end) in decimal years."""
        return self.epoch_year, self.epoch_year + SPAN_YEARS

    def at(self, decimal_year: float) -> tuple[np.ndarray, np.ndarray]:
        """g, h at one decimal year: g(t) = g(t0) + (t - t0) dg/dt (WMM report eq. 9)."""
        dt = float(decimal_year) - self.epoch_year
        return self.g + dt * self.gd, self.h + dt * self.hd


def read_cof(path, name: str | None = None) -> WMMCoefficients:
    """Parse a NOAA .COF file."""
    text = Path(path).read_text(encoding="ascii").splitlines()
    head = text[0].split()
    shape = (NMAX + 1, NMAX + 1)
    g, h, gd, hd = (np.zeros(shape) for _ in range(4))
    for line in text[1:]:
        if line.startswith("9999") or not line.strip():
            break
        parts = line.split()
        n, m = int(parts[0]), int(parts[1])
        if n > NMAX:
            break
        g[n, m], h[n, m], gd[n, m], hd[n, m] = (float(v) for v in parts[2:6])
    title = head[1]
    for a in (g, h, gd, hd):
        a.setflags(write=False)
    return WMMCoefficients(name or title.replace("-", "").lower(), title, float(head[0]),
                           head[2] if len(head) > 2 else "", g, h, gd, hd)


@functools.cache
def load(name: str) -> WMMCoefficients:
    """The coefficient set of model ``name`` (one of FILES), read on first use."""
    path = DATA_DIR / FILES[name]
    if not path.exists():
        raise DataUnavailableError(f"WMM coefficient file {path} is missing from the "
                                   "installation", field="model")
    return read_cof(path, name)
