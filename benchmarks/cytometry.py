"""Deformability cytometry: the look-up table's build time beside its accuracy, the modulus
of many events, and the fit at a size it has not seen, each from a cold cache.

* ``skfsi lut --quick`` (5 x 6 points on h = 0.16, with its accuracy subset), and with
  ``--full`` the default 20 x 20 table (about a minute on 2 cores), each in an empty cache
  folder: wall time, points in the table, flagged points, the stated accuracy in ``E``;
* ``emodulus`` for 100 000 events through the shipped table (both schemes);
* ``skfsi fit --deformation`` at alpha = 0.6007 in an empty cache, then again warm (a new
  process: its imports included), then warm inside this process (the fit alone).

    python benchmarks/cytometry.py [--full]
"""

import contextlib
import io
import os
import subprocess
import sys
import tempfile
import time

import numpy as np

from skfsi.cytometry import LutGrid, default_table, emodulus, lut

FIT = ["fit", "--tube-radius", "10.94um", "--particle-radius", "6.572um", "--viscosity",
       "15mPa*s", "--flow-rate", "0.04uL/s", "--deformation", "0.00962+-0.0002", "--quiet"]


def _table(quick):
    with tempfile.TemporaryDirectory() as cache:
        os.environ["SKFSI_MESH_DIR"] = cache
        t = lut(default_table().channel, grid=LutGrid.quick() if quick else LutGrid())
    acc = t.accuracy
    print(f"lut {'--quick' if quick else '(default)'}: {t.seconds:7.1f} s, "
          f"{int(t.ok.sum())} points in the table, {len(t.stop) - int(t.ok.sum())} flagged; "
          f"E within {acc['max_rel']:.2%} ({acc['rms_rel']:.2%} rms) at off-grid sizes on "
          f"h {acc['h_fine']:.3g}")


def main():
    _table(quick=True)
    if "--full" in sys.argv:
        _table(quick=False)
    table = default_table()
    ch = table.channel
    rng = np.random.default_rng(1)
    area = rng.uniform(40, 250, 100_000)
    deform = rng.uniform(0.003, 0.04, 100_000)
    for scheme in ("skfsi", "dclab"):
        t0 = time.perf_counter()
        r = emodulus(area, deform, ch, table, scheme=scheme)
        print(f"emodulus, 100 000 events, scheme {scheme}: {time.perf_counter() - t0:.2f} s "
              f"({int(r.inside.sum())} inside the table)")
    with tempfile.TemporaryDirectory() as cache:
        env = {**os.environ, "SKFSI_MESH_DIR": cache}
        for state in ("cold", "warm"):
            t0 = time.perf_counter()
            out = subprocess.run(["skfsi", *FIT], check=True, capture_output=True, text=True,
                                 env=env).stdout.strip().splitlines()[-1]
            print(f"skfsi fit --deformation ({state} cache): "
                  f"{time.perf_counter() - t0:.1f} s: {out}")
        os.environ["SKFSI_MESH_DIR"] = cache
        from skfsi.cli import main as cli

        for _ in range(2):                  # the first builds pint's registry
            t0 = time.perf_counter()
            with contextlib.redirect_stdout(io.StringIO()):
                cli(FIT)
            seconds = time.perf_counter() - t0
        print(f"skfsi fit --deformation (warm cache, inside a process): {seconds:.2f} s")


if __name__ == "__main__":
    main()
