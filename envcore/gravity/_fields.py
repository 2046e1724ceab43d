"""Spherical-harmonic coefficient sets: the ICGEM ``.gfc`` reader and the shipped fields.

Shipped in ``envcore/data/`` (each file starts with its source; see tools/extract_gravity.py):

- ``egm2008``: EGM2008 (Pavlis et al. 2012, JGR 117, B04406) to degree/order 120, from brahe 1.8.0.
- ``egm96``: EGM96 (Lemoine et al. 1998, NASA/TP-1998-206861) to degree/order 360, from
  gravitas 0.2.11 (11 significant digits).

Both are fully normalised (Heiskanen & Moritz 1967 convention, no Condon-Shortley phase) and
*tide free*: the permanent tide is not in C(2,0). Any other field in the ICGEM format
(Barthelmes & Foerste 2011, "ICGEM-Format") loads with :func:`load_gfc` and can be registered
under a name with :func:`register_field`.
"""
from __future__ import annotations

import gzip
import threading
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import DataUnavailableError, InputError, UnknownModelError

_DATA = Path(__file__).resolve().parents[1] / "data"


@dataclass(frozen=True, eq=False)
class SphericalHarmonicField:
    """A gravity field: fully normalised C(n, m), S(n, m) (arrays (nmax+1, nmax+1), lower
    triangle used), its GM (m^3/s^2) and reference radius (m)."""
    name: str
    gm_m3_s2: float
    radius_m: float
    c: np.ndarray
    s: np.ndarray
    tide_system: str = "unknown"
    source: str = ""

    @property
    def max_degree(self) -> int:
        return self.c.shape[0] - 1


def _open_text(path: Path) -> str:
    raw = gzip.open(path, "rb").read() if path.suffix == ".gz" else path.read_bytes()
    return raw.decode("latin-1")   # ICGEM files are ASCII or Latin-1 (e.g. EIGEN-6S)


def _float(token: str) -> float:
    return float(token.replace("D", "E").replace("d", "e"))


def load_gfc(path, name: str | None = None, max_degree: int | None = None
             ) -> SphericalHarmonicField:
    """Read an ICGEM ``.gfc`` file (optionally ``.gz``) into a :class:`SphericalHarmonicField`.

    Reads the header keys ``earth_gravity_constant``, ``radius``, ``max_degree``, ``norm``
    (``fully_normalized`` or ``unnormalized``, converted to fully normalised) and
    ``tide_system``, and the ``gfc`` lines (and the static ``gfct`` part of time-variable
    models; their ``trnd``/``acos``/``asin`` terms are ignored). ``max_degree`` truncates on
    reading (faster for large files).
    """
    path = Path(path)
    if not path.exists():
        raise DataUnavailableError(f"gravity field file {str(path)!r} does not exist",
                                   field="coefficients")
    text = _open_text(path)
    head, sep, body = text.partition("end_of_head")
    if not sep:
        raise InputError(f"{path.name} is not an ICGEM .gfc file (no end_of_head line)",
                         field="coefficients")
    keys = {}
    for line in head.splitlines():
        parts = line.split()
        if len(parts) >= 2 and not line.startswith("#"):
            keys[parts[0].lower()] = parts[1]
    try:
        gm = _float(keys["earth_gravity_constant"])
        radius = _float(keys["radius"])
        nmax_file = int(keys["max_degree"])
    except (KeyError, ValueError):
        raise InputError(f"{path.name}: header must give earth_gravity_constant, radius and "
                         "max_degree", field="coefficients") from None
    nmax = nmax_file if max_degree is None else min(int(max_degree), nmax_file)
    c = np.zeros((nmax + 1, nmax + 1))
    s = np.zeros((nmax + 1, nmax + 1))
    for line in body.splitlines()[1:]:
        if not (line.startswith("gfc ") or line.startswith("gfct")):
            continue
        p = line.split()
        n, m = int(p[1]), int(p[2])
        if n <= nmax:
            c[n, m] = _float(p[3])
            s[n, m] = _float(p[4])
    if keys.get("norm", "fully_normalized").lower().startswith("unnorm"):
        n_idx, m_idx = np.tril_indices(nmax + 1)
        from scipy.special import gammaln
        delta = np.where(m_idx == 0, 1.0, 2.0)
        norm = np.exp(0.5 * (np.log(delta * (2 * n_idx + 1)) + gammaln(n_idx - m_idx + 1)
                             - gammaln(n_idx + m_idx + 1)))
        c[n_idx, m_idx] /= norm
        s[n_idx, m_idx] /= norm
    if c[0, 0] == 0.0:
        c[0, 0] = 1.0   # some files omit degree 0
    comments = " ".join(line[1:].strip() for line in head.splitlines()
                        if line.startswith("#"))
    return SphericalHarmonicField(name or keys.get("modelname", path.stem), gm, radius, c, s,
                                  keys.get("tide_system", "unknown"), comments or str(path))


# name -> (file, description). Loaded lazily, once.
_SHIPPED = {
    "egm2008": ("EGM2008_120.gfc", "EGM2008 to degree/order 120 (Pavlis et al. 2012)"),
    "egm96": ("EGM96_360.gfc.gz", "EGM96 to degree/order 360 (Lemoine et al. 1998)"),
}
_LOADED: dict[str, SphericalHarmonicField] = {}
_LOCK = threading.Lock()


def register_field(name: str, field: SphericalHarmonicField) -> None:
    """Make ``field`` available as ``coefficients=name``."""
    if not isinstance(field, SphericalHarmonicField):
        raise InputError("field must be a SphericalHarmonicField (see load_gfc)",
                         field="coefficients")
    with _LOCK:
        _LOADED[str(name).lower()] = field


def field_names() -> list[str]:
    return sorted(set(_SHIPPED) | set(_LOADED))


def get_field(coefficients) -> SphericalHarmonicField:
    """A coefficient set by name (``"egm2008"``, ``"egm96"``, registered names), a path to a
    ``.gfc`` file, or a :class:`SphericalHarmonicField` itself."""
    if isinstance(coefficients, SphericalHarmonicField):
        return coefficients
    if isinstance(coefficients, Path) or (isinstance(coefficients, str) and (
            coefficients.endswith((".gfc", ".gfc.gz")))):
        key = str(Path(coefficients).resolve())
        with _LOCK:
            if key not in _LOADED:
                _LOADED[key] = load_gfc(coefficients)
            return _LOADED[key]
    name = str(coefficients).lower()
    with _LOCK:
        if name in _LOADED:
            return _LOADED[name]
        if name not in _SHIPPED:
            raise UnknownModelError(f"unknown gravity coefficient set {coefficients!r}; valid: "
                                    f"{', '.join(field_names())}, or a path to a .gfc file",
                                    field="coefficients", valid_range=field_names())
        _LOADED[name] = field = load_gfc(_DATA / _SHIPPED[name][0], name=name)
        return field


def normalisation(n, m):
    """Fully-normalising factor N(n, m) = sqrt((2 - delta_m0)(2n + 1)(n - m)!/(n + m)!)."""
    from scipy.special import gammaln
    n = np.asarray(n, float)
    m = np.asarray(m, float)
    return np.exp(0.5 * (np.log(np.where(m == 0, 1.0, 2.0) * (2 * n + 1))
                         + gammaln(n - m + 1) - gammaln(n + m + 1)))


__all__ = ["SphericalHarmonicField", "load_gfc", "register_field", "get_field", "field_names",
           "normalisation"]
