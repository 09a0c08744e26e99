"""Rigid-sphere level against limits, closed forms, published values and itself refined."""

import numpy as np
import pytest

from skfsi import reference
from skfsi.levels.rigid import RigidResult, free_particle, rigid_sphere
from skfsi.mesh.params import MeshParams


@pytest.fixture(scope="module")
def at06():
    return rigid_sphere(0.6)


@pytest.mark.slow
def test_observed_convergence_order_of_K():
    """Independent route (an observed order): successive differences of K over four meshes (h
    ratio 4/3) decay like h^p, p ~ 3-4."""
    hs = np.array([0.08, 0.06, 0.045, 0.034])
    K = np.array([rigid_sphere(0.6, h=h).K for h in hs])
    dK = np.abs(np.diff(K))
    p = np.polyfit(np.log(hs[:-1]), np.log(dK), 1)[0]
    assert 2.7 < p < 5.0, p
    # monotone from one side: the differences have one sign
    assert np.all(np.diff(K) < 0) or np.all(np.diff(K) > 0)


@pytest.mark.parametrize("alpha", [0.05, 0.1])
def test_small_sphere_limits(alpha):
    """Independent route (Haberman & Sayre's expansion, Faxen's law): K, V_hat and D/K of a small
    sphere."""
    r = rigid_sphere(alpha)
    # K -> 1 as 1 / (1 - 2.1044 alpha + O(alpha^3)) = 1 + 2.1044 alpha + 4.4285 alpha^2 + ...
    assert (r.K - 1) / alpha == pytest.approx(2.1044 + 4.4285 * alpha, abs=10 * alpha**2)
    # force-free velocity: Faxen's 1 - 2 alpha^2 / 3, the wall entering at higher order
    assert abs(r.V_hat - reference.faxen_V_hat(alpha)) < 1e-3 * alpha**2
    # and D -> 1 - 2 alpha^2 / 3 once the common wall factor K is divided out
    assert r.D / r.K == pytest.approx(reference.faxen_V_hat(alpha), abs=0.01 * alpha**2)


@pytest.mark.parametrize("alpha", [0.1, 0.2, 0.3])
def test_haberman_sayre_where_accurate(alpha):
    """Independent route (Haberman & Sayre): K to 5e-4 where their formula holds."""
    assert rigid_sphere(alpha).K == pytest.approx(reference.haberman_sayre_K(alpha), rel=5e-4)


def test_haberman_sayre_badly_wrong_beyond_half(at06):
    """Independent route (Haberman & Sayre): beyond alpha = 0.5 their formula is off by more than
    2 %, as known."""
    assert abs(at06.K / reference.haberman_sayre_K(0.6) - 1) > 0.02


def test_published_values_at_alpha_06(at06):
    """Independent route (the paper's numbers): V_hat, K and V0 at the published forces, alpha =
    0.6."""
    pub = reference.PUBLISHED_ALPHA_06
    assert at06.V_hat == pytest.approx(pub["V_hat"], abs=5e-4)
    assert at06.K == pytest.approx(pub["K"], abs=5e-3)
    for f, V0 in pub["f_to_V0"].items():
        V = at06.V_hat + 2 * 0.6**2 * f / (9 * at06.K)
        assert V == pytest.approx(V0, abs=1.5e-3), f


def test_lubrication_growth():
    """Independent route (Bungay & Brenner): K ~ delta^(-5/2) as alpha -> 1, approaching Bungay &
    Brenner's coefficient."""
    alphas = np.array([0.9, 0.95, 0.97])
    K = np.array([rigid_sphere(a).K for a in alphas])
    delta = (1 - alphas) / alphas
    slopes = np.diff(np.log(K)) / np.diff(np.log(delta))
    assert np.all((-2.6 < slopes) & (slopes < -2.3)), slopes
    ratio = K / np.array([reference.lubrication_K(a) for a in alphas])
    assert np.all(np.diff(ratio) > 0) and 0.93 < ratio[-1] < 1.0, ratio


def test_tube_length_independence(at06):
    """Consistency check: the default L = 3 is converged: a 50 % longer tube moves K and V_hat by
    < 1e-7 relative (measured 2e-8), while a short tube (L = 1.6) moves K by 1.6e-4."""
    long = rigid_sphere(0.6, L=4.5)
    short = rigid_sphere(0.6, L=1.6)
    assert abs(long.K / at06.K - 1) < 1e-7
    assert abs(long.V_hat / at06.V_hat - 1) < 1e-7
    assert abs(short.K / long.K - 1) > 10 * abs(at06.K / long.K - 1)


@pytest.mark.parametrize("f", [0.0, -39.3, 100.3])
def test_single_solve_with_V_unknown_agrees_with_superposition(at06, f):
    """Independent route (one solve with V unknown): the superposed V0 and a force-free state."""
    V, x = free_particle(at06.operator, f=f)
    assert V == pytest.approx(at06.V_hat + 2 * 0.6**2 * f / (9 * at06.K), rel=1e-10, abs=1e-12)
    # and the state it returns is force-free
    drag = at06.operator.drag(x)
    assert drag == pytest.approx(-f * 4 / 3 * np.pi * 0.6**3, abs=1e-8 * max(1, abs(f)))


def test_superposed_state_is_force_free(at06):
    """Consistency check: the superposed state at V0 carries no net force; a body force is
    balanced by the drag."""
    assert abs(at06.drag()) < 1e-9 * 6 * np.pi * 0.6 * at06.K
    r = rigid_sphere(0.6, f=31.0)
    assert r.V0 == pytest.approx(1.0, abs=1.5e-3)
    assert r.drag() == pytest.approx(-31.0 * 4 / 3 * np.pi * 0.6**3, rel=1e-9)


def test_frames(at06):
    """Consistency check: lab and particle frames differ by V0; an unknown frame is refused."""
    lab, particle = at06.velocity("lab"), at06.velocity("particle")
    z = at06.spaces.component_dofs("z")
    np.testing.assert_allclose(lab[z] - particle[z], at06.V0)
    with pytest.raises(ValueError, match="frame"):
        at06.velocity("moving")


def test_save_and_reload(at06, tmp_path):
    """Consistency check: the result reloads equal, with its operator rebuilt."""
    path = at06.save(tmp_path / "rigid.npz")
    back = RigidResult.load(path)
    assert back.K == at06.K and back.D == at06.D and back.mesh == at06.mesh
    np.testing.assert_array_equal(back.state(), at06.state())
    assert back.drag() == pytest.approx(at06.drag(), abs=1e-12)


def test_bad_input():
    """Consistency check: bad rigid-sphere parameters and an unknown solver are refused."""
    for kwargs in (dict(alpha=1.0), dict(alpha=-0.1), dict(alpha=0.5, f=float("nan")),
                   dict(alpha=0.5, h=0), dict(alpha=0.5, L=1.0)):
        with pytest.raises(ValueError):
            rigid_sphere(**kwargs)
    with pytest.raises(ValueError, match="solver"):
        rigid_sphere(0.5, h=0.2, solver="magic")
    assert MeshParams(0.5).h == 0.05
