"""``skfsi stability-map``."""

from __future__ import annotations

import sys

from skfsi.cli import options as opt
from skfsi.questions.reach import LOADS, MAP_H, MARCHES

__all__ = ["add_parser", "run"]


def add_parser(sub):
    """The subcommand's parser, with its options, on the subparsers ``sub``."""
    smap = sub.add_parser("stability-map",
                          help="how far each ALE march gets in eps, and why it stops")
    opt.add_alpha(smap, "0.1:0.9:9", table=True)
    smap.add_argument("--loads", nargs="+", default=list(LOADS), choices=LOADS,
                      help="load cases (default: all)")
    smap.add_argument("--marches", nargs="+", default=list(MARCHES), choices=MARCHES,
                      help="marches: Newton with arclength, natural Newton, Picard (default: all)")
    smap.add_argument("--quick", action="store_true",
                      help="5 values of alpha from 0.1 to 0.9, arclength Newton only, folds "
                           "not re-checked on the refined mesh")
    smap.add_argument("--no-check", action="store_true", dest="no_check",
                      help="do not re-check folds on the refined mesh")
    opt.add_mesh(smap, h=MAP_H, L=False)
    opt.add_flow_index(smap)
    smap.add_argument("--workers", type=int, default=None,
                      help="processes (default: the number of cores)")
    opt.add_quiet(smap)
    opt.add_output_options(smap, "draw the map", "FILE (writes FILE.json and FILE.csv)")
    smap.set_defaults(run=run, resumes="map-points")
    return smap


def run(args) -> int:
    """The map; status 1 if a march raised (named on stderr)."""
    import numpy as np

    from skfsi.questions.reach import MapStop, stability_map

    alphas, marches, check = args.alpha, args.marches, not args.no_check
    if args.quick:
        alphas, marches, check = np.linspace(0.1, 0.9, 5), ["arclength"], False
    res = stability_map(alphas, loads=args.loads, marches=marches, h=args.h, check=check,
                        workers=args.workers, progress=opt.progress(args),
                        medium=opt.flow_law(args))
    opt.emit(args, res, res.table())
    opt.figure(args, "plot_stability_map", res)
    if args.save:
        res.save(args.save)
        res.write_csv(args.save)
    errors = [p for p in res.points if p.stop == MapStop.ERROR]
    for p in errors:
        print(f"skfsi stability-map: alpha = {p.alpha:g}, {p.load}, {p.march} raised: "
              f"{p.reason}", file=sys.stderr)
    return 1 if errors else 0
