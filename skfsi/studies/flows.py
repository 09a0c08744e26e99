"""Leading- and first-order flows at alpha = 0.6 (paper, Fig. 10), and V1 = 0.

For f = -107.7 (pinned), -39.3 and 100.3 (V0 = 1.5, faster than the flow: the particle
pushes fluid back upstream and a recirculation appears between particle and wall).
"""

from __future__ import annotations

import numpy as np

from skfsi.levels.oneway import leading_order
from skfsi.reference import PUBLISHED_ALPHA_06

__all__ = ["gap_velocity", "numbers", "plot", "recirculates", "run"]

FORCES = (-107.7, -39.3, 100.3)


def gap_velocity(lo, f, width=0.05):
    """Lab-frame axial velocity at the fluid nodes of the gap, ``|z| < width``, ``r > alpha``."""
    spaces = lo.rigid.spaces
    zd = spaces.component_dofs("z")
    z, r = spaces.u.doflocs[:, zd]
    pick = (np.abs(z) < width) & (r > lo.alpha)
    return lo.rigid.velocity("lab", lo.V0(f))[zd[pick]]


def recirculates(lo, f) -> bool:
    """Backflow in the gap: between the particle (moving at V0 > 0) and the wall at rest the
    axial velocity turns negative, so the lab-frame streamlines close on themselves."""
    return bool(gap_velocity(lo, f).min() < 0)


def run(quick=False, alpha=0.6):
    lo = leading_order(alpha, h=0.08 if quick else None)
    paper = PUBLISHED_ALPHA_06["f_to_V0"] if alpha == 0.6 else {}
    rows = [{"f": f, "V0": lo.V0(f), "V0_paper": paper.get(f), "V1": lo.first_order(f).V1,
             "recirculation": recirculates(lo, f)} for f in FORCES]
    for r in rows:
        print(f"f = {r['f']:7.1f}: V0 = {r['V0']:.4f}"
              + ("" if r["V0_paper"] is None else f" (paper {r['V0_paper']:g})")
              + f", V1 = {r['V1']:.1e}, recirculation in the gap: {r['recirculation']}")
    return {"alpha": alpha, "rows": rows, "leading": lo}


def numbers(data):
    """The key numbers (the leading-order solution itself is not saved)."""
    return {"alpha": data["alpha"], "rows": data["rows"]}


def plot(data, ax=None):
    """Streamlines of v0 (top row) and v1 (bottom row) for each force."""
    import matplotlib.pyplot as plt

    from skfsi.plotting import plot_flows

    fig, axes = plt.subplots(2, len(data["rows"]), figsize=(14, 5), layout="constrained")
    for k, row in enumerate(data["rows"]):
        plot_flows(data["leading"], row["f"], axes[:, k])
    return axes
