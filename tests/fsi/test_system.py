"""The ALE residual and its exact Jacobian."""

import numpy as np
import pytest

from skfsi.fsi.options import AleMesh, AleSolid
from skfsi.fsi.system import ale_system
from skfsi.levels.rigid import rigid_sphere
from skfsi.linalg import factorize
from skfsi.mesh.params import MeshParams
from skfsi.mesh.tube import build_mesh
from skfsi.rheology import Newtonian, PowerLaw, poiseuille_profile


@pytest.fixture(scope="module")
def system():
    return ale_system(build_mesh(MeshParams(0.6, h=0.1)), AleMesh(penalty=0.0))


def _newton(S, eps, f, y=None, steps=8):
    y = np.zeros(S.T.shape[1]) if y is None else y
    norms = []
    for _ in range(steps):
        R = S.reduced_residual(y, eps, f)
        norms.append(np.linalg.norm(R))
        if norms[-1] < 1e-11:
            break
        y = y - factorize(S.reduced_jacobian(y, eps))(R)
    return y, norms


def _taylor_slopes(S, eps, f, seed=1):
    """Log-log slopes of ``|R(y + h dy) - R(y) - h J dy|`` about a deformed, flowing state."""
    rng = np.random.default_rng(seed)
    y, _ = _newton(S, eps, f, steps=3)
    y = y + 1e-3 * rng.standard_normal(len(y))
    R0, J = S.reduced_residual(y, eps, f), S.reduced_jacobian(y, eps)
    dy = rng.standard_normal(len(y)) * 1e-2
    hs = np.array([1e-2, 1e-3, 1e-4])   # at 1e-1 a strained state leaves the Taylor regime
    rem = [np.linalg.norm(S.reduced_residual(y + h * dy, eps, f) - R0 - h * (J @ dy))
           for h in hs]
    return np.diff(np.log(rem)) / np.diff(np.log(hs))


@pytest.mark.parametrize("eps, f", [(0.05, 0.0), (0.2, -30.0)])
def test_taylor_remainder_is_second_order(system, eps, f):
    """Independent route (finite differences of the residual): |R(y + h dy) - R(y) - h J dy| ~
    h^2 about a deformed, flowing state."""
    slopes = _taylor_slopes(system, eps, f)
    assert np.all(np.abs(slopes - 2) < 0.1), slopes


def test_a_uniform_pressure_is_a_null_load(system):
    """Consistency check: adding one constant to both pressures of a deformed, flowing
    state leaves every equation unchanged (the fluid's Piola form and the solid's
    cofactor ``-p J F^-T`` integrate a constant to boundary terms that cancel across the
    interface), so no answer depends on where the pressure datum sits. With the solid's
    ``-p F^-T`` the same shift changed them by 4e-3."""
    S, eps = system, 0.3
    y, _ = _newton(S, eps, 0.0, steps=3)
    x = S.full(y)
    shift = np.zeros_like(x)
    n2, n1 = S.n2, S.n1
    shift[2 * n2:2 * n2 + 2 * n1] = 5.0
    R0, R1 = (S.Q @ S.residual(z, eps, 0.0) for z in (x, x + shift))
    assert np.abs(R1 - R0).max() < 1e-11, np.abs(R1 - R0).max()


def test_newton_converges_quadratically(system):
    """Independent route (Newton's theory): with the exact Jacobian each step squares the
    residual."""
    _, norms = _newton(system, 0.1, 0.0)
    norms = np.array(norms)
    assert norms[-1] < 1e-10
    # each step squares the (relative) residual: log-ratios double
    rel = norms / norms[0]
    k = np.nonzero(rel < 1e-2)[0][0]
    assert np.log(rel[k + 1]) < 1.7 * np.log(rel[k])


def test_stiff_limit_is_the_rigid_sphere(system):
    """Independent route (the rigid level): at eps -> 0 the ALE velocity is the rigid sphere's,
    with and without a body force."""
    y, _ = _newton(system, 1e-6, 0.0)
    x = system.full(y)
    rig = rigid_sphere(0.6, tube=system.tube)
    assert x[-2] == pytest.approx(rig.V0, abs=1e-7)
    assert abs(x[-1]) < 1e-9           # the pinning force vanishes
    y, _ = _newton(system, 1e-6, 50.0)
    assert system.full(y)[-2] == pytest.approx(rigid_sphere(0.6, f=50.0, tube=system.tube).V0,
                                               abs=1e-7)


@pytest.mark.parametrize("penalty", [0.0, 5.0])
def test_branch_tangent_is_the_derivative_of_the_solution(system, penalty):
    """Independent route (a central difference of two solves): ``dy/deps`` from ``J t =
    -dR/deps`` against a central difference of two solves, with and without the interface
    penalty (whose ``eps`` factor ``dR/deps`` must see)."""
    from skfsi.continuation import branch_tangent
    from skfsi.fsi.problem import AleProblem

    if penalty:
        system = ale_system(system.tube, mesh=AleMesh(penalty=penalty))
    eps, de = 0.1, 1e-4
    y0, _ = _newton(system, eps, 0.0)
    yp, _ = _newton(system, eps + de, 0.0, y=y0.copy())
    ym, _ = _newton(system, eps - de, 0.0, y=y0.copy())
    t = branch_tangent(AleProblem(system, 0.0), y0, eps)
    fd = (yp - ym) / (2 * de)
    assert np.linalg.norm(t - fd) < 1e-5 * np.linalg.norm(t)
    assert (system.T @ t)[-2] < 0    # V falls as the particle softens


@pytest.fixture(scope="module")
def tension_system():
    return ale_system(build_mesh(MeshParams(0.6, h=0.1)), AleMesh(penalty=0.0),
                      AleSolid(gamma=0.5))


def test_taylor_remainder_with_interfacial_tension(tension_system):
    """Independent route (finite differences of the residual): the tension's rows of the
    Jacobian."""
    slopes = _taylor_slopes(tension_system, 0.2, 0.0, seed=2)
    assert np.all(np.abs(slopes - 2) < 0.1), slopes


@pytest.mark.slow
def test_interfacial_tension_on_a_stiff_sphere_is_the_laplace_pressure(system, tension_system):
    """Independent route (Young-Laplace): a stiff sphere with tension ``gamma``: the solid
    pressure rises by ``2 gamma / alpha`` (Young-Laplace), the shape and the velocity do not
    change."""
    eps = 1e-6
    x0 = system.full(_newton(system, eps, 0.0)[0])
    x1 = tension_system.full(_newton(tension_system, eps, 0.0)[0])
    ps = tension_system.index["ps"]
    jump = tension_system.split(x1)[3][ps] - system.split(x0)[3][ps]
    assert np.allclose(jump, 2 * 0.5 / 0.6, rtol=1e-4), (jump.min(), jump.max())
    assert x1[-2] == pytest.approx(x0[-2], abs=1e-9)
    assert np.abs(x1[:system.n2]).max() < 1e-5


def test_taylor_remainder_with_the_interface_penalty():
    """Independent route (finite differences of the residual): the penalty's rows enter the
    Jacobian (without them the remainder would fall like h)."""
    S = ale_system(build_mesh(MeshParams(0.6, h=0.1)), mesh=AleMesh(penalty=5.0))
    slopes = _taylor_slopes(S, 0.2, 0.0, seed=3)
    assert np.all(np.abs(slopes - 2) < 0.1), slopes


def test_interface_penalty_sees_wiggles_not_smooth_fields(system):
    """Consistency check: ``d . K d`` is zero for a translation, small for a smooth field and
    large for a node-to-node wiggle and for bumps of alternating sign on the facets (vertices
    at rest), the pattern the first-derivative jump alone misses (``d . K d`` of it was
    5e-15)."""
    from skfsi.fem.spaces import interface_nodes
    from skfsi.fsi.interface import interface_penalty

    S = system
    K = interface_penalty(S.tube, S.bd)
    z, r = S.bd.doflocs
    comp = np.arange(S.n2) % 2                       # (z, r) interleaved
    shift = np.where(comp == 0, 0.3, -0.2)
    assert np.abs(K @ shift).max() < 1e-10
    smooth = np.where(comp == 0, z * r, z**2 - r**2)
    on = np.flatnonzero(np.isclose(np.hypot(z, r), 0.6))
    _, radial, _ = interface_nodes(S.bd, S.tube)     # vertex, midside, vertex, ... front to rear
    wiggle, bumps = np.zeros(S.n2), np.zeros(S.n2)
    wiggle[radial] = (-1.0) ** np.arange(len(radial))
    bumps[radial[1::2]] = (-1.0) ** np.arange(len(radial[1::2]))
    e_smooth, e_wiggle, e_bumps = (u @ K @ u / (u[on] @ u[on]) for u in (smooth, wiggle, bumps))
    assert e_smooth < 1e-3 * min(e_wiggle, e_bumps), (e_smooth, e_wiggle, e_bumps)


def test_interface_penalty_is_of_fifth_order_on_a_smooth_field():
    """Independent route (an observed order): on a smooth field the jumps are those of the P2
    interpolant: ``d . K d`` falls like ``h^5`` (each vertex ``h^6``, ``1 / h`` vertices); an
    observed order, two meshes."""
    from skfem import Basis

    from skfsi.fem.spaces import interface_nodes, vector_p2
    from skfsi.fsi.interface import interface_penalty

    values = []
    for h in (0.1, 0.05):
        tube = build_mesh(MeshParams(0.6, h=h))
        basis = Basis(tube.mesh, vector_p2())
        _, rd, _ = interface_nodes(basis, tube)
        z, r = basis.doflocs[:, rd]
        u = np.zeros(basis.N)
        u[rd] = np.cos(3 * np.arctan2(r, z))
        values.append(u @ interface_penalty(tube, basis) @ u)
    order = np.log(values[0] / values[1]) / np.log(2.0)
    assert 4.5 < order < 5.5, order


def test_bad_penalty():
    """Consistency check: a negative interface penalty is refused."""
    with pytest.raises(ValueError, match="penalty"):
        ale_system(build_mesh(MeshParams(0.6, h=0.2)), mesh=AleMesh(penalty=-1.0))


def test_precomputed_assembly_is_scikit_fems():
    """Independent route (scikit-fem's own assembly): the residual and Jacobian blocks assembled
    from precomputed shape-function terms (``_Terms``, ``_Pair``) equal scikit-fem's ``asm``
    of the same forms, written out."""
    from skfem import BilinearForm, ElementTriP1, LinearForm, asm
    from skfem.helpers import ddot

    from skfsi.fsi.system import _Pair, _Terms

    bd = ale_system(build_mesh(MeshParams(0.6, h=0.2)), AleMesh(penalty=0.0)).bdF
    bp = bd.with_element(ElementTriP1())
    rng = np.random.default_rng(0)
    shape2, shape = (2, 2) + bd.dx.shape, bd.dx.shape
    A, att, m = rng.standard_normal(shape2), rng.standard_normal(shape), rng.standard_normal(shape)
    tv, tp = _Terms(bd), _Terms(bp)
    ref_v = asm(LinearForm(lambda w, _: ddot(A, w.grad) + att * w[1]), bd)
    ref_p = asm(LinearForm(lambda q, _: m * q), bp)
    assert np.abs(tv.linear((A, att, m)) - ref_v).max() < 1e-12 * np.abs(ref_v).max()
    assert np.abs(tp.linear((A, att, m)) - ref_p).max() < 1e-12 * np.abs(ref_p).max()
    # a tangent: the fluxes of each of the five trial terms (Grad u entries, u_r)
    coefs = [(rng.standard_normal(shape2), rng.standard_normal(shape),
              rng.standard_normal(shape)) for _ in range(5)]

    def trial_terms(u):
        G = u.grad
        return [G[0][0], G[0][1], G[1][0], G[1][1], u[1]]

    @BilinearForm
    def vv(u, w, _):
        return sum(ddot(c[0], w.grad) * t + c[1] * w[1] * t
                   for c, t in zip(coefs, trial_terms(u), strict=True))

    @BilinearForm
    def vp(u, q, _):
        return sum(c[2] * q * t for c, t in zip(coefs, trial_terms(u), strict=True))

    @BilinearForm
    def pv(p, w, _):
        return (ddot(coefs[0][0], w.grad) + coefs[0][1] * w[1]) * p

    for fast, ref in ((_Pair(tv, tv).bilinear(coefs), asm(vv, bd)),
                      (_Pair(tv, tp).bilinear(coefs), asm(vp, bd, bp)),
                      (_Pair(tp, tv).bilinear(coefs[:1]), asm(pv, bp, bd))):
        assert abs(fast - ref).max() < 1e-12 * abs(ref).max()


@pytest.mark.parametrize("t, inverted", [(0.35, False), (0.22, True)])
def test_an_inversion_between_the_quadrature_points_is_caught(system, t, inverted):
    """Independent route: the midside node of an interior fluid edge moved to the fraction
    ``t`` of the edge from one vertex. Along the edge ``dx/ds`` at that vertex is ``(4 t - 1)
    (b - a)``: for ``t < 1/4`` the element is inverted at the vertex, which a dense lattice
    of points finds, while the quadrature points of ``min_jacobian`` stay positive; the
    map's margin (Bernstein bound) is negative exactly then."""
    from skfem import Basis

    from skfsi.fem.spaces import vector_p2
    from skfsi.fsi.problem import AleProblem

    S = system
    mesh = S.tube.mesh
    fluid = np.zeros(mesh.t.shape[1], bool)
    fluid[S.tube.elements("fluid")] = True
    inner = np.nonzero((mesh.f2t[1] >= 0) & fluid[mesh.f2t[0]] & fluid[np.abs(mesh.f2t[1])])[0]
    mid = mesh.p[:, mesh.facets[:, inner]].mean(axis=1)
    k = inner[np.argmin(np.hypot(mid[0] - 1.5, mid[1] - 0.5))]   # well inside the fluid
    a, b = mesh.p[:, mesh.facets[:, k]].T
    x = S.g.copy()
    x[S.bd.facet_dofs[:, k]] = (t - 0.5) * (b - a)
    P = AleProblem(S, 0.0)
    y = P.reduce(x)
    assert np.allclose(S.split(S.full(y))[0][S.bd.facet_dofs[:, k]], (t - 0.5) * (b - a))
    n = 24                                                    # a lattice, vertices included
    xi = np.array([(i / n, j / n) for i in range(n + 1) for j in range(n + 1 - i)]).T
    lat = Basis(mesh, vector_p2(), quadrature=(xi, np.ones(xi.shape[1])),
                elements=np.abs(mesh.f2t[:, k]))
    G = np.asarray(lat.interpolate(S.split(S.full(y))[0]).grad)
    det = (1 + G[0, 0]) * (1 + G[1, 1]) - G[0, 1] * G[1, 0]
    assert (det.min() < 0) == inverted
    assert P.min_jacobian(y) > 0                        # the quadrature points miss it
    assert P.admissible(y) == (not inverted) and (S.map_margin(y) < 0) == inverted


def test_the_mesh_slides_along_the_wall_unless_the_particle_is_compressible():
    """Consistency check of the mesh motion's data: on the wall ``d_r = 0`` and ``d_z`` is
    free (the gap's fluid elements follow the interface's sliding; pinned, they were crushed
    at ``alpha = 0.9``), except for the compressible particle, whose pressure datum must
    stay at the wall point (0, 1); the inlet and outlet are pinned in both cases."""
    from skfsi.fem.spaces import COMPONENTS
    from skfsi.mesh.tube import INLET, OUTLET, WALL

    tube = build_mesh(MeshParams(0.6, h=0.2))
    for nu, slides in ((0.5, True), (5 / 12, False)):       # bulk kappa infinite, 5
        S = ale_system(tube, AleMesh(penalty=0.0), AleSolid(nu=nu))
        free = set(S.index["d_free"].tolist())
        ends = set(S.bd.get_dofs([tube.facets(n) for n in (INLET, OUTLET)]).all().tolist())
        wall = S.bd.get_dofs(tube.facets(WALL))
        z = [k for k in wall.all(COMPONENTS["z"]).tolist() if k not in ends]
        r = wall.all(COMPONENTS["r"]).tolist()
        assert z and all((k in free) == slides for k in z)
        assert not any(k in free for k in r) and not any(k in free for k in ends)


@pytest.fixture(scope="module")
def linear_system(system):
    return ale_system(system.tube, AleMesh(penalty=0.0), AleSolid(law="linear"))


@pytest.mark.parametrize("eps, f", [(0.05, 0.0), (0.2, -30.0)])
def test_taylor_remainder_of_the_linear_law(linear_system, eps, f):
    """Independent route (finite differences of the residual): the linear law's rows of the
    Jacobian."""
    slopes = _taylor_slopes(linear_system, eps, f, seed=3)
    assert np.all(np.abs(slopes - 2) < 0.1), slopes


def test_the_two_laws_share_their_small_strain_limit(system, linear_system):
    """Consistency check of the two constitutive laws (:data:`skfsi.fsi.options.SOLID_LAWS`):
    in the stiff limit their states agree to ``O(eps^2)`` (both linearise to the leading
    order's solid): their displacements differ by ``O(eps^2)``, so the gap relative to
    the ``O(eps)`` displacement falls 10-fold when ``eps`` does (measured 0.8 eps)."""
    gaps = []
    for eps in (0.02, 0.002):
        a, b = (S.full(_newton(S, eps, 0.0)[0]) for S in (system, linear_system))
        d_a, d_b = a[:system.n2], b[:system.n2]
        gaps.append(np.abs(d_a - d_b).max() / np.abs(d_a).max())
    assert gaps[0] / gaps[1] == pytest.approx(10, rel=0.05)
    assert 0.1 < gaps[1] / 0.002 < 10        # the laws do differ, at O(eps^2)


@pytest.mark.parametrize("options", [dict(mesh=AleMesh(penalty=5.0)),
                                     dict(solid=AleSolid(gamma=0.5)),
                                     dict(solid=AleSolid(nu=0.4)),
                                     dict(solid=AleSolid(law="linear"))])
def test_the_reduced_jacobian_is_q_j_t_on_a_fixed_pattern(system, options):
    """Independent route (the sparse products): the reduced Jacobian from its precomputed map
    (:class:`skfsi.linalg.ReducedProduct`) against the sparse product ``Q J T`` of the full
    Jacobian, at rest (where many entries vanish) and at a deformed, flowing state, with the
    penalty, the tension, the compressible and the linear solid; its pattern the same at both."""
    S = ale_system(system.tube, **options)
    rng = np.random.default_rng(0)
    y = 1e-2 * rng.standard_normal(S.T.shape[1])
    patterns = []
    for state in (np.zeros_like(y), y):
        K = S.reduced_jacobian(state, 0.2)
        K0 = S.Q @ S.jacobian(S.full(state), 0.2) @ S.T
        assert abs(K - K0).max() <= 1e-13 * abs(K0).max()
        patterns.append(K.indices if not S.gamma else None)
    if not S.gamma:
        assert np.array_equal(*patterns)


@pytest.fixture(scope="module")
def power_system(system):
    return ale_system(system.tube, AleMesh(penalty=0.0), viscosity=PowerLaw(0.6))


@pytest.mark.parametrize("eps, f", [(0.05, 0.0), (0.2, -30.0)])
def test_taylor_remainder_with_a_power_law_fluid(system, power_system, eps, f):
    """Independent route (finite differences of the residual): with the power-law fluid
    (``n = 0.6``) ``|R(y + h dy) - R(y) - h J dy| ~ h^2`` about a deformed, flowing state
    (the Newtonian march's, in the power law's residual)."""
    rng = np.random.default_rng(5)
    y, _ = _newton(system, eps, f, steps=3)
    y = y + 1e-3 * rng.standard_normal(len(y))
    S = power_system
    R0, J = S.reduced_residual(y, eps, f), S.reduced_jacobian(y, eps)
    dy = rng.standard_normal(len(y)) * 1e-2
    hs = np.array([1e-2, 1e-3, 1e-4])
    rem = [np.linalg.norm(S.reduced_residual(y + h * dy, eps, f) - R0 - h * (J @ dy))
           for h in hs]
    slopes = np.diff(np.log(rem)) / np.diff(np.log(hs))
    assert np.all(np.abs(slopes - 2) < 0.1), slopes


def test_a_power_law_fluid_carries_its_own_poiseuille_profile(system, power_system):
    """Independent route (the closed form of :func:`skfsi.rheology.poiseuille_profile`):
    at the stiff start the power-law fluid (``n = 0.6``, damped Newton from rest) carries
    ``1 - r^(8/3)`` half a radius inside the inlet, 2.5 radii from the particle, to 4e-3
    (the mesh's error there; the particle's own disturbance is 9e-5 in the Newtonian
    flow), and is more than 0.1 from the Newtonian ``1 - r^2``, which the Newtonian system
    carries there to 2e-4; the Newtonian law's system is the system without a law, bit for
    bit."""
    from skfsi.continuation import newton
    from skfsi.fsi.problem import AleProblem

    for S, n in ((system, 1.0), (power_system, 0.6)):
        res = newton(AleProblem(S, 0.0), np.zeros(S.T.shape[1]), 1e-4)
        assert res.converged
        v = S.split(S.full(res.y))[1]
        dofs = np.concatenate([S.bd.nodal_dofs[0], S.bd.facet_dofs[0]])
        z, r = S.bd.doflocs[:, dofs]
        near = np.abs(z + 2.5) < 0.2
        vz, r = v[dofs[near]], r[near]
        err = np.abs(vz - poiseuille_profile(n, r)).max()
        assert err < (2e-4 if n == 1 else 4e-3), (n, err)
        if n != 1:
            assert np.abs(vz - (1 - r**2)).max() > 0.1
    plain = ale_system(system.tube, AleMesh(penalty=0.0), viscosity=Newtonian())
    y = _newton(system, 0.05, 0.0, steps=2)[0]
    assert np.array_equal(plain.g, system.g)
    assert np.array_equal(plain.reduced_residual(y, 0.05, 0.0),
                          system.reduced_residual(y, 0.05, 0.0))
    assert (plain.reduced_jacobian(y, 0.05) != system.reduced_jacobian(y, 0.05)).nnz == 0


def test_a_system_with_another_viscosity_is_the_system_built_with_it(system, power_system):
    """Consistency check: ``with_viscosity`` (the stiff start's continuation in ``n``,
    sharing the assembled operators) gives the inflow, residual and Jacobian of the system
    built with that law, bit for bit."""
    y = _newton(system, 0.05, 0.0, steps=2)[0]
    other = system.with_viscosity(PowerLaw(0.6))
    assert np.array_equal(other.g, power_system.g) and not np.array_equal(other.g, system.g)
    assert np.array_equal(other.reduced_residual(y, 0.05, 0.0),
                          power_system.reduced_residual(y, 0.05, 0.0))
    assert (other.reduced_jacobian(y, 0.05) != power_system.reduced_jacobian(y, 0.05)).nnz == 0
