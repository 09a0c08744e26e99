"""``skfsi predict``."""

from __future__ import annotations

import sys

from skfsi.cli import options as opt

__all__ = ["add_parser", "run"]


def add_parser(sub):
    """The subcommand's parser, with its options, on the subparsers ``sub``."""
    pred = sub.add_parser(
        "predict", help="an experiment in physical units: velocity and shape from the "
                        "cheapest level accurate to --tol",
        description="Quantities with units, e.g. --tube-radius 50um --particle-radius 30um "
                    "--viscosity 1mPa*s --shear-modulus 2kPa --flow-rate 1uL/min. Axial "
                    "quantities are positive along the flow.")
    opt.add_experiment(pred, modulus=True)
    pred.add_argument("--tol", type=float, default=1e-3,
                      help="relative error allowed in the velocity (default %(default)s)")
    opt.add_mesh(pred, h=None, L=False)
    opt.add_json(pred)
    pred.set_defaults(run=run)
    return pred


def run(args) -> None:
    """The experiment's velocity and shape from the cheapest level accurate to ``--tol``."""
    from skfsi.questions.prediction import predict

    problem = opt.experiment_from(args, shear_modulus=args.shear_modulus,
                                  youngs_modulus=args.youngs_modulus)
    res = predict(problem, tol=args.tol, h=args.h)
    if res.warning:
        print(f"skfsi: warning: {res.warning}", file=sys.stderr)
    opt.emit(args, res, {**res.summary(), **problem.summary()})
