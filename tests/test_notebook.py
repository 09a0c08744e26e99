"""The classroom notebook runs from top to bottom and says what it should."""

import re
from pathlib import Path

import pytest

NOTEBOOK = Path(__file__).resolve().parent.parent / "docs" / "walkthrough.ipynb"


@pytest.mark.slow     # about a minute; the documentation build executes it too
def test_the_walkthrough_runs_and_its_numbers_hold():
    """Consistency check: every cell executes (figures inline); the rigid-sphere FEM and series
    agree, the departures of the nonlinear solution have slope 2, and what V0 + eps^2 V2
    leaves of the ALE's V falls faster than eps^2. The exercises' answers are what their
    questions say: the fastest sedimenting size near the paper's 0.4; the body force alone
    slows the elastic particle, by what its own second order says (to 3 %); the march with
    flow passes the crease onset, then the wrinkle onset, and ends at a fold just past it
    (docs/research.md: crease 0.386 at h = 0.12); refining the mesh moves V_hat by less
    than 1e-5 and V2 by less than 1 %."""
    nbformat = pytest.importorskip("nbformat")
    nbclient = pytest.importorskip("nbclient")
    nb = nbformat.read(NOTEBOOK, as_version=4)
    nbclient.NotebookClient(nb, timeout=600, kernel_name="python3",
                            resources={"metadata": {"path": str(NOTEBOOK.parent)}}).execute()
    text = "\n".join(o.get("text", "") for c in nb.cells if c.cell_type == "code"
                     for o in c.get("outputs", []) if o.get("output_type") == "stream")
    images = sum("image/png" in o.get("data", {}) for c in nb.cells if c.cell_type == "code"
                 for o in c.get("outputs", []))
    assert images >= 4

    def numbers(after):
        return [float(x) for x in re.findall(r"[-+]?\d+\.\d+(?:e[-+]?\d+)?",
                                             text.split(after)[1].splitlines()[0])]

    assert numbers("relative difference in V_hat: ")[0] < 1e-5
    sV, su = numbers("shape departure: ")
    assert 1.8 < sV < 2.3 and 1.8 < su < 2.3
    rows = {e: numbers(f"eps = {e}: V - V0 = ") for e in ("0.02", "0.05", "0.1", "0.2")}
    for e in ("0.05", "0.1", "0.2"):                # the second order removes the eps^2 term
        assert abs(rows[e][-1]) < 0.2 * abs(rows[e][0])
    assert abs(rows["0.2"][-1] / rows["0.1"][-1]) > 2**2.5
    a_fast, v_fast = numbers("answer 1: the fastest particle has alpha = ")
    assert 0.38 < a_fast < 0.45 and v_fast > 0
    V2_body, *_, share = numbers("answer 2: V2 = ")
    assert V2_body < 0 and share == pytest.approx(1, abs=0.03)
    end, crease, wrinkle = numbers("answer 3: the march ends at eps = ")
    assert "(fold)" in text.split("answer 3:")[1].splitlines()[0]
    assert crease == pytest.approx(0.386, rel=0.01) and crease < wrinkle < end
    moved_V_hat, moved_V2, *_ = numbers("answer 4: V_hat moves by ")
    assert moved_V_hat < 1e-5 and moved_V2 < 1e-2
