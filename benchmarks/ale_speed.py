"""ALE level: time per continuation step, Newton iterations, memory and accuracy of V.

For each mesh a fresh process runs the continuation at alpha = 0.6 (Poiseuille flow) over
eps = 0.05, 0.1, ..., 1.0 until it stops, and reports the unknowns, seconds and Newton
iterations per step, the peak resident memory, the largest eps reached and why it
stopped, where the surface reached the crease and wrinkle onsets (``eps_crease``,
``eps_wrinkle``) and the first fold. The errors of V(eps) at 0.2, 0.3, 0.35 and 0.4 are taken
against the finest mesh.
``--gamma`` adds an interfacial tension (0: the paper's model); ``--penalty`` sets the
interface penalty (default the package's; 0: plain Galerkin).

    python benchmarks/ale_speed.py [--h 0.12 0.08 0.06] [--gamma 0.3] [--penalty 0]
"""

from __future__ import annotations

import argparse
import json
import resource
import subprocess
import sys

import numpy as np

from skfsi.fsi.options import PENALTY, AleMesh, AleSolid


def one(h, gamma, penalty):
    """One mesh, in this process: print a JSON line."""
    from skfsi.fsi.level import ale

    r = ale(0.6, eps=np.round(np.arange(0.05, 1.001, 0.05), 10), mesh=AleMesh(h=h, penalty=penalty),
            solid=AleSolid(gamma=gamma))
    print(json.dumps(dict(h=h, unknowns=r.system.T.shape[1], eps=r.eps.tolist(),
                          V=r.V.tolist(), iterations=r.newton_iterations.tolist(),
                          seconds=r.step_seconds.tolist(), total=r.seconds,
                          eps_max=r.eps_max_reached, stop=r.stop_reason, V0=r.V0,
                          crease=r.eps_crease, wrinkle=r.eps_wrinkle,
                          fold=r.folds[0]["eps"] if r.folds else float("nan"),
                          peak_MB=resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024)))


def run(h, gamma, penalty):
    """One mesh in a fresh process, so that the peak memory is its own."""
    out = subprocess.run([sys.executable, __file__, "--one", str(h), "--gamma", str(gamma),
                          "--penalty", str(penalty)],
                         check=True, capture_output=True, text=True).stdout
    return json.loads(out.strip().splitlines()[-1])


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--h", type=float, nargs="+", default=[0.12, 0.08, 0.06])
    ap.add_argument("--gamma", type=float, default=0.0, help="interfacial tension")
    ap.add_argument("--penalty", type=float, default=PENALTY, help="interface penalty")
    ap.add_argument("--one", type=float, help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.one is not None:
        one(args.one, args.gamma, args.penalty)
        return
    rows = [run(h, args.gamma, args.penalty) for h in args.h]
    ref = dict(zip(rows[-1]["eps"], rows[-1]["V"], strict=True))
    shown = (0.2, 0.3, 0.35, 0.4)
    print(f"{'h':>6} {'unknowns':>9} {'s/step':>7} {'Newton/step':>11} {'peak MB':>8} "
          + " ".join(f"{f'V({e})':>12} {'err':>8}" for e in shown)
          + f" {'crease':>8} {'wrinkle':>8} {'fold':>8} {'eps max':>8} {'total s':>8}  stop")
    for r in rows:
        V = dict(zip(r["eps"], r["V"], strict=True))
        cells = []
        for e in shown:
            v = V.get(e, float("nan"))
            cells.append(f"{v:12.8f} {abs(v / ref[e] - 1) if e in ref else float('nan'):8.1e}")
        print(f"{r['h']:>6} {r['unknowns']:>9} {np.mean(r['seconds']):7.2f} "
              f"{np.mean(r['iterations']):11.1f} {r['peak_MB']:8.0f} {' '.join(cells)} "
              f"{r['crease']:8.5f} {r['wrinkle']:8.5f} {r['fold']:8.5f} "
              f"{r['eps_max']:8.4f} {r['total']:8.1f}  {r['stop']}", flush=True)


if __name__ == "__main__":
    main()
