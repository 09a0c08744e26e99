"""Peak memory of the stability map's heaviest tasks, each in a process of its own.

The arclength marches with flow and with ``f*`` at ``alpha = 0.7`` and ``0.9`` and their fold
checks on the refined mesh (21.8k unknowns at 0.7) were the map's largest processes; this runs
them as the map does (:func:`skfsi.questions.reach.stability_map` on two workers, one task per
process) and prints each point's reach, stop, refined fold, wall time and peak resident memory
(``VmHWM`` of the march's and the check's processes; issue 11 asks for under 400 MB).

    python benchmarks/map_memory.py
"""

import time

from skfsi.questions.reach import stability_map


def main():
    t0 = time.perf_counter()
    m = stability_map([0.7, 0.9], loads=("poiseuille", "critical"), marches=("arclength",),
                      workers=2)
    print(f"{'alpha':>5} {'load':>10} {'reached':>8} {'stop':>14} {'refined':>8} "
          f"{'s':>6} {'peak MB':>7}")
    for p in m.points:
        print(f"{p.alpha:5.1f} {p.load:>10} {p.eps_reached:8.5f} {p.stop:>14} "
              f"{p.refined_fold_eps:8.5f} {p.seconds:6.1f} {p.peak_MB:7.0f}")
    print(f"largest peak {max(p.peak_MB for p in m.points):.0f} MB; "
          f"{time.perf_counter() - t0:.0f} s on 2 workers")


if __name__ == "__main__":
    main()
