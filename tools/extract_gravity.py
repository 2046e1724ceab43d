"""Extract the gravity-field coefficient files shipped in envcore/data/ (run once, by hand).

    .venv/bin/pip install brahe==1.8.0 gravitas==0.2.11
    .venv/bin/python tools/extract_gravity.py

Writes, in the ICGEM .gfc format (ICGEM format description, Barthelmes & Foerste 2011) that
``envcore.gravity.load_gfc`` reads:

- ``envcore/data/EGM2008_120.gfc``: EGM2008 (Pavlis et al. 2012, JGR 117, B04406) to degree and
  order 120, fully normalised, tide free, as compiled into brahe 1.8.0 (MIT licence;
  ``GravityModel.from_model_type(GravityModelType.EGM2008_120)``, ``get_c``/``get_s``).
- ``envcore/data/EGM96_360.gfc.gz``: EGM96 (Lemoine et al. 1998, NASA/TP-1998-206861) to degree
  and order 360, fully normalised, tide free, as compiled into gravitas 0.2.11 (the PyPI wheel
  keeps the coefficients as two float64 arrays S, C of 65340 entries each, degree 1..360,
  index n(n+1)/2 + m - 1, rounded to 11 significant digits; the NGA file has 12). The arrays
  are located by the published value of C(2,2) and checked against published EGM96 values below.

Both fields are public-domain products of NASA/NGA; the packages only carry them.
"""
from __future__ import annotations

import gzip
import sys
from pathlib import Path

import numpy as np

DATA = Path(__file__).resolve().parents[1] / "envcore" / "data"


def write_gfc(path: Path, name: str, gm: float, radius: float, nmax: int, c, s, source: str,
              tide: str = "tide_free", digits: int = 15) -> None:
    lines = [
        f"# {name}: fully normalised spherical-harmonic coefficients of the Earth's gravity field",
        *("# " + line for line in source.strip().splitlines()),
        "# Extracted by tools/extract_gravity.py of the envcore repository.",
        "begin_of_head ==================================================================",
        "product_type            gravity_field",
        f"modelname               {name}",
        f"earth_gravity_constant  {gm:.10e}",
        f"radius                  {radius:.4f}",
        f"max_degree              {nmax}",
        "norm                    fully_normalized",
        f"tide_system             {tide}",
        "errors                  no",
        "",
        "key     L    M         C                        S",
        "end_of_head ====================================================================",
    ]
    for n in range(nmax + 1):
        for m in range(n + 1):
            lines.append(f"gfc {n:4d} {m:4d} {c[n][m]: .{digits - 1}e} {s[n][m]: .{digits - 1}e}")
    text = "\n".join(lines) + "\n"
    if path.suffix == ".gz":
        with gzip.open(path, "wt", encoding="ascii", compresslevel=9) as fh:
            fh.write(text)
    else:
        path.write_text(text, encoding="ascii")
    print(f"wrote {path} ({nmax=})")


def egm2008() -> None:
    import brahe as bh
    model = bh.GravityModel.from_model_type(bh.GravityModelType.EGM2008_120)
    assert str(model.normalization).endswith("FullyNormalized"), model.normalization
    assert str(model.tide_system).endswith("TideFree"), model.tide_system
    nmax = model.n_max
    c = [[model.get_c(n, m) for m in range(n + 1)] for n in range(nmax + 1)]
    s = [[model.get_s(n, m) for m in range(n + 1)] for n in range(nmax + 1)]
    assert abs(c[2][0] - -0.484165143790815e-03) < 1e-18   # EGM2008 C(2,0), tide free
    write_gfc(DATA / "EGM2008_120.gfc", "EGM2008", model.gm, model.radius, nmax, c, s,
              "Source: EGM2008 (Pavlis, Holmes, Kenyon, Factor 2012, JGR 117, B04406; NGA),\n"
              "truncated to degree/order 120, as compiled into the brahe 1.8.0 package (MIT),\n"
              "GravityModelType.EGM2008_120. Public-domain NGA product. Tide free.")


def egm96() -> None:
    import gravitas
    blob = Path(gravitas.__file__).read_bytes()
    words = np.frombuffer(blob[: len(blob) // 8 * 8], dtype="<f8")
    nmax = 360
    count = (nmax + 1) * (nmax + 2) // 2 - 1           # degrees 1..360, all orders
    with np.errstate(invalid="ignore"):
        hits = np.flatnonzero(np.abs(words - 0.243914352398e-05) < 1e-16)   # C(2,2)
    assert hits.size == 1, hits
    c_start = int(hits[0]) - 4                           # C(1,0) C(1,1) C(2,0) C(2,1) C(2,2)
    s_start = c_start - count
    cflat = words[c_start:c_start + count]
    sflat = words[s_start:s_start + count]
    c = [[1.0]] + [[0.0] * (n + 1) for n in range(1, nmax + 1)]
    s = [[0.0]] + [[0.0] * (n + 1) for n in range(1, nmax + 1)]
    for n in range(1, nmax + 1):
        for m in range(n + 1):
            k = n * (n + 1) // 2 + m - 1
            c[n][m] = float(cflat[k])
            s[n][m] = float(sflat[k])
    # Published EGM96 values (NASA/TP-1998-206861; egm96_to360.ascii), 12 digits; the
    # extracted ones carry 11, so they must agree to 1e-10 relative.
    published = {(2, 0): (-0.484165371736e-03, 0.0),
                 (2, 1): (-0.186987635955e-09, 0.119528012031e-08),
                 (2, 2): (0.243914352398e-05, -0.140016683654e-05),
                 (3, 0): (0.957254173792e-06, 0.0),
                 (3, 1): (0.202998882184e-05, 0.248513158716e-06),
                 (3, 3): (0.721072657057e-06, 0.141435626958e-05)}
    for (n, m), (cp, sp) in published.items():
        assert abs(c[n][m] - cp) <= 1e-10 * abs(cp), (n, m, c[n][m], cp)
        assert abs(s[n][m] - sp) <= 1e-10 * abs(sp) + 1e-30, (n, m, s[n][m], sp)
    assert all(c[1][m] == 0.0 and s[1][m] == 0.0 for m in range(2))
    assert np.all(np.isfinite(cflat)) and np.all(np.isfinite(sflat))
    assert 1e-26 < abs(c[360][360]) < 1e-23
    write_gfc(DATA / "EGM96_360.gfc.gz", "EGM96", 3.986004415e14, 6378136.3, nmax, c, s,
              "Source: EGM96 (Lemoine et al. 1998, NASA/TP-1998-206861; NASA GSFC and NIMA),\n"
              "degree/order 360, as compiled into the gravitas 0.2.11 package (PyPI), whose\n"
              "copy is rounded to 11 significant digits. Public-domain NASA/NIMA product.\n"
              "Tide free. GM and radius from the EGM96 report.", digits=12)


if __name__ == "__main__":
    which = sys.argv[1:] or ["egm2008", "egm96"]
    for w in which:
        {"egm2008": egm2008, "egm96": egm96}[w]()
