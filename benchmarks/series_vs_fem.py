"""Error of K and V_hat against wall time: FEM meshes, the reflection iteration, the direct
series solve.

Reference: the direct solve with N = 60 (converged to rounding for alpha <= 0.9).
Each timing is the best of three runs in this process (the mesh comes from the cache; its
generation time is reported by ``rigid_speed_accuracy.py``).

    python benchmarks/series_vs_fem.py [--alpha 0.6 0.9]
"""

from __future__ import annotations

import argparse
import time
import warnings

H_LADDER = (0.1, 0.07, 0.05, 0.035, 0.025)
TOLS = (1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9)
NS = (2, 3, 4, 6, 8, 10, 13, 16, 20, 25)


def best_of(fn, repeats=3):
    best, out = float("inf"), None
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out


def run(alpha):
    from skfsi.levels.rigid import rigid_sphere
    from skfsi.levels.series import direct, reflections
    from skfsi.mesh.params import MeshParams
    from skfsi.mesh.tube import build_mesh

    ref = direct(alpha, N=60)
    rows = {"fem": [], "iteration": [], "direct": []}

    def err(r):
        return abs(r.K / ref.K - 1), abs(r.V_hat / ref.V_hat - 1)

    for h in H_LADDER:
        tube = build_mesh(MeshParams(alpha, h=h))
        t, r = best_of(lambda tube=tube: rigid_sphere(alpha, tube=tube), 2)
        rows["fem"].append((f"h={h}", t, *err(r), r.ndofs))
    N_iter = 3 if alpha <= 0.8 else 10
    for tol in TOLS:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            t, r = best_of(lambda tol=tol: reflections(alpha, N=N_iter, tol=tol))
        rows["iteration"].append((f"N={N_iter} tol={tol:g} ({r.reflections} refl.)", t, *err(r),
                                  2 * N_iter))
    for N in NS:
        t, r = best_of(lambda N=N: direct(alpha, N=N))
        rows["direct"].append((f"N={N}", t, *err(r), 2 * N))
    return ref, rows


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--alpha", type=float, nargs="+", default=[0.6, 0.9])
    ap.add_argument("--plot", default="benchmarks/series_vs_fem.png")
    args = ap.parse_args()
    results = {}
    for alpha in args.alpha:
        ref, rows = run(alpha)
        results[alpha] = rows
        print(f"\nalpha = {alpha}: reference K = {ref.K:.12f}, V_hat = {ref.V_hat:.12f}")
        print(f"{'method':>10} {'setting':>34} {'seconds':>8} {'err K':>9} {'err V_hat':>9} "
              f"{'unknowns':>9}")
        for method, rs in rows.items():
            for label, t, eK, eV, n in rs:
                print(f"{method:>10} {label:>34} {t:8.4f} {eK:9.1e} {eV:9.1e} {n:9d}", flush=True)
    plot(results, args.plot)


def plot(results, path):
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(11, 4.5), layout="constrained", sharey=True)
    for ax, (alpha, rows) in zip(axes, results.items(), strict=False):
        for (method, rs), style in zip(rows.items(), ("o-", "s-", "^-"), strict=True):
            t = [max(r[1], 1e-4) for r in rs]
            ax.loglog(t, [max(r[2], 1e-16) for r in rs], style, label=f"{method}: K")
            ax.loglog(t, [max(r[3], 1e-16) for r in rs], style, mfc="none", alpha=0.6,
                      label=f"{method}: V_hat")
        ax.axhline(1e-8, color="0.6", lw=0.8)
        ax.set(xlabel="wall time [s]", title=f"alpha = {alpha}")
    axes[0].set_ylabel("relative error")
    axes[0].legend(fontsize=7)
    fig.savefig(path, dpi=120)
    print(f"figure: {path}")


if __name__ == "__main__":
    main()
