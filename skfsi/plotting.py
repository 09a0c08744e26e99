"""Figures. matplotlib is imported here only, and only when a figure is drawn."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from skfsi.fem import post
from skfsi.questions.reach import MapStop

__all__ = ["plot_ale", "plot_flows", "plot_isoelastics", "plot_phase", "plot_rigid",
           "plot_second_alpha",
           "plot_second_shape", "plot_series", "plot_shape", "plot_solid_field",
           "plot_stability_map", "save_figure"]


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

    Parameters
    ----------
    result
        A :class:`skfsi.RigidResult`.
    ax
        The axes to draw on (``None``: a new figure).
    zoom
        Half-length of the window along the axis, in tube radii.
    frame
        ``'lab'`` or ``'particle'``: the frame of the streamlines.
    """
    import matplotlib.pyplot as plt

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
    return _finish_flow(ax, pc, result.alpha, zoom, "pressure",
                        f"rigid sphere, alpha = {result.alpha:g}, f = {result.f:g}, "
                        f"V0 = {result.V0:.5f} ({frame} frame)")


def _finish_flow(ax, pc, alpha, zoom, label, title):
    """The sphere, the axes limits and labels, and the pressure colour bar of a flow plot."""
    from matplotlib.patches import Circle

    ax.add_patch(Circle((0, 0), alpha, color="0.6", zorder=3))
    ax.set(xlim=(-zoom, zoom), ylim=(-1, 1), aspect="equal", xlabel="z", ylabel="r",
           title=title)
    ax.figure.colorbar(pc, ax=ax, label=label, shrink=0.8)
    return ax


def plot_series(result, ax=None, zoom: float = 1.6):
    """Lab-frame streamlines over the pressure from the series (method of reflections).

    Parameters
    ----------
    result
        A :class:`skfsi.SeriesResult`.
    ax
        The axes to draw on (``None``: a new figure).
    zoom
        Half-length of the window along the axis, in tube radii.
    """
    import matplotlib.pyplot as plt

    from skfsi.levels.series import field

    if ax is None:
        _, ax = plt.subplots(figsize=(8, 3.6), layout="constrained")
    z, rho = np.meshgrid(np.linspace(-zoom, zoom, 161), np.linspace(0, 1, 51))
    inside = np.hypot(z, rho) < result.alpha
    zz, rr = np.where(inside, zoom, z), np.where(inside, 0.0, rho)
    fl = field(result, zz, rr)
    psi = np.ma.masked_where(inside, fl.psi)
    p = np.ma.masked_where(inside, fl.p - fl.p[-1, 80])
    lim = np.abs(p).max()
    for sign in (1, -1):
        pc = ax.pcolormesh(z, sign * rho, p, cmap="RdBu_r", vmin=-lim, vmax=lim,
                           shading="gouraud", rasterized=True)
        ax.contour(z, sign * rho, psi, levels=np.linspace(psi.min(), psi.max(), 24)[1:-1],
                   colors="k", linewidths=0.6, linestyles="solid")
    return _finish_flow(ax, pc, result.alpha, zoom, "pressure (0 at the wall, z = 0)",
                        f"series (N = {result.N}), alpha = {result.alpha:g}, "
                        f"f = {result.f:g}, V0 = {result.V0:.6f} (lab frame)")


def save_figure(ax, path: str | Path) -> Path:
    """Write the figure of ``ax`` to ``path`` and close it.

    Parameters
    ----------
    ax
        Axes of the figure.
    path
        The file; its suffix is the format.
    """
    import matplotlib.pyplot as plt

    path = Path(path)
    ax.figure.savefig(path, dpi=150)
    plt.close(ax.figure)
    return path


def _mirrored(ax, z, r, **kw):
    """Draw a meridian curve and its mirror image about the axis."""
    line, = ax.plot(z, r, **kw)
    kw.pop("label", None)
    ax.plot(z, -r, color=line.get_color(), **{k: v for k, v in kw.items() if k != "color"})
    return line


def plot_shape(result, ax=None, exaggerate: bool = True):
    """Undeformed sphere, the tube wall and the leading-order shape ``x + eps u0`` at the
    result's ``eps``.

    When the deformation is too small to see, a second curve is scaled so that the largest
    surface displacement ``|u0|`` (both components) is 15 % of the radius, or half the gap
    ``1 - alpha`` if that is less (so the drawn shape stays inside the tube); its ``eps`` is
    given in the legend.

    Parameters
    ----------
    result
        A :class:`skfsi.OneWayResult`.
    ax
        The axes to draw on (``None``: a new figure).
    exaggerate
        Add the scaled curve when the deformation is too small to see.
    """
    import matplotlib.pyplot as plt

    if ax is None:
        _, ax = plt.subplots(figsize=(5, 4.4), layout="constrained")
    a = result.alpha
    th = np.linspace(0, np.pi, 200)
    _mirrored(ax, a * np.cos(th), a * np.sin(th), color="0.5", lw=1, label="undeformed")
    z, r = result.shape()
    _mirrored(ax, z, r, color="C0", label=f"eps = {result.eps:g}")
    amp = np.hypot(result.u0_r, result.u0_theta).max()
    if exaggerate and amp > 0:
        eps_x = min(0.15 * a, 0.5 * (1 - a)) / amp
        if eps_x > 1.5 * result.eps:
            z, r = result.shape(eps_x)
            _mirrored(ax, z, r, color="C3", ls="--", label=f"exaggerated: eps = {eps_x:.3g}")
    for wall in (1, -1):
        ax.axhline(wall, color="k", lw=1.5)
    ax.axhline(0, color="0.8", lw=0.6)
    ax.set(aspect="equal", xlabel="z", ylabel="r", ylim=(-1.1, 1.1),
           title=f"alpha = {a:g}, f = {result.f:g}: u0_r front {result.u0_r_front:+.4f}, "
                 f"rear {result.u0_r_rear:+.4f}")
    ax.title.set_fontsize(9)
    ax.legend(fontsize=7, loc="lower right")
    return ax


def plot_phase(diagram, ax=None, points=None):
    """Phase diagram: the critical force ``f*(alpha)`` with shapes drawn at chosen points.

    ``points`` is a list of ``(i_alpha, f)``; by default one on each side of the curve at
    three values of ``alpha``. The force axis is symmetric-logarithmic; the shapes are
    exaggerated to a 20 % radial surface displacement.

    Parameters
    ----------
    diagram
        A :class:`skfsi.PhaseDiagram`.
    ax
        The axes to draw on (``None``: a new figure).
    points
        ``(i_alpha, f)`` pairs at which to draw shapes (``None``: the default six).
    """
    import matplotlib.pyplot as plt

    if ax is None:
        _, ax = plt.subplots(figsize=(7.5, 5.5), layout="constrained")
    a, fc = diagram.alpha, diagram.f_critical
    lo, hi = min(fc.min() * 3, -100.0), max(300.0, -fc.min())
    ax.plot(a, fc, "g-", lw=2, label="f*(alpha): u0_r(alpha, 0) = 0")
    ax.fill_between(a, fc, hi, color="C0", alpha=0.08)
    ax.fill_between(a, lo, fc, color="C3", alpha=0.08)
    ax.set_yscale("symlog", linthresh=10)
    ax.set(xlabel="alpha", ylabel="body force f", ylim=(lo, hi), xlim=(a[0] - 0.05, a[-1] + 0.05),
           title="leading-order shape phase diagram (shapes exaggerated)")
    ax.text(0.02, 0.97, "above: front displacement > 0 (bullet pointing downstream)",
            transform=ax.transAxes, va="top", fontsize=8)
    ax.text(0.02, 0.03, "below: front displacement < 0", transform=ax.transAxes, fontsize=8)
    if points is None:
        idx = np.unique(np.linspace(len(a) // 3, len(a) - 1, 3).astype(int))
        points = [(i, fc[i] + d) for i in idx for d in (abs(fc[i]), -abs(fc[i]))]
    to_axes = ax.transData + ax.transAxes.inverted()
    for i, f in points:
        ax.plot(a[i], f, "r.", ms=8)
        z0, r0 = diagram.shape(i, f, 0.0)
        z1, r1 = diagram.shape(i, f, 1.0)
        amp = np.abs(np.hypot(z1, r1) - np.hypot(z0, r0)).max()
        z, r = diagram.shape(i, f, 0.2 * a[i] / amp if amp > 0 else 0.0)
        x, y = to_axes.transform((a[i], f))
        inset = ax.inset_axes([x + 0.01, y - 0.06, 0.1, 0.12])
        inset.fill(np.r_[z, z[::-1]], np.r_[r, -r[::-1]], color="0.55")
        inset.set(aspect="equal", xticks=[], yticks=[])
        inset.patch.set_alpha(0)
        for side in inset.spines.values():
            side.set_visible(False)
    ax.legend(loc="lower right", fontsize=8)
    return ax


def plot_solid_field(lo, f: float, ax, component: str = "sigma_rtheta", vlim=None):
    """A solid stress component inside the particle (L2-projected onto P1), mirrored.

    Parameters
    ----------
    lo
        The leading order (:func:`skfsi.leading_order`).
    f
        The body force.
    ax
        The axes to draw on.
    component
        A :class:`skfsi.levels.elasticity.StressField` component.
    vlim
        The colour scale's symmetric limit (``None``: the field's largest magnitude).
    """
    from skfem import ElementTriP1

    spaces = lo.solid.spaces
    basis = spaces.u.with_element(ElementTriP1())
    values = getattr(lo.stress(f), component)
    y = basis.project(values)
    z, r, tri, s = _field_on_refined(basis, y, nrefs=1)
    lim = np.abs(s).max() if vlim is None else vlim
    for sign in (1, -1):
        pc = ax.tripcolor(z, sign * r, tri, sign * s if component == "sigma_rtheta" else s,
                          shading="gouraud", cmap="RdBu_r", vmin=-lim, vmax=lim,
                          rasterized=True)
    return pc


def plot_flows(lo, f: float, axes=None):
    """Lab-frame streamlines of the leading-order and first-order flows at body force ``f``,
    with ``sigma_rtheta`` of the solid shaded inside the particle (paper, Fig. 10).

    In the mirrored lower half ``sigma_rtheta`` changes sign with ``e_theta``.

    Parameters
    ----------
    lo
        The leading order (:func:`skfsi.leading_order`).
    f
        The body force.
    axes
        Two axes to draw on (``None``: a new figure).
    """
    import matplotlib.pyplot as plt

    if axes is None:
        _, axes = plt.subplots(2, 1, figsize=(7, 6), layout="constrained")
    rig = lo.rigid
    spaces = rig.spaces
    first = lo.first_order(f)
    V0 = lo.V0(f)
    flows = [(rig.velocity("lab", V0), f"leading order, V0 = {V0:.4f}"),
             (spaces.split(first.x)[0], f"first order, V1 = {first.V1:.1e}")]
    for ax, (vel, title) in zip(axes, flows, strict=True):
        basis, psi = post.stream_function(spaces, vel)
        z, r, tri, s = _field_on_refined(basis, psi)
        near = np.abs(z) < 1.5
        levels = np.linspace(s[near].min(), s[near].max(), 26)[1:-1]
        for sign in (1, -1):
            ax.tricontour(z, sign * r, tri, s, levels=levels, colors="k", linewidths=0.5,
                          linestyles="solid")
        pc = plot_solid_field(lo, f, ax)
        ax.figure.colorbar(pc, ax=ax, label="solid sigma_rtheta", shrink=0.8)
        ax.set(xlim=(-1.5, 1.5), ylim=(-1, 1), aspect="equal", xlabel="z", ylabel="r",
               title=f"alpha = {lo.alpha:g}, f = {f:g}: {title}")
    return axes


def plot_ale(result, axes=None):
    """Deformed shapes against the leading-order shapes (left) and the departures from the
    leading-order solution against ``eps`` on log-log axes with fitted slopes (right).

    Parameters
    ----------
    result
        An :class:`skfsi.AleResult`.
    axes
        Two axes to draw on (``None``: a new figure).
    """
    import matplotlib.pyplot as plt

    if axes is None:
        _, axes = plt.subplots(1, 2, figsize=(11, 4.5), layout="constrained")
    ax, bx = axes
    a, th = result.alpha, result.theta
    ax.plot(a * np.cos(th), a * np.sin(th), "k:", lw=1, label="undeformed")
    c, s = np.cos(th), np.sin(th)
    colours = plt.get_cmap("viridis")(np.linspace(0, 0.9, max(len(result.eps), 1)))
    for k, e in enumerate(result.eps):
        ur, ut = result.u_r[k], result.u_theta[k]
        line, = ax.plot(a * c + ur * c - ut * s, a * s + ur * s + ut * c, color=colours[k],
                        label=f"eps = {e:g}")
        ur0, ut0 = e * result.u0_r, e * result.u0_theta
        ax.plot(a * c + ur0 * c - ut0 * s, a * s + ur0 * s + ut0 * c, ls="--",
                color=line.get_color(), lw=0.8)
    ax.set(aspect="equal", xlabel="z", ylabel="r",
           title=f"alpha = {a:g}, f = {result.f:g}: ALE (solid), leading order (dashed)")
    ax.legend(fontsize=7)
    if len(result.eps) >= 2:
        sV, su = result.slopes()
        bx.loglog(result.eps, result.departure_V, "o-", label=f"|V - V0| (slope {sV:.2f})")
        bx.loglog(result.eps, result.departure_u, "s-",
                  label=f"rms(u - eps u0) on the surface (slope {su:.2f})")
        ref = result.departure_u[0] * (result.eps / result.eps[0]) ** 2
        bx.loglog(result.eps, ref, "k:", lw=0.8, label="slope 2")
        bx.legend(fontsize=8)
    bx.set(xlabel="eps", ylabel="departure from the leading order",
           title=f"largest eps reached: {result.eps_max_reached:.4g}")
    return axes


def plot_second_shape(result, ax=None, eps: float | None = None):
    """Undeformed sphere, the leading-order shape ``X + eps u0`` and the second-order one
    ``X + eps u0 + eps^2 u1`` (at the result's ``eps``, else 0.2).

    Parameters
    ----------
    result
        A :class:`skfsi.SecondOrderResult`.
    ax
        The axes to draw on (``None``: a new figure).
    eps
        The ``eps`` drawn (``None``: the result's, else 0.2).
    """
    import matplotlib.pyplot as plt

    if ax is None:
        _, ax = plt.subplots(figsize=(5, 4.4), layout="constrained")
    a = result.alpha
    eps = eps or result.eps or 0.2
    th = result.theta
    _mirrored(ax, a * np.cos(th), a * np.sin(th), color="0.5", lw=1, label="undeformed")
    c, s = np.cos(th), np.sin(th)
    ur, ut = eps * result.u0_r, eps * result.u0_theta
    _mirrored(ax, (a + ur) * c - ut * s, (a + ur) * s + ut * c, color="C0", ls="--",
              label=f"leading order, eps = {eps:g}")
    z, r = result.shape(eps)
    _mirrored(ax, z, r, color="C3", label="second order")
    ax.axhline(0, color="0.8", lw=0.6)
    ax.set(aspect="equal", xlabel="z", ylabel="r",
           title=f"alpha = {a:g}, f = {result.f:g}: V0 = {result.V0:.5f}, V2 = {result.V2:.4e}")
    ax.title.set_fontsize(9)
    ax.legend(fontsize=7, loc="lower right")
    return ax


def plot_second_alpha(rows, ax=None):
    """``V2(alpha)`` with Poiseuille flow (``f = 0``) and for the unit body force alone, from
    the rows of ``skfsi second --alpha START:STOP:NUM``.

    Parameters
    ----------
    rows
        The rows: dicts with ``alpha``, ``V2_flow`` and ``V2_body_unit``.
    ax
        The axes to draw on (``None``: a new figure).
    """
    import matplotlib.pyplot as plt

    if ax is None:
        _, ax = plt.subplots(figsize=(5.5, 4), layout="constrained")
    a = np.array([r["alpha"] for r in rows])
    ax.plot(a, [r["V2_flow"] for r in rows], "o-", label="Poiseuille flow, f = 0")
    ax.plot(a, [r["V2_body_unit"] for r in rows], "s--", label="body force alone, f = 1")
    ax.axhline(0, color="0.7", lw=0.6)
    ax.set(xlabel="alpha", ylabel="V2", yscale="symlog",
           title="second-order velocity: V = V0 + eps^2 V2")
    ax.yaxis.set_tick_params(labelsize=7)
    ax.legend(fontsize=8)
    return ax


#: Marker per stop reason of the stability map.
_STOP_MARKERS = {
    MapStop.END_OF_RANGE: "^", MapStop.PAST_WRINKLE: "p", MapStop.GENUINE_FOLD: "*",
    MapStop.SPURIOUS_FOLD: "x", MapStop.UNCHECKED_FOLD: "+", MapStop.BRANCH_POINT: "P",
    MapStop.NEWTON_FAILURE: "o", MapStop.INVERTED: "v", MapStop.PICARD_FAILURE: "s",
    MapStop.PICARD_BUDGET: "D", MapStop.ERROR: "X"}


def plot_isoelastics(data, reference_label: str, title: str, ax=None, ymax=None):
    """A look-up table's isoelastic lines (one ``eps``, so one modulus, each) in the plane
    of ``area_um`` and ``deform``, coloured by the modulus, over a published table's points.

    Parameters
    ----------
    data
        A dict with this table's ``area_um``, ``deform``, ``emodulus_kPa``, ``eps`` and
        ``identifier``, and the published table's points ``reference`` (rows ``area_um,
        deform, emodulus``).
    reference_label, title
        The published table's legend entry and the axes' title.
    ax
        The axes (``None``: a new figure).
    ymax
        The deformation axis' end (``None``: 1.1 times this table's largest, at least 0.05).
    """
    import matplotlib.pyplot as plt
    from matplotlib.colors import LogNorm

    if ax is None:
        _, ax = plt.subplots(figsize=(7, 4.5))
    ref = np.asarray(data["reference"])
    e = np.asarray(data["emodulus_kPa"])
    norm = LogNorm(vmin=e.min(), vmax=e.max())
    ax.scatter(ref[:, 0], ref[:, 1], c=ref[:, 2], norm=norm, s=2, cmap="viridis", alpha=0.35,
               label=reference_label)
    eps = np.asarray(data["eps"])
    a, d = np.asarray(data["area_um"]), np.asarray(data["deform"])
    for value in np.unique(eps):
        k = eps == value
        if k.sum() > 1:
            order = np.argsort(a[k])
            ax.plot(a[k][order], d[k][order], "-", color=plt.cm.viridis(norm(e[k][0])), lw=1.6)
    ax.plot([], [], "k-", label=f"{data['identifier']} isoelastics")
    ax.set(xlabel="area_um (µm²)", ylabel="deform",
           ylim=(0, max(0.05, float(d.max()) * 1.1) if ymax is None else ymax),
           xlim=(0, max(float(a.max()), 300) * 1.02), title=title)
    ax.figure.colorbar(plt.cm.ScalarMappable(norm=norm, cmap="viridis"), ax=ax,
                       label="Young's modulus (kPa)")
    return ax


def plot_stability_map(smap, axes=None):
    """The stability map: per load case the largest ``eps`` of each method against
    ``alpha`` (marker: the stop reason) over the asymptotic scales; the series' ``N = 3``
    error in the last panel.

    Parameters
    ----------
    smap
        A :class:`skfsi.StabilityMap`.
    axes
        The axes to draw on, one per panel (``None``: a new figure).
    """
    import matplotlib.pyplot as plt

    loads = list(dict.fromkeys(p.load for p in smap.points))
    if axes is None:
        _, axes = plt.subplots(1, len(loads) + 1, figsize=(4.2 * (len(loads) + 1), 4),
                               layout="constrained")
    axes = np.atleast_1d(axes)
    colors = {"arclength": "C0", "natural": "C1", "picard": "C2"}
    for ax, load in zip(axes, loads, strict=False):
        sc = sorted((s for s in smap.scales if s.load == load), key=lambda s: s.alpha)
        a = np.array([s.alpha for s in sc])
        if len(a):
            ax.plot(a, [s.eps_1pct for s in sc], "k--", lw=1, label="leading order within 1 %")
            ax.plot(a, [s.eps_small_strain for s in sc], "k:", lw=1,
                    label="eps max|u0| = 0.25 alpha")
            ax.plot(a, [s.lubrication for s in sc], color="0.6", lw=1, label="delta^(5/2)")
        for march, color in colors.items():
            pts = sorted((p for p in smap.points if p.load == load and p.march == march),
                         key=lambda p: p.alpha)
            if not pts:
                continue
            ax.plot([p.alpha for p in pts], [p.eps_reached for p in pts], "-", color=color,
                    lw=1, label=march)
            for name, style in (("eps_crease", "--"), ("eps_wrinkle", ":")):
                on = [(p.alpha, getattr(p, name, np.nan)) for p in pts]
                on = [(a, e) for a, e in on if np.isfinite(e)]
                if on:
                    ax.plot(*zip(*on, strict=True), style, color=color, lw=2, alpha=0.6,
                            label=f"{march}: {name[4:]} onset (l3/l1 = "
                                  f"{'2.4' if name == 'eps_crease' else '3.4'})")
            for p in pts:
                ax.plot(p.alpha, p.eps_reached, _STOP_MARKERS.get(p.stop, "."), color=color,
                        ms=6, mfc="none")
        ax.set(xlabel="alpha", ylabel="largest eps reached", yscale="log",
               title=f"{load} (h = {smap.h:g})")
        ax.title.set_fontsize(9)
    for stop, m in _STOP_MARKERS.items():
        if any(p.stop == stop for p in smap.points):
            axes[0].plot([], [], m, color="k", mfc="none", label=stop)
    axes[0].legend(fontsize=6, loc="lower left")
    if len(axes) > len(loads):
        ax = axes[len(loads)]
        sc = sorted({s.alpha: s for s in smap.scales}.values(), key=lambda s: s.alpha)
        ax.semilogy([s.alpha for s in sc], [s.series_N3_error for s in sc], "ko-", ms=3)
        ax.set(xlabel="alpha", ylabel="relative error of V_hat",
               title="series with N = 3 sphere modes")
        ax.title.set_fontsize(9)
    return axes[0]
