"""One-way coupled leading order against symmetry, limits, published values and refinement."""

import json

import numpy as np
import pytest

from skfsi import reference
from skfsi.levels.oneway import OneWayResult, SmallStrainWarning, leading_order, one_way


@pytest.fixture(scope="module")
def lo06():
    return leading_order(0.6)


def test_loads_balance(lo06):
    # Poiseuille drive: the consistent load balances to rounding
    """Consistency check: the two drives' solid loads balance (the body force to the curved
    sphere's volume error)."""
    assert abs(lo06.imbalance_P) < 1e-10
    # body-force drive: balanced up to the volume error of the curved P2 sphere (~1e-7)
    assert abs(lo06.imbalance_B) < 1e-6


def test_poiseuille_alone_gives_a_bullet_pointing_downstream(lo06):
    """Independent route (Stokes reversibility): the flow's shape is a downstream bullet, odd
    about the equator."""
    front, rear = lo06.front_rear(0.0)
    assert front > 0.3 and rear < -0.3
    # Stokes reversibility: the leading-order shape is odd about the equator
    s = lo06.surface(0.0)
    th = np.linspace(0.05, np.pi / 2, 9)
    np.testing.assert_allclose(s.at("u_r", th), -s.at("u_r", np.pi - th), atol=2e-4)


def test_body_force_alone_deforms_only_through_the_wall():
    """Independent route (the unbounded limit, Murata): per unit traction scale (f alpha for a
    displacement f alpha^2 / mu), the body-force deformation vanishes as alpha -> 0 (a
    sedimenting sphere in unbounded fluid stays round)."""
    ratios = []
    for a in (0.1, 0.2, 0.4):
        s = leading_order(a, h=0.08)
        ub = s.surface(1.0)
        up = s.surface(0.0)
        ratios.append(np.abs(ub.u_r - up.u_r).max() / a**2)
    assert ratios[0] < ratios[1] < ratios[2]
    assert ratios[0] < 0.05 * ratios[2]


def test_published_values_at_alpha_06(lo06):
    """Independent route (the paper's numbers): V0 at the published forces and f* = -39.3 at
    alpha = 0.6."""
    for f, V0 in reference.PUBLISHED_ALPHA_06["f_to_V0"].items():
        assert lo06.V0(f) == pytest.approx(V0, abs=1.5e-3), f
    # f = -39.3 leaves little deformation at the front: the critical force is close to it
    assert lo06.f_critical == pytest.approx(-39.3, rel=0.01)
    front0, _ = lo06.front_rear(0.0)
    assert abs(lo06.front_rear(-39.3)[0]) < 0.01 * front0


def test_superposition_is_exact(lo06):
    """Consistency check: the shape and stress at any f are the superposition of the two drives."""
    f = 17.0
    sP, sB, sf = lo06.surface(0.0), lo06.surface(1.0), lo06.surface(f)
    np.testing.assert_allclose(sf.u_r, sP.u_r + f * (sB.u_r - sP.u_r), atol=1e-12)
    lo_min, lo_max = lo06.sigma_rtheta_range([f])
    st = lo06.stress(f)
    assert lo_min[0] == pytest.approx(st.sigma_rtheta.min()) and \
        lo_max[0] == pytest.approx(st.sigma_rtheta.max())


@pytest.mark.slow
def test_first_order_velocity_vanishes_and_shrinks_with_refinement():
    """Independent route (theory: V1 = 0): the computed V1 falls faster than h^2 with refinement."""
    hs = np.array([0.1, 0.07, 0.05, 0.035])
    V1 = np.array([abs(leading_order(0.6, h=h).first_order(100.3).V1) for h in hs])
    assert V1[-1] < 1e-6 and V1[-1] < V1[0] / 30, V1
    assert np.polyfit(np.log(hs), np.log(V1), 1)[0] > 2


def test_surface_displacement_is_mesh_independent(lo06):
    """Consistency check: the surface displacement and f* on a finer mesh agree to 1e-4."""
    fine = leading_order(0.6, h=0.035)
    th = np.linspace(0, np.pi, 41)
    for f in (0.0, -107.7, 100.3):
        a, b = lo06.surface(f), fine.surface(f)
        scale = np.abs(b.u_r).max()
        assert np.abs(a.at("u_r", th) - b.at("u_r", th)).max() < 1e-4 * scale
        assert np.abs(a.at("u_theta", th) - b.at("u_theta", th)).max() < 1e-4 * scale
    assert abs(lo06.f_critical / fine.f_critical - 1) < 1e-4


def test_one_way_result_save_load_and_warning(lo06, tmp_path):
    """Consistency check: the result reloads equal (files of 0.3 too); the shape at eps = 0 is
    the sphere; a large strain warns."""
    r = one_way(0.6, f=-39.3, eps=0.1, lo=lo06)
    assert r.small_strain and r.V0 == pytest.approx(0.493, abs=1.5e-3)
    assert r.sigma_rtheta_min < 0
    back = OneWayResult.load(r.save(tmp_path / "ow.npz"))
    assert back == r and back.summary() == r.summary()
    assert r.u_r_front == pytest.approx(0.1 * r.u0_r_front, rel=1e-15)
    old = {k: v for k, v in r.summary().items()
           if k not in ("u0_r_front", "u0_r_rear", "h", "L", "nu", "version")}
    old.update(u_r_front=r.u0_r_front, u_r_rear=r.u0_r_rear)    # 0.3's keys, per unit eps
    np.savez(tmp_path / "old.npz", summary=json.dumps(old), theta=r.theta, u_r=r.u0_r,
             u_theta=r.u0_theta)
    assert OneWayResult.load(tmp_path / "old.npz").summary() == {
        **r.summary(), "h": None, "L": None, "version": "before 0.5.0"}
    np.testing.assert_array_equal(back.u0_r, r.u0_r)
    z, rr = r.shape(0.0)
    np.testing.assert_allclose(np.hypot(z, rr), 0.6, atol=1e-12)
    with pytest.warns(SmallStrainWarning):
        one_way(0.6, f=100.3, eps=0.2, lo=lo06)


@pytest.mark.parametrize("kwargs", [dict(eps=-0.1), dict(eps=float("nan")),
                                    dict(f=float("inf")), dict(alpha=1.2)])
def test_bad_input(kwargs):
    """Consistency check: bad one-way parameters are refused."""
    args = dict(alpha=0.6, f=0.0, eps=0.1) | kwargs
    with pytest.raises(ValueError):
        one_way(args.pop("alpha"), h=0.2, **args)


def test_leading_order_does_not_depend_on_the_tube_length():
    """Consistency check: u0 at the front and rear and f* from L = 3 and 6 agree to the mesh
    error (5e-5)."""
    short, long_ = (leading_order(0.6, h=0.08, L=L) for L in (3.0, 6.0))
    for f in (0.0, 1.0):
        np.testing.assert_allclose(short.front_rear(f), long_.front_rear(f), rtol=5e-5)
    assert short.f_critical == pytest.approx(long_.f_critical, rel=1e-4)


def test_a_compressible_particle_deforms_more():
    """Consistency check: ``nu < 1/2`` at the one-way level (measured front u0_r at alpha 0.6:
    0.367 / 0.419 / 0.596 / 0.906 for nu = 0.5 / 0.45 / 0.3 / 0.1); nu -> 1/2 is the
    incompressible answer; V1 still vanishes."""
    from skfsi.levels.oneway import one_way

    fronts = [one_way(0.6, eps=0.05, h=0.12, nu=nu).u0_r_front for nu in (0.5, 0.3, 0.1)]
    assert fronts[0] < fronts[1] < fronts[2]
    near = one_way(0.6, eps=0.05, h=0.12, nu=0.5 - 1e-8).u0_r_front
    assert near == pytest.approx(fronts[0], rel=1e-6)
    assert abs(one_way(0.6, eps=0.05, h=0.12, nu=0.3).V1) < 1e-4


# --- a power-law fluid: one flow solve per body force, the solid linear in its load -------

def test_power_law_one_way_of_index_one_is_the_newtonian_level():
    """Independent route (the superposed linear level): the power-law one-way route at flow
    index 1 gives the Newtonian V0, u0, f_critical and V1 on the same mesh to round-off
    (measured 1e-14, 2e-12, 1e-10, 3e-15)."""
    from skfsi.levels.shear_thinning import power_law_leading_order
    from skfsi.mesh.params import MeshParams
    from skfsi.mesh.tube import build_mesh
    from skfsi.rheology import PowerLaw
    tube = build_mesh(MeshParams(0.6, h=0.12, far=2.0))
    power = OneWayResult(**power_law_leading_order(tube, 3.0, PowerLaw(1.0)), eps=0.1,
                         small_strain=True, seconds=0.0)
    linear = one_way(0.6, f=3.0, eps=0.1, tube=tube)
    assert power.V0 == pytest.approx(linear.V0, abs=1e-12)
    np.testing.assert_allclose(power.u0_r, linear.u0_r, atol=1e-10)
    assert power.f_critical == pytest.approx(linear.f_critical, rel=1e-8)
    assert power.V1 == pytest.approx(linear.V1, abs=1e-12)


def test_power_law_u0_is_the_ale_stiff_starts_on_the_same_mesh():
    """Independent route (the ALE's own fluid fluxes and its neo-Hookean solid at eps =
    1e-4): in a power law (n = 0.7, f = 2) the stiff start's displacement per unit eps is the
    one-way u0 on the same layered mesh to O(eps) (measured 8.5e-6 of 0.33)."""
    from skfsi.fsi.level import ale
    from skfsi.fsi.options import AleMesh
    from skfsi.mesh.params import FAR_RESOLVED
    from skfsi.mesh.tube import build_mesh
    from skfsi.rheology import PowerLaw
    law, spec = PowerLaw(0.7), AleMesh(h=0.16)
    march = ale(0.6, f=2.0, eps=[0.03], mesh=spec, medium=law)
    ow = one_way(0.6, f=2.0, eps=0.03, tube=build_mesh(spec.params(0.6, FAR_RESOLVED)),
                 medium=law)
    scale = np.max(np.abs(ow.u0_r))
    assert np.max(np.abs(march.u0_r - ow.u0_r)) < 1e-4 * scale
    assert np.max(np.abs(march.u0_theta - ow.u0_theta)) < 1e-4 * scale
    assert march.V0 == pytest.approx(ow.V0, abs=1e-8)


@pytest.mark.slow
def test_power_law_one_way_regularisation_critical_force_and_V1():
    """Consistency check: dividing the regularisation by 10 moves V0, u0 and f_critical by
    less than 1e-6 relative (measured 6e-9, 4e-8, 4e-9); the front displacement vanishes at
    f_critical (to 1e-10 of its value at f = 0); V1 is zero to the mesh's accuracy (the
    fore-aft symmetry; measured 8e-7)."""
    from skfsi.rheology import PowerLaw
    base = one_way(0.6, f=3.0, eps=0.1, h=0.1, medium=PowerLaw(0.7))
    finer = one_way(0.6, f=3.0, eps=0.1, h=0.1, medium=PowerLaw(0.7, delta=1e-4))
    assert finer.V0 == pytest.approx(base.V0, rel=1e-6)
    assert finer.u0_r_front == pytest.approx(base.u0_r_front, rel=1e-6)
    assert finer.f_critical == pytest.approx(base.f_critical, rel=1e-6)
    at = one_way(0.6, f=base.f_critical, eps=0.1, h=0.1, medium=PowerLaw(0.7))
    assert abs(at.u0_r_front) < 1e-10 * abs(base.u0_r_front)
    assert abs(base.V1) < 1e-5 * base.V0
    assert base.medium == {"flow_index": 0.7, "delta": 1e-3}


def test_cli_oneway_in_a_power_law_fluid(capsys):
    """Consistency check: ``skfsi oneway --flow-index 0.6`` is ``one_way(medium=
    PowerLaw(0.6))``; the series refuses a power law in one line."""
    import json

    from skfsi.cli.app import main
    from skfsi.rheology import PowerLaw
    assert main(["oneway", "--alpha", "0.6", "--h", "0.16", "--json", "--flow-index",
                 "0.6"]) == 0
    out = json.loads(capsys.readouterr().out)
    r = one_way(0.6, h=0.16, medium=PowerLaw(0.6))
    assert out["medium"] == {"flow_index": 0.6, "delta": 1e-3} and out["V0"] == r.V0
    assert out["V2"] is None
    assert main(["oneway", "--alpha", "0.6", "--method", "reflections",
                 "--flow-index", "0.6"]) == 2
    assert "needs a Newtonian fluid" in capsys.readouterr().err
