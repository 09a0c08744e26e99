"""Mesh convergence of the rigid-sphere level: K, D and V_hat against h for several alpha.

Richardson extrapolation of the three finest meshes (with the order they show) gives the
converged values; the table reports the relative error of every mesh against them, and
in particular of the default ``h``. This is where the user guide's accuracy table comes from:

    skfsi study rigid_convergence            # full run, a few minutes
"""

from __future__ import annotations

import numpy as np

from skfsi.levels.rigid import rigid_sphere
from skfsi.mesh.params import MeshParams

__all__ = ["plot", "richardson", "run"]

ALPHAS = (0.1, 0.2, 0.4, 0.6, 0.8, 0.9)
H_LADDER = (0.08, 0.06, 0.045, 0.034, 0.025, 0.019)


def richardson(h, y):
    """Extrapolate ``y(h)`` from its three finest values; return the limit and the order."""
    h, y = np.asarray(h), np.asarray(y)
    p = np.log(abs(y[-3] - y[-2]) / abs(y[-2] - y[-1])) / np.log(h[-3] / h[-2])
    return y[-1] + (y[-1] - y[-2]) / ((h[-2] / h[-1]) ** p - 1), p


def run(quick=False):
    """Solve on the ladder for each alpha; return errors against the extrapolated limits."""
    alphas = (0.6,) if quick else ALPHAS
    ladder = (0.1, 0.08, 0.06, 0.045) if quick else H_LADDER
    h_default = MeshParams(0.5).h
    out = {"h": list(ladder), "h_default": h_default, "alpha": {}}
    for a in alphas:
        rows = [rigid_sphere(a, h=h) for h in ladder]
        default = rigid_sphere(a)
        entry = {"ndofs": [r.ndofs for r in rows], "ndofs_default": default.ndofs}
        for key in ("K", "D", "V_hat"):
            y = [getattr(r, key) for r in rows]
            limit, order = richardson(ladder, y)
            entry[key] = {"values": y, "limit": limit, "order": order,
                          "errors": [abs(v / limit - 1) for v in y],
                          "error_default": abs(getattr(default, key) / limit - 1)}
        out["alpha"][a] = entry
        print(f"alpha={a}: K={entry['K']['limit']:.9f} (order {entry['K']['order']:.2f}), "
              f"default h={h_default}: {default.ndofs} unknowns, err K "
              f"{entry['K']['error_default']:.1e}, D {entry['D']['error_default']:.1e}, "
              f"V_hat {entry['V_hat']['error_default']:.1e}", flush=True)
    return out


def plot(data, ax=None):
    """Relative error of K (solid) and V_hat (dashed) against h, log-log."""
    import matplotlib.pyplot as plt

    if ax is None:
        _, ax = plt.subplots(figsize=(5.5, 4), layout="constrained")
    for a, e in data["alpha"].items():
        line, = ax.loglog(data["h"], e["K"]["errors"], "o-", label=f"K, alpha={a}")
        ax.loglog(data["h"], e["V_hat"]["errors"], "s--", color=line.get_color())
    ax.axvline(data["h_default"], color="0.6", lw=0.8)
    ax.set(xlabel="h", ylabel="relative error", title="rigid sphere: mesh convergence")
    ax.legend(fontsize=7)
    return ax
