"""The command line: output, JSON keys, plots and one-line errors."""

import json
import subprocess
import sys

import numpy as np
import pytest

from skfsi.cli.app import main


def test_rigid_json_keys(capsys):
    """Independent route (the paper's V0 at alpha = 0.6): ``skfsi rigid --json`` has its keys and
    the published V0."""
    assert main(["rigid", "--alpha", "0.6", "--f", "-39.3", "--h", "0.08", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert {"alpha", "f", "D", "K", "V_hat", "V0", "ndofs", "seconds"} <= set(out)
    assert out["V0"] == pytest.approx(0.493, abs=1.5e-3)
    assert out["ndofs"] > 1000 and out["seconds"] > 0


def test_rigid_text_plot_and_save(tmp_path, capsys):
    """Consistency check: the text output names its numbers; the figure and the saved result are
    written."""
    png, npz = tmp_path / "flow.png", tmp_path / "r.npz"
    assert main(["rigid", "--alpha", "0.4", "--h", "0.1", "--plot", str(png),
                 "--save", str(npz)]) == 0
    text = capsys.readouterr().out
    for key in ("D ", "K ", "V_hat", "V0", "unknowns", "time"):
        assert key in text
    assert png.stat().st_size > 10_000 and npz.exists()


@pytest.mark.parametrize("args, message", [
    (["--alpha", "1.5"], "alpha"), (["--alpha", "0"], "alpha"), (["--alpha", "nan"], "alpha"),
    (["--h", "-0.1"], "h (mesh size)"), (["--h", "inf"], "h (mesh size)"),
    (["--L", "1.0"], "too short"), (["--f", "inf"], "f (body force)"),
])
def test_bad_input_gives_one_line_error(args, message, capsys):
    """Consistency check: a bad rigid-sphere request is a one-line error naming the parameter."""
    assert main(["rigid", *args]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("skfsi: error:") and message in err and "\n" not in err


def test_console_script_exit_status():
    """Consistency check: the console script exits 2 without a traceback on bad input."""
    proc = subprocess.run([sys.executable, "-m", "skfsi.cli", "rigid", "--alpha", "-1"],
                          capture_output=True, text=True)
    assert proc.returncode == 2
    assert "Traceback" not in proc.stderr and "alpha" in proc.stderr


def test_oneway_json_keys_and_plot(tmp_path, capsys):
    """Independent route (the paper's f* at alpha = 0.6): ``skfsi oneway --json`` keys, u at eps,
    V1 ~ 0 and the one-way bound from V2."""
    png = tmp_path / "shape.png"
    assert main(["oneway", "--alpha", "0.6", "--f", "-39.3", "--eps", "0.1", "--h", "0.08",
                 "--json", "--plot", str(png)]) == 0
    out = json.loads(capsys.readouterr().out)
    keys = {"alpha", "f", "eps", "V0", "V1", "u0_r_front", "u0_r_rear", "u_r_front", "u_r_rear",
            "f_critical", "sigma_rtheta_min", "sigma_rtheta_max"}
    assert keys <= set(out) and out["u_r_front"] == pytest.approx(out["eps"] * out["u0_r_front"])
    assert abs(out["V1"]) < 1e-5 and out["f_critical"] == pytest.approx(-39.2, abs=0.4)
    assert out["eps_oneway"] == pytest.approx(np.sqrt(1e-3 / abs(out["V2"])))
    assert png.stat().st_size > 10_000


def test_oneway_warns_when_strain_is_not_small(capsys):
    """Consistency check: a large strain at the one-way level warns."""
    assert main(["oneway", "--f", "100.3", "--eps", "0.3", "--h", "0.1"]) == 0
    assert "warning" in capsys.readouterr().err


@pytest.mark.parametrize("args", [["--eps", "-1"], ["--eps", "nan"], ["--alpha", "1"]])
def test_oneway_bad_input(args, capsys):
    """Consistency check: bad one-way requests are one-line errors."""
    assert main(["oneway", "--h", "0.1", *args]) == 2
    assert capsys.readouterr().err.startswith("skfsi: error:")


def test_phase_json_and_plot(tmp_path, capsys):
    """Consistency check: ``skfsi phase`` tabulates f*(alpha) (rising with alpha), draws it and
    saves a diagram that reloads."""
    png, saved = tmp_path / "phase.png", tmp_path / "phase.json"
    assert main(["phase", "--alpha", "0.4:0.6:3", "--h", "0.08", "--json", "--plot", str(png),
                 "--save", str(saved)]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["alpha"] == pytest.approx([0.4, 0.5, 0.6])
    assert np.all(np.diff(out["f_critical"]) > 0)         # f* rises towards zero with alpha
    assert png.stat().st_size > 10_000
    from skfsi.levels.oneway import PhaseDiagram

    back = PhaseDiagram.load(saved)
    np.testing.assert_allclose(back.f_critical, out["f_critical"])
    assert back.u0_r_front(2, back.f_critical[2]) == pytest.approx(0, abs=1e-12)


@pytest.mark.parametrize("value", ["0.1:0.8:3:4", "a:b:3", "0.1:1.2:3", "0", ""])
def test_phase_malformed_range(value):
    """Consistency check: a malformed alpha range is refused by the parser."""
    with pytest.raises(SystemExit) as exc:
        main(["phase", "--alpha", value])
    assert exc.value.code == 2


def test_one_range_grammar_for_every_option():
    """Consistency check: ``START:STOP[:NUM]`` (NUM default 8) or ``a,b,c`` means the same
    for alpha, eps, f (one parser, :func:`skfsi.cli.options.parse_values`)."""
    from skfsi.cli.options import alpha_range, eps_range, parse_values

    for parse in (alpha_range, eps_range, parse_values):
        np.testing.assert_allclose(parse("0.1:0.8"), np.linspace(0.1, 0.8, 8))
        np.testing.assert_allclose(parse("0.1:0.8:3"), [0.1, 0.45, 0.8])
        np.testing.assert_allclose(parse("0.2,0.3"), [0.2, 0.3])


def test_every_flag_has_help_and_a_shared_flag_means_the_same_everywhere():
    """Consistency check of the CLI grammar: every option of every subcommand has a help
    text; the shared ones (``--alpha``, ``--f``, ``--no-flow``, ``--eps``, ``--h``, ``--L``,
    ``--nu``, ``--json``, ``--quiet``, ``--out``) keep one destination and one meaning (their
    help opens with the same words) in every subcommand that has them; ``--alpha`` takes a
    range wherever the subcommand makes a table over it."""
    from skfsi.cli import build_parser
    from skfsi.cli.options import alpha_range

    subs = next(a for a in build_parser()._actions if a.dest == "command").choices
    shared = {}
    for name, sp in subs.items():
        for act in sp._actions:
            if act.dest == "help":
                continue
            assert act.help, (name, act.option_strings or act.dest)
            for flag in act.option_strings:
                if flag in ("--alpha", "--f", "--no-flow", "--eps", "--h", "--L", "--nu",
                            "--json", "--quiet", "--out"):
                    shared.setdefault(flag, set()).add((act.dest, act.help[:20]))
    for flag, meanings in shared.items():
        assert len(meanings) == 1, (flag, meanings)
    for name in ("phase", "second", "stability-map", "sweep"):
        alpha = next(a for a in subs[name]._actions if a.dest == "alpha")
        assert alpha.type is alpha_range, name


def test_the_command_line_defaults_are_the_python_defaults():
    """Consistency check: every option of ``skfsi ale``, ``compare``, ``oneway``, ``second``
    and ``rigid`` that is a parameter of the function it calls has that function's default
    (``None`` resolved to the mesh it stands for), so the same call gives one answer."""
    import inspect

    from skfsi import ale, compare, one_way, rigid_sphere, second_order
    from skfsi.cli.app import build_parser
    from skfsi.fsi.options import ALE_H
    from skfsi.mesh.params import MeshParams

    mesh = {"h": MeshParams(0.5).h, "L": MeshParams(0.5).L}
    subs = next(a for a in build_parser()._actions if a.dest == "command").choices
    cases = {"ale": (ale, {"h": ALE_H, "L": mesh["L"]}), "compare": (compare, {}),
             "oneway": (one_way, mesh), "second": (second_order, {**mesh, "nu": 0.5}),
             "rigid": (rigid_sphere, mesh)}
    checked = 0
    for name, (fn, resolved) in cases.items():
        params = inspect.signature(fn).parameters
        for act in subs[name]._actions:
            if act.dest not in params or params[act.dest].default is inspect.Parameter.empty:
                continue
            py = params[act.dest].default
            py = resolved.get(act.dest, py) if py is None else py
            cli = act.type(act.default) if isinstance(act.default, str) and act.type else \
                act.default
            assert np.allclose(cli, py) if py is not None and not isinstance(py, str) \
                else cli == py, (name, act.dest, cli, py)
            checked += 1
    assert checked >= 20


def test_rigid_reflections_same_keys_as_fem(capsys, tmp_path):
    """Independent route (FEM against the series): the same keys and K to 3e-5; the paper's
    iteration takes its N = 3 and tens of reflections."""
    keys = {"alpha", "f", "D", "K", "V_hat", "V0", "ndofs", "seconds", "method"}
    assert main(["rigid", "--alpha", "0.6", "--f", "-39.3", "--method", "reflections",
                 "--json"]) == 0
    series = json.loads(capsys.readouterr().out)
    assert main(["rigid", "--alpha", "0.6", "--f", "-39.3", "--h", "0.08", "--json"]) == 0
    fem = json.loads(capsys.readouterr().out)
    assert keys <= set(series) and keys <= set(fem)
    assert series["K"] == pytest.approx(fem["K"], rel=3e-5)
    assert main(["rigid", "--method", "reflections", "--iterate", "--json"]) == 0
    paper = json.loads(capsys.readouterr().out)
    assert paper["N"] == 3 and 50 < paper["reflections"] < 500
    png = tmp_path / "series.png"
    assert main(["rigid", "--method", "reflections", "--alpha", "0.5", "--plot", str(png)]) == 0
    assert png.stat().st_size > 10_000


@pytest.mark.parametrize("args", [["--N", "0"], ["--tol", "-1"], ["--alpha", "1.0"]])
def test_rigid_reflections_bad_input(args, capsys):
    """Consistency check: bad series requests are one-line errors."""
    assert main(["rigid", "--method", "reflections", *args]) == 2
    assert capsys.readouterr().err.startswith("skfsi: error:")


def test_rigid_reflections_unreachable_tolerance_warns(capsys):
    """Consistency check: a tolerance the series cannot reach within N_max warns."""
    assert main(["rigid", "--method", "reflections", "--alpha", "0.95", "--tol", "1e-12",
                 "--N-max", "12"]) == 0
    assert "warning" in capsys.readouterr().err


def test_oneway_and_phase_from_the_series(capsys):
    """Independent route (FEM against the series): the one-way level's f* and stress from both,
    and the series' phase diagram."""
    assert main(["oneway", "--method", "reflections", "--f", "-39.3", "--json"]) == 0
    series = json.loads(capsys.readouterr().out)
    assert main(["oneway", "--f", "-39.3", "--h", "0.08", "--json"]) == 0
    fem = json.loads(capsys.readouterr().out)
    assert set(series) == set(fem) and series["method"] == "reflections"
    assert series["f_critical"] == pytest.approx(fem["f_critical"], rel=1e-3)
    assert series["sigma_rtheta_min"] == pytest.approx(fem["sigma_rtheta_min"], rel=1e-2)
    assert main(["phase", "--method", "reflections", "--alpha", "0.4,0.6", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["method"] == "reflections"
    assert out["f_critical"][1] == pytest.approx(-39.156, abs=2e-3)


def test_the_mesh_cache_lives_outside_the_working_folder(tmp_path, monkeypatch, capsys):
    """Consistency check: meshes go to the per-user cache (here ``$SKFSI_MESH_DIR``), never into
    the folder a command runs in; ``skfsi cache`` says where and how big, by kind,
    ``--clear KIND`` empties one kind, ``--clear`` all of it."""
    from skfsi.cache import cache_dir
    from skfsi.mesh.params import MeshParams
    from skfsi.mesh.tube import build_mesh

    monkeypatch.setenv("SKFSI_MESH_DIR", str(tmp_path / "cache"))
    monkeypatch.chdir(tmp_path)
    build_mesh(MeshParams(0.5, h=0.3))
    point = cache_dir() / "points" / "rigid" / "x.json"      # what a sweep keeps there
    point.parent.mkdir(parents=True)
    point.write_text("{}")
    assert [p.name for p in tmp_path.iterdir()] == ["cache"]
    assert main(["cache"]) == 0
    out = capsys.readouterr().out
    assert str(cache_dir()) in out
    assert " meshes             1 entries" in out and " points             1 entries" in out
    assert main(["cache", "--clear", "points"]) == 0
    assert "removed 1 files (points)" in capsys.readouterr().out
    assert [p.name for p in cache_dir().iterdir()] == ["meshes"]
    assert main(["cache", "--clear"]) == 0
    assert "removed 1 files" in capsys.readouterr().out and not cache_dir().exists()
    monkeypatch.delenv("SKFSI_MESH_DIR")
    assert cache_dir().parts[-2:] == ("skfsi", "meshes") and tmp_path not in cache_dir().parents
