"""``skfsi compare``."""

from __future__ import annotations

import sys

from skfsi.cli import options as opt

__all__ = ["add_parser", "run"]


def add_parser(sub):
    """The subcommand's parser, with its options, on the subparsers ``sub``."""
    comp = sub.add_parser(
        "compare", help="every level on one question: V and the front and rear displacement "
                        "at one eps, wall time and error estimate per level",
        description="Rigid sphere (finite elements and the series), one-way coupled, second "
                    "order and the nonlinear ALE at one (alpha, f, eps); the error estimates "
                    "are against the most accurate level run (skfsi.compare).")
    opt.add_alpha(comp)
    opt.add_drive(comp)
    opt.add_eps(comp, 0.2)
    comp.add_argument("--tol", type=float, default=1e-3,
                      help="relative error allowed in V: the level it calls for is marked "
                           "(default %(default)s)")
    opt.add_mesh(comp, h=None, L=False)
    opt.add_flow_index(comp)
    opt.add_json(comp)
    opt.add_quiet(comp)
    comp.set_defaults(run=run)
    return comp


def run(args):
    """Every level on one question; its report, or its JSON with the warnings on stderr."""
    from skfsi.questions.comparison import compare

    res = compare(args.alpha, f=args.f, poiseuille=0.0 if args.no_flow else 1.0,
                  eps=args.eps, tol=args.tol, h=args.h, progress=opt.progress(args),
                  medium=opt.flow_law(args))
    if args.json:                   # the report carries its warnings, the JSON does not
        for warning in [r.note for r in res.levels if r.level == "ale" and r.note] + [
                res.warning]:
            if warning:
                print(f"skfsi: warning: {warning}", file=sys.stderr)
    opt.emit(args, res)
