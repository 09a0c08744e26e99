"""``skfsi sweep``."""

from __future__ import annotations

import sys

from skfsi.cli import options as opt
from skfsi.registry import LEVELS

__all__ = ["add_parser", "run"]


def add_parser(sub):
    """The subcommand's parser, with its options, on the subparsers ``sub``."""
    sw = sub.add_parser("sweep", help="a table over grids of alpha, f and eps at one level "
                                      "(process pool or Dask; points cached, resumable)")
    sw.add_argument("--level", choices=tuple(LEVELS), required=True,
                    help="the level each point is solved at")
    sw.add_argument("--alpha", type=opt.alpha_range, required=True,
                    help="particle radius / tube radius, in (0, 1): a value, a,b,c or "
                         "START:STOP[:NUM]")
    sw.add_argument("--f", type=lambda t: opt.parse_values(t, "f"), default="0",
                    help="axial body-force density on the particle: values as --alpha "
                         "(default 0)")
    sw.add_argument("--eps", type=lambda t: opt.parse_values(t, "eps"), default="0.1",
                    help="elasticity parameter: values as --alpha (default 0.1; unused by "
                         "rigid)")
    sw.add_argument("--no-flow", action="store_true", dest="no_flow",
                    help="no Poiseuille flow: the body force alone drives the particle")
    opt.add_mesh(sw, h=None, L=False)
    opt.add_flow_index(sw)
    sw.add_argument("--out", required=True, metavar="FILE.csv",
                    help="where the output goes: the table, CSV, or Parquet for "
                         "FILE.parquet (needs pyarrow)")
    opt.add_pool(sw)
    opt.add_quiet(sw)
    sw.set_defaults(run=run, resumes="points")
    return sw


def run(args) -> None:
    """The table, written to ``--out``."""
    import time

    from skfsi.questions.sweeps import PointStop, grid, sweep, write_table

    t0 = time.perf_counter()
    tasks = grid(args.level, args.alpha, args.f, args.eps,
                 poiseuille=0.0 if args.no_flow else 1.0, h=args.h,
                 flow_index=args.flow_index)
    rows = sweep(tasks, workers=args.workers, dask=args.dask,
                 progress=not args.quiet and sys.stderr.isatty())
    path = write_table(rows, args.out)
    failed = sum(r.get("stop") != PointStop.OK for r in rows)
    if not args.quiet:
        print(f"{len(rows)} points ({failed} not ok) in {time.perf_counter() - t0:.1f} s: "
              f"{path}")
