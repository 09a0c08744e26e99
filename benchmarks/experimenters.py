"""Wall times of the experimenters' layer: predict, fit and sweeps (issue 13, item 6).

* ``skfsi predict`` on the command line (a fresh process, the second-order coefficients
  cached), for a request the rigid level answers;
* ``skfsi fit`` from a cached ALE table (a fresh process);
* a sweep of 200 one-way points (4 alpha x 10 f x 5 eps) on 1 and 2 workers, each from an
  empty point cache (meshes cached), and the speed-up.

    python benchmarks/experimenters.py
"""

import subprocess
import tempfile
import time

import numpy as np

from skfsi.questions.sweeps import grid, sweep

EXPERIMENT = ["--tube-radius", "50um", "--particle-radius", "30um", "--viscosity", "1mPa*s"]


def _cli(args):
    subprocess.run(["skfsi", *args], check=True, capture_output=True)   # warm the caches
    t0 = time.perf_counter()
    subprocess.run(["skfsi", *args], check=True, capture_output=True)
    return time.perf_counter() - t0


def main():
    t = _cli(["predict", *EXPERIMENT, "--shear-modulus", "2kPa", "--flow-rate", "1uL/min"])
    print(f"skfsi predict (rigid level, coefficients cached): {t:.2f} s")
    t = _cli(["fit", *EXPERIMENT, "--centreline-speed", "1mm/s", "--front", "3um+-0.1um"])
    print(f"skfsi fit (front displacement, ALE table cached): {t:.2f} s")
    alphas, fs, eps = [0.3, 0.4, 0.5, 0.6], np.linspace(-20, 20, 10), [0.02, 0.04, 0.06,
                                                                       0.08, 0.1]
    times = {}
    for workers in (1, 2):
        with tempfile.TemporaryDirectory() as cache:
            tasks = grid("one-way", alphas, fs, eps, cache=cache)
            t0 = time.perf_counter()
            rows = sweep(tasks, workers=workers)
            times[workers] = time.perf_counter() - t0
        bad = sum(r["stop"] != "ok" for r in rows)
        print(f"sweep of {len(rows)} one-way points on {workers} worker(s): "
              f"{times[workers]:.1f} s ({bad} not ok)")
    print(f"speed-up on 2 workers: {times[1] / times[2]:.2f}")


if __name__ == "__main__":
    main()
