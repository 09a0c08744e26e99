"""ALE level: the Picard (partitioned) loop next to monolithic Newton, per converged eps.

Both methods march at alpha = 0.6 (Poiseuille flow) over eps = 0.05, 0.1, ... until they
stop; the table gives, per target, the iterations and seconds of each and the difference
of their velocities, then how far each got and why it stopped.

    python benchmarks/picard_vs_newton.py [--h 0.12] [--stop 0.6]
"""

from __future__ import annotations

import argparse

import numpy as np

from skfsi.fsi.level import ale
from skfsi.fsi.options import AleMarch, AleMesh


def _cell(x) -> str:
    return f"{x[1]:9d} {x[2]:6.2f}" if x else f"{'-':>9} {'-':>6}"


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--h", type=float, default=0.12)
    ap.add_argument("--stop", type=float, default=0.6, help="last target")
    args = ap.parse_args()
    targets = np.round(np.arange(0.05, args.stop + 1e-9, 0.05), 10)
    runs = {m: ale(0.6, eps=targets, mesh=AleMesh(h=args.h),
                   march=AleMarch(iteration=m)) for m in ("newton", "picard")}
    by_eps = {m: {float(e): (V, n, s) for e, V, n, s in zip(r.eps, r.V, r.newton_iterations,
                                                             r.step_seconds, strict=True)}
              for m, r in runs.items()}
    print(f"h = {args.h}: per converged eps, iterations and seconds")
    print(f"{'eps':>6} {'Newton it':>9} {'s':>6} {'Picard it':>9} {'s':>6} {'|V_N - V_P|':>11}")
    for e in targets:
        n, p = by_eps["newton"].get(float(e)), by_eps["picard"].get(float(e))
        if n is None and p is None:
            break
        diff = f"{abs(n[0] - p[0]):11.1e}" if n and p else f"{'-':>11}"
        print(f"{e:6.2f} {_cell(n)} {_cell(p)} {diff}")
    for m, r in runs.items():
        print(f"{m}: largest eps {r.eps_max_reached:.4f} in {r.seconds:.1f} s; "
              f"{r.stop_reason.split(';')[0]}")


if __name__ == "__main__":
    main()
