"""The method of reflections against the reflection number (paper, Fig. A.1).

The reflections' partial sums (``skfsi.levels.series``) with the paper's three sphere modes
(``N = 3``): the
relative error of ``V_hat = D / K`` after ``j`` reflections against the converged direct
solve. Each contribution is a fixed fraction of the last, a fraction that approaches 1 as
``alpha`` grows (the wall reflects more), and the error falls to the floor of the
three-mode truncation (Fig. A.2, ``sphere_modes``). The paper's
stopping rule (last contribution below 1e-5) is marked.
"""

from __future__ import annotations

import numpy as np

from skfsi.levels.series import direct, reflections

__all__ = ["plot", "run"]

ALPHAS = (0.2, 0.4, 0.6, 0.8)


def run(quick=False):
    """Error of ``V_hat`` per reflection, the reflections the paper's rule takes, and the
    rate: the ratio of successive contributions (the spectral radius of ``T``)."""
    out = {"alpha": [], "error": [], "paper_rule": [], "rate": [], "floor": []}
    for a in (0.4, 0.6) if quick else ALPHAS:
        exact = direct(a).V_hat
        it = reflections(a, N=3, tol=1e-13, max_reflections=5000)
        V = np.array([D / K for D, K in it.history])
        err = np.abs(V / exact - 1).tolist()
        rule = reflections(a, N=3).reflections
        floor = abs(direct(a, N=3).V_hat / exact - 1)
        steps = np.abs(np.diff(V))
        steps = steps[steps > 1e-14 * abs(exact)][-20:]     # above round-off
        rate = float(np.median(steps[1:] / steps[:-1]))
        for k, v in (("alpha", a), ("error", err), ("paper_rule", rule), ("rate", rate),
                     ("floor", floor)):
            out[k].append(v)
        print(f"alpha = {a}: {rule} reflections by the paper's rule, each contribution "
              f"x{rate:.3f} the last, three-mode floor {floor:.1e}")
    return out


def plot(data, ax=None):
    import matplotlib.pyplot as plt

    if ax is None:
        _, ax = plt.subplots(figsize=(5.5, 4.2), layout="constrained")
    for k, a in enumerate(data["alpha"]):
        err = np.maximum(data["error"][k], 1e-17)
        line, = ax.semilogy(np.arange(len(err)), err, label=f"alpha = {a:g}")
        j = data["paper_rule"][k]
        ax.semilogy([j], [err[min(j, len(err) - 1)]], "o", color=line.get_color())
    ax.set(xlabel="reflections j", ylabel="relative error of V_hat",
           title="Fig. A.1: reflections (N = 3; dot: the paper's 1e-5 rule)")
    ax.set_xscale("symlog", linthresh=10)
    ax.legend(fontsize=8)
    return ax
