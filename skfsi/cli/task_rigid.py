"""``skfsi rigid``."""

from __future__ import annotations

from skfsi.cli import options as opt

__all__ = ["add_parser", "run"]


def add_parser(sub):
    """The subcommand's parser, with its options, on the subparsers ``sub``."""
    rigid = sub.add_parser("rigid", help="rigid sphere: wall-correction factors D, K and V0")
    opt.add_alpha(rigid)
    opt.add_drive(rigid, no_flow=False)
    opt.add_mesh(rigid, solver=True)
    opt.add_series_options(rigid)
    opt.add_flow_index(rigid)
    opt.add_output_options(rigid, "draw streamlines (lab frame) and pressure", "FILE.npz")
    rigid.set_defaults(run=run)
    return rigid


def run(args) -> None:
    """The rigid sphere by finite elements or by the series."""
    from skfsi.levels.rigid import rigid_sphere
    from skfsi.levels.series import direct, reflections

    if args.method == "fem":
        res = rigid_sphere(args.alpha, f=args.f, h=args.h, L=args.L, solver=args.solver,
                           medium=opt.flow_law(args))
    elif args.flow_index != 1:
        raise ValueError("the series (--method reflections) needs a Newtonian fluid "
                         "(--flow-index 1): superposition holds at n = 1 only")
    elif args.iterate:
        res = reflections(args.alpha, f=args.f, N=3 if args.N is None else args.N,
                          tol=1e-5 if args.tol is None else args.tol)
    else:
        res = direct(args.alpha, f=args.f, N=args.N, N_max=args.N_max,
                     tol=1e-10 if args.tol is None else args.tol)
    opt.emit(args, res)
    opt.figure(args, "plot_series" if args.method == "reflections" else "plot_rigid", res)
    if args.save:
        res.save(args.save)
