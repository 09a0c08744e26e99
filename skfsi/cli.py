"""Command line: ``skfsi rigid ...``.

Every failure the user can cause (bad parameters, a failed mesh, a singular system) ends
in a one-line ``skfsi: error: ...`` on stderr and exit status 2, never a traceback.
"""

from __future__ import annotations

import argparse
import json
import sys

from .linalg import SOLVERS
from .params import MeshParams

_MESH_DEFAULTS = MeshParams(0.5)


def _add_mesh_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--h", type=float, default=_MESH_DEFAULTS.h,
                   help="element size in the near region, tube radii (default %(default)s)")
    p.add_argument("--L", type=float, default=_MESH_DEFAULTS.L,
                   help="tube half-length, tube radii (default %(default)s)")
    p.add_argument("--solver", choices=SOLVERS, default="superlu",
                   help="sparse direct solver (default %(default)s)")


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="skfsi", description="Elastic particle in a tube under Stokes flow.")
    sub = parser.add_subparsers(dest="command", required=True)
    rigid = sub.add_parser("rigid", help="rigid sphere: wall-correction factors D, K and V0")
    rigid.add_argument("--alpha", type=float, default=0.6,
                       help="sphere radius / tube radius, in (0, 1) (default %(default)s)")
    rigid.add_argument("--f", type=float, default=0.0,
                       help="axial body-force density on the particle (default %(default)s)")
    _add_mesh_options(rigid)
    rigid.add_argument("--json", action="store_true", help="print one JSON object")
    rigid.add_argument("--plot", metavar="FILE.png",
                       help="draw streamlines (lab frame) and pressure")
    rigid.add_argument("--save", metavar="FILE.npz", help="save the result for reloading")
    rigid.set_defaults(run=_rigid)
    return parser


def _rigid(args) -> None:
    from .stokes import rigid_sphere

    res = rigid_sphere(args.alpha, f=args.f, h=args.h, L=args.L, solver=args.solver)
    if args.json:
        print(json.dumps(res.summary()))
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
        from .plotting import plot_rigid, save_figure

        save_figure(plot_rigid(res), args.plot)
    if args.save:
        res.save(args.save)


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``skfsi`` console script; returns the exit status."""
    parser = _parser()
    args = parser.parse_args(argv)
    try:
        args.run(args)
    except (ValueError, OSError) as err:
        print(f"skfsi: error: {err}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
