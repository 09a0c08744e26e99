"""The user guide's table of first folds at alpha = 0.2, 0.4, 0.6, 0.8: genuine or spurious.

Each row is ``ale(alpha, eps=targets, h=0.12, check_folds=True)``: the first fold of the
march, the same march on the mesh refined :data:`skfsi.fsi.level.FOLD_REFINE`-fold and with the
other interface treatment (penalised <-> plain Galerkin), the classification, and the
physical diagnostics of the state at the fold (the largest ``l3 / l1`` on the surface and
where, against the crease onset 2.4 and the wrinkle onset 3.4, the smallest principal
surface stretch, largest curvature, ``min J``). Prints wall time per row.

    python benchmarks/fold_table.py
"""

import time

import numpy as np

from skfsi.fsi.level import ale
from skfsi.fsi.options import AleMarch, AleMesh

ROWS = [(0.2, None, np.linspace(0.2, 2.0, 10)), (0.4, None, np.linspace(0.05, 0.8, 16)),
        (0.6, None, np.linspace(0.05, 0.6, 12)), (0.6, 0.0, np.linspace(0.05, 0.6, 12)),
        (0.8, None, np.linspace(0.02, 0.3, 15))]


def _eps(e):
    return "none" if e is None else f"{e:.5f}"


def main():
    print(f"{'alpha':>5} {'treatment':>9} {'fold':>8} {'theta':>5} {'refined':>8} "
          f"{'shift':>6} {'other':>8} {'kind':>14} {'l3/l1':>5} {'at':>4} {'stretch':>7} "
          f"{'kappa':>5} "
          f"{'min J':>5} {'s':>5}")
    for alpha, penalty, targets in ROWS:
        t0 = time.perf_counter()
        mesh = AleMesh(h=0.12) if penalty is None else AleMesh(h=0.12, penalty=penalty)
        r = ale(alpha, eps=targets, mesh=mesh, march=AleMarch(check_folds=True))
        name = "penalised" if penalty is None else "plain"
        if not r.folds:
            print(f"{alpha:5.1f} {name:>9}     none: {r.stop_kind} at {r.eps_max_reached:.4f} "
                  f"({time.perf_counter() - t0:.0f} s)")
            continue
        fo = r.folds[0]
        shift = "" if fo["shift"] is None else f"{100 * fo['shift']:5.1f}%"
        print(f"{alpha:5.1f} {name:>9} {fo['eps']:8.5f} {fo['theta_deg']:5.0f} "
              f"{_eps(fo['refined_eps']):>8} {shift:>6} {_eps(fo['other_eps']):>8} "
              f"{fo['kind']:>14} {fo['stretch_ratio']:5.2f} {fo['stretch_ratio_theta_deg']:4.0f} "
              f"{fo['min_stretch']:7.3f} "
              f"{fo['max_curvature']:5.2f} {fo['min_J']:5.3f} {time.perf_counter() - t0:5.0f}")


if __name__ == "__main__":
    main()
