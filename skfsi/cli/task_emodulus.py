"""``skfsi emodulus``."""

from __future__ import annotations

import sys

from skfsi.cli import options as opt

__all__ = ["add_parser", "run"]


def add_parser(sub):
    """The subcommand's parser, with its options, on the subparsers ``sub``."""
    emod = sub.add_parser(
        "emodulus", help="deformability cytometry: Young's modulus of events from their area "
                         "and deformation, through a look-up table",
        description="One event (--area-um, --deform) or a CSV of them (--events, columns "
                    "area_um and deform); the table is the shipped one unless --table.")
    opt.add_channel(emod)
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
    opt.add_json(emod)
    emod.set_defaults(run=run)
    return emod


def run(args) -> None:
    """The events' moduli: printed, as JSON, or written to ``--out``."""
    import csv

    import numpy as np

    from skfsi.cytometry import emodulus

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
    res = emodulus(area, deform, opt.channel_from(args), args.table, scheme=args.scheme)
    outside = int((~res.inside).sum())
    if outside:
        print(f"skfsi: warning: {outside} of {area.size} events lie outside the table "
              f"{res.table!r} (emodulus NaN)", file=sys.stderr)
    if args.out is None:
        opt.emit(args, res)
        return
    with open(args.out, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["area_um", "deform", "emodulus_kPa", "sigma_kPa"])
        w.writerows(zip(area, deform, res.emodulus_kPa, res.sigma_kPa, strict=True))
