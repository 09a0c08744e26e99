"""``skfsi lut``."""

from __future__ import annotations

import sys

from skfsi.cli import options as opt

__all__ = ["add_parser", "run"]


def add_parser(sub):
    """The subcommand's parser, with its options, on the subparsers ``sub``."""
    lutp = sub.add_parser(
        "lut", help="deformability cytometry: a look-up table (area_um, deform) -> Young's "
                    "modulus in dclab's format",
        description="A neo-Hookean particle in a Newtonian medium in the equivalent cylinder "
                    "of a square channel (radius 1.094 x half the width) or a tube: the second "
                    "order at small strain, the ALE beyond; points the march did not reach or "
                    "past the crease onset are flagged and left out.")
    opt.add_channel(lutp)
    lutp.add_argument("--alpha", type=opt.alpha_range, default=None,
                      help="particle radius / tube radius (the equivalent cylinder's), in "
                           "(0, 1): a,b,c or START:STOP[:NUM] (default 0.25:0.85:20)")
    lutp.add_argument("--eps", type=opt.eps_range, default=None,
                      help="elasticity parameter mu_f U_c / (mu_s rho0): values as --alpha "
                           "(default 20 from 0.05 to 1, geometric)")
    opt.add_mesh(lutp, h=None, L=False)
    lutp.add_argument("--quick", action="store_true",
                      help="a coarse 5 x 6 table on h = 0.16: a first look, and the tests'")
    lutp.add_argument("--no-accuracy", dest="accuracy", action="store_false",
                      help="skip the mesh-convergence subset that states the table's accuracy")
    lutp.add_argument("--out", required=True, metavar="FILE.txt",
                      help="where the output goes: the table (dclab's LUT text format)")
    opt.add_pool(lutp)
    opt.add_quiet(lutp)
    lutp.set_defaults(run=run, resumes="points")
    return lutp


def run(args) -> None:
    """The table, written to ``--out`` in dclab's format."""
    from skfsi.cytometry import LutGrid, lut
    from skfsi.parallel import Pool

    base = LutGrid.quick() if args.quick else LutGrid()
    grid = LutGrid(base.alphas if args.alpha is None else args.alpha,
                   base.eps if args.eps is None else args.eps,
                   base.h if args.h is None else args.h)
    table = lut(opt.channel_from(args), grid, args.accuracy, Pool(args.workers, args.dask),
                progress=not args.quiet and sys.stderr.isatty())
    path = table.write(args.out)
    if not args.quiet:
        print(f"{table.report()}: {path}")
