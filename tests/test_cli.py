"""The command line: output, JSON keys, plots and one-line errors."""

import json
import subprocess
import sys

import pytest

from skfsi.cli import main


def test_rigid_json_keys(capsys):
    assert main(["rigid", "--alpha", "0.6", "--f", "-39.3", "--h", "0.08", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert {"alpha", "f", "D", "K", "V_hat", "V0", "ndofs", "seconds"} <= set(out)
    assert out["V0"] == pytest.approx(0.493, abs=1.5e-3)
    assert out["ndofs"] > 1000 and out["seconds"] > 0


def test_rigid_text_plot_and_save(tmp_path, capsys):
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
    assert main(["rigid", *args]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("skfsi: error:") and message in err and "\n" not in err


def test_console_script_exit_status():
    proc = subprocess.run([sys.executable, "-m", "skfsi.cli", "rigid", "--alpha", "-1"],
                          capture_output=True, text=True)
    assert proc.returncode == 2
    assert "Traceback" not in proc.stderr and "alpha" in proc.stderr
