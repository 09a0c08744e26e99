"""Surface shapes at alpha = 0.6 with Poiseuille flow (paper, Fig. 4) and under the body
force alone (Fig. 7).

Per ``eps``: the one-way (leading-order) shape ``X + eps u0``, the second-order shape
``X + eps u0 + eps^2 u1``, Murata's shape (the leading order in unbounded fluid,
:func:`skfsi.reflections.unbounded`; under the body force alone it is the sphere itself)
and the nonlinear ALE surface (``h = 0.08``), each compared with the ALE by the rms
distance of the surface displacement over its size. The paper's
``eps`` are 0.08, 0.2, 0.4 (flow) and 0.1, 0.4, 0.7 (``f = 10``, no flow); an ``eps``
beyond the ALE march's reach on this mesh is drawn without the ALE and says so.
"""

from __future__ import annotations

import numpy as np

from skfsi.fsi.level import ale
from skfsi.fsi.options import AleMesh
from skfsi.levels.perturbation import second_order
from skfsi.levels.series import series_solid, unbounded

__all__ = ["plot", "run"]

ALPHA = 0.6
CASES = {"flow": (1.0, 0.0, (0.08, 0.2, 0.4)), "body": (0.0, 10.0, (0.1, 0.4, 0.7))}


def run(quick=False):
    h = 0.12 if quick else 0.08
    out = {"alpha": ALPHA, "h": h}
    murata = series_solid(unbounded(ALPHA))
    for name, (p, f, eps) in CASES.items():
        eps = eps[:2] if quick else eps
        so = second_order(ALPHA, f=f, poiseuille=p, h=h)
        r = ale(ALPHA, f, eps=list(eps), mesh=AleMesh.of(h), poiseuille=p)
        reached = dict(zip(np.round(r.eps, 10), range(len(r.eps)), strict=True))
        rows = []
        u0 = np.interp(r.theta, so.theta, so.u0_r), np.interp(r.theta, so.theta, so.u0_theta)
        u1 = np.interp(r.theta, so.theta, so.u1_r), np.interp(r.theta, so.theta, so.u1_theta)
        uP, uB = (np.array(murata.surface(x, r.theta)) for x in (0.0, 1.0))
        um = p * uP + f * (uB - uP)
        for e in eps:
            row = {"eps": e, "ale": None, "oneway_error": None, "second_error": None,
                   "murata_error": None}
            if (k := reached.get(round(e, 10))) is not None:
                ale_u = np.array([r.u_r[k], r.u_theta[k]])
                size = np.sqrt(np.mean(ale_u**2))
                one = e * np.array(u0)
                two = one + e**2 * np.array(u1)
                row.update(ale={"u_r": r.u_r[k].tolist(), "u_theta": r.u_theta[k].tolist()},
                           oneway_error=float(np.sqrt(np.mean((one - ale_u) ** 2)) / size),
                           second_error=float(np.sqrt(np.mean((two - ale_u) ** 2)) / size),
                           murata_error=float(np.sqrt(np.mean((e * um - ale_u) ** 2)) / size))
            rows.append(row)
            print(f"{name}, eps = {e:g}: " + (
                f"one-way {row['oneway_error']:.2e}, second order {row['second_error']:.2e}, "
                f"Murata {row['murata_error']:.2e} from the ALE surface (rms, relative)"
                if row["ale"] else
                f"beyond the ALE reach ({r.eps_max_reached:.4g}, {r.stop_kind})"))
        out[name] = {"poiseuille": p, "f": f, "theta": r.theta.tolist(),
                     "u0": [u.tolist() for u in u0], "u1": [u.tolist() for u in u1],
                     "murata": um.tolist(),
                     "rows": rows, "reach": r.eps_max_reached}
    return out


def _draw(axis, a, th, ur, ut, **kw):
    """The surface ``alpha + u`` in the meridian plane, ``u = (u_r, u_theta)`` at ``th``."""
    c, s = np.cos(th), np.sin(th)
    axis.plot((a + ur) * c - ut * s, (a + ur) * s + ut * c, **kw)


def plot(data, ax=None):
    import matplotlib.pyplot as plt

    n = max(len(data[c]["rows"]) for c in CASES)
    if ax is None:
        _, ax = plt.subplots(2, n, figsize=(3.4 * n, 5.6), layout="constrained")
    a = data["alpha"]
    for i, name in enumerate(CASES):
        d = data[name]
        th = np.array(d["theta"])
        u0, u1, um = np.array(d["u0"]), np.array(d["u1"]), np.array(d["murata"])
        for j, row in enumerate(d["rows"]):
            axis, e = ax[i][j], row["eps"]
            _draw(axis, a, th, 0 * th, 0 * th, color="k", lw=0.8)
            _draw(axis, a, th, *(e * u0), color="C0", ls="--", label="one-way")
            _draw(axis, a, th, *(e * u0 + e**2 * u1), color="C1", label="second order")
            _draw(axis, a, th, *(e * um), color="C2", ls="-.", lw=0.8, label="Murata")
            if row["ale"]:
                _draw(axis, a, th, np.array(row["ale"]["u_r"]), np.array(row["ale"]["u_theta"]),
                      ls="none", marker="o", ms=2, color="C3", label="ALE")
            title = f"{name}, eps = {e:g}" + ("" if row["ale"] else " (beyond the ALE reach)")
            axis.set(aspect="equal", title=title)
            axis.title.set_fontsize(8)
            axis.legend(fontsize=6, loc="lower center")
    return ax
