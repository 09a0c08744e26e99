"""Each study runs with quick=True and gives the number it is about; ``skfsi study``
writes its figure and data."""

import json

import numpy as np
import pytest

from skfsi.cli.app import main
from skfsi.studies import FIGURES, load


def test_rigid_convergence_quick():
    """Independent route (an observed order): K converges at order 3-5, the default mesh within
    1e-5."""
    study = load("rigid_convergence")
    data = study.run(quick=True)
    e = data["alpha"][0.6]
    assert 2.7 < e["K"]["order"] < 5.5
    assert e["K"]["error_default"] < 1e-5 and e["V_hat"]["error_default"] < 1e-6
    assert study.plot(data) is not None


def test_wall_factors_quick():
    """Independent route (the series, the paper, Haberman & Sayre): Fig. 2: FEM and series agree;
    K(0.6) is the paper's 11.09; Haberman & Sayre hold at 0.3 and not at 0.6; the lubrication
    limit is approached from above; the sedimentation velocity peaks at 0.4 (Fig. 6a)."""
    study = load("wall_factors")
    data = study.run(quick=True)
    K, Ks, D, Ds = (np.array(data[k]) for k in ("K", "K_series", "D", "D_series"))
    assert np.abs(K / Ks - 1).max() < 1e-4 and np.abs(D / Ds - 1).max() < 1e-4
    assert Ks[-1] == pytest.approx(11.09, rel=1e-3)                      # alpha = 0.6
    hs = np.array(data["K_haberman_sayre"]) / Ks - 1
    assert abs(hs[0]) < 1e-3 and abs(hs[-1]) > 1e-2
    assert np.all(np.diff(np.array(data["K_lubrication"]) / Ks) < 0)   # -> 1 as alpha -> 1
    assert data["alpha"][int(np.argmax(data["V_tilde"]))] == pytest.approx(0.4)
    assert np.all(np.diff(K) > 0) and np.all(np.diff(data["V_hat"]) < 0)
    assert study.plot(data) is not None


def test_reflection_convergence_quick():
    """Independent route (the paper's numbers): Fig. A.1: the paper's rule takes 32 reflections
    at alpha = 0.4 and 100 at 0.6, the error shrinking per reflection by a factor that
    approaches 1 as alpha grows, down to the three-mode floor."""
    study = load("reflection_convergence")
    data = study.run(quick=True)
    assert data["paper_rule"] == [32, 100]
    assert 0.5 < data["rate"][0] < data["rate"][1] < 1
    for err, floor in zip(data["error"], data["floor"], strict=True):
        assert err[-1] == pytest.approx(floor, rel=1e-2) and err[0] > 1e3 * floor
    assert study.plot(data) is not None


def test_sphere_modes_quick():
    """Independent route (the converged series): Fig. A.2: three modes beat two, and the error
    grows steeply with alpha (5.5e-4 at 0.8 with three, the map's series error)."""
    study = load("sphere_modes")
    data = study.run(quick=True)
    assert all(e3 < e2 for e2, e3 in zip(data["N2"], data["N3"], strict=True))
    assert np.all(np.diff(np.log(data["N3"])) > 2)
    assert data["N3"][-1] == pytest.approx(5.5e-4, rel=0.05)
    assert study.plot(data) is not None


def test_phase_diagram_quick():
    """Independent route (the paper's numbers): f*(0.6) = -39.2 and V0 at the published forces;
    f* rises with alpha."""
    study = load("phase_diagram")
    data = study.run(quick=True)
    assert data.f_critical[1] == pytest.approx(-39.2, abs=0.3)      # alpha = 0.6
    assert np.all(np.diff(data.f_critical) > 0)
    paper = study.against_paper(data)
    assert paper["f_critical"][0] == pytest.approx(paper["f_critical"][1], abs=0.3)
    assert paper["V0_critical"][0] == pytest.approx(paper["V0_critical"][1], abs=0.002)
    assert all(v == pytest.approx(w, abs=0.002) for v, w in paper["V0"].values())
    assert study.plot(data) is not None


def test_stress_range_quick():
    """Independent route (linearity in f): the stress envelopes are convex and concave; the
    pinned particle's shear sign."""
    study = load("stress_range")
    data = study.run(quick=True)
    f, smin, smax = data["f"], data["min"], data["max"]
    # pinned particle (f = -107.7): clockwise shear dominates the upper half
    i = np.argmin(np.abs(f + 110))
    assert smin[i] < -10 and smax[i] < 0.05 * abs(smin[i])
    # envelopes of functions linear in f: the maximum is convex, the minimum concave
    assert np.all(np.diff(smax, 2) >= -1e-9) and np.all(np.diff(smin, 2) <= 1e-9)
    assert study.plot(data) is not None


def test_first_order_flow_quick():
    """Independent route (the paper's V0, theory V1 = 0): the first-order flow recirculates at f
    = 100.3 only."""
    study = load("first_order_flow")
    data = study.run(quick=True)
    rows = {r["f"]: r for r in data["rows"]}
    assert rows[100.3]["recirculation"] and not rows[-39.3]["recirculation"]
    assert not rows[-107.7]["recirculation"]
    assert all(abs(r["V1"]) < 1e-4 for r in data["rows"])
    assert all(r["V0"] == pytest.approx(r["V0_paper"], abs=0.002) for r in data["rows"])
    assert study.plot(data) is not None


def test_ale_departure_quick():
    """Independent route (the second order, the paper's slopes): Figs. 3b, 5, 6b: the ALE departs
    from the leading order as eps^2 in V (with flow and sedimenting) and in the shape from the
    one-way one, as eps from Murata's (the paper: 2.17, 2.00, 1.07, 2.00); at eps = 0.02 the
    departure of V is the second order's eps^2 |V2| to 1 % (measured 0.05-0.5 %: the two
    routes share only the mesh)."""
    study = load("ale_departure")
    data = study.run(quick=True)
    for name in ("poiseuille", "sedimentation"):
        for row in data[name]:
            assert 1.9 < row["slope_V"] < 2.1 and 1.9 < row["slope_u_oneway"] < 2.1
            assert row["dV"][0] / (row["eps"][0] ** 2 * abs(row["V2"])) == pytest.approx(
                1, abs=0.01)
    mean = data["poiseuille_mean_slopes"]
    assert 0.95 < mean["u_murata"] < 1.2 and mean["u_oneway"] == pytest.approx(2, abs=0.05)
    assert study.plot(data) is not None


def test_rtdc_quick():
    """Independent route (dclab's LE-2D-FEM-19, Mokbel et al. 2017) on the shipped table:
    at every size with points of deformation 0.005 to 0.03, ``E_LE / E - 1`` against the
    deformation is a line through zero within 1 % (measured 0.76 % at most, 18 sizes): the
    two agree in the small-deformation limit; the slope changes sign across the sizes
    (measured -2.9 to +4.2; the models part beyond small strain), and the figure draws."""
    pytest.importorskip("dclab")
    study = load("rtdc")
    data = study.run(quick=True)
    assert len(data["sizes"]) >= 15
    assert max(abs(r["intercept"]) for r in data["sizes"]) < 0.01
    slopes = [r["slope"] for r in data["sizes"]]
    assert min(slopes) < -1 and max(slopes) > 1
    ax = study.plot(data)
    assert ax.get_xlabel().startswith("area_um")


def test_he_table_quick():
    """Independent route (dclab's HE-2D-FEM-22, Wittwer et al. 2022, COMSOL: the same
    neo-Hookean particle in the same power law, channel and flow rate): at this package's
    table points where HE-2D-FEM-22 is FEM-based (deformation 0.005-0.04, 60-250 µm²) its
    modulus is this table's within 2 % (measured 0.55 % on the quick grid, 0.60 % on the
    default one); HE-2D-FEM-22 reaches larger deformations at every size (this table ends
    at the crease onset); the figure draws."""
    pytest.importorskip("dclab")
    study = load("he_table")
    data = study.run(quick=True)
    assert data["window"].sum() >= 8 and data["max_deviation"] < 0.02
    assert all(r["he_deform_max"] > r["deform_max"] for r in data["reach"]
               if np.isfinite(r["he_deform_max"]))
    ax = study.plot(data)
    assert ax.get_xlabel().startswith("area_um")


@pytest.mark.slow
def test_scaling_cost_quick():
    """Independent route (dclab's effective-viscosity scaling of HE-2D-FEM-22, against this
    package's table of each buffer's own power law): the cost does not depend on the flow
    rate (both scalings are exact within one flow index: to 1e-9), is a few per cent at
    most (measured 2.1 % on the default grid), and follows the buffer's index against the
    table's 0.6039 at 60 µm² (above it dclab's modulus is high, below it low)."""
    pytest.importorskip("dclab")
    study = load("scaling_cost")
    data = study.run(quick=True)
    rows = [r for r in data["rows"] if np.isfinite(r["cost"])]
    assert len(rows) >= 24
    by = {(r["medium"], r["temperature"], r["area_um"], r["deform"], r["flow_rate"]): r["cost"]
          for r in rows}
    for (m, T, a, d, Q), cost in by.items():
        if Q == 0.04 and (m, T, a, d, 0.16) in by:
            assert by[(m, T, a, d, 0.16)] == pytest.approx(cost, abs=1e-9)
    assert max(abs(r["cost"]) for r in rows) < 0.05
    for r in rows:
        if r["area_um"] == 60.0:
            assert np.sign(r["cost"]) == np.sign(r["flow_index"] - 0.6039), r
    assert study.plot(data) is not None


@pytest.mark.slow
def test_rtdc_linear_law():
    """Independent route (dclab's LE-2D-FEM-19, a linear-elastic particle) against this
    package's particle with the same kind of law (``law='linear'``, Hooke's law in the
    current configuration) at 73, 135 and 220 µm², and the law's own share: the neo-Hookean
    table read at the linear law's points, ``E_NH / E - 1``, rises with the deformation at
    73 µm² (slope measured +1.47) and falls at 220 µm² (-1.15), the same signs as the
    neo-Hookean table's departure from LE-2D-FEM-19 there (slopes -1.87 and +2.72 of
    ``E_LE / E_NH``): the law accounts for four fifths and two fifths of it. Like with like,
    ``E_LE / E - 1`` is a line through zero within 1 % (measured -0.7, -0.2, 0.0 %) and
    within 1 % over deformations 0.005-0.03 at 135 µm² (0.75 %); at 73 and 220 µm² it stays
    off by up to 2.0 % and 4.0 % (slopes -0.48, +1.48), which no law tried here removes."""
    pytest.importorskip("dclab")
    lin = load("rtdc").linear_law()
    small, middle, large = lin
    assert all(abs(r["intercept"]) < 0.01 for r in lin)
    assert middle["max_deviation"] < 0.01
    assert small["law_slope"] > 0.5 and large["law_slope"] < -0.5
    for r in (small, large):
        assert abs(r["slope"]) < abs(r["table_slope"])     # the law's share of the departure
        assert np.sign(r["table_slope"]) == -np.sign(r["law_slope"])


def test_every_study_is_tested_here():
    """Consistency check: each study of skfsi.studies has a test here."""
    import inspect
    import sys

    tested = {name.removeprefix("test_").removesuffix("_quick")
              for name, _ in inspect.getmembers(sys.modules[__name__], inspect.isfunction)}
    assert set(FIGURES) <= tested


def test_the_study_command(tmp_path, capsys):
    """Consistency check: ``--list`` names every study with its figure; a run writes the figure
    as PNG and PDF and the data as JSON into ``--out``, with a progress line and the wall
    time; an unknown name is a one-line error before anything runs."""
    assert main(["study", "--list"]) == 0
    listing = capsys.readouterr().out
    assert all(name in listing and FIGURES[name] in listing for name in FIGURES)
    assert main(["study", "wall_factors", "--quick", "--out", str(tmp_path / "figs")]) == 0
    err = capsys.readouterr().err
    assert "[1/1] wall_factors" in err and " s -> " in err
    files = sorted(p.name for p in (tmp_path / "figs").iterdir())
    assert files == ["wall_factors.json", "wall_factors.pdf", "wall_factors.png"]
    data = json.loads((tmp_path / "figs" / "wall_factors.json").read_text())
    assert data["alpha"][2] == pytest.approx(0.4) and len(data["K_series"]) == 6
    assert main(["study", "no_such_study"]) == 2
    assert "unknown study 'no_such_study'" in capsys.readouterr().err


def test_velocity_alpha_quick():
    """Independent route (Murata, Faxen, the lubrication limit, FEM against the series): Figs.
    3a, 6a: the first reflection is Murata's unbounded result (Faxen's ``1 - 2 alpha^2 / 3``
    with flow, Stokes' law sedimenting), the lubrication limit is approached as ``alpha ->
    1``; series and FEM agree; the elastic particle is slower than the rigid one, by
    ``eps^2``; sedimentation is fastest near ``alpha = 0.4``."""
    from skfsi.reference import faxen_V_hat

    study = load("velocity_alpha")
    data = study.run(quick=True)
    a = np.array(data["alpha"])
    flow, sed = data["poiseuille"], data["sedimentation"]
    assert np.allclose(flow["murata"], faxen_V_hat(a), rtol=1e-12)
    assert np.allclose(sed["murata"], 2 * a**2 * 10 / 9, rtol=1e-12)
    for d in (flow, sed):
        series = dict(zip(data["alpha"], d["series"], strict=True))
        for alpha, fem, V in zip(data["alpha_fem"], d["fem"], d["ale"], strict=True):
            assert fem == pytest.approx(series[alpha], rel=1e-4)
            assert V[0] < fem and V[1] < V[0]
            assert 3 < (fem - V[1]) / (fem - V[0]) < 5      # eps^2: the second eps twice the first
    assert a[int(np.argmax(sed["series"]))] == pytest.approx(0.4, abs=0.051)
    gap = dict(zip(a, np.abs(np.subtract(flow["series"], flow["bungay_brenner"])), strict=True))
    assert gap[0.95] < 3e-4 < gap[0.8] < 5e-3                 # the lubrication limit, 0.11 h0^2
    assert study.plot(data) is not None


@pytest.mark.slow     # 12 s
def test_surface_shapes_quick():
    """Independent route (the ALE surface): Figs. 4, 7: against the ALE surface the one-way shape
    is off by O(eps) of its size and the second-order shape by O(eps^2) (ratios between the
    two eps within 25 % of eps and eps^2), for the flow and for the body force alone; Murata's
    (unbounded) shape misses the tube's part of ``u0`` and is off by O(1) of it (measured 0.15
    with flow, 0.62 under the body force, where it is the undeformed sphere in shape) at every
    eps."""
    study = load("surface_shapes")
    data = study.run(quick=True)
    for case in ("flow", "body"):
        (a, b) = data[case]["rows"]
        ratio = b["eps"] / a["eps"]
        assert b["oneway_error"] / a["oneway_error"] == pytest.approx(ratio, rel=0.25)
        assert b["second_error"] / a["second_error"] == pytest.approx(ratio**2, rel=0.25)
        assert a["second_error"] < 0.2 * a["oneway_error"]
        assert a["murata_error"] > max(0.1, 3 * a["oneway_error"])
    assert study.plot(data) is not None


def test_verification_quick():
    """Independent route (the series, a manufactured solution): Figs. B.1, B.2: the inflated
    particle moves like the larger rigid sphere to the mesh's accuracy (1e-6 against the
    series at the default mesh), its error falls at more than second order in h, and the
    neo-Hookean manufactured solution converges at third order (P2; measured 2.99)."""
    study = load("verification")
    data = study.run(quick=True)
    assert max(data["inflated"][0.6]["error"]) < 1e-6
    assert data["fluid"][0.6]["slope"] > 2.5
    assert data["solid"]["slope"] == pytest.approx(3, abs=0.3)
    assert study.plot(data) is not None


def test_compressibility_quick():
    """Independent route (the ALE level, Murata 1980): sedimenting at alpha = 0.2, V2 changes
    sign with the Poisson ratio (measured at h = 0.12: -1.6534e-3 at nu = 1/2, -5.128e-4 at
    0.3, +1.549e-3 at 0.1), as Murata (1980) found for the unbounded particle; the second
    order and the ALE agree to 0.1 % (measured 1e-4, 7e-4, 4e-4) and the second order's root
    lies between 0.2 and 0.3."""
    study = load("compressibility")
    data = study.run(quick=True)
    (case,) = data["cases"]
    np.testing.assert_allclose(case["V2_ale"], case["V2"], rtol=1e-3)
    assert case["V2"][0] < case["V2"][1] < 0 < case["V2"][2]
    assert 0.2 < case["nu_neutral"] < 0.3
    assert study.plot(data) is not None
