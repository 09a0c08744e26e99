"""Figures. matplotlib is imported here only, and only when a figure is drawn."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from . import post


def _field_on_refined(basis, y, nrefs=2):
    """Refine the (curved) elements of ``basis`` for plotting: ``(z, r, triangles, values)``.

    scikit-fem's ``refinterp`` works on all elements of the mesh; the triangles of the
    elements outside ``basis`` (e.g. the solid, for a fluid field) are dropped after it.
    """
    from skfem import Basis

    full = Basis(basis.mesh, basis.elem, intorder=1)
    m, values = full.refinterp(y, nrefs=nrefs)
    nsub = m.t.shape[1] // basis.mesh.t.shape[1]
    keep = (basis.tind[:, None] * nsub + np.arange(nsub)).ravel()
    return m.p[0], m.p[1], m.t[:, keep].T, values


def plot_rigid(result, ax=None, zoom: float = 1.6, frame: str = "lab"):
    """Streamlines (contours of the stream function) over the pressure, around the sphere.

    The meridian plane is mirrored about the axis; the sphere is drawn in grey.
    """
    import matplotlib.pyplot as plt
    from matplotlib.patches import Circle

    if ax is None:
        _, ax = plt.subplots(figsize=(8, 3.6), layout="constrained")
    spaces = result.spaces
    z, r, tri, p = _field_on_refined(spaces.p, result.pressure())
    lim = np.percentile(np.abs(p[np.abs(z) < zoom]), 99)
    for sign in (1, -1):
        pc = ax.tripcolor(z, sign * r, tri, p, shading="gouraud", cmap="RdBu_r",
                          vmin=-lim, vmax=lim, rasterized=True)
    basis, psi = post.stream_function(spaces, result.velocity(frame))
    z, r, tri, s = _field_on_refined(basis, psi)
    levels = np.linspace(s.min(), s.max(), 24)[1:-1]
    for sign in (1, -1):
        ax.tricontour(z, sign * r, tri, s, levels=levels, colors="k", linewidths=0.6,
                      linestyles="solid")
    ax.add_patch(Circle((0, 0), result.alpha, color="0.6", zorder=3))
    ax.set(xlim=(-zoom, zoom), ylim=(-1, 1), aspect="equal", xlabel="z", ylabel="r",
           title=f"rigid sphere, alpha = {result.alpha:g}, f = {result.f:g}, "
                 f"V0 = {result.V0:.5f} ({frame} frame)")
    ax.figure.colorbar(pc, ax=ax, label="pressure", shrink=0.8)
    return ax


def save_figure(ax, path: str | Path) -> Path:
    """Write the figure of ``ax`` to ``path`` and close it."""
    import matplotlib.pyplot as plt

    path = Path(path)
    ax.figure.savefig(path, dpi=150)
    plt.close(ax.figure)
    return path
