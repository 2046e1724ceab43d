"""Figure 8 of Briese, Klöckner, Reiner 2017: the J246 ascent under four atmosphere models.

Flies JSBSim's J2461 script four times in-process, each in an environment that differs from the
default only in its atmosphere (isa2, isa3, us76, nrlmsise00), and plots the temperature and
density met along each ascent and the differences in atmosphere and trajectory from US76.

    python examples/jsbsim_figure8.py [OUT_DIR]      # the same as: envcore fly-compare --local

Writes OUT_DIR/figure8.png (default out/fly-compare), compare.csv and one flight-<model>.csv each.
"""
import sys

from envclient.jsbsim.compare import compare_atmospheres

if __name__ == "__main__":
    out = sys.argv[1] if len(sys.argv) > 1 else "out/fly-compare"
    for path in compare_atmospheres(["isa2", "isa3", "us76", "nrlmsise00"], reference="us76",
                                    out_dir=out, progress=True):
        print(path)
