"""The O(eps^2) departure of the elastic particle from the leading order (paper, Figs. 3b, 5).

Full nonlinear ALE solutions at alpha = 0.6 over a range of small eps, with Poiseuille flow;
the departures |V - V0| and rms(u - eps u0) on the surface are fitted on log-log axes.
"""

from __future__ import annotations

import numpy as np

from skfsi.ale import ale


def run(quick=False, alpha=0.6):
    eps = [0.01, 0.02, 0.04] if quick else list(np.geomspace(0.01, 0.2, 7))
    result = ale(alpha, eps=eps, h=0.12 if quick else None, progress=None if quick else print)
    sV, su = result.slopes()
    print(f"alpha = {alpha}: slopes of the departures: V {sV:.3f}, surface {su:.3f}")
    return {"result": result, "slope_V": sV, "slope_u": su}


def plot(data, ax=None):
    from skfsi.plotting import plot_ale

    return plot_ale(data["result"], ax)
