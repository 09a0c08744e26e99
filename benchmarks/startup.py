"""Start-up: ``import skfsi`` beside ``import skfem`` in the same environment, ``skfsi
--help``, and a warm ``skfsi fit`` in a new process, each the median of several runs
(processes of their own, so that nothing is imported twice).

    python benchmarks/startup.py [--runs 7]
"""

import argparse
import statistics
import subprocess
import sys
import tempfile
import time

FIT = ["fit", "--tube-radius", "10.94um", "--particle-radius", "6.572um", "--viscosity",
       "15mPa*s", "--flow-rate", "0.04uL/s", "--deformation", "0.00962+-0.0002", "--quiet"]


def _median(cmd, runs, env=None):
    times = []
    for _ in range(runs):
        t0 = time.perf_counter()
        subprocess.run(cmd, check=True, capture_output=True, env=env)
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", type=int, default=7)
    n = ap.parse_args().runs
    py = sys.executable
    bare = _median([py, "-c", "pass"], n)
    skfem = _median([py, "-c", "import skfem"], n)
    skfsi = _median([py, "-c", "import skfsi"], n)
    helps = _median([py, "-m", "skfsi.cli", "--help"], n)
    print(f"python -c pass        {bare:6.3f} s")
    print(f"import skfem          {skfem:6.3f} s")
    print(f"import skfsi          {skfsi:6.3f} s   ({skfsi / skfem:.2f} x skfem)")
    print(f"skfsi --help          {helps:6.3f} s   ({helps / skfem:.2f} x skfem)")
    import os

    with tempfile.TemporaryDirectory() as cache:
        env = {**os.environ, "SKFSI_MESH_DIR": cache}
        subprocess.run([py, "-m", "skfsi.cli", *FIT], check=True, capture_output=True, env=env)
        warm = _median([py, "-m", "skfsi.cli", *FIT], n, env)
    print(f"skfsi fit (warm)      {warm:6.3f} s   (a new process, the cache warm)")


if __name__ == "__main__":
    main()
