"""Deformability cytometry (:mod:`skfsi.cytometry`): channels, tables, moduli, dclab."""

import csv
import json
import math
import warnings
from dataclasses import replace

import numpy as np
import pytest

from skfsi import cytometry
from skfsi.cli.app import main
from skfsi.cytometry import (
    EQUIVALENT_RADIUS,
    LutGrid,
    build,
    emodulus,
    lut,
    make_channel,
    read_table,
)
from skfsi.parallel import Pool
from skfsi.units import physical

ALPHAS = (0.4, 0.5, 0.6)
EPS = (0.03, 0.05, 0.08, 0.12)


@pytest.fixture(scope="module")
def second_order_table(tmp_path_factory):
    """A table of the second order alone (its strain bound lifted: smooth and fast), for
    the checks of format, scaling and interpolation."""
    root = tmp_path_factory.mktemp("points")
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(build, "LUT_SECOND_STRAIN", math.inf)
        return lut(grid=LutGrid(ALPHAS, EPS, 0.16), accuracy=False, pool=Pool(1, cache=root))


def test_the_channel_and_the_units_agree():
    """Independent route (:func:`skfsi.units.physical` on the equivalent cylinder): the
    channel's radius is 1.094 half-widths (a tube's one), ``U_c = 2 Q / (pi R^2)``, and
    ``E = 3 eta U_c / (eps R)`` is the modulus whose ``eps`` ``physical`` gives back."""
    ch = make_channel("20 um", "0.04 uL/s", "15 mPa*s")
    assert ch.radius == pytest.approx(EQUIVALENT_RADIUS * 10e-6)
    assert make_channel("20um", shape="tube").radius == pytest.approx(10e-6)
    E = float(ch.youngs_modulus(0.2))
    p = physical(f"{ch.radius} m", "5 um", "15 mPa*s", youngs_modulus=f"{E} Pa",
                 flow_rate="0.04 uL/s")
    assert ch.problem("5 um", f"{E} Pa") == p
    assert p.eps == pytest.approx(0.2, rel=1e-12)
    assert p.speed_scale == pytest.approx(ch.speed_scale, rel=1e-12)
    with pytest.raises(ValueError, match="channel width"):
        make_channel("20 s")
    with pytest.raises(ValueError, match="positive"):
        make_channel(flow_rate="-1 uL/s")
    with pytest.raises(ValueError, match="square"):
        make_channel(shape="round")


def test_the_table_scales_as_the_model(second_order_table, tmp_path):
    """Independent route (the same points computed for another channel): the model has no
    scale of its own, so the table built for a 30 µm tube at 0.1 µL/s in 5 mPa s has the
    same dimensionless points, and its areas and moduli are the standard table's scaled by
    ``R^2`` and ``eta Q / R^3`` (:meth:`LookupTable.scaled`)."""
    other = make_channel("30 um", "0.1 uL/s", "5 mPa*s", shape="tube")
    t = second_order_table
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(build, "LUT_SECOND_STRAIN", math.inf)
        direct = lut(other, LutGrid(ALPHAS, EPS, 0.16), accuracy=False,
                     pool=Pool(1, cache=tmp_path))
    np.testing.assert_allclose(direct.deformation, t.deformation, rtol=1e-12)
    a, d, e = t.scaled(other)
    np.testing.assert_allclose(a, direct.area_um, rtol=1e-12)
    np.testing.assert_allclose(e, direct.emodulus_kPa, rtol=1e-12)
    assert np.all(np.diff(t.deformation.reshape(3, 4), axis=1) > 0)   # stiffer, rounder


def test_write_and_read_in_dclabs_format(second_order_table, tmp_path):
    """Consistency check: a written table reads back point for point, with its channel and
    the dimensionless columns, and its metadata block is JSON."""
    t = second_order_table
    path = t.write(tmp_path / "lut.txt")
    r = read_table(path)
    np.testing.assert_allclose(r.area_um, t.area_um, rtol=1e-8)
    np.testing.assert_allclose(r.deform, t.deform, rtol=1e-8)
    np.testing.assert_allclose(r.emodulus_kPa, t.emodulus_kPa, rtol=1e-8)
    np.testing.assert_allclose(r.alpha, t.alpha[t.ok])
    assert r.channel == t.channel and r.metadata["identifier"] == t.identifier
    with pytest.raises(ValueError, match="not a look-up table|no table"):
        read_table(tmp_path / "missing.txt")


def test_dclab_reads_the_table_and_interpolates_it_as_the_dclab_scheme(second_order_table,
                                                                      tmp_path):
    """Independent route (``dclab``'s reader, scaling rule and interpolation): its
    ``get_emodulus`` with this table, for events between the table's points in a 30 µm
    channel at 0.16 µL/s in 5 mPa s, returns what :func:`emodulus` gives with
    ``scheme='dclab'`` (the same rule: linear in area and deform over their largest table
    values), to 1e-6 (the two scaled copies of the table differ by rounding, and so may
    their triangulations; measured 2e-9): the file, the scaling and the scheme are dclab's.
    The physics against dclab's own table is the check below."""
    em = pytest.importorskip("dclab.features.emodulus")
    t = second_order_table
    path = t.write(tmp_path / "lut.txt")
    other = make_channel("30 um", "0.16 uL/s", "5 mPa*s")
    a, d, _ = t.scaled(other)
    a, d = (a[:-1] + a[1:]) / 2, np.sqrt(d[:-1] * d[1:])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")     # dclab warns that half the events are outside
        got = em.get_emodulus(deform=d, area_um=a, medium=5.0, channel_width=30.0,
                              flow_rate=0.16, px_um=0, temperature=None, visc_model=None,
                              lut_data=str(path))
    ours = emodulus(a, d, other, path, scheme="dclab").emodulus_kPa
    assert np.isfinite(got).sum() >= 4
    np.testing.assert_array_equal(np.isfinite(got), np.isfinite(ours))
    np.testing.assert_allclose(ours[np.isfinite(got)], got[np.isfinite(got)], rtol=1e-6)


def test_interpolation_between_sizes_it_has_not_seen(second_order_table):
    """Independent route (points left out of the table): the middle size's points, read
    through a table of the other two, come back within 0.5 % by this package's scheme
    (log E linear in sqrt(area), log deform); dclab's scheme (E linear in area and deform)
    is several times worse there."""
    t = second_order_table
    keep = np.array([a != 0.5 for a in t.alpha])
    sub = replace(t, stop=[s if k else "left out" for s, k in zip(t.stop, keep, strict=True)])
    mid = ~keep
    area = t.channel.area_um2(t.area[mid])
    ours = emodulus(area, t.deformation[mid], t.channel, sub)
    theirs = emodulus(area, t.deformation[mid], t.channel, sub, scheme="dclab")
    true = t.channel.youngs_modulus(t.eps[mid]) / 1e3
    inside = ours.inside & theirs.inside
    assert inside.sum() >= 2
    err = np.abs(ours.emodulus_kPa[inside] / true[inside] - 1)
    err_dclab = np.abs(theirs.emodulus_kPa[inside] / true[inside] - 1)
    assert err.max() < 5e-3 and err_dclab.max() > 2 * err.max()


def test_events_outside_the_table(second_order_table):
    """Consistency check: an event beyond the table's support is NaN (and counted), every
    event outside is a one-line error naming the table's span."""
    t = second_order_table
    r = emodulus([t.area_um[0], 500.0], [t.deform[0], 0.01], t.channel, t)
    assert r.inside.tolist() == [True, False] and math.isnan(r.emodulus_kPa[1])
    with pytest.raises(ValueError, match="outside the table"):
        emodulus([500.0], [0.01], t.channel, t)
    with pytest.raises(ValueError, match="scheme"):
        emodulus([50.0], [0.01], t.channel, t, scheme="spline")


def test_cli_lut_and_emodulus(tmp_path, monkeypatch, capsys):
    """Consistency check: ``skfsi lut`` writes a table ``skfsi emodulus`` reads, for one
    event (text and JSON) and for a CSV of events; a missing event is exit status 2."""
    monkeypatch.setattr(build, "LUT_SECOND_STRAIN", math.inf)
    monkeypatch.setenv("SKFSI_MESH_DIR", str(tmp_path / "cache"))
    table = tmp_path / "lut.txt"
    assert main(["lut", "--alpha", "0.4,0.5,0.6", "--eps", "0.03,0.05,0.08", "--h", "0.16",
                 "--no-accuracy", "--workers", "1", "--out", str(table)]) == 0
    t = read_table(table)
    a, d, e = float(t.area_um[4]), float(t.deform[4]), float(t.emodulus_kPa[4])
    capsys.readouterr()
    assert main(["emodulus", "--area-um", str(a), "--deform", str(d), "--table", str(table),
                 "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["emodulus_kPa"][0] == pytest.approx(e, rel=1e-6)
    events = tmp_path / "events.csv"
    with events.open("w", newline="") as fh:
        csv.writer(fh).writerows([["area_um", "deform"], [a, d], [900.0, 0.01]])
    res = tmp_path / "moduli.csv"
    assert main(["emodulus", "--events", str(events), "--table", str(table),
                 "--out", str(res)]) == 0
    assert "1 of 2 events lie outside" in capsys.readouterr().err
    rows = list(csv.DictReader(res.open()))
    assert float(rows[0]["emodulus_kPa"]) == pytest.approx(e, rel=1e-6)
    assert rows[1]["emodulus_kPa"] == "nan"
    assert main(["emodulus", "--area-um", "50", "--table", str(table)]) == 2



def _dclab_ratio(table, alpha):
    """dclab's LE-2D-FEM-19 modulus over this table's at the table's points of the grid
    size nearest ``alpha`` (no pixelation correction, the table's channel and viscosity),
    their deformations and the size."""
    em = pytest.importorskip("dclab.features.emodulus")
    a_grid = table.alpha[table.ok]
    size = a_grid[np.argmin(np.abs(a_grid - alpha))]
    k = a_grid == size
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")     # dclab warns when some events are outside
        le = em.get_emodulus(deform=table.deform[k], area_um=table.area_um[k], medium=15.0,
                             channel_width=20.0, flow_rate=0.04, px_um=0, temperature=None,
                             visc_model=None, lut_data="LE-2D-FEM-19")
    return le / table.emodulus_kPa[k], table.deform[k], size


@pytest.mark.parametrize("alpha", [0.45, 0.6, 0.75])
def test_the_shipped_table_against_dclabs_LE_2D_FEM_19(alpha):
    """Independent route (Mokbel et al.'s linear-elastic FEM table, through dclab's
    ``get_emodulus``) on the shipped table's points with deformation 0.005 to 0.03 at three
    sizes (grid sizes 0.44, 0.60, 0.76: 73, 134 and 215 µm²). In the small-deformation
    limit the two models must agree: a straight line through ``E_LE / E - 1`` against the
    deformation meets zero within 0.5 % (measured -0.27 %, +0.21 %, -0.12 %). Beyond it they
    part in proportion to the deformation (slopes measured -1.9, -0.3, +2.3): at 134 µm²
    within 1 % over the whole range (0.63 % at most; the issue's bar), at 73 and 215 µm² by
    up to 4.2 % and 5.5 % at deformation 0.03 (``skfsi study rtdc``)."""
    ratio, deform, _ = _dclab_ratio(cytometry.default_table(), alpha)
    k = (deform >= 0.005) & (deform <= 0.03) & np.isfinite(ratio)
    assert k.sum() >= 4
    slope, intercept = np.polyfit(deform[k], ratio[k] - 1, 1)
    assert abs(intercept) < 5e-3
    if alpha == 0.6:
        assert np.all(np.abs(ratio[k] - 1) < 0.01)
    else:
        assert abs(slope) > 0.5       # they part: the models differ beyond small strain


@pytest.mark.slow
def test_the_shipped_table_is_what_the_code_computes(tmp_path):
    """Consistency check: one size of the shipped table (the grid's 0.60, all its moduli),
    recomputed from a cold point cache at the table's mesh, gives the shipped points to
    1e-6 (the file's 8 digits), the second order below the ALE in ``eps``."""
    shipped = cytometry.default_table()
    size = float(shipped.alpha[np.argmin(np.abs(shipped.alpha - 0.6))])
    k = np.isclose(shipped.alpha, size)
    t = lut(grid=LutGrid([size], h=shipped.h), accuracy=False, pool=Pool(1, cache=tmp_path))
    np.testing.assert_allclose(t.eps[t.ok], shipped.eps[k], rtol=1e-6)
    np.testing.assert_allclose(t.deform, shipped.deform[k], rtol=1e-6)
    np.testing.assert_allclose(t.area_um, shipped.area_um[k], rtol=1e-6)
    levels = [lv for lv, ok in zip(t.level, t.ok, strict=True) if ok]
    assert levels == sorted(levels, key=lambda lv: lv != "second-order") and "ale" in levels


def test_dclabs_own_table_through_this_package():
    """Independent route (dclab's ``get_emodulus`` on its own LE-2D-FEM-19): the same table
    read by :func:`read_table` and interpolated by :func:`emodulus` with ``scheme='dclab'``
    gives dclab's moduli to 1e-6 for events in another channel (30 µm, 0.16 µL/s,
    5 mPa s: the scaling applied to the table, as dclab does for a single viscosity)."""
    em = pytest.importorskip("dclab.features.emodulus")
    from dclab.features.emodulus.load import get_lut_path

    path = get_lut_path("LE-2D-FEM-19")
    rng = np.random.default_rng(0)
    area, deform = rng.uniform(60, 500, 200), rng.uniform(0.005, 0.08, 200)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        theirs = em.get_emodulus(deform=deform, area_um=area, medium=5.0, channel_width=30.0,
                                 flow_rate=0.16, px_um=0, temperature=None, visc_model=None,
                                 lut_data="LE-2D-FEM-19")
    ours = emodulus(area, deform, make_channel("30um", "0.16uL/s", "5mPa*s"), path,
                    scheme="dclab")
    assert read_table(path).identifier == "LE-2D-FEM-19"
    inside = np.isfinite(theirs)
    assert inside.sum() > 100
    np.testing.assert_array_equal(ours.inside, inside)
    np.testing.assert_allclose(ours.emodulus_kPa[inside], theirs[inside], rtol=1e-6)


def test_no_bridge_across_the_end_of_the_branch():
    """Consistency check: an event past where the march ended at its size (120 µm²: the
    shipped line ends at deformation 0.044) but inside the convex hull of the table's
    points is outside the table for this package's scheme; dclab's rule, whose support is
    that hull, gives it a modulus (2.08 kPa)."""
    t = cytometry.default_table()
    ch = make_channel()
    ours = emodulus([120.0], [0.05], ch, t, check=False)
    theirs = emodulus([120.0], [0.05], ch, t, scheme="dclab")
    assert not ours.inside[0] and theirs.inside[0]
    assert emodulus([120.0], [0.02], ch, t).inside[0]
