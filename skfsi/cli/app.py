"""Command line: ``skfsi rigid ...``.

Every failure the user can cause (bad parameters, a failed mesh, a singular system) ends
in a one-line ``skfsi: error: ...`` on stderr and exit status 2, never a traceback.
"""

from __future__ import annotations

import argparse
import json
import sys

from skfsi import __version__
from skfsi.cache import ENV, KINDS, cache_dir, entries
from skfsi.fsi.options import ALE_EPS, ALE_H, ITERATIONS, PENALTY, SOLID_LAWS
from skfsi.linalg import SOLVERS
from skfsi.mesh.params import MeshParams
from skfsi.questions.reach import LOADS as MAP_LOADS
from skfsi.questions.reach import MAP_H
from skfsi.questions.reach import MARCHES as MAP_MARCHES
from skfsi.questions.sweeps import LEVELS

__all__ = ["build_parser", "main"]

_MESH_DEFAULTS = MeshParams(0.5)


# ----------------------------------------------------------------- shared option groups
# Each option means the same in every subcommand that has it; its help is written once.

def _add_alpha(p: argparse.ArgumentParser, default="0.6", table: bool = False) -> None:
    if table:
        p.add_argument("--alpha", type=_alpha_range, default=default,
                       help="particle radius / tube radius, in (0, 1): a value, a,b,c or "
                            "START:STOP[:NUM] (a table; default %(default)s)")
    else:
        p.add_argument("--alpha", type=float, default=float(default),
                       help="particle radius / tube radius, in (0, 1) (default %(default)s)")


def _add_drive(p: argparse.ArgumentParser, no_flow: bool = True) -> None:
    p.add_argument("--f", type=float, default=0.0,
                   help="axial body-force density on the particle, positive along the flow "
                        "(default %(default)s)")
    if no_flow:
        p.add_argument("--no-flow", action="store_true", dest="no_flow",
                       help="no Poiseuille flow: the body force alone drives the particle")


def _add_eps(p: argparse.ArgumentParser, default, help_: str = "") -> None:
    p.add_argument("--eps", type=float, default=default,
                   help="elasticity parameter mu_f U_c / (mu_s rho0), viscous stress over "
                        "shear modulus " + (help_ or "(default %(default)s)"))


def _add_mesh(p: argparse.ArgumentParser, h=_MESH_DEFAULTS.h, L: bool = True,
              solver: bool = False) -> None:
    p.add_argument("--h", type=float, default=h,
                   help="element size near the particle, tube radii (default "
                        + ("%(default)s)" if h is not None else "each level's own)"))
    if L:
        p.add_argument("--L", type=float, default=_MESH_DEFAULTS.L,
                       help="tube half-length, tube radii (default %(default)s)")
    if solver:
        p.add_argument("--solver", choices=SOLVERS, default="superlu",
                       help="sparse direct solver (default %(default)s)")


def _add_nu(p: argparse.ArgumentParser, note: str = "") -> None:
    p.add_argument("--nu", type=float, default=0.5,
                   help="Poisson ratio of the particle, in (0, 1/2] (default 1/2: "
                        f"incompressible{note})")


def _add_method(p: argparse.ArgumentParser) -> None:
    p.add_argument("--method", choices=("fem", "reflections"), default="fem",
                   help="finite elements or the semi-analytic series (default %(default)s)")


def _add_json(p: argparse.ArgumentParser) -> None:
    p.add_argument("--json", action="store_true", help="print one JSON object")


def _add_quiet(p: argparse.ArgumentParser) -> None:
    p.add_argument("--quiet", action="store_true", help="no progress output on stderr")


def _add_pool(p: argparse.ArgumentParser) -> None:
    """Where the points of a table are solved (:func:`skfsi.questions.sweeps.sweep`)."""
    p.add_argument("--workers", type=int, default=None,
                   help="local processes (default: the cores; 1: this process)")
    p.add_argument("--dask", metavar="ADDRESS", default=None,
                   help="run on this dask.distributed scheduler instead (skfsi[dask])")


def _add_output_options(p: argparse.ArgumentParser, plot: str, save: str) -> None:
    _add_json(p)
    p.add_argument("--plot", metavar="FILE.png", help=plot)
    p.add_argument("--save", metavar=save, help="save the result for reloading (.npz or "
                                                ".json; the result type's load reads it)")


def _add_series_options(p: argparse.ArgumentParser) -> None:
    _add_method(p)
    p.add_argument("--N", type=int, default=None,
                   help="series: modes n = 2..2N (default: chosen for --tol)")
    p.add_argument("--tol", type=float, default=None,
                   help="series: relative tolerance on D and K (default 1e-10; with "
                        "--iterate the paper's 1e-5 on the latest contribution)")
    p.add_argument("--N-max", type=int, default=160, dest="N_max",
                   help="series: largest N tried for --tol (default %(default)s)")
    p.add_argument("--iterate", action="store_true",
                   help="series: sum the reflections as the paper does (N = 3 unless --N) "
                        "instead of the direct solve")


def _add_experiment(p: argparse.ArgumentParser, modulus: bool) -> None:
    """The experiment of ``predict`` and ``fit``, quantities with units (pint)."""
    for name, what in (("tube-radius", "tube radius (required)"),
                       ("particle-radius", "undeformed particle radius (required)"),
                       ("viscosity", "fluid viscosity (required)"),
                       *((("shear-modulus", "particle shear modulus"),
                          ("youngs-modulus", "or Young's modulus (incompressible: 3 x shear)"))
                         if modulus else ()),
                       ("flow-rate", "drive: volume flow rate"),
                       ("mean-speed", "or the mean speed of the flow"),
                       ("centreline-speed", "or its centre-line speed"),
                       ("pressure-gradient", "or the pressure gradient -dp/dz"),
                       ("density-difference", "body force: particle minus fluid density"),
                       ("g", "its gravity along the flow (default 9.80665 m/s^2)"),
                       ("force", "or an applied axial force on the particle")):
        p.add_argument(f"--{name}", dest=name.replace("-", "_"), metavar="QUANTITY",
                       help=what)


def _add_channel(p: argparse.ArgumentParser) -> None:
    """The RT-DC channel of ``lut`` and ``emodulus``, quantities with units (pint)."""
    p.add_argument("--channel-width", dest="channel_width", metavar="QUANTITY",
                   default="20um", help="channel width (default %(default)s)")
    p.add_argument("--flow-rate", dest="flow_rate", metavar="QUANTITY", default="0.04uL/s",
                   help="volume flow rate (default %(default)s)")
    p.add_argument("--viscosity", metavar="QUANTITY", default="15mPa*s",
                   help="medium viscosity (default %(default)s)")
    p.add_argument("--channel", dest="shape", choices=("square", "tube"), default="square",
                   help="square (equivalent radius 1.094 x half the width; default) or tube")


def _series(args):
    from skfsi.levels.series import direct, reflections

    if args.iterate:
        return reflections(args.alpha, f=args.f, N=3 if args.N is None else args.N,
                           tol=1e-5 if args.tol is None else args.tol)
    return direct(args.alpha, f=args.f, N=args.N, N_max=args.N_max,
                  tol=1e-10 if args.tol is None else args.tol)

def build_parser() -> argparse.ArgumentParser:
    """The parser of every subcommand (each with its options and its run function)."""
    parser = argparse.ArgumentParser(
        prog="skfsi", description="Elastic particle in a tube under Stokes flow.")
    parser.add_argument("--version", action="version", version=f"skfsi {__version__}")
    sub = parser.add_subparsers(dest="command", required=True)
    comp = sub.add_parser(
        "compare", help="every level on one question: V and the front and rear displacement "
                        "at one eps, wall time and error estimate per level",
        description="Rigid sphere (finite elements and the series), one-way coupled, second "
                    "order and the nonlinear ALE at one (alpha, f, eps); the error estimates "
                    "are against the most accurate level run (skfsi.compare).")
    _add_alpha(comp)
    _add_drive(comp)
    _add_eps(comp, 0.2)
    comp.add_argument("--tol", type=float, default=1e-3,
                      help="relative error allowed in V: the level it calls for is marked "
                           "(default %(default)s)")
    _add_mesh(comp, h=None, L=False)
    _add_json(comp)
    _add_quiet(comp)
    comp.set_defaults(run=_compare)

    rigid = sub.add_parser("rigid", help="rigid sphere: wall-correction factors D, K and V0")
    _add_alpha(rigid)
    _add_drive(rigid, no_flow=False)
    _add_mesh(rigid, solver=True)
    _add_series_options(rigid)
    _add_output_options(rigid, "draw streamlines (lab frame) and pressure", "FILE.npz")
    rigid.set_defaults(run=_rigid)

    oneway = sub.add_parser("oneway", aliases=["one-way"],
                            help="leading-order deformation, solid stress and V1")
    _add_alpha(oneway)
    _add_drive(oneway, no_flow=False)
    _add_eps(oneway, 0.1)
    _add_nu(oneway, "; fem only")
    _add_mesh(oneway, solver=True)
    _add_method(oneway)
    _add_output_options(oneway, "draw the undeformed and deformed shape", "FILE.npz")
    oneway.set_defaults(run=_oneway)

    phase = sub.add_parser("phase", help="shape phase diagram: critical body force f*(alpha)")
    _add_alpha(phase, "0.1:0.8:15", table=True)
    _add_mesh(phase, L=False, solver=True)
    _add_method(phase)
    _add_output_options(phase, "draw the phase diagram", "FILE.json")
    _add_quiet(phase)
    phase.set_defaults(run=_phase)

    alep = sub.add_parser("ale", help="nonlinear ALE FSI: continuation in eps")
    _add_alpha(alep)
    _add_drive(alep)
    alep.add_argument("--eps", type=_eps_range, default=",".join(map(str, ALE_EPS)),
                      help="elasticity parameter: the march's targets, START:STOP[:NUM] (NUM "
                           "default 8) or a,b,c (default %(default)s)")
    alep.add_argument("--iteration", choices=ITERATIONS, default="newton",
                      help="monolithic Newton or partitioned Picard (default %(default)s)")
    _add_mesh(alep, h=ALE_H)
    _add_nu(alep, "; below it Newton only")
    alep.add_argument("--law", choices=SOLID_LAWS, default=SOLID_LAWS[0],
                      help="the particle's constitutive law: the paper's neo-Hookean solid "
                           "(default) or Hooke's law in the current configuration")
    alep.add_argument("--mesh-model", choices=("elastic", "harmonic"), default="elastic",
                      dest="mesh_model", help="mesh-motion equation (default %(default)s)")
    alep.add_argument("--mesh-nu", type=float, default=0.1, dest="mesh_nu",
                      help="Poisson ratio of the elastic mesh motion (default %(default)s)")
    alep.add_argument("--gamma", type=float, default=0.0,
                      help="interfacial tension (default 0, the paper's model; docs/research.md)")
    alep.add_argument("--penalty", type=float, default=PENALTY,
                      help="interface penalty weight (default %(default)s; 0: plain Galerkin)")
    alep.add_argument("--check-folds", action="store_true", dest="check_folds",
                      help="re-run on a mesh refined 1.5-fold and classify each fold as a "
                           "property of the model or of the discretisation")
    _add_output_options(alep, "shapes and the departure plot",
                        "FILE (writes FILE.npz, FILE.csv, FILE.vtu)")
    _add_quiet(alep)
    alep.set_defaults(run=_ale)

    second = sub.add_parser("second", aliases=["second-order"],
                            help="second order: V2 and the O(eps^2) shape")
    _add_alpha(second, table=True)
    _add_drive(second)
    _add_eps(second, None, "(optional): also print the prediction V0 + eps^2 V2 and the "
                           "shape there")
    _add_mesh(second)
    _add_nu(second, "; below, the compressible neo-Hookean solid")
    _add_output_options(second, "the second-order shape (one alpha) or V2(alpha)",
                        "FILE.npz (one alpha) or FILE.json (a table)")
    _add_quiet(second)
    second.set_defaults(run=_second)

    smap = sub.add_parser("stability-map",
                          help="how far each ALE march gets in eps, and why it stops")
    _add_alpha(smap, "0.1:0.9:9", table=True)
    smap.add_argument("--loads", nargs="+", default=list(MAP_LOADS), choices=MAP_LOADS,
                      help="load cases (default: all)")
    smap.add_argument("--marches", nargs="+", default=list(MAP_MARCHES), choices=MAP_MARCHES,
                      help="marches: Newton with arclength, natural Newton, Picard (default: all)")
    smap.add_argument("--quick", action="store_true",
                      help="5 values of alpha from 0.1 to 0.9, arclength Newton only, folds "
                           "not re-checked on the refined mesh")
    smap.add_argument("--no-check", action="store_true", dest="no_check",
                      help="do not re-check folds on the refined mesh")
    _add_mesh(smap, h=MAP_H, L=False)
    smap.add_argument("--workers", type=int, default=None,
                      help="processes (default: the number of cores)")
    _add_quiet(smap)
    _add_output_options(smap, "draw the map", "FILE (writes FILE.json and FILE.csv)")
    smap.set_defaults(run=_stability_map, resumes="map-points")

    study = sub.add_parser("study", help="reproduce a result of the paper: run a study, "
                                         "write its figure (PNG, PDF) and data (JSON)")
    study.add_argument("name", nargs="?", help="a study (see --list) or 'all'")
    study.add_argument("--list", action="store_true", help="name the studies and their figures")
    study.add_argument("--quick", action="store_true",
                       help="the coarse, fast run of the test suite")
    study.add_argument("--out", default=".",
                       help="where the output goes: the folder for NAME.png, NAME.pdf and "
                            "NAME.json (default: here)")
    study.add_argument("--dpi", type=int, default=110, help="PNG resolution (default 110)")
    study.set_defaults(run=_study)

    pred = sub.add_parser(
        "predict", help="an experiment in physical units: velocity and shape from the "
                        "cheapest level accurate to --tol",
        description="Quantities with units, e.g. --tube-radius 50um --particle-radius 30um "
                    "--viscosity 1mPa*s --shear-modulus 2kPa --flow-rate 1uL/min. Axial "
                    "quantities are positive along the flow.")
    _add_experiment(pred, modulus=True)
    pred.add_argument("--tol", type=float, default=1e-3,
                      help="relative error allowed in the velocity (default %(default)s)")
    _add_mesh(pred, h=None, L=False)
    _add_json(pred)
    pred.set_defaults(run=_predict)

    fitp = sub.add_parser(
        "fit", help="the shear modulus from a measured velocity and/or shape",
        description="The experiment as for predict (no modulus), and one or more "
                    "observations VALUE+-ERROR, e.g. --front 1.2um+-0.1um --aspect 1.05+-0.01.")
    _add_experiment(fitp, modulus=False)
    for name, what in (("velocity", "particle velocity (m/s units)"),
                       ("relative-velocity", "velocity over the mean flow speed"),
                       ("front", "radial displacement of the front"),
                       ("rear", "radial displacement of the rear"),
                       ("aspect", "length over width"),
                       ("deformation", "RT-DC deformation, 1 - circularity")):
        fitp.add_argument(f"--{name}", dest=f"obs_{name.replace('-', '_')}",
                          metavar="VALUE+-ERROR", help=what)
    _add_mesh(fitp, h=None, L=False)
    _add_json(fitp)
    _add_quiet(fitp)
    fitp.set_defaults(run=_fit)

    sw = sub.add_parser("sweep", help="a table over grids of alpha, f and eps at one level "
                                      "(process pool or Dask; points cached, resumable)")
    sw.add_argument("--level", choices=LEVELS, required=True,
                    help="the level each point is solved at")
    sw.add_argument("--alpha", type=_alpha_range, required=True,
                    help="particle radius / tube radius, in (0, 1): a value, a,b,c or "
                         "START:STOP[:NUM]")
    sw.add_argument("--f", type=lambda t: _values(t, "f"), default="0",
                    help="axial body-force density on the particle: values as --alpha "
                         "(default 0)")
    sw.add_argument("--eps", type=lambda t: _values(t, "eps"), default="0.1",
                    help="elasticity parameter: values as --alpha (default 0.1; unused by "
                         "rigid)")
    sw.add_argument("--no-flow", action="store_true", dest="no_flow",
                    help="no Poiseuille flow: the body force alone drives the particle")
    _add_mesh(sw, h=None, L=False)
    sw.add_argument("--out", required=True, metavar="FILE.csv",
                    help="where the output goes: the table, CSV, or Parquet for "
                         "FILE.parquet (needs pyarrow)")
    _add_pool(sw)
    _add_quiet(sw)
    sw.set_defaults(run=_sweep, resumes="points")

    lutp = sub.add_parser(
        "lut", help="deformability cytometry: a look-up table (area_um, deform) -> Young's "
                    "modulus in dclab's format",
        description="A neo-Hookean particle in a Newtonian medium in the equivalent cylinder "
                    "of a square channel (radius 1.094 x half the width) or a tube: the second "
                    "order at small strain, the ALE beyond; points the march did not reach or "
                    "past the crease onset are flagged and left out.")
    _add_channel(lutp)
    lutp.add_argument("--alpha", type=_alpha_range, default=None,
                      help="particle radius / tube radius (the equivalent cylinder's), in "
                           "(0, 1): a,b,c or START:STOP[:NUM] (default 0.25:0.85:20)")
    lutp.add_argument("--eps", type=_eps_range, default=None,
                      help="elasticity parameter eta U_c / (mu R): values as --alpha "
                           "(default 20 from 0.05 to 1, geometric)")
    _add_mesh(lutp, h=None, L=False)
    lutp.add_argument("--quick", action="store_true",
                      help="a coarse 5 x 6 table on h = 0.16: a first look, and the tests'")
    lutp.add_argument("--no-accuracy", dest="accuracy", action="store_false",
                      help="skip the mesh-convergence subset that states the table's accuracy")
    lutp.add_argument("--out", required=True, metavar="FILE.txt",
                      help="where the output goes: the table (dclab's LUT text format)")
    _add_pool(lutp)
    _add_quiet(lutp)
    lutp.set_defaults(run=_lut, resumes="points")

    emod = sub.add_parser(
        "emodulus", help="deformability cytometry: Young's modulus of events from their area "
                         "and deformation, through a look-up table",
        description="One event (--area-um, --deform) or a CSV of them (--events, columns "
                    "area_um and deform); the table is the shipped one unless --table.")
    _add_channel(emod)
    emod.add_argument("--area-um", type=float, default=None,
                      help="the event's convex area in um^2")
    emod.add_argument("--deform", type=float, default=None,
                      help="the event's deformation, 1 - circularity")
    emod.add_argument("--events", metavar="FILE.csv", default=None,
                      help="a CSV with columns area_um and deform, one event a row")
    emod.add_argument("--table", metavar="LUT", default=None,
                      help="a look-up table file (skfsi lut, or one of dclab's); default: the "
                           "shipped table")
    emod.add_argument("--scheme", choices=("skfsi", "dclab"), default="skfsi",
                      help="interpolation: skfsi (log E linear in sqrt(area), log deform; "
                           "default) or dclab (E linear in area, deform)")
    emod.add_argument("--out", metavar="FILE.csv", default=None,
                      help="where the output goes: the events with emodulus_kPa, sigma_kPa "
                           "(default: printed)")
    _add_json(emod)
    emod.set_defaults(run=_emodulus)

    cache = sub.add_parser("cache", help="the cache: its folder and its entries by kind, with "
                                         "their sizes; --clear empties it or one kind")
    cache.add_argument("--clear", nargs="?", const="all", default=None, metavar="KIND",
                       choices=("all", *KINDS),
                       help="delete every entry, or those of one kind: " + ", ".join(KINDS))
    cache.set_defaults(run=_cache)
    return parser



def _eps_range(text: str):
    """``START:STOP[:NUM]`` or ``a,b,c`` (:func:`_values`) of positive, increasing eps."""
    import numpy as np

    values = _values(text, "eps")
    if np.any(values <= 0) or np.any(np.diff(values) <= 0):
        raise argparse.ArgumentTypeError(f"eps values must be positive and increasing: {text!r}")
    return values


def _stability_map(args) -> int:
    import numpy as np

    from skfsi.questions.reach import MapStop, stability_map

    alphas, marches, check = args.alpha, args.marches, not args.no_check
    if args.quick:
        alphas, marches, check = np.linspace(0.1, 0.9, 5), ["arclength"], False

    progress = _progress(args)

    res = stability_map(alphas, loads=args.loads, marches=marches, h=args.h, check=check,
                        workers=args.workers, progress=progress)
    if args.json:
        print(json.dumps(res.table()))
    else:
        print(f"{'alpha':>6} {'load':>10} {'march':>9} {'eps reached':>11} "
              f"{'eps 1%':>8} {'small strain':>12}  stop")
        for r in res.table():
            print(f"{r['alpha']:6.3f} {r['load']:>10} {r['march']:>9} "
                  f"{r['eps_reached']:11.4f} {r.get('eps_1pct', np.nan):8.4f} "
                  f"{r.get('eps_small_strain', np.nan):12.4f}  {r['stop']}")
        print(f"{len(res.points)} marches in {res.seconds:.0f} s on {res.workers} processes "
              f"(h = {res.h:g})")
    if args.plot:
        from skfsi.plotting import plot_stability_map, save_figure

        save_figure(plot_stability_map(res), args.plot)
    if args.save:
        res.save(args.save)
        res.write_csv(args.save)
    errors = [p for p in res.points if p.stop == MapStop.ERROR]
    for p in errors:
        print(f"skfsi stability-map: alpha = {p.alpha:g}, {p.load}, {p.march} raised: "
              f"{p.reason}", file=sys.stderr)
    return 1 if errors else 0


def _ale(args) -> None:
    import numpy as np

    from skfsi.fsi.march import ale

    res = ale(args.alpha, f=args.f, eps=args.eps, h=args.h, L=args.L, iteration=args.iteration,
              mesh_model=args.mesh_model, mesh_nu=args.mesh_nu, nu=args.nu, law=args.law,
              gamma=args.gamma, penalty=args.penalty, poiseuille=0.0 if args.no_flow else 1.0,
              progress=_progress(args), check_folds=args.check_folds)
    if args.json:
        print(json.dumps(res.summary()))
    else:
        print(f"alpha = {res.alpha:g}   f = {res.f:g}   rigid V0 = {res.V0:.8f}   "
              f"({res.iteration})")
        print(f"{'eps':>8} {'V':>12} {'V - V0':>11} {'u_r front':>10} {'u_r rear':>10} "
              f"{'Newton':>6} {'s':>6}")
        nf = np.zeros(len(res.eps), int) if res.folds_before is None else res.folds_before
        for e, v, n, t, ur, k in zip(res.eps, res.V, res.newton_iterations, res.step_seconds,
                                     res.u_r, nf, strict=True):
            print(f"{e:8.4f} {v:12.8f} {v - res.V0:11.2e} {ur[0]:10.5f} {ur[-1]:10.5f} "
                  f"{n:6d} {t:6.2f}{' *' if k else ''}")
        if len(res.eps) >= 2:
            sV, su = res.slopes()
            print(f"log-log slopes of the departures: V {sV:.2f}, surface {su:.2f}")
        for fo in res.folds:
            turn = "turns back" if fo["direction"] < 0 else "turns forward again"
            print(f"fold: the branch {turn} at eps = {fo['eps']:.5g} (V = {fo['V']:.8f}); "
                  f"det J {'changes' if fo['det_sign_changed'] else 'keeps'} its sign; the "
                  f"singular mode is largest at theta = {fo['theta_deg']:.0f} deg; largest "
                  f"l3/l1 {fo['stretch_ratio']:.2f} at {fo['stretch_ratio_theta_deg']:.0f} deg "
                  f"({_onset(fo['stretch_ratio'])}), smallest surface stretch "
                  f"{fo['min_stretch']:.3f}, curvature up to {fo['max_curvature']:.2f} / alpha, "
                  f"min J {fo['min_J']:.3f}")
            if "kind" in fo:
                mesh = ("absent on the refined mesh" if fo["refined_eps"] is None else
                        f"at {fo['refined_eps']:.5g} on the refined mesh "
                        f"({100 * fo['shift']:.1f} % away)")
                other = ("the other interface treatment stops before it"
                         if not fo["other_reached"] else
                         "absent with the other interface treatment"
                         if fo["other_eps"] is None else
                         f"at {fo['other_eps']:.5g} with the other interface treatment "
                         f"({100 * fo['other_shift']:.1f} % away)")
                print(f"      {mesh}, {other}: a property of the {fo['kind']}")
        for b in res.branch_points:
            print(f"branch point passed: det J changes sign between eps = "
                  f"{b['eps_before']:.5g} and {b['eps_after']:.5g} without a fold (the tangent "
                  f"turns by {np.degrees(np.arccos(min(b['tangent_cosine'], 1.0))):.1f} deg); "
                  f"the march stays on its branch, which another crosses there")
        if res.folds_before is not None and res.folds_before.any():
            print("rows marked * lie beyond a fold pair: on the branch that starts at eps = 0, "
                  "not on its primary part")
        print(f"surface: largest l3/l1 on the path {res.max_stretch_ratio:.3f} "
              f"({_onset(res.max_stretch_ratio)}); crease onset (2.4) "
              + (f"at eps = {res.eps_crease:.5g}" if np.isfinite(res.eps_crease)
                 else "not reached")
              + "; wrinkle onset (3.4) "
              + (f"at eps = {res.eps_wrinkle:.5g}" if np.isfinite(res.eps_wrinkle)
                 else "not reached"))
        print(f"largest eps reached: {res.eps_max_reached:.5g} ({res.stop_reason}); "
              f"total {res.seconds:.1f} s")
    if args.plot:
        from skfsi.plotting import plot_ale, save_figure

        save_figure(plot_ale(res)[0], args.plot)
    if args.save:
        res.save(args.save)
        res.export(args.save)


def _onset(ratio: float) -> str:
    """Where a surface stretch ratio ``l3 / l1`` stands against the onsets."""
    from skfsi.fsi.onsets import CREASE_RATIO, WRINKLE_RATIO

    if ratio >= WRINKLE_RATIO:
        return "past the wrinkle onset: the smooth state is unstable to short waves"
    if ratio >= CREASE_RATIO:
        return "past the crease onset: the smooth state is metastable"
    return "below the crease onset"


def _values(text: str, name: str = "value"):
    """The one range parser of the command line: ``START:STOP[:NUM]`` (``NUM`` points,
    default 8, by ``linspace``) or ``a,b,c`` into an array of finite numbers."""
    import numpy as np

    try:
        if ":" in text:
            parts = text.split(":")
            if len(parts) not in (2, 3):
                raise ValueError
            num = int(parts[2]) if len(parts) == 3 else 8
            values = np.linspace(float(parts[0]), float(parts[1]), num)
        else:
            values = np.array([float(x) for x in text.split(",")])
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"malformed {name} range {text!r}: use START:STOP[:NUM] or a,b,c") from None
    if values.size == 0 or not np.all(np.isfinite(values)):
        raise argparse.ArgumentTypeError(f"no finite {name} values in {text!r}")
    return values


def _alpha_range(text: str):
    """``START:STOP[:NUM]`` or ``a,b,c`` (:func:`_values`) of alpha values in (0, 1)."""
    import numpy as np

    values = _values(text, "alpha")
    if not np.all((values > 0) & (values < 1)):
        raise argparse.ArgumentTypeError(f"alpha values must lie in (0, 1), got {text!r}")
    return values


def _progress(args):
    """The progress callback of a subcommand: lines on stderr unless ``--quiet``."""
    def progress(line: str) -> None:
        if not getattr(args, "quiet", False):
            print(line, file=sys.stderr, flush=True)

    return progress


def _second(args) -> None:
    from skfsi.levels.perturbation import ONEWAY_TOL, second_order, second_order_table

    pois = 0.0 if args.no_flow else 1.0
    if args.no_flow and args.f == 0:
        raise ValueError("--no-flow needs a nonzero body force --f")
    if len(args.alpha) > 1:
        table = second_order_table(args.alpha, args.f, pois, h=args.h, L=args.L, nu=args.nu,
                                   progress=_progress(args))
        rows = table.rows()
        if args.json:
            print(json.dumps({**table.summary(), "rows": rows}))
        else:
            print(f"{'alpha':>8} {'V0':>12} {'V2':>13} {'V2 (f=0)':>13} {'V2 (no flow, f=1)':>18}")
            for r in rows:
                print(f"{r['alpha']:8.4f} {r['V0']:12.8f} {r['V2']:13.6e} {r['V2_flow']:13.6e} "
                      f"{r['V2_body_unit']:18.6e}")
        if args.plot:
            from skfsi.plotting import plot_second_alpha, save_figure

            save_figure(plot_second_alpha(rows), args.plot)
        if args.save:
            table.save(args.save)
        return
    res = second_order(float(args.alpha[0]), f=args.f, poiseuille=pois, eps=args.eps, h=args.h,
                       L=args.L, nu=args.nu)
    if args.json:
        print(json.dumps(res.summary()))
    else:
        c = res.V2_coefficients
        print(f"alpha = {res.alpha:g}   f = {res.f:g}   "
              f"{'no Poiseuille flow' if args.no_flow else 'Poiseuille flow'}   "
              f"{'' if res.nu == 0.5 else f'nu = {res.nu:g}   '}"
              f"(h = {res.h:g}, L = {res.L:g})\n"
              f"V0 = {res.V0:.8f}   V1 = {res.V1:.2e} (theory: 0)   V2 = {res.V2:.6e}\n"
              f"V2(f) = {c[0]:.6e} {c[1]:+.6e} f {c[2]:+.6e} f^2 {c[3]:+.6e} f^3 "
              f"(with flow; without: {c[3]:.6e} f^3)\n"
              f"second-order surface displacement per eps^2: front u1_r = {res.u1_r[0]:+.6f}, "
              f"rear u1_r = {res.u1_r[-1]:+.6f}   (leading order per eps: "
              f"{res.u0_r[0]:+.6f}, {res.u0_r[-1]:+.6f})\n"
              f"the rigid/one-way velocity is within {ONEWAY_TOL:g} (centre-line speeds) of "
              f"the elastic one for eps < {res.eps_oneway:.4g}")
        if res.eps is not None:
            print(f"at eps = {res.eps:g}: V = V0 + eps^2 V2 = {res.V_predicted:.8f}, front "
                  f"{res.u_r_front:+.5f}, rear {res.u_r_rear:+.5f}")
        print(f"solid load imbalance {res.imbalance:.1e}; time {res.seconds:.2f} s")
    if args.plot:
        from skfsi.plotting import plot_second_shape, save_figure

        save_figure(plot_second_shape(res), args.plot)
    if args.save:
        res.save(args.save)


def _oneway(args) -> None:
    import warnings

    from skfsi.levels.oneway import one_way, one_way_series

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        if args.method == "reflections":
            if args.nu != 0.5:
                raise ValueError("--nu: the series solves the incompressible particle only")
            res = one_way_series(args.alpha, f=args.f, eps=args.eps)
        else:
            res = one_way(args.alpha, f=args.f, eps=args.eps, h=args.h, L=args.L,
                          solver=args.solver, nu=args.nu)
    for w in caught:
        print(f"skfsi: warning: {w.message}", file=sys.stderr)
    bound = {"V2": None, "eps_oneway": None}   # the series level has no second order
    if res.leading is not None:                      # V2 from the second order on it
        from skfsi.levels.perturbation import ONEWAY_TOL, oneway_bound

        bound = dict(zip(("V2", "eps_oneway"), oneway_bound(res.leading, res.f), strict=True))
    if args.json:
        print(json.dumps({**res.summary(), **bound}))
    else:
        zmin, zmax = res.sigma_rtheta_min_at, res.sigma_rtheta_max_at
        v1 = ("0 (the series has no odd modes)" if args.method == "reflections"
              else f"{res.V1:.2e} (theory: 0)")
        print(f"alpha = {res.alpha:g}   f = {res.f:g}   eps = {res.eps:g}   ({args.method})\n"
              f"V0 = {res.V0:.8f}   V1 = {v1}\n"
              f"surface displacement per unit eps: front u0_r = {res.u0_r_front:+.6f}, "
              f"rear u0_r = {res.u0_r_rear:+.6f}\n"
              f"sigma_rtheta in the particle: min {res.sigma_rtheta_min:.5f} at (z, r) = "
              f"({zmin[0]:.3f}, {zmin[1]:.3f}), max {res.sigma_rtheta_max:.5f} at "
              f"({zmax[0]:.3f}, {zmax[1]:.3f})\n"
              f"critical body force f*(alpha) = {res.f_critical:.4f}\n"
              f"load imbalance {res.imbalance:.1e}; time {res.seconds:.2f} s")
        if bound["V2"] is not None:
            print(f"V2 = {bound['V2']:.5e}: the one-way velocity is within {ONEWAY_TOL:g} "
                  f"(centre-line speeds) of the elastic one for eps < "
                  f"{bound['eps_oneway']:.4g}" + ("" if res.eps < bound["eps_oneway"] else
                                                  f" (not at eps = {res.eps:g})"))
    if args.plot:
        from skfsi.plotting import plot_shape, save_figure

        save_figure(plot_shape(res), args.plot)
    if args.save:
        res.save(args.save)


def _phase(args) -> None:
    from skfsi.levels.oneway import phase_diagram, phase_diagram_series

    progress = _progress(args)

    if args.method == "reflections":
        pd = phase_diagram_series(args.alpha, progress=progress)
    else:
        pd = phase_diagram(args.alpha, h=args.h, solver=args.solver, progress=progress)
    if args.json:
        print(json.dumps({"alpha": pd.alpha.tolist(), "f_critical": pd.f_critical.tolist(),
                          "V0_critical": pd.V0_critical.tolist(), "K": pd.K.tolist(),
                          "V_hat": pd.V_hat.tolist(), "seconds": pd.seconds,
                          "method": args.method}))
    else:
        print(f"{'alpha':>8} {'f*':>12} {'V0(f*)':>10}")
        for a, fc, v in zip(pd.alpha, pd.f_critical, pd.V0_critical, strict=True):
            print(f"{a:8.4f} {fc:12.4f} {v:10.5f}")
        print(f"{len(pd.alpha)} values of alpha in {pd.seconds:.1f} s")
    if args.plot:
        from skfsi.plotting import plot_phase, save_figure

        save_figure(plot_phase(pd), args.plot)
    if args.save:
        pd.save(args.save)


def _rigid(args) -> None:
    import warnings

    from skfsi.levels.rigid import rigid_sphere

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        if args.method == "reflections":
            res = _series(args)
        else:
            res = rigid_sphere(args.alpha, f=args.f, h=args.h, L=args.L, solver=args.solver)
    for w in caught:
        print(f"skfsi: warning: {w.message}", file=sys.stderr)
    if args.json:
        print(json.dumps(res.summary()))
    elif args.method == "reflections":
        print(f"alpha = {res.alpha:g}   f = {res.f:g}   (series, {res.algorithm})\n"
              f"D     = {res.D:.12f}\nK     = {res.K:.12f}\nV_hat = {res.V_hat:.12f}\n"
              f"V_til = {res.V_tilde:.12f}\nV0    = {res.V0:.12f}\n"
              f"modes n <= {2 * res.N}, {res.reflections} reflections, estimated error "
              f"{res.error_estimate:.1e}\ntime  = {res.seconds:.3f} s")
    else:
        t = res.timings
        print(f"alpha = {res.alpha:g}   f = {res.f:g}\n"
              f"D     = {res.D:.8f}\nK     = {res.K:.8f}\n"
              f"V_hat = {res.V_hat:.8f}   (D/K, force-free in Poiseuille flow)\n"
              f"V_til = {res.V_tilde:.8f}   (2 alpha^2 f / 9K, sedimentation)\n"
              f"V0    = {res.V0:.8f}\n"
              f"mesh h = {res.mesh.h:g}, L = {res.mesh.L:g}, {res.ndofs} unknowns\n"
              f"time  = {res.seconds:.2f} s (mesh {t['mesh']:.2f}, assembly "
              f"{t['assembly']:.2f}, solve {t['solve']:.2f})")
    if args.plot:
        from skfsi.plotting import plot_rigid, plot_series, save_figure

        save_figure((plot_series if args.method == "reflections" else plot_rigid)(res),
                    args.plot)
    if args.save:
        res.save(args.save)


def _study(args):
    import time
    from pathlib import Path

    import matplotlib
    import numpy as np

    from skfsi.studies import FIGURES, describe, jsonable, load

    if args.list or not args.name:
        for name, figure in FIGURES.items():
            print(f"{name:24s} {figure:14s} {describe(name)}")
        return
    names = list(FIGURES) if args.name == "all" else [args.name]
    for name in names:
        load(name)                                      # unknown names fail before any run
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    for k, name in enumerate(names, 1):
        study, t0 = load(name), time.perf_counter()
        print(f"[{k}/{len(names)}] {name} ({FIGURES[name]}) ...", file=sys.stderr, flush=True)
        data = study.run(quick=args.quick)
        fig = np.ravel(study.plot(data))[0].figure
        for ext in ("png", "pdf"):
            fig.savefig(out / f"{name}.{ext}", dpi=args.dpi)
        plt.close(fig)
        numbers = jsonable(study.numbers(data) if hasattr(study, "numbers") else data)
        (out / f"{name}.json").write_text(json.dumps(numbers, indent=1))
        print(f"[{k}/{len(names)}] {name}: {time.perf_counter() - t0:.1f} s -> "
              f"{out / name}.png, .pdf, .json", file=sys.stderr, flush=True)


def _compare(args):
    from skfsi.questions.comparison import compare

    progress = _progress(args)

    res = compare(args.alpha, f=args.f, poiseuille=0.0 if args.no_flow else 1.0,
                  eps=args.eps, tol=args.tol, h=args.h, progress=progress)
    if not args.json:
        print(res.table())          # the warnings are in the table
        return
    for warning in [r.note for r in res.levels if r.level == "ale" and r.note] + [res.warning]:
        if warning:
            print(f"skfsi: warning: {warning}", file=sys.stderr)
    print(json.dumps(res.summary()))


def _cache(args):
    from skfsi.cache import cache_dir, clear_cache, entries

    found = entries()
    total = sum(p.stat().st_size for ps in found.values() for p in ps) / 1e6
    print(f"cache: {cache_dir()} ({total:.1f} MB; ${ENV} overrides it)")
    for kind, paths in found.items():
        if paths or kind != "other":
            size = sum(p.stat().st_size for p in paths) / 1e6
            print(f"  {kind:13s} {len(paths):6d} entries {size:9.2f} MB"
                  + (f"  {KINDS[kind]}" if kind in KINDS else ""))
    if args.clear:
        n = clear_cache(None if args.clear == "all" else args.clear)
        print(f"removed {n} files" + ("" if args.clear == "all" else f" ({args.clear})"))


def _experiment(args, **modulus):
    """The :class:`skfsi.units.PhysicalProblem` of ``predict``'s and ``fit``'s options."""
    from skfsi.units import G_EARTH, physical

    for name in ("tube_radius", "particle_radius", "viscosity"):
        if getattr(args, name) is None:
            raise ValueError(f"--{name.replace('_', '-')} is required")
    return physical(args.tube_radius, args.particle_radius, args.viscosity, **modulus,
                    flow_rate=args.flow_rate, mean_speed=args.mean_speed,
                    centreline_speed=args.centreline_speed,
                    pressure_gradient=args.pressure_gradient,
                    density_difference=args.density_difference,
                    g=G_EARTH if args.g is None else args.g, force=args.force)


def _predict(args) -> None:
    from skfsi.questions.prediction import predict

    problem = _experiment(args, shear_modulus=args.shear_modulus,
                          youngs_modulus=args.youngs_modulus)
    res = predict(problem, tol=args.tol, h=args.h)
    if res.warning:
        print(f"skfsi: warning: {res.warning}", file=sys.stderr)
    if args.json:
        print(json.dumps({**res.summary(), **problem.summary()}))
        return
    print(f"alpha = {res.alpha:.4g}, eps = {res.eps:.4g}, f = {res.f:.4g}"
          + ("" if res.poiseuille else " (no flow: velocities on the sedimentation scale)"))
    print(f"level: {res.level} ({res.reason})")
    print(f"V = {res.V:.6g} (V0 = {res.V0:.6g}, V2 = {res.V2:.4g}): "
          f"{res.velocity_m_per_s * 1e3:.6g} mm/s")
    print(f"front and rear move out by {res.front_m * 1e6:.4g} um and "
          f"{res.rear_m * 1e6:.4g} um (radially)")


def _measured(name: str, text: str) -> tuple[float, float]:
    """``VALUE+-ERROR`` (or ``VALUE±ERROR``) in SI units."""
    from skfsi.units import registry

    ureg = registry()
    parts = text.replace("±", "+-").split("+-")
    if len(parts) != 2:
        raise ValueError(f"--{name}: give VALUE+-ERROR, got {text!r}")
    try:
        value, err = (ureg.Quantity(x.strip()) for x in parts)
    except Exception as exc:  # pint raises many kinds
        raise ValueError(f"--{name}: cannot read {text!r} ({exc})") from None
    if isinstance(value, ureg.Quantity):
        try:
            err = err.to(value.units) if isinstance(err, ureg.Quantity) else err * value.units
        except Exception:
            raise ValueError(f"--{name}: value and error have different units") from None
        return float(value.to_base_units().magnitude), float(err.to_base_units().magnitude)
    return float(value), float(err)


def _fit(args) -> None:
    from skfsi.questions.inverse import fit

    problem = _experiment(args, shear_modulus="1 Pa")     # the modulus is what is sought
    obs = {k.removeprefix("obs_"): _measured(k.removeprefix("obs_").replace("_", "-"), v)
           for k, v in vars(args).items() if k.startswith("obs_") and v is not None}
    res = fit(problem, obs, h=args.h, progress=_progress(args))
    if not res.consistent:
        print(f"skfsi: warning: {res.message}", file=sys.stderr)
    if args.json:
        print(json.dumps(res.summary()))
        return
    for e in res.estimates:
        print(f"{e.observable}: eps = {e.eps:.5g} +- {e.eps_sigma:.2g} ({e.model})")
    print(f"eps = {res.eps:.5g} +- {res.eps_sigma:.2g}: shear modulus "
          f"{res.shear_modulus_Pa:.5g} +- {res.shear_modulus_sigma_Pa:.2g} Pa")


def _sweep(args) -> None:
    import time

    from skfsi.questions.sweeps import PointStop, grid, sweep, write_table

    t0 = time.perf_counter()
    tasks = grid(args.level, args.alpha, args.f, args.eps,
                 poiseuille=0.0 if args.no_flow else 1.0, h=args.h)
    rows = sweep(tasks, workers=args.workers, dask=args.dask,
                 progress=not args.quiet and sys.stderr.isatty())
    path = write_table(rows, args.out)
    failed = sum(r.get("stop") != PointStop.OK for r in rows)
    if not args.quiet:
        print(f"{len(rows)} points ({failed} not ok) in {time.perf_counter() - t0:.1f} s: "
              f"{path}")


def _channel(args):
    from skfsi.cytometry.tables import make_channel

    return make_channel(args.channel_width, args.flow_rate, args.viscosity, shape=args.shape)


def _lut(args) -> None:
    from skfsi.cytometry.tables import lut

    t = lut(_channel(args), alphas=args.alpha, eps=args.eps, h=args.h, quick=args.quick,
            accuracy=args.accuracy, workers=args.workers, dask=args.dask,
            progress=not args.quiet and sys.stderr.isatty())
    path = t.write(args.out)
    if not args.quiet:
        acc = t.accuracy
        print(f"{int(t.ok.sum())} table points of {len(t.stop)} ({len(t.stop) - int(t.ok.sum())}"
              f" flagged: not reached or past the crease onset) in {t.seconds:.1f} s"
              + (f"; accuracy in E: {acc['max_rel']:.2%} at most, {acc['rms_rel']:.2%} rms "
                 f"(h {t.h:g} against {acc['h_fine']:.3g})" if acc else "") + f": {path}")


def _emodulus(args) -> None:
    import csv

    import numpy as np

    from skfsi.cytometry.tables import emodulus

    if (args.events is None) == (args.area_um is None or args.deform is None):
        raise ValueError("give one event (--area-um and --deform) or --events FILE.csv")
    if args.events is not None:
        with open(args.events, newline="") as fh:
            rows = list(csv.DictReader(fh))
        if not rows or not {"area_um", "deform"} <= set(rows[0]):
            raise ValueError(f"{args.events}: needs the columns area_um and deform")
        area = np.array([float(r["area_um"]) for r in rows])
        deform = np.array([float(r["deform"]) for r in rows])
    else:
        area, deform = np.array([args.area_um]), np.array([args.deform])
    res = emodulus(area, deform, _channel(args), args.table, scheme=args.scheme)
    outside = int((~res.inside).sum())
    if outside:
        print(f"skfsi: warning: {outside} of {area.size} events lie outside the table "
              f"{res.table!r} (emodulus NaN)", file=sys.stderr)
    if args.out is not None:
        with open(args.out, "w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow(["area_um", "deform", "emodulus_kPa", "sigma_kPa"])
            w.writerows(zip(area, deform, res.emodulus_kPa, res.sigma_kPa, strict=True))
        return
    if args.json:
        print(json.dumps(res.summary()))
        return
    for a, d, e, s in zip(area, deform, res.emodulus_kPa, res.sigma_kPa, strict=True):
        print(f"area_um {a:.5g}, deform {d:.5g}: E = {e:.5g} +- {s:.2g} kPa")


def _warn(message, category, filename, lineno, file=None, line=None):
    """A warning as one line on stderr (``skfsi: warning: ...``)."""
    print(f"skfsi: warning: {message}", file=sys.stderr)


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``skfsi`` console script; returns the exit status.

    Parameters
    ----------
    argv
        The arguments (``None``: the process's).
    """
    import warnings

    parser = build_parser()
    args = parser.parse_args(argv)
    kind = getattr(args, "resumes", None)       # the cache kind of a resumable command
    before = len(entries()[kind]) if kind else 0
    try:
        with warnings.catch_warnings():
            warnings.showwarning = _warn
            status = args.run(args)
    except (ValueError, OSError) as err:
        print(f"skfsi: error: {err}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        kept = (f": {len(entries()[kind]) - before} points finished are kept in the cache "
                f"({cache_dir()}); the same command resumes from them" if kind else "")
        print(f"skfsi: interrupted{kept}", file=sys.stderr)
        return 130
    return status or 0


if __name__ == "__main__":
    sys.exit(main())
