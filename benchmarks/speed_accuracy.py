"""One chart across the levels: error of the particle velocity against wall time, alpha = 0.6.

Rigid ``V_hat``: FEM on a ladder of meshes (mesh from the cache, assembly and solve timed),
the series by the number of sphere modes ``N`` (direct solve), the paper's reflection
iteration by its tolerance; the reference is the converged series (``direct``, 1e-10).
``V(eps = 0.2)`` with Poiseuille flow: the ALE march on several meshes, the second-order
prediction ``V0 + eps^2 V2`` (FEM, two meshes), the leading-order value ``V0`` (one-way
level, FEM); the reference is the ALE on the finest mesh (``--h-ref``). Same machine, same
run; every point a fresh solve (meshes cached before timing).

    python benchmarks/speed_accuracy.py [--plot docs/speed_accuracy.png] [--json FILE]
"""

from __future__ import annotations

import argparse
import json
import time

from skfsi.fsi.options import AleMesh

ALPHA, EPS = 0.6, 0.2


def _timed(fn):
    t0 = time.perf_counter()
    value = fn()
    return value, time.perf_counter() - t0


def rigid_points():
    from skfsi.levels.rigid import rigid_sphere
    from skfsi.levels.series import direct, reflections
    from skfsi.mesh.params import MeshParams
    from skfsi.mesh.tube import build_mesh

    ref = direct(ALPHA, tol=1e-10).V_hat
    out = []
    for h in (0.2, 0.15, 0.1, 0.08, 0.06, 0.05):
        build_mesh(MeshParams(ALPHA, h=h))                       # cache it, untimed
        r, s = _timed(lambda h=h: rigid_sphere(ALPHA, h=h))
        out.append(dict(method="rigid FEM", knob=f"h = {h}", seconds=s,
                        error=abs(r.V_hat / ref - 1)))
    for N in (2, 3, 4, 6, 8, 12):
        r, s = _timed(lambda N=N: direct(ALPHA, N=N))
        out.append(dict(method="series (direct)", knob=f"N = {N}", seconds=s,
                        error=abs(r.V_hat / ref - 1)))
    for tol in (1e-3, 1e-5, 1e-7, 1e-9):
        r, s = _timed(lambda tol=tol: reflections(ALPHA, N=6, tol=tol))
        out.append(dict(method="reflections (N = 6)", knob=f"tol = {tol:g}", seconds=s,
                        error=abs(r.V_hat / ref - 1)))
    return out, ref


def eps_points(h_ref):
    from skfsi.fsi.level import ale
    from skfsi.levels.oneway import one_way
    from skfsi.levels.perturbation import second_order
    from skfsi.mesh.params import MeshParams
    from skfsi.mesh.tube import build_mesh

    hs = (0.16, 0.12, 0.08)
    for h in (*hs, h_ref):
        build_mesh(MeshParams(ALPHA, h=h))
    ref = ale(ALPHA, eps=[EPS], mesh=AleMesh(h=h_ref)).V[0]
    out = []
    for h in hs:
        r, s = _timed(lambda h=h: ale(ALPHA, eps=[EPS], mesh=AleMesh(h=h)))
        out.append(dict(method="ALE", knob=f"h = {h}", seconds=s, error=abs(r.V[0] / ref - 1)))
    for h in (0.12, 0.08):
        r, s = _timed(lambda h=h: second_order(ALPHA, eps=EPS, h=h))
        out.append(dict(method="second order", knob=f"h = {h}", seconds=s,
                        error=abs(r.V_predicted / ref - 1)))
    for h in (0.12, 0.08):
        r, s = _timed(lambda h=h: one_way(ALPHA, eps=EPS, h=h))
        out.append(dict(method="leading order (one-way)", knob=f"h = {h}", seconds=s,
                        error=abs(r.V0 / ref - 1)))
    return out, ref


def plot(data, path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.ticker import NullFormatter

    fig, axes = plt.subplots(1, 2, figsize=(11, 4.6), layout="constrained")
    for ax, key, title in ((axes[0], "rigid", f"rigid V_hat, alpha = {ALPHA}"),
                           (axes[1], "eps", f"V(eps = {EPS}), alpha = {ALPHA}, Poiseuille")):
        rows = data[key]
        for m in dict.fromkeys(r["method"] for r in rows):
            pts = [r for r in rows if r["method"] == m]
            ax.loglog([r["seconds"] for r in pts], [max(r["error"], 1e-16) for r in pts],
                      "o-", label=m)
            for r in pts:
                ax.annotate(r["knob"], (r["seconds"], max(r["error"], 1e-16)), fontsize=8,
                            textcoords="offset points", xytext=(5, 2))
        ax.set(xlabel="wall time (s)", ylabel="relative error", title=title)
        ax.xaxis.set_minor_formatter(NullFormatter())          # decades only: no overlap
        ax.legend(fontsize=9)
    axes[0].text(0.02, 0.02, "reference: converged series", transform=axes[0].transAxes,
                 fontsize=9)
    axes[1].text(0.02, 0.02, f"reference: ALE at h = {data['h_ref']}",
                 transform=axes[1].transAxes, fontsize=9)
    fig.savefig(path, dpi=150)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--h-ref", type=float, default=0.05, help="mesh of the V(eps) reference")
    ap.add_argument("--plot", help="write the chart (PNG)")
    ap.add_argument("--json", help="write the points")
    args = ap.parse_args()
    rigid, ref_r = rigid_points()
    eps, ref_e = eps_points(args.h_ref)
    data = dict(rigid=rigid, eps=eps, V_hat_ref=ref_r, V_ref=ref_e, h_ref=args.h_ref)
    print(f"{'method':>26} {'knob':>12} {'seconds':>9} {'rel. error':>11}")
    for r in rigid + eps:
        print(f"{r['method']:>26} {r['knob']:>12} {r['seconds']:9.3f} {r['error']:11.2e}")
    if args.plot:
        plot(data, args.plot)
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(data, fh, indent=1)


if __name__ == "__main__":
    main()
