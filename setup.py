"""Build of envcore's compiled kernels; everything else is configured in pyproject.toml.

``envcore._ckernels`` (envcore/_ckernels.c): C99 against the CPython buffer protocol only, so
building needs no numpy headers (docs/CONVENTIONS.md, "Compiled kernels"). -O2 without
-ffast-math: results must match the published reference values. Three value-safe flags:
-fno-math-errno lets sqrt vectorise (sqrt is exact either way); -fno-trapping-math lets the
compiler turn branches into selects (vectorised atan2 and grid variation; the floating-point
exception flags are never read, the results are the same bits); -ffp-contract=off keeps
a * b + c as two roundings in every target_clones version (AVX-512 and FMA targets would
contract), so all versions and the numpy fallbacks compute the same operations.
``optional``: without a C compiler the install still succeeds and envcore runs its numpy
fallbacks (tests/magnetic/test_backends.py and tests/gravity/test_gravity_kernels.py then fail,
saying so, unless ENVCORE_NO_CKERNELS=1).
"""
import sys

from setuptools import Extension, setup

_ARGS = ([] if sys.platform == "win32"
         else ["-O2", "-fno-math-errno", "-fno-trapping-math", "-ffp-contract=off"])

setup(ext_modules=[Extension("envcore._ckernels", sources=["envcore/_ckernels.c"],
                             extra_compile_args=_ARGS, optional=True)])
