"""The shape phase diagram (paper, Fig. 8): critical body force f*(alpha) over [0.1, 0.8].

Above f* the front of the particle moves out (a bullet pointing downstream), below it in.
Each alpha costs two fluid and two solid solves; the shapes at any (alpha, f, eps) follow
by superposition.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from skfsi.levels.oneway import phase_diagram
from skfsi.reference import PUBLISHED_ALPHA_06
from skfsi.results import velocity_from_factors

__all__ = ["against_paper", "numbers", "plot", "run"]

#: The paper's critical body force and velocity at alpha = 0.6 (Figs. 8, 9: V0 = 0.493).
PAPER_CRITICAL = (-39.3, 0.493)


def run(quick=False):
    """f*(alpha) and both drives' surface displacement; quick: three alpha, coarse mesh."""
    alphas = np.array([0.4, 0.6, 0.8]) if quick else np.linspace(0.1, 0.8, 15)
    data = phase_diagram(alphas, h=0.08 if quick else None, progress=None if quick else print)
    paper = against_paper(data)
    print(f"alpha = 0.6: f* = {paper['f_critical'][0]:.2f} (paper {PAPER_CRITICAL[0]}), "
          f"V0* = {paper['V0_critical'][0]:.4f} (paper {PAPER_CRITICAL[1]}); V0 at the paper's "
          "f: " + ", ".join(f"{f:g}: {v:.4f} ({w:g})" for f, (v, w) in paper["V0"].items()))
    return data


def against_paper(data) -> dict:
    """At ``alpha = 0.6``: ``(value, paper)`` for ``f*``, ``V0*`` and ``V0 = V_hat + 2
    alpha^2 f / (9 K)`` at the paper's body forces."""
    i = int(np.argmin(np.abs(data.alpha - 0.6)))
    if abs(data.alpha[i] - 0.6) > 1e-9:
        return {}
    a, K, Vh = data.alpha[i], data.K[i], data.V_hat[i]
    return {"f_critical": (float(data.f_critical[i]), PAPER_CRITICAL[0]),
            "V0_critical": (float(data.V0_critical[i]), PAPER_CRITICAL[1]),
            "V0": {f: (float(sum(velocity_from_factors(Vh * K, K, a, f))), v)
                   for f, v in PUBLISHED_ALPHA_06["f_to_V0"].items()}}


def numbers(data):
    """The diagram and its comparison with the paper."""
    return {**dataclasses.asdict(data), "paper": against_paper(data)}


def plot(data, ax=None):
    from skfsi.plotting import plot_phase

    return plot_phase(data, ax)
