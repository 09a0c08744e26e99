"""Effect of the interface penalty on V and on the shape, and on the error of the departure.

At alpha = 0.6 (eps = 0.01, 0.2, 0.25: plain Galerkin stops at 0.2612 at h = 0.05) and
0.4 (eps = 0.01, 0.2, 0.4): the march at
h = 0.12 with the default penalty and without it (plain Galerkin), against plain Galerkin
at h = 0.05. Prints the change of V and of the surface displacement (rms over the nodes,
relative to its size) that the penalty makes, and the error of the departure
``u - eps u0`` of each treatment against the h = 0.05 one (interpolated in theta); a
target that one of the three marches does not reach is printed as such.

    python benchmarks/penalty_effect.py
"""

import numpy as np

from skfsi.fsi.level import ale
from skfsi.fsi.options import PENALTY, AleMesh


def _departure(r, i, e):
    return r.u_r[i] - e * r.u0_r, r.u_theta[i] - e * r.u0_theta


def _rms(a, b):
    return np.sqrt(np.mean(a**2 + b**2))


def main():
    print(f"{'alpha':>5} {'eps':>5} {'dV':>9} {'d shape':>9} {'dep. err plain':>15} "
          f"{'dep. err penalised':>19}")
    for a, eps in ((0.6, [0.01, 0.2, 0.25]), (0.4, [0.01, 0.2, 0.4])):
        ref = ale(a, eps=eps, mesh=AleMesh(h=0.05, penalty=0.0))
        runs = {c: ale(a, eps=eps, mesh=AleMesh(h=0.12, penalty=c)) for c in (0.0, PENALTY)}
        for i, e in enumerate(eps):
            if min(len(r.eps) for r in (ref, *runs.values())) <= i:
                print(f"{a:5.1f} {e:5.2f}  not reached (plain h = 0.05: "
                      f"{ref.eps_max_reached:.4g}, h = 0.12: plain "
                      f"{runs[0.0].eps_max_reached:.4g}, penalised "
                      f"{runs[PENALTY].eps_max_reached:.4g})")
                continue
            b = [np.interp(runs[0.0].theta, ref.theta, x) for x in _departure(ref, i, e)]
            errs = []
            for c in (0.0, PENALTY):
                d = _departure(runs[c], i, e)
                errs.append(_rms(d[0] - b[0], d[1] - b[1]) / _rms(*b))
            p, q = runs[PENALTY], runs[0.0]
            dV = p.V[i] - q.V[i]
            ds = _rms(p.u_r[i] - q.u_r[i], p.u_theta[i] - q.u_theta[i]) / _rms(q.u_r[i],
                                                                              q.u_theta[i])
            print(f"{a:5.1f} {e:5.2f} {dV:9.1e} {ds:9.1e} {errs[0]:15.2e} {errs[1]:19.2e}",
                  flush=True)


if __name__ == "__main__":
    main()
