"""Crease and wrinkle onset along the ALE march: mesh convergence and interfacial tension.

For each mesh ``h`` (and tension ``gamma``) a fresh process marches at ``alpha`` with
Poiseuille flow towards ``eps = 2`` and prints where the largest surface ratio ``l3 / l1``
reaches the crease onset 2.4 and the wrinkle onset 3.4 (``AleResult.eps_crease``,
``eps_wrinkle``, located on the path), the largest ratio on the primary branch, the first
fold, the reach, how the march stopped, and the wall time; then the relative change of
``eps_crease`` between consecutive meshes.

    python benchmarks/crease_onset.py [--alpha 0.2] [--h 0.12 0.08 0.06 0.04] [--gamma 0 0.3]
"""

from __future__ import annotations

import argparse
import json
import math
import subprocess
import sys

from skfsi.fsi.options import AleMesh, AleSolid


def one(alpha, h, gamma):
    """One march, in this process: print a JSON line."""
    import numpy as np

    from skfsi.fsi.level import ale
    from skfsi.questions.reach import peak_memory_MB

    r = ale(alpha, eps=[2.0], mesh=AleMesh(h=h), solid=AleSolid(gamma=gamma))
    back = [fo["eps"] for fo in r.folds if fo["direction"] < 0]
    print(json.dumps(dict(alpha=alpha, h=h, gamma=gamma, unknowns=r.system.T.shape[1],
                          eps_crease=r.eps_crease, eps_wrinkle=r.eps_wrinkle,
                          max_ratio=r.max_stretch_ratio,
                          fold=back[0] if back else np.nan, reach=r.eps_max_reached,
                          stop=r.stop_kind, seconds=r.seconds,
                          peak_MB=peak_memory_MB())))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--alpha", type=float, default=0.2)
    ap.add_argument("--h", type=float, nargs="+", default=[0.12, 0.08, 0.06, 0.04])
    ap.add_argument("--gamma", type=float, nargs="+", default=[0.0])
    ap.add_argument("--one", nargs=3, type=float, help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.one:
        one(*args.one)
        return
    print(f"{'gamma':>5} {'h':>5} {'unknowns':>8} {'eps_crease':>10} {'eps_wrinkle':>11} "
          f"{'max l3/l1':>9} {'fold':>8} {'reach':>8} {'stop':>10} {'s':>6} {'MB':>5}")
    for gamma in args.gamma:
        prev = None
        for h in args.h:
            out = subprocess.run([sys.executable, __file__, "--one", str(args.alpha), str(h),
                                  str(gamma)], capture_output=True, text=True, check=True)
            d = json.loads(out.stdout.strip().splitlines()[-1])
            both = prev is not None and math.isfinite(prev) and math.isfinite(d["eps_crease"])
            change = (f"  crease moved {100 * (d['eps_crease'] / prev - 1):+.2f} %" if both
                      else "")
            print(f"{gamma:5.2f} {h:5.3f} {d['unknowns']:8d} {d['eps_crease']:10.5f} "
                  f"{d['eps_wrinkle']:11.5f} {d['max_ratio']:9.3f} {d['fold']:8.5f} "
                  f"{d['reach']:8.5f} {d['stop']:>10} {d['seconds']:6.1f} "
                  f"{d['peak_MB']:5.0f}{change}", flush=True)
            prev = d["eps_crease"]


if __name__ == "__main__":
    main()
