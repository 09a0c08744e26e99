"""One-way coupled leading order: the rigid-sphere traction deforms the particle.

At leading order in ``eps`` everything is linear in the two drives, so each ``alpha``
costs two fluid solves (one factorisation, :mod:`skfsi.levels.rigid`) and two solid solves (one
factorisation, :mod:`skfsi.levels.elasticity`):

- drive P: Poiseuille flow, ``f = 0``, the particle force-free at ``V = V_hat``;
- drive B: unit body force ``f = 1`` in fluid at rest, ``V = 2 alpha^2 / (9 K)``.

For any ``f`` the displacement is ``u0 = u_P + f u_B`` and the shape
``r_s(theta) = alpha + eps u0_r(alpha, theta)``. The first-order flow moves the no-slip
condition from the deformed surface to the sphere: in the particle frame
``v1 = -(u0 . grad) v0`` on ``r = alpha`` and ``v1 = -V1 e_z`` far away; its force
balance gives ``V1`` (zero by symmetry).
"""

from __future__ import annotations

import json
import warnings
from dataclasses import dataclass, field, fields

import numpy as np

from skfsi.checks import check_finite
from skfsi.contour import ContourMeasures, outline, shape_summary, surface_measures
from skfsi.fem import post
from skfsi.fem.spaces import solid_spaces
from skfsi.levels.accuracy import ONE_WAY_SHAPE_TOL, strain_bound
from skfsi.levels.elasticity import SolidOperator, StressField, solid_operator, stress
from skfsi.levels.rigid import RigidResult, rigid_sphere
from skfsi.mesh.params import FAR_RESOLVED, MeshParams
from skfsi.mesh.tube import TubeMesh, build_mesh
from skfsi.results import Result, package_version, velocity_from_factors
from skfsi.rheology import law_of

__all__ = ["FirstOrderFlow", "LeadingOrder", "OneWayResult", "PhaseDiagram", "SmallStrainWarning",
           "check_eps", "first_order_flow", "leading_order", "one_way", "one_way_series",
           "phase_diagram",
           "phase_diagram_series"]

#: The one-way shape's estimated error is the leading-order strain ``eps max|u0| / alpha``
#: (:mod:`skfsi.levels.accuracy`); above this the level warns (a shape off by a quarter).
SMALL_STRAIN_LIMIT = strain_bound("rigid", ONE_WAY_SHAPE_TOL)


class SmallStrainWarning(UserWarning):
    """The leading-order deformation at the requested ``eps`` is not small."""


def check_eps(eps: float) -> float:
    """Return ``eps`` or raise ``ValueError`` unless it is finite and non-negative."""
    e = check_finite("eps (stiffness ratio)", eps)
    if e < 0:
        raise ValueError(f"eps (stiffness ratio) must be non-negative, got {eps!r}")
    return e


@dataclass(frozen=True, eq=False)
class FirstOrderFlow:
    """First-order flow for one body force.

    Attributes
    ----------
    f, V1
        Body force and the first-order particle velocity from the force balance.
    x
        Lab-frame stacked ``(v1, p1)``: zero on the wall and far away, ``g + V1 e_z`` on
        the sphere with ``g = -(u0 . grad) v0``.
    """

    f: float
    V1: float
    x: np.ndarray


@dataclass(frozen=True, eq=False)
class LeadingOrder:
    """The leading-order solution at one ``alpha``, both drives, ready to superpose.

    Attributes
    ----------
    rigid
        The rigid-sphere result (fluid spaces, factorisation, unit flows).
    solid
        The solid operator (its spaces and factorisation).
    x_P, x_B
        Stacked solid ``(u, p)`` for the Poiseuille drive and the unit body force.
    imbalance_P, imbalance_B
        The pinning multipliers of the two solves: the axial force density the loads
        fail to balance (rounding-level when the force balance holds).
    """

    rigid: RigidResult
    solid: SolidOperator
    x_P: np.ndarray
    x_B: np.ndarray
    imbalance_P: float
    imbalance_B: float
    _cache: dict = field(default_factory=dict, repr=False)

    @property
    def alpha(self) -> float:
        return self.rigid.alpha

    def V0(self, f: float) -> float:
        """Leading-order velocity ``V_hat + 2 alpha^2 f / (9 K)``."""
        return sum(velocity_from_factors(self.rigid.D, self.rigid.K, self.alpha, f))

    def solid_state(self, f: float, poiseuille: float = 1.0) -> np.ndarray:
        """Stacked solid ``(u0, p0)`` for body force ``f`` and ``poiseuille`` times the flow."""
        return poiseuille * self.x_P + f * self.x_B

    def surface(self, f: float, poiseuille: float = 1.0) -> post.SurfaceField:
        """Surface displacement per unit ``eps``: ``u_r``, ``u_theta`` (and ``z``, ``rho``)."""
        state = self.solid_state(f, poiseuille)[: self.solid.spaces.nu]
        return post.surface_vector(self.solid.spaces, state, names=("u_r", "u_theta"))

    def front_rear(self, f: float) -> tuple[float, float]:
        """``u0_r`` at ``theta = 0`` (front, ``+z``) and ``theta = pi`` (rear)."""
        s = self._surfaces()
        ur = s[0].u_r + f * s[1].u_r
        return float(ur[0]), float(ur[-1])

    def _surfaces(self):
        if "surf" not in self._cache:
            self._cache["surf"] = (self.surface(0.0), post.surface_vector(
                self.solid.spaces, self.x_B[: self.solid.spaces.nu], names=("u_r", "u_theta")))
        return self._cache["surf"]

    @property
    def f_critical(self) -> float:
        """Body force at which the front displacement ``u0_r(alpha, 0)`` vanishes."""
        front_P, front_B = self._surfaces()[0].u_r[0], self._surfaces()[1].u_r[0]
        return float(-front_P / front_B)

    def stress(self, f: float) -> StressField:
        """Solid stress for body force ``f`` (at the quadrature points)."""
        sP, sB = self._stresses()
        return StressField(sP.z, sP.r, *(getattr(sP, k) + f * getattr(sB, k) for k in
                                         ("sigma_rr", "sigma_rtheta", "sigma_thetatheta",
                                          "sigma_phiphi")))

    def _stresses(self):
        if "stress" not in self._cache:
            self._cache["stress"] = (stress(self.solid.spaces, self.x_P),
                                     stress(self.solid.spaces, self.x_B))
        return self._cache["stress"]

    def sigma_rtheta_range(self, fs) -> tuple[np.ndarray, np.ndarray]:
        """Minimum and maximum of ``sigma_rtheta`` over the particle for each ``f``."""
        sP, sB = (s.sigma_rtheta.ravel() for s in self._stresses())
        fs = np.atleast_1d(np.asarray(fs, dtype=float))
        values = sP[None, :] + fs[:, None] * sB[None, :]
        return values.min(axis=1), values.max(axis=1)

    def first_order(self, f: float) -> FirstOrderFlow:
        """The first-order flow for body force ``f`` (one more fluid solve,
        :func:`first_order_flow`).

        On a rigid no-slip sphere (particle frame: ``v0 = 0`` there) the tangential
        derivatives of ``v0`` vanish, so ``dv0_R/dR = 0`` by continuity and
        ``dv0_theta/dR = tau`` (the shear traction), here the traction recovered
        from the consistent load at the interface nodes (:func:`skfsi.post.recovered_traction`),
        more accurate than differentiating the P2 velocity.
        """
        traction = post.recovered_traction(self.rigid, V=self.V0(f))
        return first_order_flow(self.rigid, self.surface(f).u_r, traction.sigma_rtheta, f)


def first_order_flow(rigid: RigidResult, u0_r: np.ndarray, tau: np.ndarray,
                     f: float = float("nan")) -> FirstOrderFlow:
    """The first-order flow of the surface displacement ``u0_r`` on the sphere whose
    leading-order flow has the shear traction ``tau`` (both at the interface nodes), the one
    routine of every level that needs it.

    The no-slip data moved from the displaced surface to the sphere is ``g = -u0_r tau
    e_theta`` (:meth:`LeadingOrder.first_order`); the flow with that data and the sphere at
    rest, ``x_g``, plus ``V1`` times the unit translation, with ``V1`` from the force balance
    ``F(x_g) = 6 pi alpha K V1``.
    """
    spaces, op = rigid.spaces, rigid.operator
    g_theta = -u0_r * tau
    x_g, = op.solve([post.sphere_data(spaces, np.zeros_like(g_theta), g_theta)])
    V1 = op.drag(x_g) / (6.0 * np.pi * rigid.alpha * rigid.K)
    return FirstOrderFlow(f, V1, x_g + V1 * rigid.x_translate)


def leading_order(alpha: float, h: float | None = None, L: float | None = None,
                  solver: str = "superlu", rigid: RigidResult | None = None,
                  nu: float = 0.5) -> LeadingOrder:
    """Solve the leading-order fluid and solid problems at ``alpha`` for both drives
    (solid Poisson ratio ``nu``; 1/2, incompressible, by default).

    Loads: drive P gets the consistent nodal load of the flow ``x_P + V_hat x_T`` and no
    body force; drive B the load of ``(2 alpha^2 / 9K) x_T`` and the unit body force
    ``int w_z r``. Both balance when the force balance holds (reported as imbalance).

    Parameters
    ----------
    alpha
        Blockage, in ``(0, 1)``.
    h, L
        Near-region element size and tube half-length (``None``: the level's defaults,
        :class:`skfsi.mesh.params.MeshParams`).
    solver
        ``'superlu'`` (default) or ``'pardiso'``.
    rigid
        The rigid sphere of the same mesh to reuse (:func:`skfsi.rigid_sphere`).
    nu
        The particle's Poisson ratio, in ``(0, 1/2]``.
    """
    if rigid is None:
        kw = {k: v for k, v in (("h", h), ("L", L)) if v is not None}
        rigid = rigid_sphere(alpha, tube=build_mesh(MeshParams(alpha, **kw)), solver=solver)
    tube = rigid.spaces.tube
    sop = solid_operator(solid_spaces(tube), solver, nu=nu)
    V_B = velocity_from_factors(rigid.D, rigid.K, rigid.alpha, 1.0)[1]
    load_P = post.nodal_load(rigid, V=rigid.V_hat)
    load_B = V_B * post.nodal_load_of(rigid.operator, rigid.x_translate) + sop.body[: sop.spaces.nu]
    (x_P, lam_P), (x_B, lam_B) = sop.solve([load_P, load_B])
    return LeadingOrder(rigid, sop, x_P, x_B, lam_P, lam_B)


@dataclass(frozen=True, eq=False)
class OneWayResult(Result):
    """Leading-order deformation and first-order velocity at one ``(alpha, f, eps)``.

    Attributes
    ----------
    alpha, f, eps
        Parameters.
    V0, V1
        Leading- and first-order particle velocities.
    u0_r_front, u0_r_rear
        ``u0_r`` at ``theta = 0`` and ``pi`` (per unit ``eps``; ``u_r_front`` and
        ``u_r_rear`` are ``eps`` times them, the displacement at ``eps``).
    f_critical
        Body force at which the front displacement vanishes, at this ``alpha``.
    sigma_rtheta_min, sigma_rtheta_max, sigma_rtheta_min_at, sigma_rtheta_max_at
        Extremes of the solid shear stress over the particle and where (``(z, r)``).
    imbalance
        Pinning multiplier of the combined load (zero when the force balance holds).
    small_strain
        Whether ``eps max |u0| <= SMALL_STRAIN_LIMIT * alpha`` on the surface.
    seconds
        Wall time.
    theta, u0_r, u0_theta
        Surface displacement per unit ``eps`` at the interface nodes.
    method
        ``'fem'`` or ``'reflections'``.
    h, L, nu
        Element size and tube half-length of the mesh (``None`` for the series) and the
        particle's Poisson ratio.
    leading
        The :class:`LeadingOrder` it came from (``None`` after :meth:`load`, for the
        series and in a power law; not part of the result's value).
    medium
        The fluid's power law (``flow_index``, ``delta``), or ``None``: Newtonian.
    version
        The package version that computed it.
    """

    alpha: float
    f: float
    eps: float
    V0: float
    V1: float
    u0_r_front: float
    u0_r_rear: float
    f_critical: float
    sigma_rtheta_min: float
    sigma_rtheta_max: float
    sigma_rtheta_min_at: tuple
    sigma_rtheta_max_at: tuple
    imbalance: float
    small_strain: bool
    seconds: float
    theta: np.ndarray = field(repr=False)
    u0_r: np.ndarray = field(repr=False)
    u0_theta: np.ndarray = field(repr=False)
    method: str = "fem"
    h: float | None = None
    L: float | None = None
    nu: float = 0.5
    leading: LeadingOrder | None = field(default=None, repr=False, compare=False)
    medium: dict | None = None
    version: str = field(default_factory=package_version, kw_only=True)

    @property
    def u_r_front(self) -> float:
        """``eps u0_r`` at the front (``theta = 0``): the displacement at the result's ``eps``."""
        return self.eps * self.u0_r_front

    @property
    def u_r_rear(self) -> float:
        """``eps u0_r`` at the rear (``theta = pi``)."""
        return self.eps * self.u0_r_rear

    def report(self) -> str:
        """``V0``, ``V1``, the surface displacement, the solid's shear stress range, the
        critical body force and the check of the load balance."""
        zmin, zmax = self.sigma_rtheta_min_at, self.sigma_rtheta_max_at
        v1 = ("0 (the series has no odd modes)" if self.method == "reflections"
              else f"{self.V1:.2e} (theory: 0)")
        return (f"alpha = {self.alpha:g}   f = {self.f:g}   eps = {self.eps:g}   "
                f"({self.method}"
                + ("" if self.medium is None else
                   f", power law n = {self.medium['flow_index']:g}") + ")\n"
                f"V0 = {self.V0:.8f}   V1 = {v1}\n"
                f"surface displacement per unit eps: front u0_r = {self.u0_r_front:+.6f}, "
                f"rear u0_r = {self.u0_r_rear:+.6f}\n"
                f"sigma_rtheta in the particle: min {self.sigma_rtheta_min:.5f} at (z, r) = "
                f"({zmin[0]:.3f}, {zmin[1]:.3f}), max {self.sigma_rtheta_max:.5f} at "
                f"({zmax[0]:.3f}, {zmax[1]:.3f})\n"
                f"critical body force f*(alpha) = {self.f_critical:.4f}\n"
                f"load imbalance {self.imbalance:.1e}; time {self.seconds:.2f} s")

    def summary(self) -> dict:
        """Scalars as a JSON-ready dictionary (with ``u_r_front``, ``u_r_rear`` and the
        contour's ``shape`` measures, :meth:`measures`, at ``eps``; ``None`` for a surface
        that intersects itself)."""
        return {**super().summary(), "u_r_front": self.u_r_front, "u_r_rear": self.u_r_rear,
                "shape": shape_summary(self.alpha, self.theta, *self.displacement())}

    def displacement(self, eps: float | None = None) -> tuple[np.ndarray, np.ndarray]:
        """``(u_r, u_theta) = eps u0`` at the surface nodes (default the result's ``eps``)."""
        eps = self.eps if eps is None else check_eps(eps)
        return eps * self.u0_r, eps * self.u0_theta

    def measures(self, eps: float | None = None) -> ContourMeasures:
        """The contour's cytometry measures (:mod:`skfsi.contour`) of ``X + eps u0``
        (default the result's ``eps``)."""
        return surface_measures(self.alpha, self.theta, *self.displacement(eps))

    def shape(self, eps: float | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Deformed surface ``(z, r)`` at the nodes: ``x + eps u0`` (default the result's eps)."""
        return outline(self.alpha, self.theta, *self.displacement(eps))

    @classmethod
    def _legacy(cls, path, data, arrays) -> OneWayResult:
        """A file of 0.3 or 0.4 (``summary`` JSON; 0.3: ``u_r_front`` per unit eps)."""
        if arrays is None or "summary" not in arrays:
            return super()._legacy(path, data, arrays)
        s = json.loads(str(arrays["summary"]))
        if "u0_r_front" not in s:
            s["u0_r_front"], s["u0_r_rear"] = s["u_r_front"], s["u_r_rear"]
        names = {f.name for f in fields(cls)} - {"theta", "u0_r", "u0_theta", "leading"}
        kw = {k: v for k, v in s.items() if k in names}
        kw["sigma_rtheta_min_at"] = tuple(kw["sigma_rtheta_min_at"])
        kw["sigma_rtheta_max_at"] = tuple(kw["sigma_rtheta_max_at"])
        kw.setdefault("version", "before 0.5.0")
        return cls(**kw, theta=arrays["theta"], u0_r=arrays["u_r"], u0_theta=arrays["u_theta"])


def _small_strain(u_r, u_theta, eps, alpha) -> bool:
    """Whether ``eps |u0| <= SMALL_STRAIN_LIMIT alpha`` on the surface; warns if not."""
    amplitude = eps * np.hypot(u_r, u_theta).max()
    if amplitude <= SMALL_STRAIN_LIMIT * alpha:
        return True
    warnings.warn(f"surface displacement eps*|u0| = {amplitude:.3g} exceeds "
                  f"{SMALL_STRAIN_LIMIT:g} of the radius {alpha:g} at eps = {eps:g}: "
                  "the leading-order answer is not to be trusted", SmallStrainWarning,
                  stacklevel=3)
    return False


def one_way(alpha: float, f: float = 0.0, eps: float = 0.1, h: float | None = None,
            L: float | None = None, solver: str = "superlu",
            lo: LeadingOrder | None = None, nu: float = 0.5, medium=None,
            tube: TubeMesh | None = None) -> OneWayResult:
    """Leading-order deformation, stress and first-order velocity at ``(alpha, f, eps)``
    (solid Poisson ratio ``nu``, used when ``lo`` is not given).

    Warns with :class:`SmallStrainWarning` when the surface displacement at ``eps``
    exceeds ``SMALL_STRAIN_LIMIT`` of the radius.

    Parameters
    ----------
    alpha, f, eps
        Blockage, axial body-force density and stiffness ratio (the shape is
        ``eps u0``).
    h, L
        Near-region element size and tube half-length (``None``: the level's defaults,
        :class:`skfsi.mesh.params.MeshParams`).
    solver
        ``'superlu'`` (default) or ``'pardiso'``.
    lo
        A :class:`LeadingOrder` of the same ``alpha`` to reuse (its drives superpose).
    nu
        The particle's Poisson ratio, in ``(0, 1/2]``.
    medium
        The fluid (:func:`skfsi.rheology.law_of`): ``None`` or Newtonian (the drives
        superposed), or a power law (:func:`skfsi.levels.shear_thinning.power_law_one_way`,
        on the mesh of the rigid level's power law; no ``lo``).
    tube
        A mesh to use instead of building one from ``alpha, h, L``.
    """
    import time

    t0 = time.perf_counter()
    f = check_finite("f (body force)", f)
    eps = check_eps(eps)
    law = law_of(medium)
    if law is not None:
        from skfsi.levels.shear_thinning import power_law_leading_order
        if lo is not None:
            raise ValueError("a LeadingOrder superposes the drives: a Newtonian fluid only")
        if tube is None:
            kw = {k: v for k, v in (("h", h), ("L", L)) if v is not None}
            tube = build_mesh(MeshParams(alpha, **kw, far=FAR_RESOLVED))
        fields = power_law_leading_order(tube, f, law, solver, nu)
        return OneWayResult(**fields, eps=eps, small_strain=_small_strain(
            fields["u0_r"], fields["u0_theta"], eps, fields["alpha"]),
            seconds=time.perf_counter() - t0)
    if lo is None and tube is not None:
        lo = leading_order(alpha, rigid=rigid_sphere(alpha, tube=tube, solver=solver), nu=nu)
    lo = leading_order(alpha, h=h, L=L, solver=solver, nu=nu) if lo is None else lo
    surf = lo.surface(f)
    front, rear = float(surf.u_r[0]), float(surf.u_r[-1])
    ext = lo.stress(f).extremes("sigma_rtheta")
    first = lo.first_order(f)
    small = _small_strain(surf.u_r, surf.u_theta, eps, lo.alpha)
    return OneWayResult(
        alpha=lo.alpha, f=f, eps=eps, V0=lo.V0(f), V1=first.V1, u0_r_front=front,
        u0_r_rear=rear, f_critical=lo.f_critical, sigma_rtheta_min=ext["min"],
        sigma_rtheta_max=ext["max"], sigma_rtheta_min_at=ext["min_at"],
        sigma_rtheta_max_at=ext["max_at"], imbalance=lo.imbalance_P + f * lo.imbalance_B,
        small_strain=small, seconds=time.perf_counter() - t0, theta=surf.theta,
        u0_r=surf.u_r, u0_theta=surf.u_theta, h=lo.rigid.mesh.h, L=lo.rigid.mesh.L,
        nu=lo.solid.nu, leading=lo)


@dataclass(frozen=True, eq=False)
class PhaseDiagram(Result):
    """The shape phase diagram over ``alpha`` (paper, Fig. 8).

    Above the critical curve ``f*(alpha)`` the front displacement is positive (a bullet
    pointing downstream), below it negative. ``u_r_P``, ``u_theta_P`` and ``u_r_B``,
    ``u_theta_B`` hold, per ``alpha``, the surface displacement of the two drives at the
    nodes ``theta`` (lists: the node count differs between meshes), so that the shape at
    any ``(alpha_i, f, eps)`` is available without solving again.

    Attributes
    ----------
    alpha
        The blockages.
    f_critical, V0_critical
        The critical body force ``f*(alpha)`` (front displacement zero) and the velocity
        there.
    K, V_hat
        The rigid sphere's wall factor and force-free velocity at each ``alpha``.
    theta
        Per ``alpha``, the surface nodes.
    u_r_P, u_theta_P, u_r_B, u_theta_B
        Per ``alpha``, the surface displacement per unit ``eps`` of the Poiseuille drive
        (``P``) and of the unit body force (``B``) at ``theta``.
    h
        The element size (``None``: the series).
    """

    alpha: np.ndarray
    f_critical: np.ndarray
    V0_critical: np.ndarray
    K: np.ndarray
    V_hat: np.ndarray
    theta: list
    u_r_P: list
    u_theta_P: list
    u_r_B: list
    u_theta_B: list
    seconds: float
    h: float | None = None
    version: str = field(default_factory=package_version, kw_only=True)

    _SUFFIX = ".json"

    def report(self) -> str:
        """``f*`` and ``V0(f*)`` per ``alpha``, as a table."""
        lines = [f"{'alpha':>8} {'f*':>12} {'V0(f*)':>10}"]
        lines += [f"{a:8.4f} {fc:12.4f} {v:10.5f}"
                  for a, fc, v in zip(self.alpha, self.f_critical, self.V0_critical, strict=True)]
        return "\n".join(lines + [f"{len(self.alpha)} values of alpha in {self.seconds:.1f} s"])

    def u0_r_front(self, i: int, f: float) -> float:
        """Front displacement per unit ``eps``, ``u0_r(alpha_i, 0)``, at body force ``f``."""
        return float(self.u_r_P[i][0] + f * self.u_r_B[i][0])

    def shape(self, i: int, f: float, eps: float) -> tuple[np.ndarray, np.ndarray]:
        """Deformed surface ``(z, r)`` at ``alpha_i`` for body force ``f`` and ``eps``."""
        a, th = self.alpha[i], np.asarray(self.theta[i])
        ur = np.asarray(self.u_r_P[i]) + f * np.asarray(self.u_r_B[i])
        ut = np.asarray(self.u_theta_P[i]) + f * np.asarray(self.u_theta_B[i])
        c, s = np.cos(th), np.sin(th)
        return a * c + eps * (ur * c - ut * s), a * s + eps * (ur * s + ut * c)


_PHASE_COLUMNS = ("f_critical", "V0_critical", "K", "V_hat", "theta", "u_r_P", "u_theta_P",
                  "u_r_B", "u_theta_B")


def _phase(alphas, row, progress, h: float | None = None) -> PhaseDiagram:
    """Tabulate ``row(alpha)`` (a dict of :data:`_PHASE_COLUMNS` and a ``note``)."""
    import time

    t0 = time.perf_counter()
    alphas = np.atleast_1d(np.asarray(alphas, dtype=float))
    if alphas.size == 0:
        raise ValueError("no alpha values given")
    cols = {k: [] for k in _PHASE_COLUMNS}
    for a in alphas:
        values = row(a)
        for k in _PHASE_COLUMNS:
            cols[k].append(values[k])
        if progress is not None:
            progress(f"alpha = {a:.4g}: f* = {values['f_critical']:.4f}, V0(f*) = "
                     f"{values['V0_critical']:.5f} ({time.perf_counter() - t0:.2f} s"
                     f"{values['note']})")
    arrays = {k: np.asarray(cols[k]) for k in ("f_critical", "V0_critical", "K", "V_hat")}
    lists = {k: cols[k] for k in _PHASE_COLUMNS[4:]}
    return PhaseDiagram(alpha=alphas, **arrays, **lists, seconds=time.perf_counter() - t0,
                        h=h)


def phase_diagram(alphas, h: float | None = None, solver: str = "superlu",
                  progress=None) -> PhaseDiagram:
    """Critical body force and both drives' surface displacement for each ``alpha``.

    Costs two fluid and two solid solves per ``alpha``.

    Parameters
    ----------
    alphas
        The blockages.
    h
        Near-region element size (``None``: the default).
    solver
        ``'superlu'`` (default) or ``'pardiso'``.
    progress
        A callable (e.g. ``print``) given a line per ``alpha``, or ``None``.
    """
    def row(a):
        lo = leading_order(a, h=h, solver=solver)
        sP, sB = lo._surfaces()
        fc = lo.f_critical
        return dict(f_critical=fc, V0_critical=lo.V0(fc), K=lo.rigid.K, V_hat=lo.rigid.V_hat,
                    theta=sP.theta, u_r_P=sP.u_r, u_theta_P=sP.u_theta, u_r_B=sB.u_r,
                    u_theta_B=sB.u_theta, note="")

    return _phase(alphas, row, progress, h=MeshParams(0.5, **({} if h is None else {"h": h})).h)


#: Polar angles at which the series results are tabulated.
SERIES_THETA = np.linspace(0.0, np.pi, 181)


def _series_stress_extremes(solid, f: float, alpha: float) -> dict:
    """Extremes of ``sigma_rtheta`` over a polar grid of the particle, and where."""
    r, th = np.meshgrid(np.linspace(alpha / 200, alpha, 200), np.linspace(0, np.pi, 181))
    s = solid.sigma_rtheta(f, r, th)
    i, j = np.argmin(s), np.argmax(s)
    where = [(float(r.flat[k] * np.cos(th.flat[k])), float(r.flat[k] * np.sin(th.flat[k])))
             for k in (i, j)]
    return {"min": float(s.flat[i]), "min_at": where[0], "max": float(s.flat[j]),
            "max_at": where[1]}


def one_way_series(alpha: float, f: float = 0.0, eps: float = 0.1, N: int | None = None,
                   tol: float = 1e-10) -> OneWayResult:
    """The one-way level from the method-of-reflections series (no finite elements).

    The series represents only the even modes of the leading-order problem; the
    first-order forcing is odd in ``z`` and its modes carry no force, so the series gives
    ``V1 = 0`` by construction (the FEM level computes it: about 1e-7).

    Parameters
    ----------
    alpha, f, eps
        Blockage, axial body-force density and stiffness ratio.
    N, tol
        The series' number of modes (``None``: grown until converged to ``tol``) and its
        tolerance (:func:`skfsi.reflections.direct`).
    """
    import time

    from skfsi.levels.series import direct, series_solid

    t0 = time.perf_counter()
    f = check_finite("f (body force)", f)
    eps = check_eps(eps)
    fluid = direct(alpha, f=f, N=N, tol=tol)
    solid = series_solid(fluid)
    ur, ut = solid.surface(f, SERIES_THETA)
    ext = _series_stress_extremes(solid, f, fluid.alpha)
    small = _small_strain(ur, ut, eps, fluid.alpha)
    front, rear = solid.front_rear(f)
    return OneWayResult(
        alpha=fluid.alpha, f=f, eps=eps, V0=fluid.V0, V1=0.0, u0_r_front=front, u0_r_rear=rear,
        f_critical=solid.f_critical, sigma_rtheta_min=ext["min"], sigma_rtheta_max=ext["max"],
        sigma_rtheta_min_at=ext["min_at"], sigma_rtheta_max_at=ext["max_at"],
        imbalance=solid.imbalance["P"] + f * solid.imbalance["B"], small_strain=small,
        seconds=time.perf_counter() - t0, theta=SERIES_THETA, u0_r=ur, u0_theta=ut,
        method="reflections")


def phase_diagram_series(alphas, tol: float = 1e-10, progress=None) -> PhaseDiagram:
    """The phase diagram from the series: one direct solve and one modal solid per ``alpha``.

    Parameters
    ----------
    alphas
        The blockages.
    tol
        The series' tolerance (:func:`skfsi.reflections.direct`).
    progress
        A callable given a line per ``alpha``, or ``None``."""
    from skfsi.levels.series import direct, series_solid

    def row(a):
        fluid = direct(a, tol=tol)
        solid = series_solid(fluid)
        urP, utP = solid.surface(0.0, SERIES_THETA)
        ur1, ut1 = solid.surface(1.0, SERIES_THETA)
        fc = solid.f_critical
        return dict(f_critical=fc, V0_critical=sum(velocity_from_factors(fluid.D, fluid.K, a, fc)),
                    K=fluid.K, V_hat=fluid.V_hat, theta=SERIES_THETA, u_r_P=urP,
                    u_theta_P=utP, u_r_B=ur1 - urP, u_theta_B=ut1 - utP,
                    note=f", series N = {fluid.N}")

    return _phase(alphas, row, progress)
