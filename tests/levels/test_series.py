"""The semi-analytic series against exact limits, the FEM level and itself."""

from pathlib import Path

import numpy as np
import pytest

from skfsi import reference
from skfsi.levels.series import (
    TruncationWarning,
    build_system,
    direct,
    factors_from,
    lambda_quadrature,
    reflections,
    series_solid,
    unbounded,
    wall_data,
)


def test_module_has_no_finite_element_dependency(modules_imported):
    """Consistency check: the series imports no finite-element code (so it is an independent
    route)."""
    series = Path(__file__).resolve().parents[2] / "skfsi" / "levels" / "series"
    imported = modules_imported(series.glob("*.py"))
    ours = {m for m in imported if m.startswith("skfsi.levels.series")}
    assert imported - ours <= {"__future__", "math", "time", "warnings", "dataclasses", "numpy",
                               "scipy.special", "skfsi.checks", "skfsi.results"}, imported


def test_wall_data_reproduces_the_sphere_modes():
    """Independent route (the closed-form modes): Fourier-Bessel wall data against the
    closed-form mode at points of the wall."""
    from scipy.special import eval_legendre

    lam, w = lambda_quadrature(0.5, 12)
    for n in (2, 4, 6):
        for kind, power in (("b", 1 - n), ("d", 3 - n)):
            hat, _ = wall_data(n, kind, 0.5, lam)
            for z in (0.0, 0.7, 2.0):
                r = np.hypot(z, 1.0)
                J = (eval_legendre(n - 2, z / r) - eval_legendre(n, z / r)) / (2 * n - 1)
                exact = (r / 0.5) ** power * J
                series = np.sum(w * hat * np.exp(-lam) * np.cos(lam * z))
                assert series == pytest.approx(exact, rel=1e-10, abs=1e-13), (n, kind, z)


@pytest.mark.parametrize("alpha", [0.05, 0.3, 0.7])
def test_first_reflection_is_the_unbounded_result(alpha):
    """Independent route (Stokes' and Faxen's laws): no wall: Stokes' law (K = 1) and Faxen's law
    (D = 1 - 2 alpha^2 / 3) exactly."""
    sys_ = build_system(alpha, 3)
    D, K = factors_from(sys_, sys_.s1["P"], sys_.s1["T"])
    assert K == pytest.approx(1.0, abs=1e-15)
    assert D == pytest.approx(reference.faxen_V_hat(alpha), abs=1e-15)


def test_small_sphere_limits():
    """Independent route (Haberman & Sayre, Faxen): K and V_hat of a small sphere."""
    r = direct(0.02)
    assert (r.K - 1) / 0.02 == pytest.approx(2.1044, abs=0.12)
    assert r.V_hat == pytest.approx(reference.faxen_V_hat(0.02), abs=1e-3 * 0.02**2)
    # Haberman & Sayre round the first coefficient to 2.1050 (2.10444): 1.1e-5 at alpha = 0.02
    assert r.K == pytest.approx(reference.haberman_sayre_K(0.02), rel=1.5e-5)


@pytest.mark.parametrize("alpha, h_rel", [(0.2, 5e-6), (0.6, 5e-6), (0.9, 3e-5)])
def test_agrees_with_the_finite_element_level(alpha, h_rel):
    """Independent route (FEM): two methods that share no code, to the FEM accuracy of the
    default mesh."""
    from skfsi.levels.rigid import rigid_sphere

    fem, series = rigid_sphere(alpha), direct(alpha)
    for key in ("K", "D"):
        assert getattr(fem, key) == pytest.approx(getattr(series, key), rel=h_rel), key
    assert fem.V_hat == pytest.approx(series.V_hat, rel=1e-6)


@pytest.mark.slow
def test_fine_fem_agrees_to_1e7():
    """Independent route (FEM on a fine mesh): D and K to 5e-7."""
    from skfsi.levels.rigid import rigid_sphere

    fem, series = rigid_sphere(0.6, h=0.025), direct(0.6)
    assert abs(fem.K / series.K - 1) < 5e-7 and abs(fem.D / series.D - 1) < 5e-7


@pytest.mark.parametrize("alpha", [0.6, 0.9])
def test_exponential_convergence_in_N(alpha):
    """Independent route (an observed rate): the truncation error falls exponentially in N."""
    r = direct(alpha, tol=1e-11)
    N = np.array([h[0] for h in r.history])
    err = np.array([abs(h[2] / r.K - 1) for h in r.history])
    pick = (err > 1e-10) & (N >= 2)
    # log(error) is linear in N: a straight-line fit explains it and its slope is negative
    slope, icpt = np.polyfit(N[pick], np.log(err[pick]), 1)
    resid = np.log(err[pick]) - (slope * N[pick] + icpt)
    assert slope < -0.3 and np.abs(resid).max() < 2.5, (slope, resid)
    assert err[pick].size >= 4


def test_direct_reaches_1e9_up_to_alpha_09():
    """Consistency check: the chosen truncation is within 1e-9 of ten more modes, up to alpha =
    0.9."""
    for a in (0.1, 0.5, 0.8, 0.9):
        r = direct(a, tol=1e-10)
        finer = direct(a, N=r.N + 10)
        assert abs(r.K / finer.K - 1) < 1e-9 and abs(r.D / finer.D - 1) < 1e-9


@pytest.mark.slow
def test_lubrication_limit_approached_at_alpha_099():
    """Independent route (the lubrication limit): K approaches it from below as alpha -> 1."""
    ratios = [direct(a, tol=1e-8).K / reference.lubrication_K(a) for a in (0.95, 0.97, 0.99)]
    assert np.all(np.diff(ratios) > 0) and 0.985 < ratios[-1] < 1.0, ratios


def test_V_hat_approaches_the_mean_speed_with_the_lubrication_correction():
    """Independent route (the lubrication limit): ``V_hat -> 1/2 + 2 (1 - alpha) / 3``: the
    series' error falls like ``(1 - alpha)^2`` (measured order 2.1-2.2 between 0.9 and 0.98, a
    log factor slowly creeping in), where the mean speed alone is off at first order."""
    gaps = np.array([0.1, 0.05, 0.02])
    err = [abs(direct(1 - g, tol=1e-8).V_hat - reference.lubrication_V_hat(1 - g)) for g in gaps]
    order = np.diff(np.log(err)) / np.diff(np.log(gaps))
    assert np.all((1.9 < order) & (order < 2.4)), order
    mean = [abs(direct(1 - g, tol=1e-8).V_hat - 0.5) for g in gaps]
    assert np.all(np.diff(np.log(mean)) / np.diff(np.log(gaps)) < 1.1)


def test_reflections_converge_to_direct_at_rate_one_minus_one_over_K():
    """Independent route (the direct solve): the reflections converge to it at the rate 1 - 1/K,
    monotonically."""
    d = direct(0.6, N=6)
    r = reflections(0.6, N=6, tol=1e-13)
    assert r.K == pytest.approx(d.K, rel=1e-10) and r.D == pytest.approx(d.D, rel=1e-10)
    errs = np.abs(np.array([h[1] for h in r.history]) - d.K)
    ratio = errs[40] / errs[39]
    assert ratio == pytest.approx(1 - 1 / d.K, abs=0.01)
    # partial sums approach the limit from one side
    assert np.all(np.diff(np.array([h[1] for h in r.history])[:60]) > 0)


def test_paper_truncation_and_stopping_rule():
    """Independent route (the paper's numbers): N = 3 and 'latest contribution below 1e-5 of the
    total', as in the paper."""
    paper = reflections(0.6, N=3, tol=1e-5)
    assert 50 < paper.reflections < 500                     # hundreds at alpha = 0.6
    exact = direct(0.6)
    # the stopping rule leaves an error of order K * tol; the N = 3 truncation 1.4e-5
    assert abs(paper.K / exact.K - 1) < 2 * exact.K * 1e-5
    assert abs(direct(0.6, N=3).K / exact.K - 1) == pytest.approx(1.35e-5, rel=0.1)
    # alpha <= 0.8 is where N = 3 stays within 0.4 % of K (8 % at 0.9)
    assert abs(direct(0.8, N=3).K / direct(0.8).K - 1) < 4e-3
    assert abs(direct(0.9, N=3).K / direct(0.9).K - 1) > 5e-2


def test_bad_input_and_unreachable_tolerance():
    """Consistency check: bad series requests are refused; an unreachable tolerance warns."""
    for kwargs in (dict(alpha=1.0), dict(alpha=0.5, N=0), dict(alpha=0.5, N=2.5),
                   dict(alpha=0.5, tol=0.0), dict(alpha=0.5, tol=-1),
                   dict(alpha=0.5, f=float("nan"))):
        with pytest.raises(ValueError):
            direct(**kwargs)
    with pytest.raises(ValueError):
        reflections(0.5, N=-1)
    with pytest.warns(TruncationWarning, match="not reached"):
        r = direct(0.95, tol=1e-13, N_max=12)
    assert r.N == 12 and np.isfinite(r.K)


def test_converged_field_satisfies_the_boundary_conditions():
    """Independent route (the boundary conditions): no slip on the wall and the sphere, the
    Poiseuille flux."""
    from skfsi.levels.series import field

    r = direct(0.6)
    z = np.linspace(-2.5, 2.5, 41)
    th = np.linspace(0.01, np.pi - 0.01, 41)
    for V in (0.0, 1.0, r.V0):
        wall = field(r, z, np.ones_like(z), V=V)
        assert np.abs(wall.u_z).max() < 1e-12 and np.abs(wall.u_rho).max() < 1e-12
        assert np.abs(wall.psi + 0.25).max() < 1e-12            # Poiseuille flux pi / 2
        sphere = field(r, 0.6 * np.cos(th), 0.6 * np.sin(th), V=V)
        assert np.abs(sphere.u_z - V).max() < 1e-7 and np.abs(sphere.u_rho).max() < 1e-7
    # far from the sphere the disturbance decays like exp(-4.47 z) to Poiseuille flow
    rho = np.linspace(0, 1, 5)
    near, far = (field(r, np.full(5, z0), rho).u_z - (1 - rho**2) for z0 in (2.0, 3.0))
    assert np.abs(far).max() < 1e-4 and np.abs(far).max() < 0.03 * np.abs(near).max()
    with pytest.raises(ValueError, match="fluid"):
        field(r, [0.0], [0.3])


@pytest.mark.parametrize("V", [0.0, 1.0, 0.4])
def test_traction_integrates_to_the_drag(V):
    """Independent route (the drag from D and K): the series' surface traction integrates to it."""
    from skfsi.levels.series import surface_traction

    r = direct(0.6)
    x, w = np.polynomial.legendre.leggauss(200)
    th = np.pi * (x + 1) / 2
    srr, srt = surface_traction(r, th, V=V)
    tz = srr * np.cos(th) - srt * np.sin(th)
    force = 2 * np.pi * 0.6**2 * np.sum(w * np.pi / 2 * tz * np.sin(th))
    assert force == pytest.approx(6 * np.pi * 0.6 * (r.D - V * r.K), rel=1e-9)


def test_fem_traction_converges_to_the_series():
    """Independent route (FEM): pointwise, the FEM traction recovered from the nodal load
    converges (about h^2)."""
    from skfsi.fem import post
    from skfsi.levels.rigid import rigid_sphere
    from skfsi.levels.series import surface_traction

    r = direct(0.6)
    th = np.linspace(0.3, np.pi - 0.3, 7)
    exact = surface_traction(r, th, V=r.V0)[1]
    errs = []
    for h in (0.07, 0.05):
        fem = rigid_sphere(0.6, h=h)
        fem_traction = post.recovered_traction(fem, V=r.V0).at("sigma_rtheta", th)
        errs.append(np.abs(fem_traction - exact).max())
    assert errs[1] < 0.7 * errs[0] and errs[1] < 0.01 * np.abs(exact).max()


@pytest.fixture(scope="module")
def solids():
    from skfsi.levels.oneway import leading_order
    from skfsi.levels.series import series_solid

    return series_solid(direct(0.6)), leading_order(0.6), series_solid(direct(0.6, N=3))


def test_series_solid_balances_and_is_pinned(solids):
    """Consistency check: the series' solid loads balance and its mean axial displacement is
    zero."""
    s, _, _ = solids
    assert abs(s.imbalance["P"]) < 1e-11 and abs(s.imbalance["B"]) < 1e-11
    # zero mean axial displacement: int u_z dV = -(4 pi / 3) a f_2(a) = 0
    C, D = s.coefficients(-20.0)
    assert abs(C[0] * 0.6**2 + D[0] * 0.6**4) < 1e-15


def test_series_solid_agrees_with_the_fem_one_way_level(solids):
    """Independent route (the FEM one-way level): the series' surface displacement and f* to
    5e-5."""
    s, lo, _ = solids
    th = np.linspace(0, np.pi, 61)
    for f in (0.0, -107.7, -39.3, 100.3):
        ur, ut = s.surface(f, th)
        fem = lo.surface(f)
        scale = np.abs(ur).max() + np.abs(ut).max()
        assert np.abs(fem.at("u_r", th) - ur).max() < 5e-5 * scale, f
        assert np.abs(fem.at("u_theta", th) - ut).max() < 5e-5 * scale, f
    assert s.f_critical == pytest.approx(lo.f_critical, rel=5e-5)
    # the stress inside: sigma_rtheta at the FEM quadrature points
    st = lo.stress(-39.3)
    r, th = np.hypot(st.z, st.r), np.arctan2(st.r, st.z)
    series = s.sigma_rtheta(-39.3, r, th)
    assert np.abs(series - st.sigma_rtheta).max() < 2e-3 * np.abs(series).max()


def test_paper_three_mode_tractions_explain_its_critical_force(solids):
    """Independent route (the paper's numbers): with N = 3 tractions f*(0.6) comes out as the
    paper's -39.3; converged it is -39.156."""
    s, _, s3 = solids
    assert s3.f_critical == pytest.approx(-39.3, abs=0.05)
    assert s.f_critical == pytest.approx(-39.156, abs=0.002)
    th = np.linspace(0, np.pi, 91)
    u, u3 = s.surface(0.0, th)[0], s3.surface(0.0, th)[0]
    assert 3e-3 < np.abs(u - u3).max() / np.abs(u).max() < 2e-2


def test_unbounded_is_murata_faxen_and_the_tube_enters_at_alpha_to_the_fifth():
    """Independent route (Murata, Faxen): the first reflection alone (Murata): ``K = 1``, ``D = 1
    - 2 alpha^2 / 3`` (Faxen); no change of shape under a body force alone (Murata 1980: ``u_r
    = 0`` on the surface, the material only slides along it); and its Poiseuille shape departs
    from the bounded series' by ``O(alpha^5)`` (relative rms)."""
    theta = np.linspace(0, np.pi, 41)
    rel = []
    for a in (0.05, 0.1, 0.2):
        r = unbounded(a)
        assert r.K == 1.0 and r.D == pytest.approx(1 - 2 * a**2 / 3, rel=1e-14)
        solid = series_solid(r)
        body = np.subtract(solid.surface(1.0, theta), solid.surface(0.0, theta))
        assert np.abs(body[0]).max() < 1e-14 * a**2 < np.abs(body[1]).max()
        m, b = solid.surface(0.0, theta), series_solid(direct(a)).surface(0.0, theta)
        rel.append(np.sqrt(np.sum(np.subtract(m, b) ** 2) / np.sum(np.square(b))))
    order = np.diff(np.log(rel)) / np.diff(np.log([0.05, 0.1, 0.2]))
    assert np.all((4.8 < order) & (order < 5.2)), order
