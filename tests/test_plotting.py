"""Figures: what they draw, not how they look."""

import matplotlib
import numpy as np

from skfsi.oneway import one_way
from skfsi.plotting import plot_ale, plot_shape

matplotlib.use("Agg")


def test_the_exaggerated_one_way_shape_stays_inside_the_tube():
    """Near ``f*`` the front hardly moves while the rest does: the exaggeration is chosen
    from the largest displacement (both components), not the radial one at the front, so
    the shape drawn stays inside the tube wall, which is drawn."""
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
    """Eight or more ``eps`` once reused the outline's grey for the last shape."""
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
