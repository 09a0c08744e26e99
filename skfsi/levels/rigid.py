"""Leading-order fluid problem: Stokes flow past a rigid sphere on the tube axis.

Weak form (lab frame, Taylor-Hood P2-P1 on the fluid region, weight ``r``): find
``(v, p)`` with the Dirichlet data below such that for all test functions ``(w, q)``
vanishing where ``v`` is prescribed

::

    int 2 e(v) : e(w) r dA - int p div w r dA = 0,
    - int q div v r dA = 0.

Dirichlet data: ``v = (1 - r^2) e_z`` on inlet and outlet (or zero), ``v = 0`` on the
wall, ``v = V e_z`` on the sphere, ``v_r = 0`` on the axis; the pressure is pinned,
``p = 0`` at the wall point ``(z, r) = (0, 1)``.

The drag is the reaction: with ``R(v, p)`` the residual vector of the momentum equation
(test functions unrestricted on the sphere), the force of the fluid on the particle is
``F_z = -2 pi sum_{i in sphere, z} R_i`` (the fluid's outward normal points into the
particle). By linearity ``F_z = 6 pi alpha (D - V K)``: one factorisation serves the two
unit problems, the sphere held fixed in Poiseuille flow (``D``) and the sphere translating
at unit speed through fluid at rest (``K``).
"""

from __future__ import annotations

import time
from dataclasses import asdict, dataclass, field, replace

import numpy as np
import scipy.sparse as sp
from skfem import asm

from skfsi.checks import check_finite
from skfsi.continuation import NewtonOptions, ProblemBase, newton
from skfsi.fem import forms
from skfsi.fem.axisym import TWO_PI, strain_inner
from skfsi.fem.spaces import MixedSpaces, fluid_spaces
from skfsi.linalg import factorize
from skfsi.mesh.params import FAR_RESOLVED, MeshParams
from skfsi.mesh.tube import AXIS_FLUID, INLET, INTERFACE, OUTLET, WALL, TubeMesh, build_mesh
from skfsi.results import WallFactors, velocity_from_factors
from skfsi.rheology import PowerLaw, index_path, law_of, poiseuille_profile

__all__ = ["FlowOperator", "RigidFlowResult", "RigidResult", "StokesOperator", "flow_operator",
           "flow_speed", "free_particle", "poiseuille_data", "rigid_sphere", "stokes_operator",
           "translation_data"]


@dataclass(frozen=True, eq=False)
class StokesOperator:
    """The assembled Stokes matrix on the fluid spaces, with a cached factorisation.

    ``matrix`` acts on stacked ``(v, p)`` vectors of length ``spaces.N``; its rows at
    velocity dofs are the momentum residual ``int sigma : grad w r`` and at pressure dofs
    the mass residual.
    """

    spaces: MixedSpaces
    matrix: sp.csr_matrix
    solver: str = "superlu"
    _lu: dict = field(default_factory=dict, repr=False)

    def residual(self, x: np.ndarray) -> np.ndarray:
        """Residual ``matrix @ x`` (there is no body force in the fluid)."""
        return self.matrix @ x

    def drag(self, x: np.ndarray) -> float:
        """Axial force ``F_z`` of the fluid on the particle, by the reaction method."""
        sz = self.spaces.velocity_dofs(INTERFACE, "z")
        return -TWO_PI * float(self.residual(x)[sz].sum())

    def solve(self, data: list[np.ndarray]) -> list[np.ndarray]:
        """Solve once per Dirichlet data vector; the factorisation is made once and kept.

        Each ``data`` vector gives the values at the prescribed dofs (inlet, outlet, wall,
        sphere, the radial velocity on the axis and the pressure pin); the rest of it is
        ignored.
        """
        if "free" not in self._lu:
            D = _dirichlet(self.spaces)
            free = np.setdiff1d(self.spaces.active, D)
            self._lu.update(D=D, free=free,
                            solve=factorize(self.matrix[free][:, free], self.solver),
                            coupling=self.matrix[free])
        D, free = self._lu["D"], self._lu["free"]
        G = np.zeros((self.spaces.N, len(data)))
        G[D] = np.column_stack(data)[D]
        X = G.copy()
        X[free] = self._lu["solve"](-(self._lu["coupling"] @ G)).reshape(len(free), -1)
        return [X[:, k] for k in range(X.shape[1])]


def stokes_operator(spaces: MixedSpaces, solver: str = "superlu") -> StokesOperator:
    """Assemble ``[[A, B^T], [B, 0]]`` with ``A`` from :func:`forms.viscous`, ``B`` from
    :func:`forms.divergence`."""
    A = asm(forms.viscous, spaces.u)
    B = asm(forms.divergence, spaces.u, spaces.p)
    return StokesOperator(spaces, sp.bmat([[A, B.T], [B, None]], format="csr"), solver)


def _dirichlet(spaces: MixedSpaces, sphere_z: bool = True) -> np.ndarray:
    """Stacked indices of the prescribed dofs (the sphere's axial dofs optional)."""
    parts = [spaces.velocity_dofs(name) for name in (INLET, OUTLET, WALL)]
    parts.append(spaces.velocity_dofs(AXIS_FLUID, "r"))
    parts.append(spaces.velocity_dofs(INTERFACE, "r"))
    if sphere_z:
        parts.append(spaces.velocity_dofs(INTERFACE, "z"))
    parts.append([spaces.pressure_pin])
    return np.unique(np.concatenate(parts))


def poiseuille_data(spaces: MixedSpaces, n: float = 1.0) -> np.ndarray:
    """Stacked vector with ``v = (1 - r^2) e_z`` at the inlet and outlet dofs, zero elsewhere;
    for a power law of index ``n`` the profile ``1 - r^((n + 1) / n)``
    (:func:`skfsi.rheology.poiseuille_profile`)."""
    x = np.zeros(spaces.N)
    for name in (INLET, OUTLET):
        dofs = spaces.velocity_dofs(name, "z")
        r = spaces.u.doflocs[1, dofs]
        x[dofs] = 1.0 - r**2 if n == 1 else poiseuille_profile(n, r)
    return x


def translation_data(spaces: MixedSpaces) -> np.ndarray:
    """Stacked vector with ``v = e_z`` at the sphere's axial dofs, zero elsewhere."""
    x = np.zeros(spaces.N)
    x[spaces.velocity_dofs(INTERFACE, "z")] = 1.0
    return x


class _FlowFields:
    """The velocity and pressure of a rigid-sphere result's ``state(V)`` on its ``spaces``."""

    def velocity(self, frame: str = "lab", V: float | None = None) -> np.ndarray:
        """Velocity dof vector in the ``'lab'`` or ``'particle'`` frame (zero outside the fluid)."""
        V = self.V0 if V is None else V
        v = self.spaces.split(self.state(V))[0].copy()
        if frame == "particle":
            v[self.spaces.component_dofs("z")] -= V
        elif frame != "lab":
            raise ValueError(f"frame must be 'lab' or 'particle', got {frame!r}")
        return v

    def pressure(self, V: float | None = None) -> np.ndarray:
        """Pressure dof vector (the same in both frames; zero at the wall point ``(0, 1)``)."""
        return self.spaces.split(self.state(V))[1]


@dataclass(frozen=True, eq=False)
class RigidResult(_FlowFields, WallFactors):
    """Rigid sphere in the tube by finite elements: the scalars of :class:`WallFactors`
    plus the two unit flows.

    Attributes
    ----------
    mesh, timings
        Mesh parameters and the time split (mesh, assembly, solve).
    operator
        The Stokes operator (spaces, matrix, factorisation).
    x_poiseuille, x_translate
        Stacked ``(v, p)`` lab-frame solutions for the sphere held fixed in Poiseuille
        flow and for the sphere translating at unit speed through fluid at rest.
    """

    mesh: MeshParams | None = None
    timings: dict = field(default_factory=dict)
    operator: StokesOperator | None = field(default=None, repr=False, compare=False)
    x_poiseuille: np.ndarray | None = field(default=None, repr=False)
    x_translate: np.ndarray | None = field(default=None, repr=False)

    METHOD = "fem"

    @property
    def spaces(self) -> MixedSpaces:
        return self.operator.spaces

    def state(self, V: float | None = None) -> np.ndarray:
        """Lab-frame ``(v, p)``: the sphere moving at ``V`` (default ``V0``) in Poiseuille flow."""
        V = self.V0 if V is None else V
        return self.x_poiseuille + V * self.x_translate

    def drag(self, V: float | None = None) -> float:
        """Axial fluid force on the sphere moving at ``V``; at ``V0`` it balances the body
        force, ``-f (4/3) pi alpha^3``."""
        return self.operator.drag(self.state(V))

    def report(self) -> str:
        """The wall factors, the velocities, the mesh and the timings."""
        t = self.timings
        return (f"alpha = {self.alpha:g}   f = {self.f:g}\n"
                f"D     = {self.D:.8f}\nK     = {self.K:.8f}\n"
                f"V_hat = {self.V_hat:.8f}   (D/K, force-free in Poiseuille flow)\n"
                f"V_til = {self.V_tilde:.8f}   (2 alpha^2 f / 9K, sedimentation)\n"
                f"V0    = {self.V0:.8f}\n"
                f"mesh h = {self.mesh.h:g}, L = {self.mesh.L:g}, {self.ndofs} unknowns\n"
                f"time  = {self.seconds:.2f} s (mesh {t['mesh']:.2f}, assembly "
                f"{t['assembly']:.2f}, solve {t['solve']:.2f})")

    def summary(self) -> dict:
        """Scalars as a JSON-ready dictionary, with the mesh size and time split."""
        return {**super().summary(), "h": self.mesh.h, "L": self.mesh.L}

    @classmethod
    def _restore(cls, values: dict) -> RigidResult:
        """The operator rebuilt on the saved mesh parameters (or read from the mesh cache)."""
        return cls(**values, operator=stokes_operator(_saved_spaces(values, "x_poiseuille")))


def _saved_spaces(values: dict, field_name: str) -> MixedSpaces:
    """The fluid spaces of a saved result, rebuilt on its mesh parameters (or read from the
    mesh cache) and checked against the length of its saved field ``field_name``."""
    spaces = fluid_spaces(build_mesh(values["mesh"]))
    if spaces.N != len(values[field_name]):
        raise ValueError("the rebuilt mesh does not match the saved fields")
    return spaces


def rigid_sphere(alpha: float, f: float = 0.0, h: float | None = None, L: float | None = None,
                 solver: str = "superlu", tube: TubeMesh | None = None,
                 verbose: bool = False, medium=None) -> RigidResult | RigidFlowResult:
    """Solve the rigid-sphere problem and return the wall-correction factors and velocity.

    Parameters
    ----------
    alpha
        Sphere radius over tube radius, in (0, 1).
    f
        Axial body-force density on the particle.
    h, L
        Near-region element size and tube half-length (defaults of :class:`MeshParams`).
    solver
        ``'superlu'`` (SciPy, default) or ``'pardiso'`` (pypardiso).
    tube
        A mesh to reuse instead of building one from ``alpha, h, L``.
    verbose
        Print the mesh and solver timings.
    medium
        The fluid (:func:`skfsi.rheology.law_of`): ``None`` or a Newtonian one (this linear
        problem, superposed), or a power law: the nonlinear problem of
        :class:`FlowOperator`, solved for each drive (:class:`RigidFlowResult`), on a mesh
        whose far field is capped at :data:`~skfsi.mesh.params.FAR_RESOLVED` ``h``.
    """
    t0 = time.perf_counter()
    f = check_finite("f (body force)", f)
    law = law_of(medium)
    if tube is None:
        kw = {k: v for k, v in (("h", h), ("L", L)) if v is not None}
        far = None if law is None else FAR_RESOLVED
        tube = build_mesh(MeshParams(alpha, **kw, far=far), verbose=verbose)
    alpha = tube.params.alpha
    t1 = time.perf_counter()
    if law is not None:
        return _rigid_flow(tube, f, law, t0, t1)
    spaces = fluid_spaces(tube)
    op = stokes_operator(spaces, solver)
    t2 = time.perf_counter()
    xp, xt = op.solve([poiseuille_data(spaces), translation_data(spaces)])
    D = op.drag(xp) / (6.0 * np.pi * alpha)
    K = -op.drag(xt) / (6.0 * np.pi * alpha)
    t3 = time.perf_counter()
    if not (np.isfinite(D) and np.isfinite(K) and K > 0):
        raise ValueError(f"rigid-sphere solve failed at alpha={alpha}: D={D}, K={K}")
    V_hat, V_tilde = velocity_from_factors(D, K, alpha, f)
    timings = {"mesh": t1 - t0, "assembly": t2 - t1, "solve": t3 - t2}
    return RigidResult(alpha=alpha, f=f, D=D, K=K, V_hat=V_hat, V_tilde=V_tilde,
                       V0=V_hat + V_tilde, ndofs=len(spaces.active) - len(_dirichlet(spaces)),
                       seconds=t3 - t0, mesh=tube.params, timings=timings, operator=op,
                       x_poiseuille=xp, x_translate=xt)


def free_particle(op: StokesOperator, f: float = 0.0) -> tuple[float, np.ndarray]:
    """Solve for the force-free velocity ``V`` in one system, ``V`` an extra unknown.

    The sphere's axial velocity dofs all equal ``V``: ``v = v_free + V e_S`` with ``e_S``
    one at those dofs. Testing the momentum equation with ``e_S`` gives the force balance

    ::

        sum_{i in sphere, z} R_i(v, p) = (2/3) alpha^3 f    (i.e. F_z + f (4/3) pi alpha^3 = 0),

    appended as the last row. The system stays symmetric. Returns ``V`` and the lab-frame
    ``(v, p)``.

    Parameters
    ----------
    op
        The assembled rigid-sphere operator (:class:`StokesOperator`) of a mesh.
    f
        Axial body-force density on the particle.
    """
    spaces = op.spaces
    alpha = spaces.tube.params.alpha
    D = _dirichlet(spaces, sphere_z=False)
    sz = spaces.velocity_dofs(INTERFACE, "z")
    free = np.setdiff1d(spaces.active, np.union1d(D, sz))
    K = op.matrix
    e = np.zeros(spaces.N)
    e[sz] = 1.0
    Ke = K @ e
    g = poiseuille_data(spaces)
    Kg = K @ g
    A = sp.bmat([[K[free][:, free], Ke[free][:, None]],
                 [Ke[free][None, :], np.array([[e @ Ke]])]], format="csc")
    rhs = np.concatenate([-Kg[free], [-(e @ Kg) + 2.0 / 3.0 * alpha**3 * f]])
    y = factorize(A, op.solver)(rhs)
    V = float(y[-1])
    x = g + V * e
    x[free] = y[:-1]
    return V, x


@dataclass(frozen=True, eq=False)
class FlowOperator:
    """The generalized Newtonian Stokes operator on the fluid spaces: the residual

    ::

        R_w(v, p) = int 2 eta(g2) e(v) : e(w) r dA - int p div w r dA,
        R_q(v)    = - int q div v r dA,

    ``g2 = 2 e(v) : e(v)`` the squared shear rate (hoop term included), ``eta`` the law of
    :mod:`skfsi.rheology`, and its exact Jacobian (:func:`forms.viscous_weighted` plus
    :func:`forms.viscous_law_tangent`). It has :class:`StokesOperator`'s ``residual`` and
    ``drag``: the reaction drag is ``F_z = -2 pi sum_{i in sphere, z} R_i``.
    """

    spaces: MixedSpaces
    law: PowerLaw
    coupling: sp.csr_matrix
    radius: np.ndarray

    def with_index(self, n: float) -> FlowOperator:
        """The same operator with the law's flow index ``n``."""
        return replace(self, law=replace(self.law, flow_index=n))

    def _fields(self, x):
        v = self.spaces.split(x)[0]
        U = self.spaces.u.interpolate(v)
        g2 = 2.0 * strain_inner(U, U, self.radius)
        return v, U, g2

    def residual(self, x: np.ndarray) -> np.ndarray:
        """``(R_w, R_q)`` at the stacked state ``x``."""
        v, U, g2 = self._fields(x)
        p = self.spaces.split(x)[1]
        Rw = asm(forms.viscous_law, self.spaces.u, U=U, eta=self.law.viscosity(g2))
        return np.concatenate([Rw + self.coupling.T @ p, self.coupling @ v])

    def jacobian(self, x: np.ndarray) -> sp.csr_matrix:
        """``dR/dx`` at ``x``, symmetric."""
        _, U, g2 = self._fields(x)
        A = (asm(forms.viscous_weighted, self.spaces.u, eta=self.law.viscosity(g2))
             + asm(forms.viscous_law_tangent, self.spaces.u, U=U,
                   deta=self.law.dviscosity(g2)))
        return sp.bmat([[A, self.coupling.T], [self.coupling, None]], format="csr")

    def drag(self, x: np.ndarray) -> float:
        """Axial force ``F_z`` of the fluid on the particle, by the reaction method."""
        sz = self.spaces.velocity_dofs(INTERFACE, "z")
        return -TWO_PI * float(self.residual(x)[sz].sum())


def flow_operator(spaces: MixedSpaces, law: PowerLaw) -> FlowOperator:
    """The :class:`FlowOperator` of ``law`` on ``spaces`` (the divergence block assembled
    once)."""
    B = asm(forms.divergence, spaces.u, spaces.p).tocsr()
    return FlowOperator(spaces, law, B, np.asarray(spaces.u.global_coordinates())[1])


class _RigidFlow(ProblemBase):
    """The flow past the rigid sphere as a nonlinear problem in the flow index ``n`` (the
    continuation parameter of :func:`newton`): inflow ``poiseuille`` times the profile of
    index ``n``, the sphere at the speed ``V``, or free (``V=None``) with the force balance
    ``sum_{i in sphere, z} R_i = (2/3) alpha^3 f`` as the last equation and ``V`` the last
    unknown (:func:`free_particle`'s bordered system)."""

    def __init__(self, op: FlowOperator, poiseuille: float, V: float | None, f: float = 0.0):
        spaces = op.spaces
        self.op, self.poiseuille, self.V, self.f = op, poiseuille, V, f
        self.e = translation_data(spaces)
        prescribed = _dirichlet(spaces, sphere_z=V is not None)
        self.free = np.setdiff1d(spaces.active, np.union1d(
            prescribed, [] if V is not None else np.flatnonzero(self.e)))
        self.force = 2.0 / 3.0 * spaces.tube.params.alpha**3 * f

    @property
    def size(self) -> int:
        return len(self.free) + (self.V is None)

    def state(self, y: np.ndarray, n: float) -> np.ndarray:
        """The stacked ``(v, p)`` of the unknowns ``y`` at the index ``n``."""
        V = y[-1] if self.V is None else self.V
        x = self.poiseuille * poiseuille_data(self.op.spaces, n) + V * self.e
        x[self.free] = y[: len(self.free)]
        return x

    def residual(self, y, n):
        R = self.op.with_index(n).residual(self.state(y, n))
        if self.V is not None:
            return R[self.free]
        return np.concatenate([R[self.free], [self.e @ R - self.force]])

    def jacobian(self, y, n):
        J = self.op.with_index(n).jacobian(self.state(y, n)).tocsc()
        Jf = J[self.free]
        if self.V is not None:
            return Jf[:, self.free]
        Je = J @ self.e
        eJ = J.T @ self.e
        return sp.bmat([[Jf[:, self.free], Je[self.free][:, None]],
                        [eJ[self.free][None, :], np.array([[self.e @ Je]])]], format="csc")

    def eps_derivative(self, y, n, R=None):
        raise NotImplementedError("the rigid flow is solved at each index, not marched")

    def solve(self, options: NewtonOptions) -> np.ndarray:
        """Newton at each index of :func:`skfsi.rheology.index_path` from rest; the stacked
        state at the law's index."""
        y = np.zeros(self.size)
        for n in index_path(self.op.law.flow_index):
            sol = newton(self, y, n, options)
            if not sol.converged:
                raise ValueError(f"the rigid-sphere flow at flow index {n:g} did not converge "
                                 f"({sol.reason}, residual {sol.residuals[-1]:.2e})")
            y = sol.y
        return self.state(y, self.op.law.flow_index)


@dataclass(frozen=True, eq=False)
class RigidFlowResult(_FlowFields, WallFactors):
    """The rigid sphere in a power-law fluid (:class:`FlowOperator`): no superposition, so
    each velocity is a root of the force balance of its own nonlinear solve.

    Attributes
    ----------
    D
        The drag on the sphere held fixed in the power-law Poiseuille flow, over
        ``6 pi alpha``.
    K
        The drag on the sphere moving at unit speed through the fluid at rest, over
        ``-6 pi alpha``: at the speed ``V`` it is ``-6 pi alpha K V^n`` (the power law is
        homogeneous of degree ``n`` in the velocity; the regularisation breaks that at
        ``O(delta^2)``).
    V_hat, V_tilde, V0
        The force-free speed in the Poiseuille flow; the settling speed in the fluid at rest,
        ``sign(f) (2 alpha^2 |f| / (9 K))^(1/n)``; the speed under both drives, a root of
        its own (``V0 != V_hat + V_tilde`` unless ``n = 1``).
    medium
        The law (``flow_index``, ``delta``).
    mesh, timings
        Mesh parameters and the time split (mesh, solve).
    operator
        The :class:`FlowOperator`.
    x
        Stacked lab-frame ``(v, p)`` of the sphere at ``V0``.
    """

    medium: dict = field(default_factory=dict)
    mesh: MeshParams | None = None
    timings: dict = field(default_factory=dict)
    operator: FlowOperator | None = field(default=None, repr=False, compare=False)
    x: np.ndarray | None = field(default=None, repr=False)

    METHOD = "fem"

    @property
    def spaces(self) -> MixedSpaces:
        return self.operator.spaces

    def state(self, V: float | None = None) -> np.ndarray:
        """Lab-frame ``(v, p)`` at ``V0`` (the only speed solved for)."""
        if V is not None and V != self.V0:
            raise ValueError("a power-law flow is solved at V0 only: no superposition")
        return self.x

    def drag(self, V: float | None = None) -> float:
        """Axial fluid force on the sphere at ``V0``: ``-f (4/3) pi alpha^3``."""
        return self.operator.drag(self.state(V))

    def report(self) -> str:
        """The drag factors, the velocities, the law, the mesh and the timings."""
        return (f"alpha = {self.alpha:g}   f = {self.f:g}   power law n = "
                f"{self.medium['flow_index']:g} (delta = {self.medium['delta']:g})\n"
                f"D     = {self.D:.8f}   (held fixed in the flow)\n"
                f"K     = {self.K:.8f}   (unit speed through fluid at rest)\n"
                f"V_hat = {self.V_hat:.8f}   (force-free in Poiseuille flow)\n"
                f"V_til = {self.V_tilde:.8f}   (sedimentation, (2 alpha^2 f / 9K)^(1/n))\n"
                f"V0    = {self.V0:.8f}   (both drives, a root of its own)\n"
                f"mesh h = {self.mesh.h:g}, L = {self.mesh.L:g}, {self.ndofs} unknowns\n"
                f"time  = {self.seconds:.2f} s")

    def summary(self) -> dict:
        """Scalars as a JSON-ready dictionary, with the law, the mesh size and time."""
        return {**super().summary(), "h": self.mesh.h, "L": self.mesh.L}

    @classmethod
    def _restore(cls, values: dict) -> RigidFlowResult:
        """The operator rebuilt on the saved mesh parameters (or read from the mesh cache)."""
        return cls(**values, operator=flow_operator(_saved_spaces(values, "x"),
                                                    PowerLaw(**values["medium"])))


#: Newton for the rigid power-law flow: the default tolerance, more iterations (a step in
#: the flow index from the previous one's state takes up to about ten near ``n = 0.5``).
RIGID_NEWTON = NewtonOptions(max_iter=30)


def _rigid_flow(tube: TubeMesh, f: float, law: PowerLaw, t0: float, t1: float):
    """:func:`rigid_sphere` for a power law: the held sphere (``D``), unit translation
    through the fluid at rest (``K``), the free particle (``V0``; and ``V_hat`` at
    ``f = 0`` when ``f != 0``)."""
    alpha, n = tube.params.alpha, law.flow_index
    op = flow_operator(fluid_spaces(tube), law)
    D = op.drag(_RigidFlow(op, 1.0, 0.0).solve(RIGID_NEWTON)) / (6.0 * np.pi * alpha)
    K = -op.drag(_RigidFlow(op, 0.0, 1.0).solve(RIGID_NEWTON)) / (6.0 * np.pi * alpha)
    free = _RigidFlow(op, 1.0, None, f)
    x = free.solve(RIGID_NEWTON)
    V0 = float(x[free.e > 0][0])
    V_hat = V0 if f == 0 else float(_RigidFlow(op, 1.0, None).solve(RIGID_NEWTON)[free.e > 0][0])
    if not (np.isfinite(D) and np.isfinite(K) and K > 0):
        raise ValueError(f"rigid-sphere solve failed at alpha={alpha}: D={D}, K={K}")
    V_tilde = float(np.sign(f) * (2.0 * alpha**2 * abs(f) / (9.0 * K)) ** (1.0 / n))
    t2 = time.perf_counter()
    return RigidFlowResult(alpha=alpha, f=f, D=D, K=K, V_hat=V_hat, V_tilde=V_tilde, V0=V0,
                           ndofs=free.size, seconds=t2 - t0, medium=asdict(law),
                           mesh=tube.params, timings={"mesh": t1 - t0, "solve": t2 - t1},
                           operator=op, x=x)


def flow_speed(alpha: float, law: PowerLaw, f: float = 0.0, poiseuille: float = 1.0,
               h: float | None = None) -> float:
    """The free particle's speed in the power law ``law`` under the body force ``f`` and
    ``poiseuille`` times the flow: the root of its force balance (one solve of
    :class:`FlowOperator`'s bordered system, on the mesh :func:`rigid_sphere` uses).

    Parameters
    ----------
    alpha
        Particle radius over tube radius.
    law
        The :class:`skfsi.rheology.PowerLaw`.
    f, poiseuille
        The drives.
    h
        Near-region element size (``None``: the default).
    """
    kw = {} if h is None else {"h": h}
    tube = build_mesh(MeshParams(alpha, **kw, far=FAR_RESOLVED))
    problem = _RigidFlow(flow_operator(fluid_spaces(tube), law), poiseuille, None,
                         check_finite("f (body force)", f))
    return float(problem.solve(RIGID_NEWTON)[problem.e > 0][0])
