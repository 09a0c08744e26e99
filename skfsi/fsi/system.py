"""Nonlinear ALE fluid-structure problem on the reference mesh: residual and exact Jacobian.

Unknowns (lab frame, reference configuration ``X = (Z, R)``, weight ``R``, no ``2 pi``):

- ``d``: one P2 displacement on the whole mesh, the solid displacement in the solid and
  the mesh displacement in the fluid (so ``u_a = u_s`` on the interface by construction);
- ``v, p_f``: fluid velocity and pressure (P2-P1 on the fluid); ``v = V e_z`` on the
  interface, Poiseuille on inlet and outlet, zero on the wall; ``p_f = 0`` at the wall
  point ``(0, 1)``;
- ``p_s``: solid pressure (P1 on the solid);
- ``V``: particle velocity, with the force balance as its equation;
- ``lam``: pinning force density, with ``int_s d_z R dX = 0`` as its equation (zero at a
  solution: a check).

Weak forms (``F2 = I + Grad d``, ``F_tt = 1 + d_r / R``, ``J = det F2 F_tt``,
``r = R + d_r``, ``G = Grad v F2^-1``)::

    fluid momentum  int [J sigma2 F2^-T : Grad w + J sigma_tt w_r / r] R dX
                    sigma2 = -p_f I + G + G^T,  sigma_tt = -p_f + 2 v_r / r
    fluid mass      int q J (tr G + v_r / r) R dX                  (= Div(J F^-1 v), Piola)
    solid momentum  int [P2 : Grad w + P_tt w_r / R] R dX + (lam - f) int w_z R dX
                    P2 = (F2 - F2^-T) / eps - p_s J F2^-T,
                    P_tt = (F_tt - 1/F_tt) / eps - p_s det F2
                    (``law='linear'``: P2 = J sigma F2^-T, P_tt = det F2 sigma_tt, with
                    sigma = (2 I - F2^-1 - F2^-T) / eps - p_s I, sigma_tt = 2 (1 - 1/F_tt)
                    / eps - p_s: Hooke's law in the current configuration)
    solid mass      int q (det F2 F_tt - 1) R dX
    mesh            int [2 mu e(d) : e(w) + l div d div w] dX   (planar linear elasticity,
                    Poisson ratio ``mesh_nu``; or the vector Laplacian) on fluid-interior dofs

The solid's pressure acts through the cofactor ``J F^-T``, as the fluid's does (Piola): the
continuum ``J = 1`` makes it ``-p_s F^-T``, but ``J = 1`` holds only weakly in the discrete
solid, where with ``-p_s F^-T`` a uniform shift of both pressures (the datum) would not be a
null load. With the cofactor the discrete solution does not depend on the datum. (The
compressible variant keeps ``-p_s F^-T``: there ``p_s`` is ``-(kappa / eps) ln J`` and its
level is physical.)

Optional interfacial tension ``gamma`` (not in the paper's model; default 0): the surface
energy ``gamma int r |(I + Grad d) t0| dS`` over the reference interface (``t0`` its unit
tangent) adds its first variation to the interface displacement rows. It also damps the
mesh-scale interface mode at which the plain Galerkin march stops (docs/research.md).

Optional interface penalty ``penalty`` (a discretisation device, default 0 here; ``ale``
switches it on): ``penalty eps sum_v R_v (h_v^2 |[d_s]_v|^2 + h_v^4 |[d_ss]_v|^2 / 4) / 2``
over the interior interface vertices, ``[d_s]`` and ``[d_ss]`` the jumps of the first and
second arclength derivatives of the P2 trace of ``d`` (a continuous interior penalty,
:func:`interface_penalty`), in units of the viscous stress. Against the elastic energy,
which carries ``1 / eps``, its weight is ``penalty eps^2``: it vanishes in the stiff limit
faster than the ``O(eps^2)`` departure from the one-way level, vanishes for smooth ``d``
as ``h -> 0`` (like ``h^5``), and damps the mesh-scale interface patterns that folded the
discrete branch at finite ``eps`` (docs/research.md, "What ends the branch?").

Coupling without multipliers: the fluid momentum residual at the interface velocity dofs
(the consistent fluid traction) is added to the solid momentum residual at the coinciding
displacement dofs — traction continuity. The axis carries ``d . n = 0``; the inlet and the
outlet carry ``d = 0`` (no data at a point that the mesh motion moves). The wall carries
``d . n = 0``: the mesh slides along it, so that the fluid elements in the particle-wall gap
follow the interface's sliding instead of being sheared across the gap (pinned, they were
crushed at ``alpha = 0.9``). The compressible particle keeps the wall pinned: its pressure
level is physical, and the datum ``p_f = 0`` at ``(0, 1)`` must stay at that point.
Force balance: ``sum_{interface, z} R_v = (2/3) alpha^3 f`` (i.e. ``F_z + f (4/3) pi alpha^3 = 0``).
"""

from __future__ import annotations

import copy
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np
import scipy.sparse as sp
from skfem import Basis, BilinearForm, ElementTriP1, ElementTriP2, asm
from skfem.helpers import ddot, sym_grad

from skfsi.fem.axisym import tr
from skfsi.fem.spaces import COMPONENTS, INTORDER, facet_basis, vector_p2
from skfsi.fsi.interface import axial_unit, interface_penalty, tension_jacobian, tension_residual
from skfsi.fsi.laws import (
    check_law,
    fluid_flux,
    fluid_flux_derivative,
    fluid_state,
    solid_flux,
    solid_flux_derivative,
    solid_state,
)
from skfsi.fsi.options import AleMesh, AleSolid
from skfsi.linalg import ReducedProduct
from skfsi.mesh.tube import (
    AXIS_FLUID,
    AXIS_SOLID,
    FLUID,
    INLET,
    INTERFACE,
    OUTLET,
    SOLID,
    WALL,
    TubeMesh,
)
from skfsi.rheology import poiseuille_profile

__all__ = ["AleSystem", "ale_system", "mesh_stiffness"]


# ----------------------------------------------------------------------------- kernels


# ------------------------------------------------------------------------------ forms
#
# scikit-fem calls a form once per pair of local basis functions; the nonlinear fluxes and
# their tangents are therefore evaluated once per assembly (at the quadrature points) and
# the forms below only contract them with the test and trial functions.

def _unit_increments(like2, like):
    """The five unit increments of a vector field: four gradient entries and ``u_r``."""
    out = []
    for k in range(2):
        for m in range(2):
            g = np.zeros_like(like2)
            g[k, m] = 1.0
            out.append((g, np.zeros_like(like)))
    out.append((np.zeros_like(like2), np.ones_like(like)))
    return out


def _tangent(fn, like2, like):
    """Linear map of ``fn(Grad u, u_r)`` as coefficients: ``[(k, m) entries..., u_r]``."""
    return [fn(g, v) for g, v in _unit_increments(like2, like)]


def _flux_terms(fluxes, vector: bool) -> np.ndarray:
    """The entries of ``fluxes = (A, a_tt, m)`` that pair with a test function's terms
    (:class:`_Terms`): ``A`` and ``a_tt`` for a vector test function, ``m`` for a scalar."""
    A, att, m = fluxes[0], fluxes[1], fluxes[2]
    return np.stack([A[0][0], A[0][1], A[1][0], A[1][1], att]) if vector else m[None]


class _Terms:
    """The shape functions of a cell basis as the terms a flux pairs with, at the
    quadrature points, precomputed for assembly: for a vector P2 basis ``w`` the four
    entries of ``Grad w`` and ``w_r`` (``A : Grad w + a_tt w_r``), for a scalar one ``q``.

    ``linear(fluxes)`` is ``int (A : Grad w + a_tt w_r) dX`` (or ``int m q dX``) for every
    test function; the same as scikit-fem's ``asm`` of that ``LinearForm``, without its
    per-basis-function loop.
    """

    def __init__(self, basis: Basis):
        first = basis.basis[0][0]
        self.vector = np.ndim(first) == 3
        per = []
        for j in range(basis.Nbfun):
            phi = basis.basis[j][0]
            G = phi.grad
            per.append([G[0][0], G[0][1], G[1][0], G[1][1], phi[1]] if self.vector
                       else [np.asarray(phi)])
        self.values = np.ascontiguousarray(np.array(per).transpose(2, 0, 1, 3))  # e, j, term, q
        self.dofs, self.N, self.dx = basis.element_dofs, basis.N, basis.dx

    def interpolate(self, u: np.ndarray) -> np.ndarray:
        """The terms of the field ``u`` (dofs of this basis) at the quadrature points,
        ``[term, element, point]``: ``Grad u`` (its four entries) and ``u_r``, or ``u``."""
        return np.ascontiguousarray(np.einsum("je,ejtq->teq", u[self.dofs], self.values))

    def linear(self, fluxes) -> np.ndarray:
        F = _flux_terms(fluxes, self.vector) * self.dx
        local = np.einsum("beq,ejbq->je", F, self.values)
        return np.bincount(self.dofs.ravel(), local.ravel(), minlength=self.N)


class _Pair:
    """Assembly of the bilinear forms between a trial and a test :class:`_Terms` (same
    cells and quadrature), the sparsity pattern computed once.

    ``bilinear(coefs)``, ``coefs[a]`` the fluxes of the ``a``-th trial term (a tangent of
    :func:`_tangent`, or ``[fluxes]`` per unit scalar trial function), is the matrix of
    ``int sum_a,b C_ab phi_a psi_b dX`` with ``C_ab`` the flux entry of ``coefs[a]`` that
    pairs with the test term ``psi_b``; element matrices by one batched product, summed
    into the CSR pattern by ``bincount``.
    """

    def __init__(self, trial: _Terms, test: _Terms):
        if trial.dx.shape != test.dx.shape:
            raise ValueError("trial and test terms on different cells or quadrature")
        self.trial, self.test = trial, test
        rows = np.broadcast_to(test.dofs[:, None, :], (len(test.dofs), len(trial.dofs),
                                                       test.dofs.shape[1]))
        cols = np.broadcast_to(trial.dofs[None, :, :], rows.shape)
        key = (rows.transpose(2, 0, 1).astype(np.int64) * trial.N
               + cols.transpose(2, 0, 1)).ravel()
        unique, self.slot = np.unique(key, return_inverse=True)
        r, c = np.divmod(unique, trial.N)
        self.indptr = np.searchsorted(r, np.arange(test.N + 1))
        self.indices, self.nnz = c.astype(np.int32), len(unique)

    def bilinear(self, coefs) -> sp.csr_matrix:
        C = np.stack([_flux_terms(c, self.test.vector) for c in coefs]) * self.trial.dx
        B = np.einsum("abeq,ejaq->ebqj", C, self.trial.values, optimize=True)
        ne, nb, nq, nj = B.shape
        Psi = self.test.values.reshape(ne, -1, nb * nq)        # a view: no copy
        K = Psi @ B.reshape(ne, nb * nq, nj)
        data = np.bincount(self.slot, K.ravel(), minlength=self.nnz)
        return sp.csr_matrix((data, self.indices, self.indptr),
                             shape=(self.test.N, self.trial.N))


#: The Jacobian's blocks that depend on the state: ``(row, column, (trial, test), flux
#: tangent)``, the row and column the fields of :meth:`AleSystem.split` (``('ps', 'ps')``
#: only for the compressible solid).
_BLOCKS = (("v", "d", ("dF", "dF"), "fluid d"), ("v", "v", ("dF", "dF"), "fluid v"),
           ("v", "pf", ("pF", "dF"), "fluid p"), ("pf", "d", ("dF", "pF"), "fluid d"),
           ("pf", "v", ("dF", "pF"), "fluid v"), ("d", "d", ("dS", "dS"), "solid d"),
           ("d", "ps", ("pS", "dS"), "solid p"), ("ps", "d", ("dS", "pS"), "solid d"),
           ("ps", "ps", ("pS", "pS"), "solid p"))


def _mesh_form(model: str, nu: float):
    """Planar mesh-motion operator, weighted by the element stiffness ``wf['k']``: linear
    elasticity (Poisson ratio ``nu``) or the vector Laplacian."""
    if model == "harmonic":
        return BilinearForm(lambda u, w, wf: wf["k"] * ddot(u.grad, w.grad))
    lam = 2 * nu / (1 - 2 * nu)   # with 2 mu = 2 (mu = 1)

    def elastic(u, w, wf):
        return wf["k"] * (2 * ddot(sym_grad(u), sym_grad(w)) + lam * tr(u.grad) * tr(w.grad))

    return BilinearForm(elastic)


def mesh_stiffness(basis, exponent: float) -> np.ndarray:
    """Element stiffness ``(A_min / A_e)^exponent`` at the quadrature points: small elements
    (near the particle) are stiff and move almost rigidly, the large ones absorb the strain
    (Jacobian-based stiffening)."""
    area = basis.dx.sum(axis=1)
    k = (area.min() / area) ** exponent
    return np.repeat(k[:, None], basis.dx.shape[1], axis=1)


# ------------------------------------------------------------------------- the system

@dataclass(frozen=True, eq=False)
class AleSystem:
    """Spaces, index sets and constant blocks of the ALE problem at one ``alpha``.

    Full vectors are ``x = (d, v, p_f, p_s, V, lam)`` with ``d``, ``v`` on the whole-mesh
    P2 numbering (``n2`` entries each) and the pressures on the whole-mesh P1 numbering.
    Reduced vectors ``y`` hold the free unknowns: ``x = T y + g``; reduced residuals are
    ``Q R(x)`` (the interface rows of the fluid momentum added to the solid's).
    """

    tube: TubeMesh
    bd: Basis      # displacement on all elements (its numbering; a one-point quadrature)
    bdF: Basis     # displacement / velocity on fluid elements
    bdS: Basis     # displacement on solid elements
    bpF: Basis
    bpS: Basis
    mesh_matrix: sp.csr_matrix   # mesh motion, interface rows removed
    body: np.ndarray
    T: sp.csr_matrix
    Q: sp.csr_matrix
    g: np.ndarray
    index: dict = field(repr=False)
    gamma: float = 0.0
    bI: object = field(default=None, repr=False)   # interface facets, solid-side traces
    penalty: float = 0.0
    penalty_matrix: sp.csr_matrix | None = field(default=None, repr=False)
    bulk: float | None = None     #: the solid's kappa (compressible); None: incompressible
    law: str = "neo-hookean"      #: the solid's constitutive law (:data:`SOLID_LAWS`)
    #: the fluid's viscosity law (:mod:`skfsi.rheology`); None: Newtonian
    viscosity: object = None
    poiseuille: float = 1.0       #: the scale of the inflow

    def with_viscosity(self, viscosity) -> AleSystem:
        """This system with the fluid's law ``viscosity``, its Poiseuille profile the inflow
        and outflow; the operators, index maps and kernels (which the law does not enter)
        shared, not rebuilt."""
        other = copy.copy(self)          # the cached properties come along
        object.__setattr__(other, "viscosity", viscosity)
        object.__setattr__(other, "g", _inflow(self.bd, self.index, self.poiseuille,
                                               viscosity, self.g))
        return other

    @property
    def alpha(self) -> float:
        return self.tube.params.alpha

    @property
    def n2(self) -> int:
        return self.bd.N

    @property
    def n1(self) -> int:
        return self.bpF.N

    @property
    def size(self) -> int:
        return 2 * self.n2 + 2 * self.n1 + 2

    def split(self, x):
        n2, n1 = self.n2, self.n1
        return (x[:n2], x[n2:2 * n2], x[2 * n2:2 * n2 + n1], x[2 * n2 + n1:2 * n2 + 2 * n1],
                x[-2], x[-1])

    @cached_property
    def _kernels(self) -> tuple[dict, dict]:
        """The :class:`_Terms` of the four bases and the :class:`_Pair` (trial, test) of
        each Jacobian block, built on first use."""
        terms = {"dF": _Terms(self.bdF), "pF": _Terms(self.bpF), "dS": _Terms(self.bdS),
                 "pS": _Terms(self.bpS)}
        blocks = (("dF", "dF"), ("pF", "dF"), ("dF", "pF"), ("dS", "dS"), ("pS", "dS"),
                  ("dS", "pS"), ("pS", "pS"))
        return terms, {b: _Pair(terms[b[0]], terms[b[1]]) for b in blocks}

    # -- residual and Jacobian of the full (unreduced) system
    @cached_property
    def _radii(self) -> tuple[np.ndarray, np.ndarray]:
        """The reference radius ``R`` at the quadrature points of the fluid and the solid."""
        return (np.asarray(self.bdF.global_coordinates()[1]),
                np.asarray(self.bdS.global_coordinates()[1]))

    def _states(self, x, eps):
        d, v, pf, ps, _, _ = self.split(x)
        terms, (RF, RS) = self._kernels[0], self._radii

        def grad_and_r(u, basis):
            g = terms[basis].interpolate(u)
            return g[:4].reshape(2, 2, *g.shape[1:]), g[4]

        fluid = fluid_state(*grad_and_r(d, "dF"), *grad_and_r(v, "dF"),
                            terms["pF"].interpolate(pf)[0], RF, self.viscosity)
        solid = solid_state(*grad_and_r(d, "dS"), terms["pS"].interpolate(ps)[0], RS, eps,
                            self.bulk, self.law)
        return fluid, solid

    def residual(self, x: np.ndarray, eps: float, f: float) -> np.ndarray:
        """Full residual ``(R_d, R_v, R_pf, R_ps, R_V, R_lam)``."""
        fluid, solid = self._states(x, eps)
        d, _, _, _, _, lam = self.split(x)
        ff, sf = fluid_flux(fluid), solid_flux(solid)
        terms = self._kernels[0]
        Rv, Rpf = terms["dF"].linear(ff), terms["pF"].linear(ff)
        Rd = terms["dS"].linear(sf) + (lam - f) * self.body + self.mesh_matrix @ d
        if self.gamma:
            Rd += self.gamma * asm(tension_residual, self.bI, d=self.bI.interpolate(d))
        if self.penalty:
            Rd += self.penalty * eps * (self.penalty_matrix @ d)
        Rps = terms["pS"].linear(sf)
        sz = self.index["v_interface_z"]
        RV = Rv[sz].sum() - 2.0 / 3.0 * self.alpha**3 * f
        Rlam = self.body @ d
        return np.concatenate([Rd, Rv, Rpf, Rps, [RV, Rlam]])

    def _blocks(self, x: np.ndarray, eps: float) -> dict:
        """The blocks of the Jacobian that depend on the state, ``{(row, column): matrix}``
        (the fields of :meth:`split`; :data:`_BLOCKS`), each on its :class:`_Pair`'s fixed
        pattern."""
        fluid, solid = self._states(x, eps)
        zero2, zero, Gv = np.zeros_like(fluid["F2"]), np.zeros_like(fluid["J"]), fluid["Gv"]

        def fl(Gd_, dr_, Gv_, vr_, p_):
            return fluid_flux_derivative(fluid, Gv, Gd_, dr_, Gv_, vr_, p_)

        zs2, zs = np.zeros_like(solid["F2"]), np.zeros_like(solid["Ftt"])
        tangents = {
            "fluid d": _tangent(lambda g, v: fl(g, v, zero2, zero, zero), zero2, zero),
            "fluid v": _tangent(lambda g, v: fl(zero2, zero, g, v, zero), zero2, zero),
            "fluid p": [fl(zero2, zero, zero2, zero, np.ones_like(zero))],
            "solid d": _tangent(lambda g, v: solid_flux_derivative(solid, g, v, zs), zs2, zs),
            "solid p": [solid_flux_derivative(solid, zs2, zs, np.ones_like(zs))]}
        pair = self._kernels[1]
        return {(row, col): pair[kernels].bilinear(tangents[tangent])
                for row, col, kernels, tangent in _BLOCKS
                if self.bulk is not None or (row, col) != ("ps", "ps")}

    def jacobian(self, x: np.ndarray, eps: float) -> sp.csr_matrix:
        """Exact Jacobian of :meth:`residual` (full system)."""
        B = self._blocks(x, eps)
        Jvd, Jvv, Jvp = B["v", "d"], B["v", "v"], B["v", "pf"]
        Jpd, Jpv, Jdd, Jdp = B["pf", "d"], B["pf", "v"], B["d", "d"], B["d", "ps"]
        Jsd, Jss = B["ps", "d"], B.get(("ps", "ps"))
        Jdd = Jdd + self.mesh_matrix
        if self.gamma:
            d = self.split(x)[0]
            Jdd = Jdd + self.gamma * asm(tension_jacobian, self.bI, d=self.bI.interpolate(d))
        if self.penalty:
            Jdd = Jdd + self.penalty * eps * self.penalty_matrix
        body = sp.csr_matrix(self.body[:, None])
        sz = self.index["v_interface_z"]
        sel = sp.csr_matrix((np.ones(len(sz)), (np.zeros(len(sz), int), sz)),
                            shape=(1, self.n2))
        JVd, JVv, JVp = sel @ Jvd, sel @ Jvv, sel @ Jvp
        zero_V = sp.csr_matrix((self.n2, 1))   # V enters only through T (interface velocity)
        return sp.bmat([
            [Jdd, None, None, Jdp, zero_V, body],
            [Jvd, Jvv, Jvp, None, None, None],
            [Jpd, Jpv, None, None, None, None],
            [Jsd, None, None, Jss, None, None],
            [JVd, JVv, JVp, None, None, None],
            [body.T, None, None, None, None, None],
        ], format="csr")

    # -- validity of the mesh map
    @staticmethod
    def nodal(u: np.ndarray, nodes: np.ndarray) -> np.ndarray:
        """The ``(z, r)`` components of a vector-P2 field ``u`` (whole-mesh numbering) at
        the P2 nodes ``nodes`` (scalar numbering, any shape): ``u[2 n]``, ``u[2 n + 1]``
        stacked first (the vertices are the nodes ``0 .. nvertices - 1``)."""
        return np.stack([u[2 * nodes], u[2 * nodes + 1]])

    @cached_property
    def _p2_nodes(self) -> tuple[np.ndarray, ...]:
        """The six P2 nodes of every element (scalar-P2 numbering: the vertices, then the
        midpoints of edges 01, 12, 02, where the local basis is nodal), the reference
        gradients of the six local basis functions at them (``grad[node, j, xi]``), the
        reference positions ``X[comp, element, node]``, ``det(dX/dxi)`` there and each
        element's orientation (its sign)."""
        p2 = ElementTriP2()
        xi = np.array([[0.0, 1.0, 0.0, 0.5, 0.5, 0.0], [0.0, 0.0, 1.0, 0.0, 0.5, 0.5]])
        grad = np.stack([np.asarray(p2.lbasis(xi, j)[1]) for j in range(6)])   # j, xi, node
        grad = np.ascontiguousarray(grad.transpose(2, 0, 1))
        nodes = self.bd.element_dofs[::2].T // 2                            # element, node
        X = self.bd.doflocs[:, 2 * nodes]                 # comp, element, node
        ref = _node_jacobian_det(X, grad)
        orient = np.sign(ref[:, :1])
        return nodes, grad, X, ref * orient, orient

    def map_margin(self, y) -> float:
        """A lower bound, over every element, of ``det(dx/dxi)`` of the current map ``x =
        X + d`` relative to the element's largest reference ``det(dX/dxi)``; positive only
        if no element is inverted anywhere (not only at the quadrature points).

        The mesh is isoparametric P2 and ``d`` is P2, so ``x(xi) = sum_j x_j phi_j(xi)``
        and ``dx/dxi`` is linear in ``xi``: ``det(dx/dxi)`` is a quadratic, fixed by its
        values at the vertices and edge midpoints (from the nodal positions alone). Its
        Bernstein coefficients are ``f(v_i)`` and ``2 f(m_ij) - (f(v_i) + f(v_j)) / 2``,
        and their smallest bounds it from below. The current radius ``r = R + d_r``, also
        quadratic, is bounded the same way and must stay ``>= 0`` (the hoop stretch
        ``r / R`` positive); a negative bound for it makes the margin negative too.
        """
        nodes, grad, X, ref, orient = self._p2_nodes
        x = X + self.nodal(self.split(self.full(y))[0], nodes)
        det = _node_jacobian_det(x, grad) * orient

        def bernstein_min(v):
            edges = ((0, 1, 3), (1, 2, 4), (0, 2, 5))
            mids = [2 * v[:, m] - 0.5 * (v[:, i] + v[:, j]) for i, j, m in edges]
            return np.minimum(v[:, :3].min(axis=1), np.min(mids, axis=0))

        margin = float((bernstein_min(det) / ref.max(axis=1)).min())
        r = x[1]
        scale = np.abs(r).max()
        return margin if bernstein_min(r).min() >= -1e-12 * scale else -1.0

    def pressure_level(self, x) -> float:
        """``p_f`` at the wall point ``(0, 1)`` of the current configuration, linear along
        the wall between its vertices. The datum ``p_f = 0`` sits on the wall vertex that
        starts there, which slides with the mesh (the incompressible particle, for which a
        uniform pressure is a null load); subtracting this from both pressures puts the
        datum back at ``(0, 1)``, the rigid level's (0 when the wall is pinned)."""
        d, _, pf, _, _, _ = self.split(x)
        mesh = self.tube.mesh
        wall = np.unique(mesh.facets[:, self.tube.facets(WALL)])
        z = mesh.p[0, wall] + self.nodal(d, wall)[0]
        order = np.argsort(z)
        return float(np.interp(0.0, z[order], pf[self.bpF.nodal_dofs[0, wall]][order]))

    # -- reduced system
    def reduced_residual(self, y, eps, f):
        return self.Q @ self.residual(self.T @ y + self.g, eps, f)

    @cached_property
    def _reduction(self) -> tuple[ReducedProduct, np.ndarray, np.ndarray]:
        """:class:`~skfsi.linalg.ReducedProduct` of ``Q J T`` with one source per entry
        of :data:`_BLOCKS` (the fluid momentum rows at the interface's axial velocity dofs
        also summed into the force balance's row), then the constant blocks (the mesh
        motion and the pinning force's row and column) and the penalty's; and the data of
        those two."""
        off = self.index["offsets"]
        sz = np.zeros(self.n2, bool)
        sz[self.index["v_interface_z"]] = True
        pair, sources = self._kernels[1], []
        for row, col, kernels, _ in _BLOCKS:
            if self.bulk is None and (row, col) == ("ps", "ps"):
                continue
            p = pair[kernels]
            rows = np.repeat(np.arange(len(p.indptr) - 1), np.diff(p.indptr))
            entry = np.arange(p.nnz)
            force = sz[rows] if row == "v" else np.zeros(p.nnz, bool)
            sources.append((np.r_[off[row] + rows, np.full(force.sum(), off["V"])],
                            np.r_[off[col] + p.indices, off[col] + p.indices[force]],
                            np.r_[entry, entry[force]]))
        body = sp.coo_matrix(self.body[:, None])
        constant = sp.bmat([[self.mesh_matrix, body], [body.T, None]]).tocoo()
        lam = np.r_[np.arange(self.n2), off["lam"]]
        penalty = sp.coo_matrix(self.penalty_matrix if self.penalty else (self.n2, self.n2))
        for C, at in ((constant, lam), (penalty, np.arange(self.n2))):
            sources.append((at[C.row], at[C.col], np.arange(C.nnz)))
        return ReducedProduct(self.Q, self.T, sources), constant.data, penalty.data

    def reduced_jacobian(self, y, eps):
        """``Q J T`` at ``x = T y + g`` (CSC) on its fixed pattern
        (:class:`~skfsi.linalg.ReducedProduct`)."""
        x = self.T @ y + self.g
        B = self._blocks(x, eps)
        product, constant, penalty = self._reduction
        K = product.matrix(product.data([B[row, col].data for row, col, _, _ in _BLOCKS
                                         if (row, col) in B]
                                        + [constant, self.penalty * eps * penalty]))
        if self.gamma:
            d = self.split(x)[0]
            rest = sp.csr_matrix((self.size - self.n2,) * 2)
            tension = asm(tension_jacobian, self.bI, d=self.bI.interpolate(d))
            K = (K + self.gamma * (self.Q @ sp.block_diag([tension, rest]) @ self.T)).tocsc()
        return K

    def full(self, y):
        return self.T @ y + self.g


def _node_jacobian_det(x: np.ndarray, grad: np.ndarray) -> np.ndarray:
    """``det(dx/dxi)`` at the six P2 nodes of each element from its nodal positions
    ``x[comp, element, node]`` and the reference gradients ``grad[node, j, xi]``:
    ``[element, node]``."""
    nq, nj, nk = grad.shape
    D = (x @ grad.transpose(1, 0, 2).reshape(nj, nq * nk)).reshape(2, -1, nq, nk)
    return D[0, ..., 0] * D[1, ..., 1] - D[0, ..., 1] * D[1, ..., 0]


def _vec_dofs(basis, tube, names, component=None):
    facets = [tube.facets(n) for n in names]
    dofs = basis.get_dofs(facets)
    return dofs.all() if component is None else dofs.all(COMPONENTS[component])


def ale_system(tube: TubeMesh, mesh: AleMesh = AleMesh(), solid: AleSolid = AleSolid(),
               poiseuille: float = 1.0, stiffening: float = 0.0,
               viscosity=None) -> AleSystem:
    """Build the spaces, constraints (``T``, ``g``), row combination ``Q`` and constant blocks.

    Parameters
    ----------
    tube
        The layered mesh.
    mesh
        The discretisation (:class:`~skfsi.fsi.options.AleMesh`: the mesh motion, and the
        weight of :func:`interface_penalty`, times ``eps`` in units of the viscous stress,
        ``penalty eps^2`` relative to the shear modulus; its ``h`` and ``L`` are the
        tube's).
    solid
        The particle (:class:`~skfsi.fsi.options.AleSolid`: its law, compressibility and
        interfacial tension, in viscous stress times tube radius).
    poiseuille
        Scale of the inflow (0: fluid at rest far away, the body force alone drives the
        particle).
    stiffening
        The exponent of :func:`mesh_stiffness`.
    viscosity
        The fluid's law (:class:`skfsi.rheology.PowerLaw`, ...; the stress ``eta(g2) (G +
        G^T)``, :func:`skfsi.fsi.laws.fluid_state`), its Poiseuille profile
        (:func:`skfsi.rheology.poiseuille_profile`) the inflow and outflow; ``None``: the
        Newtonian fluid, ``1 - r^2``.
    """
    mesh_model, mesh_nu, penalty = mesh.mesh_model, mesh.mesh_nu, mesh.penalty
    gamma, law, bulk = solid.gamma, solid.law, solid.bulk
    check_law(law, bulk)
    if not np.isfinite(stiffening):
        raise ValueError(f"mesh stiffening exponent must be finite, got {stiffening!r}")
    mesh = tube.mesh
    fl, so = tube.elements(FLUID), tube.elements(SOLID)
    bd = Basis(mesh, vector_p2(), intorder=0)   # numbering only: one point per element
    bdF = Basis(mesh, vector_p2(), elements=fl, intorder=INTORDER)
    bdS = Basis(mesh, vector_p2(), elements=so, intorder=INTORDER)
    bpF = bdF.with_element(ElementTriP1())
    bpS = bdS.with_element(ElementTriP1())
    n2, n1 = bd.N, bpF.N
    size = 2 * n2 + 2 * n1 + 2
    off = {"d": 0, "v": n2, "pf": 2 * n2, "ps": 2 * n2 + n1, "V": size - 2, "lam": size - 1}

    # displacement: normal component fixed on the axis; inlet and outlet pinned (both
    # components), so that the Poiseuille data given there at the reference radius are the
    # data at the current radius and the flux does not depend on L; the wall's normal
    # component fixed, its tangential one free (the incompressible particle: a uniform
    # pressure shift is a null load, so the datum may move with the mesh). The compressible
    # particle's wall is pinned, so that the wall point (0, 1) where p_f = 0 stays there
    # (the datum is the rigid level's) in a mesh without a kink: with the wall sliding and
    # that one point held, the mesh kinked there and the pressure at the kink, the datum,
    # was off the smooth field by O(eps) (0.22 eps at alpha = 0.6 under f = 10), which
    # squeezes a compressible particle (V2 off by 33 % at nu = 0.4; docs/compressible.md)
    d_fixed = np.unique(np.concatenate([
        _vec_dofs(bd, tube, (AXIS_FLUID, AXIS_SOLID), "r"),
        _vec_dofs(bd, tube, (INLET, OUTLET)),
        _vec_dofs(bd, tube, (WALL,), None if bulk is not None else "r")]))
    d_free = np.setdiff1d(np.arange(n2), d_fixed)
    d_interface = _vec_dofs(bd, tube, (INTERFACE,))
    # velocity: Dirichlet on inlet, outlet, wall, interface; v_r = 0 on the axis
    v_fluid = np.unique(bdF.element_dofs)
    v_fixed = np.unique(np.concatenate([
        _vec_dofs(bd, tube, (INLET, OUTLET, WALL, INTERFACE)),
        _vec_dofs(bd, tube, (AXIS_FLUID,), "r")]))
    v_free = np.setdiff1d(v_fluid, v_fixed)
    v_iz = _vec_dofs(bd, tube, (INTERFACE,), "z")
    pf_all = np.unique(bpF.element_dofs)
    pf_free = pf_all[pf_all != bpF.nodal_dofs[0, tube.pressure_pin_node]]
    ps_all = np.unique(bpS.element_dofs)

    cols = [off["d"] + d_free, off["v"] + v_free, off["pf"] + pf_free, off["ps"] + ps_all]
    ncols = sum(len(c) for c in cols) + 2
    rows, cidx, vals = [], [], []
    k = 0
    for c in cols:
        rows.append(c)
        cidx.append(np.arange(k, k + len(c)))
        vals.append(np.ones(len(c)))
        k += len(c)
    rows += [off["v"] + v_iz, [off["V"]], [off["lam"]]]
    cidx += [np.full(len(v_iz), k), [k], [k + 1]]
    vals += [np.ones(len(v_iz)), [1.0], [1.0]]
    T = sp.csr_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cidx))),
                      shape=(size, ncols))
    # Q: reduced rows = free d rows (+ fluid momentum rows at interface nodes), free v rows,
    # free p_f rows, p_s rows, V row, lam row
    qr, qc = [], []
    k = 0
    for c in cols:
        qr.append(np.arange(k, k + len(c)))
        qc.append(c)
        k += len(c)
    pos = {int(dof): i for i, dof in enumerate(d_free)}
    inter = [dof for dof in d_interface if int(dof) in pos]
    qr.append(np.array([pos[int(dof)] for dof in inter]))
    qc.append(off["v"] + np.array(inter))
    qr += [[k], [k + 1]]
    qc += [[off["V"]], [off["lam"]]]
    Q = sp.csr_matrix((np.ones(sum(len(r) for r in qr)), (np.concatenate(qr),
                       np.concatenate(qc))), shape=(ncols, size))
    inflow = off["v"] + np.concatenate([_vec_dofs(bd, tube, (name,), "z")
                                        for name in (INLET, OUTLET)])
    # the mesh-motion rows at the interface are dropped: those dofs carry the solid equation
    keep = np.ones(n2)
    keep[d_interface] = 0.0
    mesh_matrix = (sp.diags(keep) @ asm(_mesh_form(mesh_model, mesh_nu), bdF,
                                         k=mesh_stiffness(bdF, stiffening))).tocsr()
    body = asm(axial_unit, bdS)
    index = dict(d_interface=d_interface, v_interface_z=v_iz, d_free=d_free, v_free=v_free,
                 pf_free=pf_free, ps=ps_all, offsets=off, inflow=inflow)
    g = _inflow(bd, index, poiseuille, viscosity, np.zeros(size))
    bI = facet_basis(tube, INTERFACE, so) if gamma else None
    return AleSystem(tube, bd, bdF, bdS, bpF, bpS, mesh_matrix, body, T, Q, g, index,
                     float(gamma), bI, float(penalty),
                     interface_penalty(tube, bd) if penalty else None,
                     None if bulk is None else float(bulk), law, viscosity, float(poiseuille))


def _inflow(bd, index, poiseuille, viscosity, g):
    """``g`` with the Poiseuille profile of ``viscosity`` (``1 - r^2`` for ``None``) times
    ``poiseuille`` on the inlet's and outlet's axial velocity dofs ``index['inflow']``."""
    g = g.copy()
    dofs = index["inflow"]
    r = bd.doflocs[1, dofs - index["offsets"]["v"]]
    g[dofs] = poiseuille * (1.0 - r**2 if viscosity is None else
                            poiseuille_profile(viscosity.flow_index, r))
    return g

