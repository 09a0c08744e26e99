"""One-way level: cost of the phase diagram and of one `skfsi oneway` solve.

The phase diagram over 15 values of alpha in [0.1, 0.8] is timed with an empty mesh cache
(meshing included) and again with the cache filled; each alpha costs two fluid and two
solid solves. The accuracy column is the change of f* against a finer mesh (h = 0.035).

    python benchmarks/oneway_speed.py
"""

from __future__ import annotations

import os
import tempfile
import time

import numpy as np


def main():
    os.environ["SKFSI_MESH_DIR"] = tempfile.mkdtemp(prefix="skfsi-bench-")
    from skfsi.levels.oneway import leading_order, phase_diagram

    alphas = np.linspace(0.1, 0.8, 15)
    t0 = time.perf_counter()
    cold = phase_diagram(alphas)
    t_cold = time.perf_counter() - t0
    t0 = time.perf_counter()
    phase_diagram(alphas)
    t_warm = time.perf_counter() - t0
    print(f"phase diagram, 15 alpha: {t_cold:.1f} s with meshing, {t_warm:.1f} s with the "
          f"mesh cache")
    print(f"{'alpha':>6} {'f* (h=0.05)':>13} {'f* (h=0.035)':>13} {'rel. change':>11} "
          f"{'s per alpha':>11}")
    for a, fc in zip(alphas[::3], cold.f_critical[::3], strict=True):
        t0 = time.perf_counter()
        leading_order(a)
        dt = time.perf_counter() - t0
        fine = leading_order(a, h=0.035).f_critical
        print(f"{a:6.3f} {fc:13.5f} {fine:13.5f} {abs(fc / fine - 1):11.1e} {dt:11.2f}")
    lo = leading_order(0.6)
    t0 = time.perf_counter()
    lo.first_order(-39.3)
    print(f"first-order flow at alpha = 0.6 (one more fluid solve, factorisation reused): "
          f"{time.perf_counter() - t0:.2f} s")


if __name__ == "__main__":
    main()
