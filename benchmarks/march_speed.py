"""The jobs that wait on the ALE march, this version against another install, in one run.

Each job runs in a new process with an empty cache folder of its own (``SKFSI_MESH_DIR``),
``--runs`` times for each install, the installs interleaved, and reports its wall times and
peak resident memory; "warm" jobs run once before they are timed, in the same folder.
``--before`` is the Python of the other install (e.g. a venv with main ``ace8f3d``);
without it only this version runs. Then, in this process, the march's cost and its bound:
the factorisations the march made, and the seconds of one Jacobian assembly and
factorisation at a state of the march, times the 20 steps a march of the branch needs at
one factorisation a step. ``--phases``: the march profiled in each install, its seconds
by phase (factorisation, triangular solves, equilibration, Jacobian assembly, residuals,
the admissibility test, the rest).

    python benchmarks/march_speed.py [--before /path/to/python] [--runs 2] [--jobs ale lut]
                                     [--phases]
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

CHANNEL = ["--channel-width", "20um", "--flow-rate", "0.04uL/s", "--viscosity", "15mPa*s"]
FIT = ["fit", "--tube-radius", "10.94um", "--particle-radius", "6.572um", "--viscosity",
       "15mPa*s", "--flow-rate", "0.04uL/s", "--deformation", "0.00962+-0.0002", "--quiet"]

#: ``name: (arguments of skfsi, warm)``; ``lut`` of the previous release took the channel
#: from defaults, this one requires it (the same values).
JOBS = {
    "ale_h0.08": (["ale", "--alpha", "0.6", "--eps", "0.05:0.6:12", "--h", "0.08", "--json",
                   "--quiet"], False),
    "ale_h0.04": (["ale", "--alpha", "0.6", "--eps", "0.05:0.6:12", "--h", "0.04", "--json",
                   "--quiet"], False),
    "compare": (["compare", "--alpha", "0.6", "--eps", "0.2"], True),
    "lut_quick": (["lut", "--quick", "--out", "{tmp}/lut.txt", "--quiet"], False),
    "fit_cold": (FIT, False),
}


def _skfsi(python: str) -> str:
    """The ``skfsi`` command of the install whose Python this is."""
    return str(Path(python).parent / "skfsi")


def _needs_channel(python: str) -> bool:
    out = subprocess.run([_skfsi(python), "lut", "--help"], capture_output=True,
                         text=True).stdout
    return "(required)" in out


def timed(python: str, name: str) -> tuple[float, float]:
    """Seconds and peak resident memory (MB) of one job in a new process with an empty
    cache of its own."""
    args, warm = JOBS[name]
    with tempfile.TemporaryDirectory() as tmp:
        args = [a.replace("{tmp}", tmp) for a in args]
        if name == "lut_quick" and _needs_channel(python):
            args = args + CHANNEL
        env = {**os.environ, "SKFSI_MESH_DIR": tmp}
        cmd = [_skfsi(python), *args]
        if warm:
            subprocess.run(cmd, env=env, check=True, capture_output=True, cwd=tmp)
        t0 = time.perf_counter()
        proc = subprocess.Popen(cmd, env=env, stdout=subprocess.DEVNULL,
                                stderr=subprocess.DEVNULL, cwd=tmp)
        _, status, usage = os.wait4(proc.pid, 0)
        seconds = time.perf_counter() - t0
        if status:
            raise RuntimeError(f"{' '.join(cmd)} failed ({status})")
        return seconds, usage.ru_maxrss / 1024


#: The march profiled by phase in each install (``--phases``): its seconds in the functions
#: that make each phase, by name, so that both versions are read alike.
PHASE_SCRIPT = """
import cProfile, json, pstats, time
import numpy as np
from skfsi import ale
eps = np.round(np.linspace(0.05, 0.6, 12), 10)
def run():
    try:
        from skfsi.fsi.options import AleMesh
        return ale(0.6, eps=eps, mesh=AleMesh(h=0.08))
    except (ImportError, TypeError):          # a version before AleMesh
        return ale(0.6, eps=eps, h=0.08)
run()
profile = cProfile.Profile()
t0 = time.perf_counter()
profile.runcall(run)
total = time.perf_counter() - t0
stats = pstats.Stats(profile).stats
def seconds(name, own=False):
    return sum(v[2] if own else v[3] for k, v in stats.items()
               if k[2] == name or (k[0] == "~" and name in k[2]))
out = {"factorisation": seconds("gstrf", True),
       "triangular solves": seconds("'solve' of 'SuperLU'", True),
       "equilibration": seconds("equilibrate"), "Jacobian assembly": seconds("reduced_jacobian"),
       "residuals": seconds("reduced_residual"), "admissibility": seconds("map_margin")}
out["the rest"] = total - sum(out.values())
out["total"] = total
print(json.dumps({k: round(v, 2) for k, v in out.items()}))
"""


def phases(python: str) -> dict:
    """The ``alpha = 0.6`` march at ``h = 0.08`` under the profiler in the install whose
    Python this is (a new process, the mesh warm): seconds by phase."""
    with tempfile.TemporaryDirectory() as tmp:
        out = subprocess.run([python, "-c", PHASE_SCRIPT], capture_output=True, text=True,
                             check=True, cwd=tmp,
                             env={**os.environ, "SKFSI_MESH_DIR": tmp}).stdout
    return json.loads(out.strip().splitlines()[-1])


def bound(h: float) -> dict:
    """The march at ``h`` in this process: its factorisations, and one Jacobian assembly and
    factorisation timed at its state ``eps = 0.3``."""
    import numpy as np

    from skfsi.fsi.level import ale
    from skfsi.fsi.options import AleMesh
    from skfsi.fsi.problem import AleProblem
    from skfsi.linalg import factorize

    r = ale(0.6, eps=np.round(np.linspace(0.05, 0.6, 12), 10), mesh=AleMesh(h=h))
    k = int(np.argmin(abs(r.eps - 0.3)))
    problem, y = AleProblem(r.system, r.f), r.states[k]
    t0 = time.perf_counter()
    J = problem.jacobian(y, r.eps[k])
    t1 = time.perf_counter()
    factorize(J, symmetric=True)
    t2 = time.perf_counter()
    return dict(h=h, seconds=r.seconds, factorizations=r.factorizations,
                jacobians=r.jacobians, residuals=r.residuals, assembly_s=t1 - t0,
                factor_s=t2 - t1, bound_s=20 * (t2 - t0), eps_max=r.eps_max_reached)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--before", help="the Python of the install to compare with")
    ap.add_argument("--runs", type=int, default=2)
    ap.add_argument("--jobs", nargs="+", default=list(JOBS), choices=list(JOBS))
    ap.add_argument("--no-bound", action="store_true", help="skip the in-process bound")
    ap.add_argument("--phases", action="store_true",
                    help="also profile the march by phase in each install")
    args = ap.parse_args()
    installs = {"this": sys.executable, **({"before": args.before} if args.before else {})}
    for name in args.jobs:
        times = {k: [] for k in installs}
        peaks = {k: [] for k in installs}
        for _ in range(args.runs):
            for label, python in installs.items():
                seconds, peak = timed(python, name)
                times[label].append(seconds)
                peaks[label].append(peak)
        line = {"job": name, **{k: [round(t, 2) for t in v] for k, v in times.items()},
                "peak_MB": {k: round(max(v)) for k, v in peaks.items()}}
        if "before" in times:
            line["speed-up"] = round(min(times["before"]) / min(times["this"]), 2)
        print(json.dumps(line), flush=True)
    if args.phases:
        for label, python in installs.items():
            print(json.dumps({"phases": label, **phases(python)}), flush=True)
    if not args.no_bound:
        for h in (0.08, 0.04):
            print(json.dumps({"bound": {k: round(v, 4) if isinstance(v, float) else v
                                        for k, v in bound(h).items()}}), flush=True)


if __name__ == "__main__":
    main()
