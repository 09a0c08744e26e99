"""``skfsi fit``."""

from __future__ import annotations

import sys

from skfsi.cli import options as opt

__all__ = ["add_parser", "run"]


def add_parser(sub):
    """The subcommand's parser, with its options, on the subparsers ``sub``."""
    fitp = sub.add_parser(
        "fit", help="the shear modulus from a measured velocity and/or shape",
        description="The experiment as for predict (no modulus), and one or more "
                    "observations VALUE+-ERROR, e.g. --front 1.2um+-0.1um --aspect 1.05+-0.01.")
    opt.add_experiment(fitp, modulus=False)
    for name, what in (("velocity", "particle velocity (m/s units)"),
                       ("relative-velocity", "velocity over the mean flow speed"),
                       ("front", "radial displacement of the front"),
                       ("rear", "radial displacement of the rear"),
                       ("aspect", "length over width"),
                       ("deformation", "RT-DC deformation, 1 - circularity")):
        fitp.add_argument(f"--{name}", dest=f"obs_{name.replace('-', '_')}",
                          metavar="VALUE+-ERROR", help=what)
    opt.add_mesh(fitp, h=None, L=False)
    opt.add_json(fitp)
    opt.add_quiet(fitp)
    fitp.set_defaults(run=run)
    return fitp


def run(args) -> None:
    """The shear modulus from the observations ``VALUE+-ERROR``."""
    from skfsi.questions.inverse import fit

    problem = opt.experiment_from(args, shear_modulus="1 Pa")     # the modulus is what is sought
    obs = {k.removeprefix("obs_"): opt.measured(k.removeprefix("obs_").replace("_", "-"), v)
           for k, v in vars(args).items() if k.startswith("obs_") and v is not None}
    res = fit(problem, obs, h=args.h, progress=opt.progress(args))
    if not res.consistent:
        print(f"skfsi: warning: {res.message}", file=sys.stderr)
    opt.emit(args, res)
