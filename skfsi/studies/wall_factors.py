"""Wall-correction factors D(alpha), K(alpha) by FEM and by the series (paper, Fig. 2).

Checked against Haberman & Sayre's closed form for K (good to alpha 0.3, wrong beyond 0.5)
and Bungay & Brenner's lubrication limit ``K (1 - alpha)^(5/2) -> 9 pi sqrt(2) / 24``; the
paper's K(0.6) = 11.09. Also V_hat = D/K and, with no Poiseuille flow and ``f = 10``, the
sedimentation velocity ``V_tilde = 2 alpha^2 f / (9 K)``: it rises like ``alpha^2`` and is
throttled by the wall, peaking near ``alpha = 0.4`` (Fig. 6a).
"""

from __future__ import annotations

import numpy as np

from skfsi.levels.rigid import rigid_sphere
from skfsi.levels.series import direct
from skfsi.reference import PUBLISHED_ALPHA_06, haberman_sayre_K, lubrication_K

__all__ = ["plot", "run"]


def run(quick=False):
    """D, K, V_hat and V_tilde(f = 10) over alpha, by FEM and by the converged series."""
    alphas = np.array([0.3, 0.35, 0.4, 0.45, 0.5, 0.6]) if quick else np.linspace(0.05, 0.95, 19)
    h = 0.1 if quick else None
    rows = [rigid_sphere(a, f=10.0, h=h) for a in alphas]
    series = [direct(a, f=10.0) for a in alphas]
    data = {"alpha": alphas.tolist(), "D": [r.D for r in rows], "K": [r.K for r in rows],
            "V_hat": [r.V_hat for r in rows], "V_tilde": [r.V_tilde for r in rows],
            "D_series": [s.D for s in series], "K_series": [s.K for s in series],
            "K_haberman_sayre": [haberman_sayre_K(a) for a in alphas],
            "K_lubrication": [lubrication_K(a) for a in alphas]}
    i = int(np.argmin(np.abs(alphas - 0.6)))
    gap = np.abs(np.array(data["K"]) / np.array(data["K_series"]) - 1).max()
    print(f"K(0.6): FEM {data['K'][i]:.4f}, series {data['K_series'][i]:.4f}, paper "
          f"{PUBLISHED_ALPHA_06['K']}; largest FEM-series difference in K {gap:.1e} "
          f"(relative)")
    return data


def plot(data, ax=None):
    """D and K on a log scale: FEM (markers), series (lines), Haberman & Sayre and the
    lubrication limit (dashed, dotted)."""
    import matplotlib.pyplot as plt

    if ax is None:
        _, ax = plt.subplots(figsize=(5.5, 4.2), layout="constrained")
    a = data["alpha"]
    ax.semilogy(a, data["K_series"], "C0-", label="K, series")
    ax.semilogy(a, data["K"], "C0o", ms=4, label="K, FEM")
    ax.semilogy(a, data["D_series"], "C1-", label="D, series")
    ax.semilogy(a, data["D"], "C1s", ms=4, label="D, FEM")
    ax.semilogy(a, data["K_haberman_sayre"], "k--", lw=0.8, label="K, Haberman & Sayre")
    ax.semilogy(a, data["K_lubrication"], "k:", lw=0.8, label="K, lubrication limit")
    top = 3 * max(data["K_series"])
    ax.set(xlabel="alpha", ylabel="wall-correction factor", ylim=(0.3, top),
           title="Fig. 2: wall-correction factors")
    ax.legend(fontsize=8)
    return ax
