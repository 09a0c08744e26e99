"""Second-order level: accuracy and wall time of ``V2``, next to the ALE route.

    python benchmarks/second_order_speed.py [--alpha 0.6] [--h 0.12 0.08 0.05] [--ref 0.035]
                                            [--curve 18] [--ale] [--root]

Prints, per mesh, the time of the four drive solves (mesh from the cache, rigid and
solid factorisations included), ``V2`` with Poiseuille flow and for the body force alone,
and their errors against the ``--ref`` mesh; then the ``V2(alpha)`` curve (``--curve N``
values of ``alpha`` in 0.1..0.9, default mesh) with its total time and the ``alpha`` where
``V2(alpha, f = 0)`` changes sign; with ``--ale``, the ALE route to the same number (a
march over eps = 0.005..0.03 at one mesh and a fit) with its time; with ``--root``, that
``alpha`` refined by Brent's method on each mesh and the reference.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from skfsi.fsi.options import AleMesh
from skfsi.levels.perturbation import neutral_alpha, second_order_coefficients
from skfsi.mesh.params import MeshParams
from skfsi.mesh.tube import build_mesh


def _timed(alpha, h):
    build_mesh(MeshParams(alpha, h=h))            # mesh in the cache: not timed
    t0 = time.perf_counter()
    so = second_order_coefficients(alpha, h=h)
    return so, time.perf_counter() - t0


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("--alpha", type=float, default=0.6)
    ap.add_argument("--h", type=float, nargs="+", default=[0.12, 0.08, 0.05])
    ap.add_argument("--ref", type=float, default=0.035)
    ap.add_argument("--curve", type=int, default=18)
    ap.add_argument("--ale", action="store_true")
    ap.add_argument("--root", action="store_true")
    args = ap.parse_args(argv)
    a = args.alpha
    ref, t_ref = _timed(a, args.ref)
    V_ref, B_ref = ref.V2(0.0), ref.V2(1.0, 0.0)
    print(f"alpha = {a}: reference h = {args.ref}: V2(f=0) = {V_ref:.8e}, "
          f"V2(no flow, f=1) = {B_ref:.8e} ({t_ref:.2f} s)")
    print(f"{'h':>6} {'unknowns':>9} {'s':>6} {'V2 (f=0)':>15} {'rel. err':>9} "
          f"{'V2 (no flow)':>15} {'rel. err':>9}")
    for h in args.h:
        so, t = _timed(a, h)
        V, B = so.V2(0.0), so.V2(1.0, 0.0)
        print(f"{h:6.3f} {so.lo.rigid.ndofs:9d} {t:6.2f} {V:15.8e} {abs(V / V_ref - 1):9.1e} "
              f"{B:15.8e} {abs(B / B_ref - 1):9.1e}")
    if args.curve:
        alphas = np.linspace(0.1, 0.9, args.curve)
        t0 = time.perf_counter()
        V2 = []
        for al in alphas:
            so = second_order_coefficients(al)
            V2.append((so.V2(0.0), so.V2(1.0, 0.0)))
            print(f"  alpha = {al:.4f}: V2(f=0) = {V2[-1][0]:+.6e}, V2(no flow, f=1) = "
                  f"{V2[-1][1]:+.6e} ({so.seconds:.2f} s)", flush=True)
        V2 = np.array(V2)
        print(f"V2(alpha) at {len(alphas)} values (default mesh, meshing included): "
              f"{time.perf_counter() - t0:.1f} s")
        s = np.nonzero(np.diff(np.sign(V2[:, 0])))[0]
        for k in s:
            x = alphas[k] - V2[k, 0] * (alphas[k + 1] - alphas[k]) / (V2[k + 1, 0] - V2[k, 0])
            print(f"V2(alpha, f = 0) changes sign near alpha = {x:.4f} (linear interpolation)")
    if args.root:
        for h in [*args.h, args.ref]:
            t0 = time.perf_counter()
            root = neutral_alpha(h=h)
            print(f"V2(alpha, f = 0) = 0 at alpha = {root:.7f} (h = {h}, "
                  f"{time.perf_counter() - t0:.1f} s)")
    if args.ale:
        from skfsi.fsi.level import ale

        eps = np.array([0.005, 0.01, 0.015, 0.02, 0.03])
        for h in args.h:
            t0 = time.perf_counter()
            r = ale(a, eps=eps, mesh=AleMesh(h=h, penalty=0.0))
            A = np.column_stack([np.ones_like(eps), eps**2, eps**3, eps**4])
            V2a = np.linalg.lstsq(A, r.V, rcond=None)[0][1]
            print(f"ALE route h = {h}: V2 = {V2a:.8e}, rel. err {abs(V2a / V_ref - 1):.1e} "
                  f"({time.perf_counter() - t0:.1f} s)")


if __name__ == "__main__":
    main()
