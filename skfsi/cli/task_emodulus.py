"""``skfsi emodulus``."""

from __future__ import annotations

import sys

from skfsi.cli import options as opt

__all__ = ["add_parser", "coverage_report", "run"]


def add_parser(sub):
    """The subcommand's parser, with its options, on the subparsers ``sub``."""
    emod = sub.add_parser(
        "emodulus", help="deformability cytometry: Young's modulus of events from their area "
                         "and deformation, through a look-up table",
        description="One event (--area-um, --deform) or a CSV of them (--events, columns "
                    "area_um and deform, optionally area_um_err and deform_err); the table "
                    "is the shipped one unless --table. The channel and the medium's "
                    "viscosity are required. Each modulus comes with the table's "
                    "uncertainty, the inputs' (--area-err, --deform-err) and the model's "
                    "(against LE-2D-FEM-19).")
    opt.add_channel(emod)
    emod.add_argument("--area-um", type=float, default=None,
                      help="the event's convex area in um^2")
    emod.add_argument("--deform", type=float, default=None,
                      help="the event's deformation, 1 - circularity")
    emod.add_argument("--area-err", dest="area_err", type=float, default=None,
                      help="its one-sigma error in um^2")
    emod.add_argument("--deform-err", dest="deform_err", type=float, default=None,
                      help="its one-sigma error")
    emod.add_argument("--events", metavar="FILE.csv", default=None,
                      help="a CSV with columns area_um and deform (and optionally "
                           "area_um_err, deform_err), one event a row")
    emod.add_argument("--px-um", dest="px_um", type=float, default=None,
                      help="pixel size in um: correct deform for pixelation first, as dclab "
                           "does (skfsi[cytometry]); without it deform must be corrected "
                           "already")
    emod.add_argument("--coverage", action="store_true",
                      help="print what the table covers in this channel, per size, and why "
                           "it ends there, instead")
    emod.add_argument("--table", metavar="LUT", default=None,
                      help="a look-up table file (skfsi lut, or one of dclab's); default: the "
                           "shipped table")
    emod.add_argument("--scheme", choices=("skfsi", "dclab"), default="skfsi",
                      help="interpolation: skfsi (log E linear in sqrt(area), log deform; "
                           "default) or dclab (E linear in area, deform)")
    emod.add_argument("--out", metavar="FILE.csv", default=None,
                      help="where the output goes: the events with emodulus_kPa, sigma_kPa "
                           "(the table's), sigma_input_kPa, model_kPa (default: printed)")
    opt.add_json(emod)
    emod.set_defaults(run=run)
    return emod


def run(args) -> None:
    """The events' moduli: printed, as JSON, or written to ``--out``; or the coverage."""
    import csv

    import numpy as np

    from skfsi.cytometry import default_table, emodulus, read_table

    channel = opt.channel_from(args)
    if args.coverage:
        table = (default_table(channel.flow_index) if args.table is None
                 else read_table(args.table))
        print(coverage_report(table, channel))
        return
    if (args.events is None) == (args.area_um is None or args.deform is None):
        raise ValueError("give one event (--area-um and --deform) or --events FILE.csv")
    area_err, deform_err = args.area_err, args.deform_err
    if args.events is not None:
        with open(args.events, newline="") as fh:
            rows = list(csv.DictReader(fh))
        if not rows or not {"area_um", "deform"} <= set(rows[0]):
            raise ValueError(f"{args.events}: needs the columns area_um and deform")
        area = np.array([float(r["area_um"]) for r in rows])
        deform = np.array([float(r["deform"]) for r in rows])
        if "area_um_err" in rows[0]:
            area_err = np.array([float(r["area_um_err"]) for r in rows])
        if "deform_err" in rows[0]:
            deform_err = np.array([float(r["deform_err"]) for r in rows])
    else:
        area, deform = np.array([args.area_um]), np.array([args.deform])
    res = emodulus(area, deform, channel, args.table, scheme=args.scheme,
                   area_err=area_err, deform_err=deform_err, px_um=args.px_um)
    outside = int((~res.inside).sum())
    if outside:
        print(f"skfsi: warning: {outside} of {area.size} events lie outside the table "
              f"{res.table!r} (emodulus NaN; --coverage says where it ends)", file=sys.stderr)
    if args.out is None:
        opt.emit(args, res)
        return
    with open(args.out, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["area_um", "deform", "emodulus_kPa", "sigma_kPa", "sigma_input_kPa",
                    "model_kPa"])
        w.writerows(zip(area, deform, res.emodulus_kPa, res.sigma_kPa, res.sigma_input_kPa,
                        res.model_kPa, strict=True))
    if not getattr(args, "json", False):
        print(f"{res.report().splitlines()[0]}: {area.size - outside} moduli in {args.out}")


def coverage_report(table, channel) -> str:
    """:meth:`skfsi.cytometry.LookupTable.coverage` as a table to read."""
    rows = table.coverage(channel)
    why = {"branch": "the smooth branch ends (fold or crease onset)",
           "grid": "the grid's softest modulus"}
    lines = [f"{table.identifier} in a {channel.describe()}: per size, the moduli it "
             "covers (stiffer than E_max the grid ends; sizes beyond these are outside)",
             "diameter_um  area_um      E_min_kPa  E_max_kPa  deform_max  soft end"]
    lines += [f"{r['diameter_um']:11.2f}  {r['area_min']:5.1f}-{r['area_max']:<5.1f}  "
              f"{r['E_min_kPa']:9.3g}  {r['E_max_kPa']:9.3g}  {r['deform_max']:10.3f}  "
              f"{why[r['soft_end']]}" for r in rows]
    return "\n".join(lines)
