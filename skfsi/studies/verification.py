"""Verification of the solid, fluid and ALE solvers (paper, Appendix B: Figs. B.1, B.2).

Fig. B.1 (the fluid on the ALE map): the particle inflated uniformly, ``d = beta X``, must
move like the rigid sphere of radius ``alpha (1 + beta)``; its velocity from the ALE-mapped
Stokes problem (:func:`skfsi.fsi.level.inflated_particle`) against the converged series at that
radius, over ``beta``. Fig. B.2 (mesh refinement): (a) the compressible neo-Hookean solid
against a manufactured finite-strain displacement ``u = C (Z R^2, R Z^2)`` (strains to
14 %; the body force ``B = -Div P`` and the traction ``P N`` of the exact field are the
loads; the weak form is :func:`skfsi.fsi.solid.solve_solid`'s), L2 error against ``h``;
(b) the inflated particle at ``beta = 0.1`` against ``h``. The paper's average slopes in
Fig. B.2 are 0.52 (solid) and 0.38 (velocity); P2 elements here give about 3 and 2-3.
"""

from __future__ import annotations

import numpy as np
from skfem import Basis, Functional, LinearForm, asm

from skfsi.fem.axisym import radius
from skfsi.fem.spaces import INTORDER, facet_basis, vector_p2
from skfsi.fsi.level import inflated_particle
from skfsi.fsi.options import AleMesh
from skfsi.fsi.solid import solve_solid
from skfsi.levels.series import direct
from skfsi.mesh.params import MeshParams
from skfsi.mesh.tube import INTERFACE, SOLID, build_mesh

__all__ = ["body_force", "displacement", "error_sq", "load_body", "load_traction", "manufactured",
           "plot", "run", "stress"]

A, EPS, KAPPA, C = 0.6, 0.5, 2.0, 0.4   # radius, 1/mu, bulk parameter, amplitude


def displacement(Z, R):
    """u = C (Z R^2, R Z^2): odd axial part (zero mean), u_r = 0 on the axis."""
    return C * Z * R**2, C * R * Z**2


def stress(Z, R):
    """First Piola-Kirchhoff stress of the exact field: (P_zZ, P_zR, P_rZ, P_rR, P_tt)."""
    F = np.array([[1 + C * R**2, 2 * C * Z * R], [2 * C * R * Z, 1 + C * Z**2]])
    Ftt = 1 + C * Z**2
    det = F[0, 0] * F[1, 1] - F[0, 1] * F[1, 0]
    FiT = np.array([[F[1, 1], -F[1, 0]], [-F[0, 1], F[0, 0]]]) / det
    lnJ = np.log(det * Ftt)
    P = (F - FiT) / EPS + KAPPA / EPS * lnJ * FiT
    Ptt = (Ftt - 1 / Ftt) / EPS + KAPPA / EPS * lnJ / Ftt
    return P[0, 0], P[0, 1], P[1, 0], P[1, 1], Ptt


def body_force(Z, R, h=1e-5):
    """B = -Div P (axisymmetric, reference coordinates), by central differences."""
    dZ = [(a - b) / (2 * h) for a, b in zip(stress(Z + h, R), stress(Z - h, R), strict=True)]
    dR = [(a - b) / (2 * h) for a, b in zip(stress(Z, R + h), stress(Z, R - h), strict=True)]
    PzZ, PzR, PrZ, PrR, Ptt = stress(Z, R)
    div_z = dZ[0] + dR[1] + PzR / R
    div_r = dZ[2] + dR[3] + (PrR - Ptt) / R
    return -div_z, -div_r


@LinearForm
def load_body(w, wf):
    Bz, Br = body_force(*wf.x)
    return (Bz * w[0] + Br * w[1]) * radius(wf)


@LinearForm
def load_traction(w, wf):
    Z, R = wf.x
    PzZ, PzR, PrZ, PrR, _ = stress(Z, R)
    nZ, nR = Z / A, R / A
    return ((PzZ * nZ + PzR * nR) * w[0] + (PrZ * nZ + PrR * nR) * w[1]) * radius(wf)


@Functional
def error_sq(wf):
    uz, ur = displacement(*wf.x)
    return ((wf["u"][0] - uz) ** 2 + (wf["u"][1] - ur) ** 2) * radius(wf)


def manufactured(h: float):
    """The neo-Hookean solve on a mesh of size ``h`` loaded by the exact field's body force and
    traction: ``(L2 error, pinning multiplier, Newton iterations, displacement)``."""
    tube = build_mesh(MeshParams(A, h=h, L=1.8))
    bS = Basis(tube.mesh, vector_p2(), elements=tube.elements(SOLID), intorder=INTORDER)
    load = asm(load_body, bS) + asm(load_traction, facet_basis(tube, INTERFACE,
                                                                 tube.elements(SOLID)))
    d, p, lam, its = solve_solid(tube, EPS, load, bulk=KAPPA)
    return np.sqrt(error_sq.assemble(bS, u=bS.interpolate(d))), lam, its, d


ALPHAS = (0.2, 0.4, 0.6)
BETAS = (0.02, 0.05, 0.1, 0.2, 0.3)
#: The paper's average slopes in Fig. B.2 (solid, velocity).
PAPER_SLOPES = {"solid": 0.52, "velocity": 0.38}


def _slope(h, err):
    return float(np.polyfit(np.log(h), np.log(err), 1)[0])


def run(quick=False):
    """Inflated-particle errors over ``beta`` (default mesh) and over ``h``; the
    manufactured solid over ``h``."""
    alphas = (0.6,) if quick else ALPHAS
    betas = (0.05, 0.1) if quick else BETAS
    out = {"alpha": list(alphas), "beta": list(betas), "paper_slopes": PAPER_SLOPES}
    out["inflated"] = {}
    for a in alphas:
        ok = [d for d in betas if d < (1 - a) / a - 0.02]     # inside the tube
        err = [abs(inflated_particle(a, d) - direct(a * (1 + d)).V_hat) for d in ok]
        out["inflated"][a] = {"beta": ok, "error": err}
        print(f"alpha = {a}: inflated particle against the series at alpha (1 + beta): "
              + ", ".join(f"{d:g}: {e:.1e}" for d, e in zip(ok, err, strict=True)))
    hs = [0.12, 0.08] if quick else [0.16, 0.12, 0.08, 0.053]
    out["h_fluid"] = hs
    out["fluid"] = {}
    for a in alphas:
        exact = direct(a * 1.1).V_hat
        err = [abs(inflated_particle(a, 0.1, mesh=AleMesh.of(h)) - exact) for h in hs]
        out["fluid"][a] = {"error": err, "slope": _slope(hs, err)}
        print(f"alpha = {a}, beta = 0.1: velocity error against h {hs}: "
              + ", ".join(f"{e:.1e}" for e in err) + f", slope {_slope(hs, err):.2f}")
    hs = [0.2, 0.1] if quick else [0.2, 0.1, 0.05]
    solid = [manufactured(h) for h in hs]
    out["h_solid"] = hs
    out["solid"] = {"error": [s[0] for s in solid], "newton": [s[2] for s in solid],
                    "slope": _slope(hs, [s[0] for s in solid])}
    print(f"neo-Hookean manufactured solution: L2 error against h {hs}: "
          + ", ".join(f"{s[0]:.1e}" for s in solid)
          + f", slope {out['solid']['slope']:.2f} (paper {PAPER_SLOPES['solid']}); "
          f"fluid mean slope {np.mean([v['slope'] for v in out['fluid'].values()]):.2f} "
          f"(paper {PAPER_SLOPES['velocity']})")
    return out


def plot(data, ax=None):
    import matplotlib.pyplot as plt

    if ax is None:
        _, ax = plt.subplots(1, 2, figsize=(10, 4), layout="constrained")
    for k, (a, d) in enumerate(data["inflated"].items()):
        ax[0].semilogy(d["beta"], d["error"], "o-", color=f"C{k}", label=f"alpha = {a:g}")
    ax[0].set(xlabel="beta (inflation)", ylabel="|V - V_hat(alpha (1 + beta))|",
              title="inflated particle, default mesh (Fig. B.1)")
    for k, (a, d) in enumerate(data["fluid"].items()):
        ax[1].loglog(data["h_fluid"], d["error"], "o-", color=f"C{k}",
                     label=f"velocity, alpha = {a:g} (slope {d['slope']:.2f})")
    ax[1].loglog(data["h_solid"], data["solid"]["error"], "ks--",
                 label=f"neo-Hookean solid (slope {data['solid']['slope']:.2f})")
    ax[1].set(xlabel="h", ylabel="error", title="mesh refinement (Fig. B.2)")
    for axis in ax:
        axis.legend(fontsize=7)
    return ax
