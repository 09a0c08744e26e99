"""The sign of V2 against the particle's Poisson ratio (the paper's outlook; Murata 1980).

``V2`` from the compressible ALE (``kappa = 2 nu / (1 - 2 nu)``): the least-squares slope of
``V - V0`` against ``eps^2`` over ``eps = 0.005 ... 0.02`` (the departure is ``eps^2``
there to 1e-3), at ``alpha = 0.2`` (nearly unbounded) and 0.6, with the flow and sedimenting
under ``f = 10``. The one-way shape of the same ``nu`` is what the ALE departs from at
``O(eps^2)`` (``tests/test_ale.py``); the second-order level is built for the incompressible
solid only, so this is the one route to the compressible ``V2`` here.
"""

from __future__ import annotations

import numpy as np

from skfsi.ale import ale

NUS = (0.5, 0.45, 0.4, 0.3, 0.2, 0.1)
ALPHAS = (0.2, 0.6)
DRIVES = {"flow": (1.0, 0.0), "sedimentation": (0.0, 10.0)}
EPS = (0.005, 0.01, 0.015, 0.02)


def V2_of(alpha, nu, poiseuille, f, h=0.12):
    """``V2`` fitted from the compressible ALE (module doc)."""
    r = ale(alpha, f, eps=list(EPS), h=h, poiseuille=poiseuille, solid_nu=nu)
    return float(np.polyfit(r.eps**2, r.V - r.V0, 1)[0])


def run(quick=False):
    cases = [("sedimentation", 0.2)] if quick else [(d, a) for d in DRIVES for a in ALPHAS]
    nus = (0.5, 0.3, 0.1) if quick else NUS
    out = {"nu": list(nus), "cases": []}
    for drive, a in cases:
        p, f = DRIVES[drive]
        V2 = [V2_of(a, nu, p, f) for nu in nus]
        signs = "".join("+" if v > 0 else "-" for v in V2)
        out["cases"].append({"drive": drive, "alpha": a, "V2": V2})
        print(f"{drive}, alpha = {a}: V2 at nu = {nus}: "
              + ", ".join(f"{v:+.3e}" for v in V2) + f" (signs {signs})")
    return out


def plot(data, ax=None):
    import matplotlib.pyplot as plt

    if ax is None:
        _, ax = plt.subplots(figsize=(5.5, 4), layout="constrained")
    for c in data["cases"]:
        V2 = np.array(c["V2"])
        ax.plot(data["nu"], V2 / abs(V2[0]), "o-", label=f"{c['drive']}, alpha = {c['alpha']}")
    ax.axhline(0, color="0.5", lw=0.6)
    ax.set(xlabel="Poisson ratio nu", ylabel="V2 / |V2(nu = 1/2)|",
           title="compressibility and the O(eps^2) velocity")
    ax.legend(fontsize=7)
    return ax
