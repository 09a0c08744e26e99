"""The sign of V2 against the particle's Poisson ratio (the paper's outlook; Murata 1980).

Two routes to ``V2`` for the compressible neo-Hookean particle (``kappa = 2 nu / (1 - 2
nu)``), at ``alpha = 0.2`` (nearly unbounded) and 0.6, with the flow and sedimenting under
``f = 10``:

* the second order (:func:`skfsi.levels.perturbation.second_order_coefficients` with ``nu``): the
  regular perturbation on the undeformed geometry, no ALE;
* the ALE: the least-squares fit of ``V - V0 = V1 eps + V2 eps^2`` over ``eps = 0.005 ...
  0.02`` (the discrete ``V1``, O(h^3) and 0 in the continuum, is 5e-6 at ``alpha = 0.6``,
  ``nu = 0.4``, ``h = 0.12``: at ``eps = 0.01`` it would be 3 % of ``eps^2 V2`` if it were
  not fitted).

Where the second order's ``V2`` changes sign between two Poisson ratios, its root
(``nu_neutral``, Brent's method on second-order solves) is the ``nu`` at which the elastic
particle moves as fast as the rigid one to ``O(eps^2)``.
"""

from __future__ import annotations

from functools import cache

import numpy as np
from scipy.optimize import brentq

from skfsi.fsi.level import ale
from skfsi.fsi.options import AleMesh, AleSolid
from skfsi.levels.perturbation import second_order_coefficients

__all__ = ["V2_ale", "V2_second", "plot", "run"]

NUS = (0.5, 0.45, 0.4, 0.3, 0.2, 0.1)
ALPHAS = (0.2, 0.6)
DRIVES = {"flow": (1.0, 0.0), "sedimentation": (0.0, 10.0)}
EPS = (0.005, 0.01, 0.015, 0.02)
H = 0.12


def V2_ale(alpha, nu, poiseuille, f, h=H):
    """``V2`` fitted from the compressible ALE (module doc)."""
    return ale(alpha, f, eps=list(EPS), mesh=AleMesh.of(h), poiseuille=poiseuille,
               solid=AleSolid(nu=nu)).velocity_coefficients()[1]


@cache
def _coefficients(alpha, nu, h):
    """The second order at ``(alpha, nu)``: its cubic gives ``V2`` of every drive."""
    return second_order_coefficients(alpha, h=h, nu=nu)


def V2_second(alpha, nu, poiseuille, f, h=H):
    """``V2`` of the second order for the compressible particle (one solve per ``(alpha,
    nu)``, shared by the drives)."""
    return float(_coefficients(alpha, nu, h).V2(f, poiseuille))


def _neutral(nus, V2, alpha, poiseuille, f):
    """The root of the second order's ``V2(nu)`` between the first sign change, or None."""
    for k in range(len(nus) - 1):
        if V2[k] * V2[k + 1] < 0:
            return float(brentq(lambda nu: V2_second(alpha, nu, poiseuille, f),
                                nus[k + 1], nus[k], xtol=1e-4))
    return None


def run(quick=False):
    cases = [("sedimentation", 0.2)] if quick else [(d, a) for d in DRIVES for a in ALPHAS]
    nus = (0.5, 0.3, 0.1) if quick else NUS
    out = {"nu": list(nus), "cases": []}
    for drive, a in cases:
        p, f = DRIVES[drive]
        so = [V2_second(a, nu, p, f) for nu in nus]
        al = [V2_ale(a, nu, p, f) for nu in nus]
        root = _neutral(nus, so, a, p, f)
        out["cases"].append({"drive": drive, "alpha": a, "V2": so, "V2_ale": al,
                             "nu_neutral": root})
        print(f"{drive}, alpha = {a}: V2 at nu = {nus}\n  second order "
              + ", ".join(f"{v:+.4e}" for v in so) + "\n  ALE          "
              + ", ".join(f"{v:+.4e}" for v in al)
              + ("\n  no sign change" if root is None else f"\n  V2 = 0 at nu = {root:.4f}"))
    return out


def plot(data, ax=None):
    import matplotlib.pyplot as plt

    if ax is None:
        _, ax = plt.subplots(figsize=(5.5, 4), layout="constrained")
    for c in data["cases"]:
        scale = abs(c["V2"][0])
        line, = ax.plot(data["nu"], np.array(c["V2"]) / scale, "-",
                        label=f"{c['drive']}, alpha = {c['alpha']}")
        ax.plot(data["nu"], np.array(c["V2_ale"]) / scale, "o", color=line.get_color())
    ax.axhline(0, color="0.5", lw=0.6)
    ax.set(xlabel="Poisson ratio nu", ylabel="V2 / |V2(nu = 1/2)|",
           title="compressibility and the O(eps^2) velocity\n(lines: second order; "
                 "markers: ALE)")
    ax.legend(fontsize=7)
    return ax
