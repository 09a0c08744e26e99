"""What the subcommands share: option groups (each option means the same in every
subcommand that has it; its help is written once), the parsers of ranges and measured
values, the experiment and the channel from the options, progress lines and the output of a
result (its report or JSON, a figure, a saved file)."""

from __future__ import annotations

import argparse
import json
import sys

from skfsi.linalg import SOLVERS
from skfsi.mesh.params import MeshParams

__all__ = ["add_alpha", "add_channel", "add_drive", "add_eps", "add_experiment", "add_flow_index",
           "add_medium",
           "add_json",
           "add_mesh", "add_method", "add_nu", "add_output_options", "add_pool", "add_quiet",
           "add_series_options", "alpha_range", "channel_from", "emit", "eps_range",
           "experiment_from", "figure", "flow_law", "measured", "medium_from", "parse_values",
           "progress"]

MESH_DEFAULTS = MeshParams(0.5)


def add_alpha(p: argparse.ArgumentParser, default="0.6", table: bool = False) -> None:
    if table:
        p.add_argument("--alpha", type=alpha_range, default=default,
                       help="particle radius / tube radius, in (0, 1): a value, a,b,c or "
                            "START:STOP[:NUM] (a table; default %(default)s)")
    else:
        p.add_argument("--alpha", type=float, default=float(default),
                       help="particle radius / tube radius, in (0, 1) (default %(default)s)")

def add_drive(p: argparse.ArgumentParser, no_flow: bool = True) -> None:
    p.add_argument("--f", type=float, default=0.0,
                   help="axial body-force density on the particle, positive along the flow "
                        "(default %(default)s)")
    if no_flow:
        p.add_argument("--no-flow", action="store_true", dest="no_flow",
                       help="no Poiseuille flow: the body force alone drives the particle")

def add_eps(p: argparse.ArgumentParser, default, help_: str = "") -> None:
    p.add_argument("--eps", type=float, default=default,
                   help="elasticity parameter mu_f U_c / (mu_s rho0), viscous stress over "
                        "shear modulus " + (help_ or "(default %(default)s)"))

def add_mesh(p: argparse.ArgumentParser, h=MESH_DEFAULTS.h, L: bool = True,
              solver: bool = False) -> None:
    p.add_argument("--h", type=float, default=h,
                   help="element size near the particle, tube radii (default "
                        + ("%(default)s)" if h is not None else "each level's own)"))
    if L:
        p.add_argument("--L", type=float, default=MESH_DEFAULTS.L,
                       help="tube half-length, tube radii (default %(default)s)")
    if solver:
        p.add_argument("--solver", choices=SOLVERS, default="superlu",
                       help="sparse direct solver (default %(default)s)")

def add_nu(p: argparse.ArgumentParser, note: str = "") -> None:
    p.add_argument("--nu", type=float, default=0.5,
                   help="Poisson ratio of the particle, in (0, 1/2] (default 1/2: "
                        f"incompressible{note})")

def _flow_index(text: str) -> float:
    try:
        n = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {text!r}") from None
    if not 0 < n < 2:
        raise argparse.ArgumentTypeError(f"the flow index must lie in (0, 2), got {text}")
    return n


def add_flow_index(p: argparse.ArgumentParser) -> None:
    p.add_argument("--flow-index", type=_flow_index, default=1.0, dest="flow_index",
                   metavar="N", help="the carrier fluid's power-law index, in tube units "
                                     "(default 1: Newtonian; below 1 shear-thinning)")


def flow_law(args):
    """The power law of ``--flow-index``, or ``None`` (Newtonian)."""
    from skfsi.rheology import PowerLaw

    return None if args.flow_index == 1 else PowerLaw(args.flow_index)


def add_method(p: argparse.ArgumentParser) -> None:
    p.add_argument("--method", choices=("fem", "reflections"), default="fem",
                   help="finite elements or the semi-analytic series (default %(default)s)")

def add_json(p: argparse.ArgumentParser) -> None:
    p.add_argument("--json", action="store_true", help="print one JSON object")

def add_quiet(p: argparse.ArgumentParser) -> None:
    p.add_argument("--quiet", action="store_true", help="no progress output on stderr")

def add_pool(p: argparse.ArgumentParser) -> None:
    """Where the points of a table are solved (:func:`skfsi.questions.sweeps.sweep`)."""
    p.add_argument("--workers", type=int, default=None,
                   help="local processes (default: the cores; 1: this process)")
    p.add_argument("--dask", metavar="ADDRESS", default=None,
                   help="run on this dask.distributed scheduler instead (skfsi[dask])")

def add_output_options(p: argparse.ArgumentParser, plot: str, save: str) -> None:
    add_json(p)
    p.add_argument("--plot", metavar="FILE.png", help=plot)
    p.add_argument("--save", metavar=save, help="save the result for reloading (.npz or "
                                                ".json; the result type's load reads it)")

def add_series_options(p: argparse.ArgumentParser) -> None:
    add_method(p)
    p.add_argument("--N", type=int, default=None,
                   help="series: modes n = 2..2N (default: chosen for --tol)")
    p.add_argument("--tol", type=float, default=None,
                   help="series: relative tolerance on D and K (default 1e-10; with "
                        "--iterate the paper's 1e-5 on the latest contribution)")
    p.add_argument("--N-max", type=int, default=160, dest="N_max",
                   help="series: largest N tried for --tol (default %(default)s)")
    p.add_argument("--iterate", action="store_true",
                   help="series: sum the reflections as the paper does (N = 3 unless --N) "
                        "instead of the direct solve")

def add_experiment(p: argparse.ArgumentParser, modulus: bool) -> None:
    """The experiment of ``predict`` and ``fit``, quantities with units (pint)."""
    add_medium(p)
    for name, what in (("tube-radius", "tube radius (required)"),
                       ("particle-radius", "undeformed particle radius (required)"),
                       *((("shear-modulus", "particle shear modulus"),
                          ("youngs-modulus", "or Young's modulus (incompressible: 3 x shear)"))
                         if modulus else ()),
                       ("flow-rate", "drive: volume flow rate"),
                       ("mean-speed", "or the mean speed of the flow"),
                       ("centreline-speed", "or its centre-line speed"),
                       ("pressure-gradient", "or the pressure gradient -dp/dz"),
                       ("density-difference", "body force: particle minus fluid density"),
                       ("g", "its gravity along the flow (default 9.80665 m/s^2)"),
                       ("force", "or an applied axial force on the particle")):
        p.add_argument(f"--{name}", dest=name.replace("-", "_"), metavar="QUANTITY",
                       help=what)

def add_channel(p: argparse.ArgumentParser) -> None:
    """The RT-DC channel of ``lut`` and ``emodulus``, quantities with units (pint), each
    required: the modulus is proportional to the viscosity and the flow rate."""
    p.add_argument("--channel-width", dest="channel_width", metavar="QUANTITY",
                   help="channel width, e.g. 20um (required)")
    p.add_argument("--flow-rate", dest="flow_rate", metavar="QUANTITY",
                   help="volume flow rate, e.g. 0.04uL/s (required)")
    add_medium(p)
    p.add_argument("--channel", dest="shape", choices=("square", "tube"), default="square",
                   help="square (equivalent radius 1.094 x half the width; default) or tube")


def add_medium(p: argparse.ArgumentParser) -> None:
    """The carrier fluid, one of three ways: a Newtonian viscosity, a medium by name at a
    temperature, or a power law's consistency and flow index (:func:`medium_from`)."""
    p.add_argument("--viscosity", metavar="QUANTITY",
                   help="a Newtonian medium's viscosity, e.g. 15mPa*s (or one of --medium, "
                        "--consistency)")
    p.add_argument("--medium", metavar="NAME", default=None,
                   help="the medium by name: '0.49%% MC-PBS', '0.59%% MC-PBS', '0.83%% "
                        "MC-PBS' (or dclab's aliases, e.g. 'CellCarrier B'), 'water'; "
                        "with --temperature")
    p.add_argument("--temperature", metavar="T", default=None,
                   help="the medium's temperature, e.g. 23degC")
    p.add_argument("--viscosity-model", dest="viscosity_model", default="buyukurganci-2022",
                   choices=("buyukurganci-2022", "herold-2017"),
                   help="dclab's MC-PBS viscosity model (default %(default)s)")
    p.add_argument("--consistency", metavar="QUANTITY", default=None,
                   help="a power law's consistency K, e.g. 0.4057Pa*s**0.6039; with "
                        "--flow-index")
    p.add_argument("--flow-index", type=_flow_index, default=None, dest="flow_index",
                   metavar="N", help="the power law's index n (with --consistency)")


def medium_from(args):
    """``(viscosity, medium)`` of :func:`add_medium`'s options: the Newtonian viscosity (a
    quantity; ``None`` with a medium) or the :class:`skfsi.rheology.Medium`; a one-line
    error unless exactly one way is given, complete."""
    from skfsi.rheology import Medium, medium
    from skfsi.units import consistency, temperature

    given = [name for name, v in (("--viscosity", args.viscosity), ("--medium", args.medium),
                                  ("--consistency", args.consistency)) if v is not None]
    if len(given) != 1:
        raise ValueError("give the medium one way: --viscosity (Newtonian), --medium NAME "
                         "--temperature T, or --consistency K --flow-index N"
                         + (f" (got {' and '.join(given)})" if given else ""))
    if args.viscosity is not None:
        if args.flow_index is not None or args.temperature is not None:
            raise ValueError("--viscosity is a Newtonian medium's: no --flow-index or "
                             "--temperature with it")
        return args.viscosity, None
    if args.medium is not None:
        if args.temperature is None:
            raise ValueError(f"--medium {args.medium!r} needs --temperature (e.g. 23degC)")
        if args.flow_index is not None:
            raise ValueError("--medium gives its own flow index: no --flow-index with it")
        return None, medium(args.medium, temperature(args.temperature), args.viscosity_model)
    if args.flow_index is None:
        raise ValueError("--consistency needs --flow-index (the power law's n)")
    return None, Medium("power law", args.flow_index,
                        consistency(args.consistency, args.flow_index))

def parse_values(text: str, name: str = "value"):
    """The one range parser of the command line: ``START:STOP[:NUM]`` (``NUM`` points,
    default 8, by ``linspace``) or ``a,b,c`` into an array of finite numbers."""
    import numpy as np

    try:
        if ":" in text:
            parts = text.split(":")
            if len(parts) not in (2, 3):
                raise ValueError
            num = int(parts[2]) if len(parts) == 3 else 8
            values = np.linspace(float(parts[0]), float(parts[1]), num)
        else:
            values = np.array([float(x) for x in text.split(",")])
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"malformed {name} range {text!r}: use START:STOP[:NUM] or a,b,c") from None
    if values.size == 0 or not np.all(np.isfinite(values)):
        raise argparse.ArgumentTypeError(f"no finite {name} values in {text!r}")
    return values

def alpha_range(text: str):
    """``START:STOP[:NUM]`` or ``a,b,c`` (:func:`values`) of alpha values in (0, 1)."""
    import numpy as np

    values = parse_values(text, "alpha")
    if not np.all((values > 0) & (values < 1)):
        raise argparse.ArgumentTypeError(f"alpha values must lie in (0, 1), got {text!r}")
    return values

def eps_range(text: str):
    """``START:STOP[:NUM]`` or ``a,b,c`` (:func:`values`) of positive, increasing eps."""
    import numpy as np

    values = parse_values(text, "eps")
    if np.any(values <= 0) or np.any(np.diff(values) <= 0):
        raise argparse.ArgumentTypeError(f"eps values must be positive and increasing: {text!r}")
    return values

def progress(args):
    """The progress callback of a subcommand: lines on stderr unless ``--quiet``."""
    def progress(line: str) -> None:
        if not getattr(args, "quiet", False):
            print(line, file=sys.stderr, flush=True)

    return progress

def measured(name: str, text: str) -> tuple[float, float]:
    """``VALUE+-ERROR`` (or ``VALUE±ERROR``) in SI units."""
    from skfsi.units import registry

    ureg = registry()
    parts = text.replace("±", "+-").split("+-")
    if len(parts) != 2:
        raise ValueError(f"--{name}: give VALUE+-ERROR, got {text!r}")
    try:
        value, err = (ureg.Quantity(x.strip()) for x in parts)
    except Exception as exc:  # pint raises many kinds
        raise ValueError(f"--{name}: cannot read {text!r} ({exc})") from None
    if isinstance(value, ureg.Quantity):
        try:
            err = err.to(value.units) if isinstance(err, ureg.Quantity) else err * value.units
        except Exception:
            raise ValueError(f"--{name}: value and error have different units") from None
        return float(value.to_base_units().magnitude), float(err.to_base_units().magnitude)
    return float(value), float(err)

def experiment_from(args, **modulus):
    """The :class:`skfsi.units.PhysicalProblem` of ``predict``'s and ``fit``'s options."""
    from skfsi.units import G_EARTH, physical

    for name in ("tube_radius", "particle_radius"):
        if getattr(args, name) is None:
            raise ValueError(f"--{name.replace('_', '-')} is required")
    if not any(getattr(args, n) is not None for n in ("viscosity", "medium", "consistency")):
        raise ValueError("--viscosity (or --medium, --consistency) is required")
    viscosity, medium = medium_from(args)
    return physical(args.tube_radius, args.particle_radius, viscosity, **modulus, medium=medium,
                    flow_rate=args.flow_rate, mean_speed=args.mean_speed,
                    centreline_speed=args.centreline_speed,
                    pressure_gradient=args.pressure_gradient,
                    density_difference=args.density_difference,
                    g=G_EARTH if args.g is None else args.g, force=args.force)

def channel_from(args):
    """The :class:`skfsi.cytometry.Channel` of ``--channel-width``, ``--flow-rate`` and the
    medium (:func:`medium_from`; a one-line error names what is missing)."""
    from skfsi.cytometry import make_channel

    missing = [f"--{n.replace('_', '-')}" for n in ("channel_width", "flow_rate")
               if getattr(args, n) is None]
    if not any(getattr(args, n) is not None for n in ("viscosity", "medium", "consistency")):
        missing.append("--viscosity (or --medium, --consistency)")
    if missing:
        names = ", ".join(missing[:-1]) + " and " * (len(missing) > 1) + missing[-1]
        raise ValueError(f"{names} {'are' if len(missing) > 1 else 'is'} required: the "
                         "modulus is proportional to the viscosity and the flow rate and "
                         "goes as the width^-3")
    viscosity, medium = medium_from(args)
    return make_channel(args.channel_width, args.flow_rate, viscosity, shape=args.shape,
                        medium=medium)


def figure(args, draw, *items) -> None:
    """With ``--plot FILE``, ``draw(*items)`` (a name in :mod:`skfsi.plotting`) saved there."""
    if getattr(args, "plot", None):
        import numpy as np

        from skfsi import plotting

        ax = getattr(plotting, draw)(*items)
        plotting.save_figure(ax if hasattr(ax, "figure") else np.ravel(ax)[0], args.plot)


def emit(args, result, data: dict | None = None) -> None:
    """Print ``result``: one JSON object (``data``, default its summary) with ``--json``,
    else its report."""
    if getattr(args, "json", False):
        print(json.dumps(result.summary() if data is None else data))
    else:
        print(result.report())
