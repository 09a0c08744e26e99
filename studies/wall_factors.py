"""Wall-correction factors D(alpha), K(alpha) and the velocities V_hat, V_tilde (paper Figs. 2-3).

With no Poiseuille flow and ``f = 10`` the sedimentation velocity
``V_tilde = 2 alpha^2 f / (9 K)`` rises like ``alpha^2`` for small particles and is
throttled by the wall (``K`` grows like ``(1 - alpha)^(-5/2)``): it peaks near
``alpha = 0.4``.
"""

from __future__ import annotations

import numpy as np

from skfsi.stokes import rigid_sphere


def run(quick=False):
    """D, K, V_hat and V_tilde(f = 10) over alpha."""
    alphas = np.array([0.3, 0.35, 0.4, 0.45, 0.5]) if quick else np.linspace(0.05, 0.95, 19)
    h = 0.1 if quick else None
    rows = [rigid_sphere(a, f=10.0, h=h) for a in alphas]
    return {"alpha": alphas.tolist(), "D": [r.D for r in rows], "K": [r.K for r in rows],
            "V_hat": [r.V_hat for r in rows], "V_tilde": [r.V_tilde for r in rows]}


def plot(data, ax=None):
    """D and K (log scale) with V_hat and V_tilde(f = 10) on a twin axis."""
    import matplotlib.pyplot as plt

    if ax is None:
        _, ax = plt.subplots(figsize=(5.5, 4), layout="constrained")
    ax.semilogy(data["alpha"], data["D"], label="D")
    ax.semilogy(data["alpha"], data["K"], label="K")
    ax.set(xlabel="alpha", ylabel="wall-correction factor")
    ax2 = ax.twinx()
    ax2.plot(data["alpha"], data["V_hat"], "k--", label="V_hat")
    ax2.plot(data["alpha"], data["V_tilde"], "k:", label="V_tilde (f = 10)")
    ax2.set_ylabel("velocity")
    ax.legend(loc="upper left")
    ax2.legend(loc="upper center")
    return ax


if __name__ == "__main__":
    import matplotlib.pyplot as plt

    plot(run())
    plt.savefig("wall_factors.png", dpi=120)
