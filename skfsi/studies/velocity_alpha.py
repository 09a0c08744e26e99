"""Particle velocity against alpha, with flow (paper, Fig. 3a) and sedimenting (Fig. 6a).

Left: ``V_hat`` with Poiseuille flow and ``f = 0``; right: ``V_tilde`` with ``f = 10`` and
the fluid at rest far away. The series (converged) and the rigid FEM, the nonlinear ALE at
three ``eps``, and the unbounded-fluid results that the first reflection reproduces
(Murata 1981 / 1980: ``K = 1``, ``D = 1 - 2 alpha^2 / 3``), with the lubrication limits
as ``alpha -> 1`` (Bungay & Brenner): ``V_hat -> 1/2 + 2 (1 - alpha) / 3`` with flow, the
lubrication ``K`` sedimenting. The elastic particle is
slower than the rigid one, by ``eps^2``, at ``alpha <= 0.6`` and faster at 0.8 (1.8 % at
``eps = 0.1`` with flow), as the paper finds toward ``alpha -> 1``.
"""

from __future__ import annotations

import numpy as np

from skfsi.fsi.level import ale
from skfsi.fsi.options import AleMesh
from skfsi.levels.rigid import rigid_sphere
from skfsi.levels.series import direct, reflections
from skfsi.reference import lubrication_K, lubrication_V_hat
from skfsi.results import velocity_from_factors

__all__ = ["plot", "run"]

F_SED = 10.0
DRIVES = {"poiseuille": (1.0, 0.0), "sedimentation": (0.0, F_SED)}


def _V0(D, K, a, p, f):
    V_hat, V_tilde = velocity_from_factors(D, K, a, f)
    return p * V_hat + V_tilde


def run(quick=False):
    """Series and Murata on a fine ``alpha`` grid; the rigid FEM (default mesh) and the ALE
    (``h = 0.12``) on a coarse one."""
    fine = np.round(np.arange(0.1, 0.951, 0.05), 2)
    coarse = (0.6,) if quick else (0.2, 0.4, 0.6, 0.8)
    eps = (0.05, 0.1) if quick else (0.1, 0.2, 0.3)
    h = 0.12
    first = [reflections(a, N=3, max_reflections=1, tol=1e30).history[0] for a in fine]
    out = {"alpha": fine.tolist(), "alpha_fem": list(coarse), "eps": list(eps)}
    # one solve per alpha gives both drives (V0 = p V_hat + V_tilde: superposition)
    series = [direct(a, f=F_SED) for a in fine]
    rigid = [rigid_sphere(a, f=F_SED) for a in coarse]
    for name, (p, f) in DRIVES.items():
        share = f / F_SED                                     # of V_tilde, linear in f
        out[name] = {
            "series": [p * s.V_hat + share * s.V_tilde for s in series],
            "murata": [_V0(D, K, a, p, f) for a, (D, K) in zip(fine, first, strict=True)],
            "fem": [p * r.V_hat + share * r.V_tilde for r in rigid],
            "ale": [list(ale(a, f, eps=eps, mesh=AleMesh.of(h), poiseuille=p).V) for a in coarse],
        }
        out[name]["bungay_brenner"] = [_V0(lubrication_V_hat(a) * lubrication_K(a),
                                           lubrication_K(a), a, p, f) for a in fine]
        for a, fem, row in zip(coarse, out[name]["fem"], out[name]["ale"], strict=True):
            print(f"{name}, alpha = {a}: rigid {fem:.6f}, ALE at eps = {eps}: "
                  + ", ".join(f"{v:.6f}" for v in row))
    return out


def plot(data, ax=None):
    import matplotlib.pyplot as plt

    if ax is None:
        _, ax = plt.subplots(1, 2, figsize=(11, 4.2), layout="constrained")
    for axis, (name, label) in zip(ax, (("poiseuille", "V_hat (f = 0), Fig. 3a"),
                                        ("sedimentation", "V_tilde (f = 10), Fig. 6a")),
                                   strict=True):
        d = data[name]
        axis.plot(data["alpha"], d["series"], "k-", label="series")
        axis.plot(data["alpha"], d["murata"], "k--", lw=0.8, label="Murata (first reflection)")
        tight = np.array(data["alpha"]) >= 0.5
        axis.plot(np.array(data["alpha"])[tight], np.array(d["bungay_brenner"])[tight], "k:",
                  lw=0.8, label="Bungay & Brenner (lubrication)")
        axis.plot(data["alpha_fem"], d["fem"], "ks", mfc="none", label="rigid FEM")
        for k, e in enumerate(data["eps"]):
            axis.plot(data["alpha_fem"], [row[k] if k < len(row) else np.nan
                                          for row in d["ale"]], "o", ms=4,
                      label=f"ALE, eps = {e:g}")
        axis.set(xlabel="alpha", ylabel="particle velocity", title=label)
        axis.legend(fontsize=7)
    ax[1].set_ylim(0, 1.5 * max(data["sedimentation"]["series"]))
    return ax
