"""``skfsi second``."""

from __future__ import annotations

from skfsi.cli import options as opt

__all__ = ["add_parser", "run"]


def add_parser(sub):
    """The subcommand's parser, with its options, on the subparsers ``sub``."""
    second = sub.add_parser("second", aliases=["second-order"],
                            help="second order: V2 and the O(eps^2) shape")
    opt.add_alpha(second, table=True)
    opt.add_drive(second)
    opt.add_eps(second, None, "(optional): also print the prediction V0 + eps^2 V2 and the "
                              "shape there")
    opt.add_mesh(second)
    opt.add_nu(second, "; below, the compressible neo-Hookean solid")
    opt.add_output_options(second, "the second-order shape (one alpha) or V2(alpha)",
                           "FILE.npz (one alpha) or FILE.json (a table)")
    opt.add_quiet(second)
    second.set_defaults(run=run)
    return second


def run(args) -> None:
    """The second order at one ``alpha``, or its table over several."""
    from skfsi.levels.perturbation import second_order, second_order_table

    pois = 0.0 if args.no_flow else 1.0
    if args.no_flow and args.f == 0:
        raise ValueError("--no-flow needs a nonzero body force --f")
    if len(args.alpha) > 1:
        table = second_order_table(args.alpha, args.f, pois, h=args.h, L=args.L, nu=args.nu,
                                   progress=opt.progress(args))
        opt.emit(args, table, {**table.summary(), "rows": table.rows()})
        opt.figure(args, "plot_second_alpha", table.rows())
        if args.save:
            table.save(args.save)
        return
    res = second_order(float(args.alpha[0]), f=args.f, poiseuille=pois, eps=args.eps, h=args.h,
                       L=args.L, nu=args.nu)
    opt.emit(args, res)
    opt.figure(args, "plot_second_shape", res)
    if args.save:
        res.save(args.save)
