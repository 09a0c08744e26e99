"""The shape phase diagram (paper, Fig. 8): critical body force f*(alpha) over [0.1, 0.8].

Above f* the front of the particle moves out (a bullet pointing downstream), below it in.
Each alpha costs two fluid and two solid solves; the shapes at any (alpha, f, eps) follow
by superposition.
"""

from __future__ import annotations

import numpy as np

from skfsi.oneway import phase_diagram


def run(quick=False):
    """f*(alpha) and both drives' surface displacement; quick: three alpha, coarse mesh."""
    alphas = np.array([0.4, 0.6, 0.8]) if quick else np.linspace(0.1, 0.8, 15)
    return phase_diagram(alphas, h=0.08 if quick else None, progress=None if quick else print)


def plot(data, ax=None):
    from skfsi.plotting import plot_phase

    return plot_phase(data, ax)
