"""Throughput of ``Environment.at``: one point, and batches of 1, 1e3 and 1e5 points.

    python -m bench environment

Only the public call is timed, ``envcore.Environment(config).at(t, r_ecef_m, v_ecef_m_s)``
(every field of the sample: geodetic position, atmosphere, wind, gravity, magnetic field, Sun
and Moon, shadow), so the same file runs against older trees of the repository and the rows
compare. Two configurations: the default environment (``Environment()``, whatever the tree's
defaults are) and an explicit US76 atmosphere with J2 gravity (the other sections default), a
row that stays the same configuration if the defaults change. Points: 0-800 km above a sphere
of the WGS84 equatorial radius, at random directions, moving at 7.5 km/s; the batch's epochs
spread over 10 minutes from the environment's epoch (seconds since it). One point: a scalar
epoch and a (3,) position, the path a vehicle stream takes on every step. Figures from a shared
2-core machine are provisional.
"""
from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from bench._table import best_time, print_table

SIZES = (1, 1_000, 100_000)
CONFIGS: tuple[tuple[str, dict[str, Any] | None], ...] = (
    ("default", None),
    ("us76 + j2", {"atmosphere": "us76", "gravity": "j2"}),
)
WGS84_A_M = 6378137.0       # WGS84 equatorial radius (NIMA TR8350.2, table 3.1)
SPAN_S = 600.0              # the batch's epochs: 10 minutes


def _states(n: int, seed: int = 5) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Seconds since the epoch (n,), ECEF positions (n, 3) m and velocities (n, 3) m/s."""
    rng = np.random.default_rng(seed)
    u = rng.normal(size=(n, 3))
    u /= np.linalg.norm(u, axis=1)[:, None]
    r = u * (WGS84_A_M + rng.uniform(0.0, 8e5, n))[:, None]
    along = np.cross([0.0, 0.0, 1.0], u)        # eastward (random directions miss the poles)
    v = 7.5e3 * along / np.linalg.norm(along, axis=1)[:, None]
    return np.linspace(0.0, SPAN_S, n), r, v


def _rows(label: str, config: dict[str, Any] | None, sizes: Sequence[int],
          min_time: float) -> list[list]:
    import envcore
    env = envcore.Environment(config)
    t, r, v = _states(max(sizes))
    rows = []
    env.at(0.0, r[0], v[0])                                  # load the models, fill caches
    per_call = best_time(lambda: env.at(0.0, r[0], v[0]), repeat=5, number=200,
                         min_time=min_time)
    rows.append([label, "one point", per_call * 1e6, 1.0 / per_call])
    for n in sizes:
        tn, rn, vn = t[:n], r[:n], v[:n]
        env.at(tn, rn, vn)
        per_call = best_time(lambda tn=tn, rn=rn, vn=vn: env.at(tn, rn, vn), repeat=3,
                             min_time=min_time)
        rows.append([label, f"batch of {n:,}", per_call * 1e6, n / per_call])
    return rows


def main(sizes: Sequence[int] = SIZES, min_time: float = 0.3) -> None:
    """Print the table (``sizes`` and ``min_time`` smaller for a smoke run)."""
    rows = []
    for label, config in CONFIGS:
        rows += _rows(label, config, sizes, min_time)
    print_table("Environment.at: every field of the sample",
                ["environment", "call", "us per call", "points/s"], rows,
                f"Best of several rounds (at least {min_time:g} s a row). 'one point': a "
                "scalar epoch and a (3,) position; a batch: (n, 3) positions with n epochs over "
                f"{SPAN_S:g} s.")


if __name__ == "__main__":
    main()
