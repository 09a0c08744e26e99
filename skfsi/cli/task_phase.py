"""``skfsi phase``."""

from __future__ import annotations

from skfsi.cli import options as opt

__all__ = ["add_parser", "run"]


def add_parser(sub):
    """The subcommand's parser, with its options, on the subparsers ``sub``."""
    phase = sub.add_parser("phase", help="shape phase diagram: critical body force f*(alpha)")
    opt.add_alpha(phase, "0.1:0.8:15", table=True)
    opt.add_mesh(phase, L=False, solver=True)
    opt.add_method(phase)
    opt.add_output_options(phase, "draw the phase diagram", "FILE.json")
    opt.add_quiet(phase)
    phase.set_defaults(run=run)
    return phase


def run(args) -> None:
    """The critical body force over ``alpha``."""
    from skfsi.levels.oneway import phase_diagram, phase_diagram_series

    if args.method == "reflections":
        pd = phase_diagram_series(args.alpha, progress=opt.progress(args))
    else:
        pd = phase_diagram(args.alpha, h=args.h, solver=args.solver,
                           progress=opt.progress(args))
    opt.emit(args, pd, {"alpha": pd.alpha.tolist(), "f_critical": pd.f_critical.tolist(),
                        "V0_critical": pd.V0_critical.tolist(), "K": pd.K.tolist(),
                        "V_hat": pd.V_hat.tolist(), "seconds": pd.seconds,
                        "method": args.method})
    opt.figure(args, "plot_phase", pd)
    if args.save:
        pd.save(args.save)
