"""``skfsi oneway``."""

from __future__ import annotations

import json

from skfsi.cli import options as opt

__all__ = ["add_parser", "run"]


def add_parser(sub):
    """The subcommand's parser, with its options, on the subparsers ``sub``."""
    oneway = sub.add_parser("oneway", aliases=["one-way"],
                            help="leading-order deformation, solid stress and V1")
    opt.add_alpha(oneway)
    opt.add_drive(oneway, no_flow=False)
    opt.add_eps(oneway, 0.1)
    opt.add_nu(oneway, "; fem only")
    opt.add_mesh(oneway, solver=True)
    opt.add_method(oneway)
    opt.add_flow_index(oneway)
    opt.add_output_options(oneway, "draw the undeformed and deformed shape", "FILE.npz")
    oneway.set_defaults(run=run)
    return oneway


def run(args) -> None:
    """The leading-order solid, with ``V2`` from the second order on it (finite elements)."""
    from skfsi.levels.oneway import one_way, one_way_series

    if args.method == "reflections":
        if args.flow_index != 1:
            raise ValueError("the series (--method reflections) needs a Newtonian fluid "
                             "(--flow-index 1): superposition holds at n = 1 only")
        if args.nu != 0.5:
            raise ValueError("--nu: the series solves the incompressible particle only")
        res = one_way_series(args.alpha, f=args.f, eps=args.eps)
    else:
        res = one_way(args.alpha, f=args.f, eps=args.eps, h=args.h, L=args.L,
                      solver=args.solver, nu=args.nu,
                      medium=opt.flow_law(args))
    bound = {"V2": None, "eps_oneway": None}   # no second order: the series, a power law
    if res.leading is not None:                      # V2 from the second order on it
        from skfsi.levels.perturbation import ONEWAY_TOL, oneway_bound

        bound = dict(zip(("V2", "eps_oneway"), oneway_bound(res.leading, res.f), strict=True))
    if args.json:
        print(json.dumps({**res.summary(), **bound}))
    else:
        print(res.report())
        if bound["V2"] is not None:
            print(f"V2 = {bound['V2']:.5e}: the one-way velocity is within {ONEWAY_TOL:g} "
                  f"(centre-line speeds) of the elastic one for eps < "
                  f"{bound['eps_oneway']:.4g}" + ("" if res.eps < bound["eps_oneway"] else
                                                  f" (not at eps = {res.eps:g})"))
    opt.figure(args, "plot_shape", res)
    if args.save:
        res.save(args.save)
