"""The projection error of the series with two and three sphere modes (paper, Fig. A.2).

The wall's reflected field is projected onto ``N`` sphere modes (``n = 2, 4, ..., 2N``);
the relative error of ``V_hat`` with ``N = 2`` and the paper's ``N = 3`` against the
converged series, over ``alpha``. It grows steeply with ``alpha``: the paper keeps
``N = 3`` to ``alpha <= 0.8``, where the error is 5.5e-4 (5.3e-3 at 0.9).
"""

from __future__ import annotations

import numpy as np

from skfsi.levels.series import direct

__all__ = ["plot", "run"]


def run(quick=False):
    alphas = np.array([0.2, 0.5, 0.8]) if quick else np.round(np.arange(0.1, 0.951, 0.05), 2)
    exact = [direct(a).V_hat for a in alphas]
    out = {"alpha": alphas.tolist()}
    for N in (2, 3):
        out[f"N{N}"] = [abs(direct(a, N=N).V_hat / e - 1)
                        for a, e in zip(alphas, exact, strict=True)]
    for a, e2, e3 in zip(alphas, out["N2"], out["N3"], strict=True):
        print(f"alpha = {a:.2f}: error of V_hat with N = 2: {e2:.1e}, N = 3: {e3:.1e}")
    return out


def plot(data, ax=None):
    import matplotlib.pyplot as plt

    if ax is None:
        _, ax = plt.subplots(figsize=(5.5, 4.2), layout="constrained")
    for N, style in ((2, "s--"), (3, "o-")):
        ax.semilogy(data["alpha"], np.maximum(data[f"N{N}"], 1e-17), style, ms=4,
                    label=f"N = {N} sphere modes")
    ax.set(xlabel="alpha", ylabel="relative error of V_hat",
           title="Fig. A.2: projection onto N sphere modes")
    ax.legend(fontsize=8)
    return ax
