"""Figures: what they draw, not how they look."""

import matplotlib
import numpy as np

from skfsi.levels.oneway import one_way
from skfsi.plotting import plot_ale, plot_shape

matplotlib.use("Agg")


def test_the_exaggerated_one_way_shape_stays_inside_the_tube():
    """Consistency check: near ``f*`` the front hardly moves while the rest does: the
    exaggeration is chosen from the largest displacement (both components), not the radial one
    at the front, so the shape drawn stays inside the tube wall, which is drawn."""
    import matplotlib.pyplot as plt

    for alpha, f in ((0.6, -39.3), (0.9, 0.0)):
        r = one_way(alpha, f, eps=0.01, h=0.12)
        ax = plot_shape(r)
        curves = [ln for ln in ax.lines if np.size(ln.get_xdata()) > 2]
        assert any("exaggerated" in str(ln.get_label()) for ln in curves)
        assert max(np.abs(np.asarray(ln.get_ydata())).max() for ln in curves) < 1
        walls = [ln for ln in ax.lines if set(np.abs(np.asarray(ln.get_ydata(), float))) == {1.0}]
        assert len(walls) == 2
        plt.close(ax.figure)


def test_the_ale_shapes_and_the_outline_have_their_own_colours():
    """Consistency check: eight or more ``eps`` once reused the outline's grey for the last
    shape."""
    import matplotlib.pyplot as plt
    from matplotlib.colors import to_rgb

    class Fake:
        alpha, f, eps_max_reached = 0.6, 0.0, 0.4
        theta = np.linspace(0, np.pi, 20)
        eps = np.linspace(0.05, 0.4, 9)
        u_r = u_theta = 0.01 * np.outer(eps, np.ones(20))
        u0_r = u0_theta = 0.01 * np.ones(20)
        departure_V = departure_u = eps**2

        def slopes(self):
            return 2.0, 2.0

    ax, _ = plot_ale(Fake())
    rgb = np.array([to_rgb(ln.get_color()) for ln in ax.lines
                    if ln.get_linestyle() in ("-", ":")])
    assert len(rgb) == 10                       # the outline and nine shapes
    gaps = np.linalg.norm(rgb[:, None] - rgb[None], axis=-1) + 9 * np.eye(10)
    assert gaps.min() > 0.05
    plt.close(ax.figure)


def test_the_stability_map_draws_the_onsets_where_the_marches_reached_them(tmp_path):
    """Consistency check: a map whose arclength marches reached the crease onset at two
    ``alpha`` (and the wrinkle onset at one) draws a crease line through those two points
    and a wrinkle line through the one, and none for a method that reached neither; an old
    map file without the onset fields still loads and draws."""
    import json
    import math

    from skfsi.plotting import plot_stability_map
    from skfsi.questions.reach import MapPoint, StabilityMap

    def point(alpha, march, crease=math.nan, wrinkle=math.nan):
        return MapPoint(alpha=alpha, load="poiseuille", march=march, f=0.0, poiseuille=1.0,
                        eps_reached=0.5, V=0.7, stop="end of range", eps_crease=crease,
                        eps_wrinkle=wrinkle)

    smap = StabilityMap(points=[point(0.2, "arclength", 0.3, 0.45), point(0.4, "arclength", 0.25),
                                point(0.6, "arclength"), point(0.2, "natural")],
                        scales=[], h=0.12, seconds=1.0)
    ax = plot_stability_map(smap)
    lines = {ln.get_label(): ln for ln in ax.lines}
    crease = [ln for label, ln in lines.items() if label.startswith("arclength: crease")]
    wrinkle = [ln for label, ln in lines.items() if label.startswith("arclength: wrinkle")]
    assert len(crease) == 1 and list(crease[0].get_xdata()) == [0.2, 0.4]
    assert list(crease[0].get_ydata()) == [0.3, 0.25]
    assert len(wrinkle) == 1 and list(wrinkle[0].get_xdata()) == [0.2]
    assert not any(label.startswith("natural: ") for label in lines)
    old = tmp_path / "old.json"
    row = {("method" if k == "march" else k): v                 # a map of 0.3
           for k, v in point(0.2, "arclength").__dict__.items()
           if k not in ("max_stretch_ratio", "eps_crease", "eps_wrinkle")}
    old.write_text(json.dumps({"points": [row], "scales": [], "h": 0.12, "seconds": 1.0}))
    back = StabilityMap.load(old)
    assert math.isnan(back.points[0].eps_crease)
    plot_stability_map(back)
