"""The level rule's estimates against the errors measured with the ALE.

    python benchmarks/level_rule.py [--h 0.12]

Per case (``alpha``, drive) and ``eps``: the leading-order strain ``s``, and for the
velocity and the shape the error of the rigid (one-way) and second-order levels against
the ALE on its own mesh (relative: to ``|V0|``; the shape's largest displacement
difference over the ALE's largest displacement) beside the estimate of
:mod:`skfsi.levels.accuracy` that chooses between them. Where the estimate is below the
mesh's own error (small ``eps``), the measured error is that floor, not the truncation.
"""

from __future__ import annotations

import argparse

import numpy as np

from skfsi.levels.accuracy import shape_estimates, velocity_estimates
from skfsi.registry import Point, answer

CASES = ((0.4, 0.0, 1.0), (0.6, 0.0, 1.0), (0.6, 10.0, 0.0))
EPS = (0.02, 0.05, 0.1, 0.2)


def measure(alpha, f, poiseuille, eps=EPS, h=0.12) -> list[dict]:
    """The errors and estimates of one case (module doc), one row per ``eps``."""
    points = [Point(f, poiseuille, e) for e in eps]
    one, second, ale = (answer(lv, alpha, points, h=h) for lv in ("one-way", "second-order",
                                                                  "ale"))
    rows = []
    for e, a, b, c in zip(eps, one, second, ale, strict=True):
        if c.stop != "ok":
            continue

        def shape_error(x, c=c):
            du = np.hypot(x.u_r - np.interp(x.theta, c.theta, c.u_r),
                          x.u_theta - np.interp(x.theta, c.theta, c.u_theta))
            return float(du.max() / np.hypot(c.u_r, c.u_theta).max())

        strain = float(np.hypot(a.u_r, a.u_theta).max() / alpha)
        v = velocity_estimates(e, b.values["V2"], strain, abs(a.V))
        s = shape_estimates(strain)
        rows.append({"alpha": alpha, "f": f, "poiseuille": poiseuille, "eps": e,
                     "strain": strain,
                     "V_rigid": abs(a.V - c.V) / abs(a.V), "V_rigid_est": v["rigid"],
                     "V_second": abs(b.V - c.V) / abs(a.V), "V_second_est": v["second-order"],
                     "shape_oneway": shape_error(a), "shape_oneway_est": s["rigid"],
                     "shape_second": shape_error(b), "shape_second_est": s["second-order"]})
    return rows


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--h", type=float, default=0.12)
    args = ap.parse_args()
    print("alpha  drive     eps    s       V rigid: err / est    V second: err / est   "
          "shape one-way: err / est   shape second: err / est")
    for case in CASES:
        for r in measure(*case, h=args.h):
            drive = "flow" if r["poiseuille"] else f"f={r['f']:g}"
            print(f"{r['alpha']:.1f}  {drive:8s} {r['eps']:5.2f}  {r['strain']:.4f}  "
                  f"{r['V_rigid']:9.2e} / {r['V_rigid_est']:8.2e}  "
                  f"{r['V_second']:9.2e} / {r['V_second_est']:8.2e}  "
                  f"{r['shape_oneway']:9.2e} / {r['shape_oneway_est']:8.2e}  "
                  f"{r['shape_second']:9.2e} / {r['shape_second_est']:8.2e}")


if __name__ == "__main__":
    main()
