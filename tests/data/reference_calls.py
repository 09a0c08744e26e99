"""The calls whose results ``tests/data/before/`` holds, as computed by the package before
its redesign (version 0.6.0, main ace8f3d): each name is a call on coarse meshes, cheap
enough for the test suite, and each result is the value that call must keep (a refactor
moves no number). ``python tests/data/reference_calls.py`` writes them again; the test
``tests/test_refactor.py`` calls each and compares with the file."""

from __future__ import annotations

import json
import platform
import sys
from importlib import metadata
from pathlib import Path

import numpy as np

HERE = Path(__file__).parent / "before"

#: What the files depend on besides the package: where these agree with the test's
#: environment, every number must be equal bit for bit.
LIBRARIES = ("numpy", "scipy", "scikit-fem", "gmsh")


def _cpu() -> str:
    """The processor's model and the BLAS kernel chosen for it (rounding may differ on
    another)."""
    import os

    try:
        with open("/proc/cpuinfo") as fh:
            model = next((ln.split(":", 1)[1].strip() for ln in fh
                          if ln.startswith("model name")), "")
    except OSError:
        model = platform.processor()
    return f"{model} {os.environ.get('OPENBLAS_CORETYPE', '')}".strip()


def environment() -> dict:
    return {"machine": platform.machine(), "cpu": _cpu(), "python": platform.python_version(),
            **{lib: metadata.version(lib) for lib in LIBRARIES}}


def _experiment():
    import skfsi

    return skfsi.physical(tube_radius="10um", particle_radius="6um", viscosity="1mPa*s",
                          flow_rate="1uL/min", shear_modulus="1kPa")


def calls() -> dict:
    """``name: (fast, thunk)``; each thunk returns a result or plain data."""
    import skfsi
    from skfsi.parallel import Pool
    from skfsi.questions.sweeps import grid, sweep

    return {
        "rigid": (True, lambda: skfsi.rigid_sphere(0.6, f=1.0, h=0.16)),
        "series": (True, lambda: skfsi.reflections.direct(0.6, f=1.0)),
        "one_way": (True, lambda: skfsi.one_way(0.6, f=2.0, eps=0.1, h=0.16)),
        "one_way_nu": (True, lambda: skfsi.one_way(0.6, f=2.0, eps=0.1, h=0.16, nu=0.4)),
        "phase": (True, lambda: skfsi.phase_diagram([0.4, 0.6], h=0.16)),
        "second_order": (True, lambda: skfsi.second_order(0.6, f=2.0, eps=0.1, h=0.16)),
        "ale": (True, lambda: skfsi.ale(0.6, eps=[0.1, 0.2], mesh=skfsi.AleMesh(h=0.16))),
        "ale_body": (False, lambda: skfsi.ale(0.5, f=10.0, poiseuille=0.0,
                                              eps=[0.05, 0.1], mesh=skfsi.AleMesh(h=0.16))),
        "compare": (False, lambda: skfsi.compare(0.6, eps=0.2, h=0.16)),
        "predict": (True, lambda: skfsi.predict(_experiment(), h=0.16)),
        "fit": (True, lambda: skfsi.fit(_experiment(), {"deformation": (0.002, 0.0002)},
                                        h=0.16)),
        "sweep": (True, lambda: sweep(grid("second-order", [0.5, 0.6], [0.0, 2.0],
                                           [0.1, 0.2], h=0.16), workers=1)),
        "sweep_ale": (False, lambda: sweep(grid("ale", [0.6], [0.0], [0.1, 0.3], h=0.16),
                                           workers=1)),
        "lut": (False, lambda: skfsi.lut(
            skfsi.cytometry.make_channel("20um", "0.04uL/s", "15mPa*s"),
            skfsi.cytometry.LutGrid([0.5, 0.6], [0.1, 0.3, 0.6], 0.16), accuracy=False,
            pool=Pool(workers=1))),
        "map_point": (False, lambda: skfsi.stability_map([0.6], loads=["poiseuille"],
                                                         marches=["arclength"], h=0.16,
                                                         check=False, workers=1)),
    }


def write(names=None) -> None:
    HERE.mkdir(parents=True, exist_ok=True)
    for name, (_, thunk) in calls().items():
        if names and name not in names:
            continue
        value = thunk()
        if isinstance(value, list):
            (HERE / f"{name}.json").write_text(json.dumps(value, indent=1, default=float))
        else:
            value.save(HERE / f"{name}.json")
        print(name, file=sys.stderr)
    (HERE / "environment.json").write_text(json.dumps(environment(), indent=1) + "\n")


if __name__ == "__main__":
    np.seterr(all="ignore")
    write(sys.argv[1:])
