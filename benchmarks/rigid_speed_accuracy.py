"""Rigid-sphere level: accuracy against wall time over a ladder of meshes.

For each ``h`` a fresh process meshes (no cache), assembles and solves, and reports the
unknowns, the time split, its peak resident memory and the error of ``K`` and ``V_hat``
against the finest level. Then the end-to-end time of a fresh ``skfsi rigid`` process
(mesh cached) is measured. Writes a table to stdout and a figure of error against time.

    python benchmarks/rigid_speed_accuracy.py [--alpha 0.6 0.9] [--solver superlu pardiso]
"""

from __future__ import annotations

import argparse
import json
import multiprocessing as mp
import resource
import subprocess
import sys
import time

H_LADDER = (0.1, 0.08, 0.06, 0.05, 0.04, 0.03, 0.022)
H_REFERENCE = 0.016


def _level(alpha, h, solver, queue):
    from skfsi.levels.rigid import rigid_sphere
    from skfsi.mesh.params import MeshParams
    from skfsi.mesh.tube import build_mesh

    tube = build_mesh(MeshParams(alpha, h=h), use_cache=False)
    r = rigid_sphere(alpha, tube=tube, solver=solver)
    queue.put(dict(h=h, K=r.K, V_hat=r.V_hat, ndofs=r.ndofs, mesh=tube.seconds,
                   assembly=r.timings["assembly"], solve=r.timings["solve"],
                   peak_MB=resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024))


def run_level(alpha, h, solver):
    """One mesh level in a fresh process, so that its peak memory is its own."""
    queue = mp.get_context("spawn").Queue()
    proc = mp.get_context("spawn").Process(target=_level, args=(alpha, h, solver, queue))
    proc.start()
    out = queue.get()
    proc.join()
    return out


def fresh_cli_seconds(alpha, h, repeats=3):
    """Wall time of ``skfsi rigid`` as a new process (the first call fills the mesh cache)."""
    cmd = [sys.executable, "-m", "skfsi.cli", "rigid", "--alpha", str(alpha), "--h", str(h),
           "--json"]
    subprocess.run(cmd, check=True, capture_output=True)
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        subprocess.run(cmd, check=True, capture_output=True)
        times.append(time.perf_counter() - t0)
    return min(times)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--alpha", type=float, nargs="+", default=[0.6, 0.9])
    ap.add_argument("--solver", nargs="+", default=["superlu"])
    ap.add_argument("--plot", default="benchmarks/rigid_speed_accuracy.png")
    ap.add_argument("--json", default=None, help="also write the rows to this file")
    args = ap.parse_args()
    rows = {}
    for alpha in args.alpha:
        ref = run_level(alpha, H_REFERENCE, "superlu")
        print(f"\nalpha = {alpha}: reference h = {H_REFERENCE}, K = {ref['K']:.10f}, "
              f"V_hat = {ref['V_hat']:.10f}, {ref['ndofs']} unknowns")
        for solver in args.solver:
            print(f"{'solver':>8} {'h':>6} {'unknowns':>9} {'mesh s':>7} {'asm s':>6} "
                  f"{'solve s':>7} {'peak MB':>8} {'err K':>8} {'err V_hat':>9}")
            for h in H_LADDER:
                r = run_level(alpha, h, solver)
                r["err_K"] = abs(r["K"] / ref["K"] - 1)
                r["err_V_hat"] = abs(r["V_hat"] / ref["V_hat"] - 1)
                rows.setdefault(f"{alpha}/{solver}", []).append(r)
                print(f"{solver:>8} {h:>6} {r['ndofs']:>9} {r['mesh']:>7.2f} {r['assembly']:>6.2f} "
                      f"{r['solve']:>7.2f} {r['peak_MB']:>8.0f} {r['err_K']:>8.1e} "
                      f"{r['err_V_hat']:>9.1e}", flush=True)
    for alpha in args.alpha:
        for h in (0.08, 0.05):
            print(f"fresh `skfsi rigid --alpha {alpha} --h {h}` process: "
                  f"{fresh_cli_seconds(alpha, h):.2f} s (mesh cached)")
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(rows, fh, indent=1)
    plot(rows, args.plot)


def plot(rows, path):
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 4.5), layout="constrained")
    for key, rs in rows.items():
        t = [r["assembly"] + r["solve"] for r in rs]
        ax.loglog(t, [r["err_K"] for r in rs], "o-", label=f"K, alpha/solver = {key}")
        ax.loglog(t, [r["err_V_hat"] for r in rs], "s--", label=f"V_hat, {key}")
    ax.axhline(1e-5, color="0.5", lw=0.8)
    ax.set(xlabel="assembly + solve [s]", ylabel="relative error vs finest mesh",
           title="rigid sphere: accuracy against wall time")
    ax.legend(fontsize=7)
    fig.savefig(path, dpi=120)
    print(f"figure: {path}")


if __name__ == "__main__":
    main()
