"""Reliability tests: fuzzing, load, faults, security, deployment. Seeded and bounded
(their share of ``make test`` is a few minutes); the long versions are ``make fuzz`` and
``python -m bench load``."""
import warnings

warnings.filterwarnings("ignore", message=".*httpx2.*")
