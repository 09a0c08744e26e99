"""What dclab's effective-viscosity scaling of HE-2D-FEM-22 costs in other MC-PBS buffers.

dclab moves ``HE-2D-FEM-22`` (a power law of index 0.6039) to another buffer, temperature,
channel and flow rate by one number, the buffer's effective viscosity in the channel
(``get_viscosity``): the moduli scale in proportion to it. For a power law that is exact
only at the table's own index; the MC-PBS buffers have ``n`` from about 0.5 to 0.7
(``buyukurganci-2022``). Here, for 0.49 % and 0.83 % MC-PBS at 23 and 37 degC in the 20 µm
channel at 0.04 and 0.16 µL/s, the modulus dclab's scaling gives (``get_emodulus`` with
``HE-2D-FEM-22``, that medium, model ``buyukurganci-2022``, no pixelation correction) is
set against this package's own table for that buffer's flow index and consistency (the ALE
in that power law, one table per index, scaled exactly to the channel and flow rate), at
three sizes and two deformations. ``cost`` is that ratio divided by the same ratio at the
table's own setting (``HE-2D-FEM-22`` against this package's table of index 0.6039 at the
same point: the two codes' like-with-like offset, 0.3-0.6 %, :mod:`skfsi.studies.he_table`),
minus one: what the scaling alone costs.
"""

from __future__ import annotations

import numpy as np

from skfsi.cytometry import LutGrid, emodulus, lut, make_channel
from skfsi.rheology import Medium, medium
from skfsi.studies.he_table import HE_MEDIUM, he_modulus

__all__ = ["BUFFERS", "DEFORMATIONS", "FLOW_RATES", "SIZES", "plot", "run"]

#: The buffers and temperatures (degC), by ``buyukurganci-2022``.
BUFFERS = (("0.49% MC-PBS", 23.0), ("0.49% MC-PBS", 37.0), ("0.83% MC-PBS", 23.0),
           ("0.83% MC-PBS", 37.0))
#: Flow rates in the 20 µm channel (µL/s).
FLOW_RATES = (0.04, 0.16)
#: Convex areas (µm²) and deformations of the events.
SIZES = (60.0, 120.0, 200.0)
DEFORMATIONS = (0.01, 0.03)


def _table(n, grid):
    """This package's table of flow index ``n`` (any consistency: it scales exactly)."""
    return lut(make_channel("20um", "0.04uL/s", medium=Medium("power law", n, 1.0)), grid,
               accuracy=False)


def run(quick=False):
    grid = LutGrid.quick() if quick else LutGrid()
    A, D = (x.ravel() for x in np.meshgrid(SIZES, DEFORMATIONS, indexing="ij"))
    he_channel = make_channel("20um", "0.04uL/s", medium=HE_MEDIUM)
    base = he_modulus(A, D) / emodulus(
        A, D, he_channel, _table(HE_MEDIUM.flow_index, grid), check=False).emodulus_kPa
    rows = []
    for name, T in BUFFERS:
        m = medium(name, T)
        table = _table(m.flow_index, grid)
        for Q in FLOW_RATES:
            ours = emodulus(A, D, make_channel("20um", f"{Q}uL/s", medium=m), table,
                            check=False).emodulus_kPa
            theirs = he_modulus(A, D, name, Q, T, "buyukurganci-2022")
            for a, d, e, t, b in zip(A, D, ours, theirs, base, strict=True):
                rows.append({"medium": name, "temperature": T, "flow_index": m.flow_index,
                             "flow_rate": Q, "area_um": float(a), "deform": float(d),
                             "E_kPa": float(e), "E_dclab_kPa": float(t),
                             "raw": float(t / e - 1), "cost": float(t / e / b - 1)})
    out = {"rows": rows, "baseline": base - 1, "sizes": SIZES, "deformations": DEFORMATIONS}
    print("dclab's scaling of HE-2D-FEM-22 (n = 0.6039) by the effective viscosity, against "
          "this package's table of each buffer's own power law (E_dclab / E - 1, the "
          "like-with-like offset at n = 0.6039 divided out):")
    print("medium         T    n      Q    " + "  ".join(
        f"{a:.0f}um2/{d:g}" for a in SIZES for d in DEFORMATIONS))
    for name, T in BUFFERS:
        for Q in FLOW_RATES:
            sel = [r for r in rows if r["medium"] == name and r["temperature"] == T
                   and r["flow_rate"] == Q]
            print(f"{name} {T:4.0f} {sel[0]['flow_index']:.3f} {Q:.2f}  " + "  ".join(
                f"{r['cost']:+10.2%}" for r in sel))
    finite = [abs(r["cost"]) for r in rows if np.isfinite(r["cost"])]
    out["max_cost"] = float(max(finite)) if finite else float("nan")
    print(f"largest |cost| {out['max_cost']:.1%} over {len(finite)} of {len(rows)} points "
          f"(NaN: beyond a table's reach)")
    return out


def plot(data, ax=None):
    import matplotlib.pyplot as plt

    if ax is None:
        _, ax = plt.subplots(figsize=(7, 4.5))
    rows = data["rows"]
    cases = sorted({(r["medium"], r["temperature"], r["flow_rate"], r["flow_index"])
                    for r in rows}, key=lambda c: c[3])
    markers = {d: m for d, m in zip(data["deformations"], "os", strict=False)}
    for i, (name, T, Q, n) in enumerate(cases):
        colour = plt.cm.viridis(i / max(1, len(cases) - 1))
        for d in data["deformations"]:
            sel = [r for r in rows if (r["medium"], r["temperature"], r["flow_rate"]) ==
                   (name, T, Q) and r["deform"] == d]
            ax.plot([r["area_um"] for r in sel], [100 * r["cost"] for r in sel],
                    marker=markers[d], color=colour, ls="-" if d == data["deformations"][0]
                    else "--", label=f"{name}, {T:g} degC, {Q:g} µL/s (n = {n:.3f})"
                    if d == data["deformations"][0] else None)
    ax.axhline(0, color="0.5", lw=0.8)
    ax.set(xlabel="area_um (µm²)", ylabel="E_dclab / E - 1 (%)",
           title="dclab's scaling of HE-2D-FEM-22: circles deform 0.01, squares 0.03")
    ax.legend(fontsize=6, loc="best")
    return ax
