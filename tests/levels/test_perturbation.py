"""Second order: the transfer against exact rigid-body answers, superposition, the ALE
level, the tube length, outputs and bad input."""

import json

import numpy as np
import pytest
import sympy as sp

from skfsi.cli.app import main
from skfsi.fem import post
from skfsi.fsi.level import ale
from skfsi.fsi.options import AleMesh
from skfsi.levels.oneway import first_order_flow
from skfsi.levels.perturbation import (
    SecondOrderResult,
    neutral_alpha,
    oneway_eps_limit,
    quadratic,
    second_order,
    second_order_coefficients,
    second_order_velocity,
    solve_drive,
)
from skfsi.levels.series import direct

H = 0.08


@pytest.fixture(scope="module")
def so06():
    return second_order_coefficients(0.6, h=H)


def _rigid_motion(ctx, u0r, u0t):
    flow = ctx.flow(1.0, 0.0)
    first = first_order_flow(ctx.lo.rigid, u0r, flow.tau)
    V1, l1 = first.V1, post.nodal_load_of(ctx.lo.rigid.operator, first.x)
    V2, V2_field, _ = second_order_velocity(ctx, u0r, u0t, np.zeros_like(u0r), flow, l1)
    return V1, V2, V2_field


def test_transfer_of_a_uniform_inflation_is_the_larger_rigid_sphere(so06):
    """Independent route (the series of the larger sphere): ``u0 = e_r`` (not a solid solution, a
    test of the fluid transfer alone): the sphere of radius ``alpha + eps``, so ``V1 =
    V_hat'(alpha)`` and ``V2 = V_hat''(alpha) / 2`` (series, central differences). Measured at
    h = 0.08: 3e-5 and 1.2e-4 relative."""
    ctx = so06.ctx
    V1, V2, _ = _rigid_motion(ctx, np.ones_like(ctx.theta), np.zeros_like(ctx.theta))
    d = 1e-3
    Vp, V, Vm = (direct(0.6 + s * d).V_hat for s in (1, 0, -1))
    assert V1 == pytest.approx((Vp - Vm) / (2 * d), rel=1e-4)
    assert V2 == pytest.approx((Vp - 2 * V + Vm) / (2 * d * d), rel=1e-3)


def test_transfer_of_an_axial_translation_changes_nothing(so06):
    """Independent route (an exact answer): ``u0 = e_z``: the particle moved along the tube axis
    moves like the original one, so ``V1 = V2 = 0`` (measured 1e-7 and 8e-5 against V_hat''/2
    = -0.248 at h = 0.08)."""
    ctx = so06.ctx
    V1, V2, _ = _rigid_motion(ctx, np.cos(ctx.theta), -np.sin(ctx.theta))
    assert abs(V1) < 1e-6 and abs(V2) < 1e-3 * 0.248


def test_the_cubic_and_the_quadratic_hold_at_a_fifth_drive(so06):
    """Consistency check: the coefficients come from four drives; a fifth solved directly agrees
    to rounding."""
    for p, f in ((1.0, -39.3), (0.0, 10.0)):
        d = solve_drive(so06.ctx, p, f)
        assert d.V2 == pytest.approx(float(so06.V2(f, p)), rel=1e-8, abs=1e-12)
        u1 = quadratic(so06.solid, f, p)             # the stacked solid (u1, p1)
        assert np.abs(d.s1 - u1).max() < 1e-8 * np.abs(u1).max()
        ss = so06.lo.solid.spaces
        surface = post.surface_vector(ss, d.s1[: ss.nu], names=("u_r", "u_theta"))
        np.testing.assert_allclose(so06.u1(f, p), [surface.u_r, surface.u_theta],
                                   atol=1e-8 * np.abs(u1).max())
        assert abs(d.V1) < 1e-6                     # theory: 0


def test_second_order_solid_is_loaded_in_balance(so06):
    """Consistency check: the first-order force vanishes, and so does the total of the
    transferred surface load (with the discrete ``div u0`` kept in Nanson's formula): the
    pinning multiplier of the u1 solve is at rounding level (5e-9 at h = 0.08, against 1e-2
    without)."""
    assert all(abs(d.imbalance) < 1e-7 for d in so06.drives)


#: The ALE fit window: ``eps`` well inside the regular perturbation's range, which shrinks
#: with the gap like ``delta^(5/2)``, ``delta = (1 - alpha) / alpha`` (paper, section 3):
#: at alpha = 0.8 the window 0.005..0.03 puts V2 1.4e-3 off on every mesh, 0.001..0.006
#: 1.4e-4 off.
EPS_FIT = np.array([0.005, 0.01, 0.015, 0.02, 0.03])
EPS_FIT_NARROW_GAP = EPS_FIT / 5


def _ale_coefficients(alpha, f, poiseuille, h, eps=EPS_FIT, theta=None):
    """``V2`` and ``u1`` from the ALE level: least squares of ``V(eps) = V0' + eps^2 V2 +
    eps^3 V3 + eps^4 V4`` and ``u(eps) / eps = u0 + eps u1 + ...`` over ``eps``
    (plain Galerkin: the interface penalty enters the eps -> 0 limit). The ALE level has a
    mesh of its own (layered: fine on the surface, coarser off it, where the second order's
    transfer of the leading-order flow wants resolution: at alpha = 0.7, h = 0.08 the second
    order on the layered mesh is 8.8e-4 off the ALE's V2, on its own mesh 4.5e-4), so ``u1``
    is interpolated along the surface (a cubic spline in ``theta``) to the angles ``theta`` of
    the second order's surface nodes."""
    from scipy.interpolate import CubicSpline

    r = ale(alpha, f, eps=eps, mesh=AleMesh(h=h, penalty=0.0), poiseuille=poiseuille)
    A = np.column_stack([np.ones_like(eps), eps**2, eps**3, eps**4])
    V2 = np.linalg.lstsq(A, r.V, rcond=None)[0][1]
    B = np.column_stack([np.ones_like(eps), eps, eps**2, eps**3])
    u1 = np.linalg.lstsq(B, r.u_r / eps[:, None], rcond=None)[0][1]
    return V2, (u1 if theta is None else CubicSpline(r.theta, u1)(theta))


@pytest.mark.slow
def test_body_force_alone_agrees_with_the_ale_level():
    """Independent route (the ALE level): alpha = 0.6, f = 20, no flow, h = 0.05, each level on
    its own mesh: V2 to 1e-3 (measured 7.9e-6), u1 to 1e-3 of its size (measured 1.2e-4; on
    one mesh 2.3e-5 and 4.6e-4)."""
    r = second_order(0.6, f=20.0, poiseuille=0.0, h=0.05)
    V2_ale, u1_ale = _ale_coefficients(0.6, 20.0, 0.0, 0.05, theta=r.theta)
    assert r.V2 == pytest.approx(V2_ale, rel=1e-3)
    assert np.abs(r.u1_r - u1_ale).max() < 1e-3 * np.abs(u1_ale).max()
    assert r.V2 < 0 and r.V0 > 0


def _check_flow_against_ale(alpha, h, u1_tol, eps=EPS_FIT):
    r = second_order(alpha, h=h)
    V2_ale, u1_ale = _ale_coefficients(alpha, 0.0, 1.0, h, eps, theta=r.theta)
    assert r.V2 == pytest.approx(V2_ale, rel=1e-3)
    assert np.abs(r.u1_r - u1_ale).max() < u1_tol * np.abs(u1_ale).max()
    return r


@pytest.mark.parametrize("alpha, h, u1_tol, eps", [
    pytest.param(0.6, 0.05, 2e-3, EPS_FIT, marks=pytest.mark.slow),
    pytest.param(0.8, 0.08, 1e-3, EPS_FIT_NARROW_GAP, marks=pytest.mark.slow)])
def test_poiseuille_flow_agrees_with_the_ale_level(alpha, h, u1_tol, eps):
    """Independent route (the ALE level): Poiseuille flow, the same ``h`` (each level on its
    mesh): V2 to 1e-3 (measured 4.4e-4 at alpha = 0.8, h = 0.08; on one mesh, before the ALE
    level had its own, 1.2e-4 at alpha = 0.6, h = 0.05, and 1.4e-4), u1 to ``u1_tol`` of its
    size (measured 4.6e-4; on one mesh 1.06e-3 and 6.0e-4; at alpha = 0.6 the two
    discretisations meet 1e-3 from h = 0.035, the slow test below). At 0.6 the elastic
    particle is slower than the rigid one, at 0.8 faster; at both the second-order
    displacement moves both poles downstream."""
    r = _check_flow_against_ale(alpha, h, u1_tol, eps)
    assert (r.V2 < 0) == (alpha < 0.63)
    assert r.u1_r[0] > 0 and r.u1_r[-1] > 0


@pytest.mark.slow
@pytest.mark.parametrize("alpha", [0.2, 0.4, 0.6])
def test_poiseuille_flow_agrees_with_the_ale_level_to_1e_3(alpha):
    """Independent route (the ALE level): h = 0.035, each level on its own mesh: V2 to 1e-3
    (measured 2.4e-5 / 6.6e-5 / 4.9e-5 at alpha = 0.2 / 0.4 / 0.6) and u1 to 1.5e-3 of its
    size (5.2e-4 / 1.04e-3 / 6.5e-4). The 1.04e-3 is the second order's: its u1 wiggles from
    node to node near the front pole on its mesh (4.6e-5 of 0.044 at 5 degrees), where the
    ALE's, on its layered mesh, is smooth; when the two shared a mesh they shared the wiggle
    (7.7e-4 then)."""
    _check_flow_against_ale(alpha, 0.035, 1.5e-3)


def _unbounded_second_order(nu=None):
    """Exact second order of a neo-Hookean sphere (radius ``a``, Poisson ratio ``nu``)
    pushed by a uniform body force ``f`` through unbounded fluid at rest, derived here from
    scratch with sympy (none of the package is used): the leading order is linear
    elasticity (``nu = 1/2``: ``u0 = f/9 (z X - 2 |X|^2 e_z)``; else a quadratic ansatz
    solved here, ``p0 = -lambda div u0``) plus the translation that makes ``u0`` tangential
    on the sphere (no leading-order shape change, Murata 1980); the second-order solid
    (module docstring of :mod:`skfsi.second_order`: ``det F = 1`` or ``ln J + eps p /
    kappa = 0``, Nanson's ``cof F``) has a cubic solution, found by a polynomial ansatz; the
    shape ``r = a + eps^2 s2``, ``s2 = u1 . N + |u0|^2 / (2 a)``, and Brenner's drag of a
    near-sphere ``6 pi a U (1 + f0 - f2 / 5)`` give ``V2 = U0 (f2 / 5 - f0)``. Returns
    ``V2 / (a^4 f^3)`` and the ``P2`` coefficient of ``s2 / (a^3 f^2)``: at ``nu = 1/2``
    -74/69255 and -37/1539 (an oblate particle, slower than the rigid one, the sign Nasouri
    et al. 2017 report; ``f0 = 0``, the volume is kept)."""
    x, y, z, a, f = sp.symbols("x y z a f", positive=True)
    X, ez, I3 = sp.Matrix([x, y, z]), sp.Matrix([0, 0, 1]), sp.eye(3)
    r2 = X.dot(X)

    def grad(v):
        return v.jacobian(X)

    def div(P):
        return sp.Matrix([sum(sp.diff(P[i, j], X[j]) for j in range(3)) for i in range(3)])

    def meridian(n):
        t = sp.Rational(n, 5)
        return {x: a * 2 * t / (1 + t * t), y: 0, z: a * (1 - t * t) / (1 + t * t)}

    U0, rr = 2 * a**2 * f / 9, sp.sqrt(r2)
    v = (3 * a / 4 * (U0 * ez / rr + U0 * z * X / rr**3)
         + a**3 / 4 * (U0 * ez / rr**3 - 3 * U0 * z * X / rr**5))
    S = -sp.Rational(3, 2) * a * U0 * z / rr**3 * I3 + grad(v) + grad(v).T
    N = X / a
    if nu is None or nu == sp.Rational(1, 2):
        lam = None
        u0 = f / 9 * (z * X - 2 * r2 * ez) + f * a**2 / 9 * ez
        A, p0 = grad(u0), -f / 9 * z
    else:
        lam = 2 * nu / (1 - 2 * nu)
        k = sp.symbols("k0:2")
        u0 = k[0] * z * X + k[1] * r2 * ez - (k[0] + k[1]) * a**2 * ez
        A = grad(u0)
        P0 = lam * A.trace() * I3 + A + A.T
        eqs = []
        for e in div(P0) + f * ez:
            eqs += sp.Poly(sp.expand(e), x, y, z).coeffs()
        eqs += [sp.simplify((P0 * N - S * N)[i].subs(meridian(2))) for i in (0, 2)]
        sol0, = sp.solve(eqs, k, dict=True)
        u0 = u0.subs(sol0)
        A, p0 = grad(u0), -lam * grad(u0).trace()
    P0 = -p0 * I3 + A + A.T
    assert div(P0) + f * ez == sp.zeros(3, 1)
    assert all(sp.simplify((P0 * N - S * N)[i].subs(meridian(n))) == 0
               for n in range(1, 6) for i in (0, 2))                  # traction balanced
    dS = sp.Matrix(3, 3, lambda i, j: sum(u0[k] * sp.diff(S[i, j], X[k]) for k in range(3)))
    t1 = dS * N - S * (A.T - A.trace() * I3) * N
    s = x * x + y * y
    c = sp.symbols("c0:14")

    def poly(coefficients, monomials):
        return sum(ci * m for ci, m in zip(coefficients, monomials, strict=True))

    u1 = (poly(c[:4], [1, z, s, z * z]) * sp.Matrix([x, y, 0])
          + poly(c[4:10], [1, z, s, z * z, s * z, z**3]) * ez)
    p1 = poly(c[10:], [1, z, s, z * z])
    B = grad(u1)
    P1 = B + B.T - p1 * I3 - A.T**2 + p0 * A.T
    if lam is None:
        mass = B.trace() - ((A * A).trace() - A.trace() ** 2) / 2
    else:
        mass = B.trace() + p1 / lam - (A * A).trace() / 2
    eqs = [c[4]]                                               # no translation
    for e in list(div(P1)) + [mass]:
        eqs += sp.Poly(sp.expand(e), x, y, z).coeffs()
    for n in range(1, 9):                                      # traction, on the meridian
        eqs += [sp.simplify((P1 * N - t1)[k].subs(meridian(n))) for k in (0, 2)]
    sol, = sp.solve(eqs, c, dict=True)
    mu = sp.symbols("mu")
    pt = {x: a * sp.sqrt(1 - mu**2), y: 0, z: a * mu}
    s2 = sp.expand(sp.simplify((u1.subs(sol).dot(N) + u0.dot(u0) / (2 * a)).subs(pt)))
    fk = [sp.integrate((2 * n + 1) / 2 * s2 / a * sp.legendre(n, mu), (mu, -1, 1))
          for n in range(3)]
    if lam is None:
        assert sp.simplify(fk[0]) == 0                         # the volume is kept
    V2 = U0 * (fk[2] / 5 - fk[0])
    return sp.simplify(V2 / (a**4 * f**3)), sp.simplify(fk[2] / (a**2 * f**2))


@pytest.mark.slow
def test_small_particles_under_a_body_force_tend_to_the_unbounded_sphere():
    """Independent route (the exact unbounded sphere): body force alone, alpha -> 0: the tube's
    ``V2 = c3 f^3`` tends to the exact unbounded value (above) with a wall correction of order
    ``alpha^3`` (measured at h = 0.08: ratio 0.99962, 0.99608, 0.96675 at alpha = 0.05, 0.1,
    0.2; order 3.08 from the last two, the first is at the mesh error, 1e-4), and so does the
    ``P2`` part of the shape (0.9987, 0.9964 at 0.05, 0.1); the leading-order surface
    displacement is a slip along the surface (its normal part, less a translation, 3e-4 of it
    at alpha = 0.05)."""
    V2_exact, f2_exact = (float(v) for v in _unbounded_second_order())
    ratio = []
    for alpha, tol in ((0.05, 2e-3), (0.1, 6e-3), (0.2, 0.05)):
        so = second_order_coefficients(alpha, h=H)
        ratio.append(so.V2_coefficients[3] / (V2_exact * alpha**4))
        ss = so.lo.solid.spaces
        u0 = post.surface_vector(ss, so.lo.x_B[: ss.nu], names=("r", "t"))
        c, s = np.cos(u0.theta), np.sin(u0.theta)
        T = (u0.r @ c) / (c @ c)
        wr, wt = u0.r - T * c, u0.t + T * s
        assert np.abs(wr).max() < 3 * alpha * tol * np.abs(wt).max()
        s2 = so.surface(1.0, 0.0).u_r + (wr**2 + wt**2) / (2 * alpha)
        f2 = 2.5 * np.trapezoid(s2 / alpha * (3 * c * c - 1) / 2 * s, u0.theta)
        assert f2 / alpha**2 == pytest.approx(f2_exact, rel=tol)
    assert ratio[0] == pytest.approx(1.0, abs=1e-3)
    order = np.log2((1 - ratio[2]) / (1 - ratio[1]))
    assert 2.8 < order < 3.3, (ratio, order)


def test_second_order_does_not_depend_on_the_tube_length(so06):
    """Consistency check: the V2 cubic of a tube twice as long agrees to 1e-4."""
    long_ = second_order_coefficients(0.6, h=H, L=6.0)
    np.testing.assert_allclose(long_.V2_coefficients, so06.V2_coefficients, rtol=1e-4)


def test_the_compressible_second_order_does_not_depend_on_the_tube_length():
    """Consistency check: the pressure level squeezes a compressible particle: with ``nu = 0.3``
    too ``V2`` (every drive) and ``u1`` are those of the tube twice as long, to 1e-3 (measured
    4.8e-4 and 4.6e-4 of their sizes, on two different meshes of ``h = 0.12``, whose own error
    in ``V2`` is about 3e-3; 2e-5 and 4e-4 at ``nu = 1/2``)."""
    short = second_order_coefficients(0.6, h=0.12, nu=0.3)
    long_ = second_order_coefficients(0.6, h=0.12, L=6.0, nu=0.3)
    np.testing.assert_allclose(long_.V2_coefficients, short.V2_coefficients, rtol=1e-3)
    s, g = short.surface(10.0, 0.0), long_.surface(10.0, 0.0)
    assert np.abs(s.u_r - g.u_r).max() < 1e-3 * np.abs(s.u_r).max()


@pytest.mark.slow
def test_mesh_convergence_of_V2():
    """Independent route (an observed order): h = 0.12, 0.08, 0.053: the differences shrink with
    an observed order above 2.5 (measured 3.4 from 0.12, 0.08, 0.05)."""
    V = [second_order_coefficients(0.6, h=h).V2(0.0) for h in (0.12, 0.08, 0.08 / 1.5)]
    d1, d2 = abs(V[1] - V[0]), abs(V[2] - V[1])
    order = np.log(d1 / d2) / np.log(1.5)
    assert order > 2.5, (V, order)


def test_oneway_bound():
    """Independent route (the formula sqrt(tol / |V2|)): the one-way bound; a negative tol is
    refused."""
    assert oneway_eps_limit(-0.0216, 1e-3) == pytest.approx(np.sqrt(1e-3 / 0.0216))
    assert oneway_eps_limit(0.0, 1e-3) == np.inf
    with pytest.raises(ValueError, match="tol"):
        oneway_eps_limit(0.1, -1.0)


def test_result_save_load_and_shape(so06, tmp_path):
    """Consistency check: the result reloads equal; its shape is X + eps u0 + eps^2 u1 and
    V_predicted is V0 + eps^2 V2."""
    r = second_order(0.6, f=-39.3, eps=0.1, so=so06)
    back = SecondOrderResult.load(r.save(tmp_path / "second.npz"))
    assert back == r and back.summary() == r.summary()
    z, rr = back.shape(0.1)
    np.testing.assert_allclose(np.hypot(z, rr)[[0, -1]],
                               0.6 + 0.1 * r.u0_r[[0, -1]] + 0.01 * r.u1_r[[0, -1]] * [1, 1],
                               atol=1e-12)
    assert r.V_predicted == pytest.approx(r.V0 + 0.01 * r.V2)


@pytest.mark.parametrize("kw", [dict(poiseuille=0.0, f=0.0), dict(poiseuille=0.5),
                                dict(eps=-0.1), dict(f=float("nan")), dict(nu=0.3)])
def test_bad_input(so06, kw):
    """Consistency check: bad second-order requests are refused."""
    with pytest.raises(ValueError):
        second_order(0.6, so=so06, **kw)


def test_a_poisson_ratio_other_than_the_reused_leading_orders_is_refused(so06):
    """Consistency check: a nu that differs from the reused leading order's is refused, not
    ignored."""
    with pytest.raises(ValueError, match="nu = 0.3 differs"):
        second_order_coefficients(0.6, lo=so06.lo, nu=0.3)
    assert second_order(0.6, so=so06, nu=0.5).nu == 0.5


def test_cli_second_json_and_plot(capsys, tmp_path):
    """Consistency check: ``skfsi second --json`` has its keys and V_predicted = V0 + eps^2 V2;
    the figure is drawn."""
    png = tmp_path / "shape.png"
    assert main(["second", "--alpha", "0.6", "--h", "0.12", "--eps", "0.2", "--json",
                 "--plot", str(png)]) == 0
    out = json.loads(capsys.readouterr().out)
    assert {"alpha", "f", "V0", "V2", "V2_coefficients", "V_predicted", "eps_oneway"} <= set(out)
    assert out["V_predicted"] == pytest.approx(out["V0"] + 0.04 * out["V2"])
    assert len(out["V2_coefficients"]) == 4 and png.stat().st_size > 10_000


def test_cli_second_alpha_table(capsys, tmp_path):
    """Consistency check: ``skfsi second --alpha a,b`` tabulates V2(alpha), negative with the
    flow below 0.63, and draws it."""
    png = tmp_path / "v2.png"
    assert main(["second", "--alpha", "0.3,0.6", "--h", "0.12", "--json", "--plot",
                 str(png)]) == 0
    rows = json.loads(capsys.readouterr().out)["rows"]
    assert [r["alpha"] for r in rows] == [0.3, 0.6] and all(r["V2_flow"] < 0 for r in rows)
    assert png.stat().st_size > 10_000


def test_cli_second_bad_input(capsys):
    """Consistency check: --no-flow without a body force and alpha outside (0, 1) are refused."""
    assert main(["second", "--no-flow", "--h", "0.12"]) == 2
    err = capsys.readouterr().err
    assert err.count("skfsi: error:") == 1 and "body force" in err
    with pytest.raises(SystemExit) as exc:
        main(["second", "--alpha", "1.2"])
    assert exc.value.code == 2



@pytest.mark.parametrize("alpha, excess", [
    pytest.param(0.4, 1.1, marks=pytest.mark.slow),
    pytest.param(0.6, 1.25, marks=pytest.mark.slow)])
def test_the_oneway_bound_against_the_ale_level(alpha, excess):
    """Independent route (the ALE level): at ``eps = sqrt(1e-3 / |V2|)`` the ALE's ``V0 - V`` is
    1e-3 to within the next order (measured 1.06e-3 at alpha = 0.4, 1.20e-3 at 0.6: the
    departure steepens beyond eps^2), and at half that eps it is ``eps^2 |V2|`` to 5 % (1.3 %,
    4.2 %)."""
    so = second_order_coefficients(alpha, h=H)
    V2 = float(so.V2(0.0))
    e = oneway_eps_limit(V2, 1e-3)
    r = ale(alpha, eps=[e / 2, e], mesh=AleMesh(h=H))
    dep = r.V0 - r.V
    assert dep[0] == pytest.approx(-V2 * (e / 2) ** 2, rel=0.05)
    assert 1e-3 < dep[1] < excess * 1e-3


@pytest.mark.slow
def test_the_sign_of_V2_changes_below_alpha_0_7():
    """Independent route (the ALE level): at alpha = 0.7 (f = 0, h = 0.08) the elastic particle
    is faster than the rigid one: V2 = +0.1518 from both routes (agreement measured 4.5e-4,
    each on its own mesh; 2e-5 when the ALE level shared the second order's), against -0.0215
    at 0.6."""
    V2_ale, _ = _ale_coefficients(0.7, 0.0, 1.0, H)
    V2 = float(second_order_coefficients(0.7, h=H).V2(0.0))
    assert V2 > 0.1 and V2 == pytest.approx(V2_ale, rel=1e-3)


@pytest.mark.slow
def test_the_neutral_blockage_ratio():
    """Independent route (the ALE level): ``V2(alpha, f = 0)`` changes sign at alpha = 0.63092 (h
    = 0.08; 0.630993 / 0.630917 / 0.630901 / 0.630898 at h = 0.12 / 0.08 / 0.05 / 0.035,
    ``benchmarks/second_order_speed.py --root``). The ALE route there gives ``V2`` = -1.3e-5
    (against 0.0099 at 0.64 and -0.0094 at 0.62: the root to 1.5e-5 in alpha)."""
    alpha = neutral_alpha(h=H, xtol=1e-5)
    assert alpha == pytest.approx(0.63092, abs=2e-5)
    V2_ale, _ = _ale_coefficients(alpha, 0.0, 1.0, H)
    assert abs(V2_ale) < 5e-5
    with pytest.raises(ValueError, match="sign"):
        neutral_alpha(h=0.12, bracket=(0.3, 0.5))


@pytest.mark.parametrize("nu", [0.5, 0.4, 0.2])
def test_the_solid_expansion_against_the_finite_strain_solid(nu):
    """Independent route (the finite-strain solid): the second-order solid terms alone — the
    volume load ``-int Q : grad w`` and the pressure equation's right-hand side (``det F = 1``
    or, compressible, ``ln J + eps p / kappa = 0``) — against the neo-Hookean solid of the ALE
    level under a dead load (:func:`skfsi.fsi.solid.solve_solid`, an independent code):
    ``(d(eps) - eps u0) / eps^2`` tends to ``u1`` with an error that halves with ``eps``
    (first order in ``eps``)."""
    from skfem import LinearForm, asm

    from skfsi.fem.axisym import radius
    from skfsi.fem.spaces import facet_basis
    from skfsi.fsi.solid import solve_solid
    from skfsi.levels.elasticity import solid_operator
    from skfsi.levels.oneway import solid_spaces
    from skfsi.levels.perturbation.drives import _volume_constraint, _volume_load
    from skfsi.mesh.params import MeshParams
    from skfsi.mesh.tube import INTERFACE, SOLID, build_mesh

    @LinearForm
    def traction(v, w):
        z, r = w.x
        th = np.arctan2(r, z)
        tn, tt = np.cos(th) + 0.5 * np.cos(2 * th), 0.3 * np.sin(th)
        t = tn * np.array([np.cos(th), np.sin(th)]) + tt * np.array([-np.sin(th), np.cos(th)])
        return (t[0] * v[0] + t[1] * v[1]) * radius(w)

    tube = build_mesh(MeshParams(0.6, h=0.15, L=1.8))
    ss = solid_spaces(tube)
    load = asm(traction, facet_basis(tube, INTERFACE, tube.elements(SOLID)))
    sop = solid_operator(ss, nu=nu)
    (x0, _), = sop.solve([load])
    u0f, p0f = ss.u.interpolate(x0[: ss.nu]), ss.p.interpolate(x0[ss.nu:])
    (x1, _), = sop.solve([np.concatenate([
        asm(_volume_load, ss.u, u0=u0f, p0=p0f),
        asm(_volume_constraint, ss.p, u0=u0f, c=float(nu == 0.5))])])
    u0, u1 = x0[: ss.nu], x1[: ss.nu]
    bulk = None if nu == 0.5 else 2 * nu / (1 - 2 * nu)
    err = [np.abs((solve_solid(tube, e, load, bulk=bulk)[0] - e * u0) / e**2 - u1).max()
           for e in (0.02, 0.01)]
    assert err[1] < 0.02 * np.abs(u1).max()
    assert err[0] / err[1] == pytest.approx(2, rel=0.05)


@pytest.mark.parametrize("nu, exact", [
    pytest.param(0.3, -3.19416224e-4, marks=pytest.mark.slow),
    pytest.param(0.1, 1.06363915e-3, marks=pytest.mark.slow)])
def test_a_small_compressible_particle_under_a_body_force_tends_to_the_unbounded_one(nu,
                                                                                     exact):
    """Independent route (the exact unbounded sphere): the compressible second order in the tube
    tends to the exact unbounded sphere of the same ``nu`` (:func:`_unbounded_second_order`;
    at 0.5 -1.0685e-3, 0.3 -3.194e-4, 0.2 +2.606e-4, 0.1 +1.0636e-3: the sign changes between
    0.3 and 0.2, as Murata found): ratio within 3e-3 at alpha = 0.05 (measured 1.0007, 0.9985
    at h = 0.08) and a wall correction of order ``alpha^3`` (2.96 at ``nu = 0.1`` from alpha =
    0.1, 0.2)."""
    V2_exact = float(_unbounded_second_order(sp.Rational(str(nu)))[0])
    assert V2_exact == pytest.approx(exact, rel=1e-8)
    ratio = [second_order_coefficients(alpha, h=H, nu=nu).V2_coefficients[3]
             / (V2_exact * alpha**4) for alpha in (0.05, 0.1, 0.2)]
    assert ratio[0] == pytest.approx(1.0, abs=3e-3)
    if nu == 0.1:
        order = np.log2((1 - ratio[2]) / (1 - ratio[1]))
        assert 2.7 < order < 3.3, (ratio, order)
