"""Solid shear stress against body force at alpha = 0.6 (paper, Fig. 9).

The range of sigma_rtheta over the particle is the envelope of a function linear in f at
every point, so one leading-order solution gives it for all f. Stress maps inside the
particle for f = -107.7 (pinned, V0 = 0), -39.3 (V0 = 0.493, little front deformation) and
31.0 (V0 = 1).
"""

from __future__ import annotations

import numpy as np

from skfsi.levels.oneway import leading_order

__all__ = ["plot", "run"]

F_MAPS = (-107.7, -39.3, 31.0)


def run(quick=False, alpha=0.6):
    lo = leading_order(alpha, h=0.08 if quick else None)
    fs = np.linspace(-150, 150, 31 if quick else 301)
    smin, smax = lo.sigma_rtheta_range(fs)
    return {"alpha": alpha, "f": fs, "min": smin, "max": smax,
            "V0": np.array([lo.V0(f) for f in fs]), "leading": lo}


def plot(data, ax=None):
    """Envelope of sigma_rtheta against f (top) and maps at F_MAPS (bottom)."""
    import matplotlib.pyplot as plt

    from skfsi.plotting import plot_solid_field

    if ax is None:
        fig = plt.figure(figsize=(8, 6), layout="constrained")
        ax = fig.add_subplot(2, 1, 1)
        maps = [fig.add_subplot(2, 3, 4 + k) for k in range(3)]
    else:
        maps = []
    ax.fill_between(data["f"], data["min"], data["max"], color="C0", alpha=0.3)
    ax.plot(data["f"], data["min"], "C0-", data["f"], data["max"], "C0-")
    ax.axhline(0, color="0.5", lw=0.6)
    for f in F_MAPS:
        ax.axvline(f, color="r", lw=0.6, ls=":")
    ax.set(xlabel="f", ylabel="sigma_rtheta (min, max over the particle)",
           title=f"alpha = {data['alpha']:g}")
    for axm, f in zip(maps, F_MAPS, strict=False):
        plot_solid_field(data["leading"], f, axm)
        axm.set(aspect="equal", title=f"f = {f:g}", xticks=[], yticks=[])
    return ax
