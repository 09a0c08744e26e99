"""Departures of the elastic particle from the leading order (paper, Figs. 3b, 5, 6b).

The nonlinear ALE march at ``alpha = 0.2, 0.4, 0.6``, with Poiseuille flow (``f = 0``,
Figs. 3b and 5) and sedimenting under ``f = 10`` without flow (Fig. 6b). ``|V - V0|``
against ``eps`` beside the second order's ``eps^2 |V2|`` (the regular perturbation on the
undeformed sphere, an independent route to the same coefficient); the rms over the
surface nodes of ``u - eps u0`` from the one-way shape (slope 2) and from Murata's
unbounded one (:func:`skfsi.reflections.unbounded`: the tube's part of ``u0`` is missing,
slope 1). Slopes are fitted for ``eps <= FIT_MAX`` (the paper leaves out ``eps > 0.5``);
the paper's averages over its three ``alpha``: 2.17 (3b), 2.00 and 1.07 (5), 2.00 (6b).
"""

from __future__ import annotations

import numpy as np

from skfsi.fsi.level import ale
from skfsi.fsi.options import AleMesh
from skfsi.levels.perturbation import second_order_coefficients
from skfsi.levels.series import series_solid, unbounded

__all__ = ["plot", "run"]

ALPHAS = (0.2, 0.4, 0.6)
DRIVES = {"poiseuille": (1.0, 0.0), "sedimentation": (0.0, 10.0)}
FIT_MAX = 0.25
#: The paper's average slopes (Figs. 3b, 5, 6b).
PAPER = {"poiseuille": {"V": 2.17, "u_oneway": 2.00, "u_murata": 1.07},
         "sedimentation": {"V": 2.00}}


def _slope(eps, y):
    eps, y = np.asarray(eps), np.asarray(y)
    keep = eps <= FIT_MAX + 1e-12
    return float(np.polyfit(np.log(eps[keep]), np.log(y[keep]), 1)[0])


def _rms(du_r, du_t):
    return np.sqrt(np.mean(du_r**2 + du_t**2, axis=-1))


def run(quick=False):
    """For each drive and ``alpha``: the converged ``eps`` of the march, ``|V - V0|``,
    ``eps^2 |V2|``, the two shape departures and their fitted slopes (``h = 0.12`` when
    ``quick``, else the default mesh)."""
    alphas = (0.6,) if quick else ALPHAS
    targets = [0.02, 0.04, 0.08] if quick else list(np.geomspace(0.02, 0.8, 9))
    h = 0.12 if quick else None
    out = {"alpha": list(alphas), "fit_max": FIT_MAX, "paper": PAPER}
    so = {a: second_order_coefficients(a, h=h) for a in alphas}
    for name, (p, f) in DRIVES.items():
        rows = []
        for a in alphas:
            r = ale(a, f, eps=targets, mesh=AleMesh.of(h), poiseuille=p)
            murata = series_solid(unbounded(a))
            uP, u1 = (np.array(murata.surface(x, r.theta)) for x in (0.0, 1.0))
            m_r, m_t = p * uP + f * (u1 - uP)
            e = r.eps[:, None]
            row = {"alpha": a, "eps": r.eps.tolist(), "dV": r.departure_V.tolist(),
                   "V2": float(so[a].V2(f, p)), "V0": r.V0,
                   "u_oneway": r.departure_u.tolist(),
                   "u_murata": _rms(r.u_r - e * m_r, r.u_theta - e * m_t).tolist(),
                   "eps_max_reached": r.eps_max_reached}
            row["slope_V"] = _slope(r.eps, row["dV"])
            row["slope_u_oneway"] = _slope(r.eps, row["u_oneway"])
            if p:
                row["slope_u_murata"] = _slope(r.eps, row["u_murata"])
            rows.append(row)
            print(f"{name}, alpha = {a}: slopes V {row['slope_V']:.2f}, u from one-way "
                  f"{row['slope_u_oneway']:.2f}" + (f", from Murata {row['slope_u_murata']:.2f}"
                                                    if p else "")
                  + f"; |V - V0| / (eps^2 |V2|) at eps = {r.eps[0]:g}: "
                  f"{row['dV'][0] / (r.eps[0] ** 2 * abs(row['V2'])):.4f}")
        out[name] = rows
        mean = {k: float(np.mean([row[f"slope_{k}"] for row in rows]))
                for k in PAPER[name]}
        out[f"{name}_mean_slopes"] = mean
        print(f"{name}: mean slopes " + ", ".join(f"{k} {v:.2f} (paper {PAPER[name][k]:.2f})"
                                                 for k, v in mean.items()))
    return out


def plot(data, ax=None):
    import matplotlib.pyplot as plt
    from matplotlib.ticker import NullFormatter

    if ax is None:
        _, ax = plt.subplots(1, 3, figsize=(14, 4.2), layout="constrained")
    panels = (("poiseuille", "V", "|V - V0| with flow (Fig. 3b)"),
              ("poiseuille", "u", "shape departure with flow (Fig. 5)"),
              ("sedimentation", "V", "|V - V0| sedimenting, f = 10 (Fig. 6b)"))
    for axis, (name, what, title) in zip(ax, panels, strict=True):
        for k, row in enumerate(data[name]):
            c, e = f"C{k}", np.array(row["eps"])
            lab = f"alpha = {row['alpha']:g}"
            if what == "V":
                axis.loglog(e, row["dV"], "o", color=c,
                            label=f"{lab}, ALE (slope {row['slope_V']:.2f})")
                axis.loglog(e, e**2 * abs(row["V2"]), "-", color=c, lw=0.8,
                            label="eps^2 |V2| (second order)" if k == 0 else None)
            else:
                axis.loglog(e, row["u_oneway"], "o-", color=c, ms=4,
                            label=f"{lab}: one-way ({row['slope_u_oneway']:.2f})")
                axis.loglog(e, row["u_murata"], "s-.", color=c, ms=4, mfc="none",
                            label=f"Murata ({row['slope_u_murata']:.2f})")
        axis.axvline(data["fit_max"], color="0.7", lw=0.6)
        axis.xaxis.set_minor_formatter(NullFormatter())      # decades only: no overlapping labels
        axis.set(xlabel="eps", title=title)
        axis.legend(fontsize=7)
    return ax
