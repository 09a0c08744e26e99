"""``skfsi study``."""

from __future__ import annotations

import json
import sys

__all__ = ["add_parser", "run"]


def add_parser(sub):
    """The subcommand's parser, with its options, on the subparsers ``sub``."""
    study = sub.add_parser("study", help="reproduce a result of the paper: run a study, "
                                         "write its figure (PNG, PDF) and data (JSON)")
    study.add_argument("name", nargs="?", help="a study (see --list) or 'all'")
    study.add_argument("--list", action="store_true", help="name the studies and their figures")
    study.add_argument("--quick", action="store_true",
                       help="the coarse, fast run of the test suite")
    study.add_argument("--out", default=".",
                       help="where the output goes: the folder for NAME.png, NAME.pdf and "
                            "NAME.json (default: here)")
    study.add_argument("--dpi", type=int, default=150, help="PNG resolution (default 150)")
    study.set_defaults(run=run)
    return study


def run(args) -> None:
    """The studies named: each one's figure (PNG, PDF) and data (JSON) in ``--out``."""
    import time
    from pathlib import Path

    import matplotlib
    import numpy as np

    from skfsi.studies import FIGURES, describe, jsonable, load

    if args.list or not args.name:
        for name, figure in FIGURES.items():
            print(f"{name:24s} {figure:14s} {describe(name)}")
        return
    names = list(FIGURES) if args.name == "all" else [args.name]
    for name in names:
        load(name)                                      # unknown names fail before any run
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    for k, name in enumerate(names, 1):
        study, t0 = load(name), time.perf_counter()
        print(f"[{k}/{len(names)}] {name} ({FIGURES[name]}) ...", file=sys.stderr, flush=True)
        data = study.run(quick=args.quick)
        fig = np.ravel(study.plot(data))[0].figure
        for ext in ("png", "pdf"):
            fig.savefig(out / f"{name}.{ext}", dpi=args.dpi)
        plt.close(fig)
        numbers = jsonable(study.numbers(data) if hasattr(study, "numbers") else data)
        (out / f"{name}.json").write_text(json.dumps(numbers, indent=1))
        print(f"[{k}/{len(names)}] {name}: {time.perf_counter() - t0:.1f} s -> "
              f"{out / name}.png, .pdf, .json", file=sys.stderr, flush=True)
