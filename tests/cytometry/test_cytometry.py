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
from skfsi.cytometry.table import STANDARD_SETTING
from skfsi.parallel import Pool
from skfsi.units import physical

ALPHAS = (0.4, 0.5, 0.6)
EPS = (0.03, 0.05, 0.08, 0.12)

STANDARD = STANDARD_SETTING      # the published tables' setting (LE-2D-FEM-19's, the shipped one's)
CHANNEL_ARGS = ["--channel-width", "20um", "--flow-rate", "0.04uL/s", "--viscosity", "15mPa*s"]


@pytest.fixture(scope="module")
def second_order_table(tmp_path_factory):
    """A table of the second order alone (its strain bound lifted: smooth and fast), for
    the checks of format, scaling and interpolation."""
    root = tmp_path_factory.mktemp("points")
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(build, "LUT_SECOND_STRAIN", math.inf)
        return lut(make_channel(*STANDARD), LutGrid(ALPHAS, EPS, 0.16), accuracy=False,
                   pool=Pool(1, cache=root))


def test_the_channel_and_the_units_agree():
    """Independent route (:func:`skfsi.units.physical` on the equivalent cylinder): the
    channel's radius is 1.094 half-widths (a tube's one), ``U_c = 2 Q / (pi R^2)``, and
    ``E = 3 eta U_c / (eps R)`` is the modulus whose ``eps`` ``physical`` gives back."""
    ch = make_channel("20 um", "0.04 uL/s", "15 mPa*s")
    assert ch.radius == pytest.approx(EQUIVALENT_RADIUS * 10e-6)
    assert make_channel(*STANDARD, shape="tube").radius == pytest.approx(10e-6)
    E = float(ch.youngs_modulus(0.2))
    p = physical(f"{ch.radius} m", "5 um", "15 mPa*s", youngs_modulus=f"{E} Pa",
                 flow_rate="0.04 uL/s")
    assert ch.problem("5 um", f"{E} Pa") == p
    assert p.eps == pytest.approx(0.2, rel=1e-12)
    assert p.speed_scale == pytest.approx(ch.speed_scale, rel=1e-12)
    with pytest.raises(ValueError, match="channel width"):
        make_channel("20 s", *STANDARD[1:])
    with pytest.raises(ValueError, match="positive"):
        make_channel("20um", "-1 uL/s", "15mPa*s")
    with pytest.raises(ValueError, match="square"):
        make_channel(*STANDARD, shape="round")
    assert ch.describe() == ("20 µm square channel (equivalent radius 10.94 µm), 0.04 µL/s, "
                             "15 mPa s")


def test_no_silent_channel_or_viscosity(tmp_path, capsys):
    """Consistency check: the channel's width, flow rate and viscosity have no default
    anywhere a modulus comes out (``make_channel``, ``lut``, ``skfsi emodulus``,
    ``skfsi lut``, ``skfsi fit``): a one-line error names what is missing, and every
    output states the channel."""
    for args in (("20um", "0.04uL/s"), ("20um", "0.04uL/s", None)):
        with pytest.raises(ValueError, match="viscosity is required"):
            make_channel(*args)
    with pytest.raises(ValueError, match="channel is required"):
        lut(None, LutGrid.quick())
    event = ["emodulus", "--area-um", "100", "--deform", "0.012"]
    for argv, missing in ((event, "--channel-width, --flow-rate and --viscosity (or "
                                  "--medium, --consistency) are"),
                          (event + CHANNEL_ARGS[:4], "--viscosity (or --medium, --consistency) is"),
                          (["lut", "--quick", "--out", str(tmp_path / "t.txt"),
                            *CHANNEL_ARGS[2:]], "--channel-width is"),
                          (["fit", "--tube-radius", "10um", "--particle-radius", "5um",
                            "--flow-rate", "0.04uL/s", "--deformation", "0.01+-0.001"],
                           "--viscosity (or --medium, --consistency) is")):
        capsys.readouterr()
        assert main(argv) == 2
        err = capsys.readouterr().err.strip()
        assert missing in err and len(err.splitlines()) == 1
    assert not (tmp_path / "t.txt").exists()
    assert main(event + CHANNEL_ARGS) == 0
    assert "20 µm square channel" in capsys.readouterr().out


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
                 "--no-accuracy", "--workers", "1", "--out", str(table), *CHANNEL_ARGS]) == 0
    t = read_table(table)
    a, d, e = float(t.area_um[4]), float(t.deform[4]), float(t.emodulus_kPa[4])
    capsys.readouterr()
    assert main(["emodulus", "--area-um", str(a), "--deform", str(d), "--table", str(table),
                 "--json", *CHANNEL_ARGS]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["emodulus_kPa"][0] == pytest.approx(e, rel=1e-6)
    events = tmp_path / "events.csv"
    with events.open("w", newline="") as fh:
        csv.writer(fh).writerows([["area_um", "deform"], [a, d], [900.0, 0.01]])
    res = tmp_path / "moduli.csv"
    assert main(["emodulus", "--events", str(events), "--table", str(table),
                 "--out", str(res), *CHANNEL_ARGS]) == 0
    assert "1 of 2 events lie outside" in capsys.readouterr().err
    rows = list(csv.DictReader(res.open()))
    assert float(rows[0]["emodulus_kPa"]) == pytest.approx(e, rel=1e-6)
    assert rows[1]["emodulus_kPa"] == "nan"
    assert main(["emodulus", "--area-um", "50", "--table", str(table), *CHANNEL_ARGS]) == 2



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
    t = lut(shipped.channel, LutGrid([size], h=shipped.h), accuracy=False,
            pool=Pool(1, cache=tmp_path))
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
    ch = t.channel
    ours = emodulus([120.0], [0.05], ch, t, check=False)
    theirs = emodulus([120.0], [0.05], ch, t, scheme="dclab")
    assert not ours.inside[0] and theirs.inside[0]
    assert emodulus([120.0], [0.02], ch, t).inside[0]


def test_input_errors_propagate():
    """Independent routes for ``sigma_input_kPa``: (i) Monte Carlo, 20 000 events drawn
    about three measured ones with their errors, whose moduli scatter with the standard
    deviation the secant propagation states (within 3 %; measured 0.1-0.7 %); (ii) the
    small-strain law ``E ~ deform^(-1/2)`` at one size, by which a deformation error alone
    gives ``sigma_E / E = sigma_D / (2 D)`` (within 6 % at deformation 0.004)."""
    t = cytometry.default_table()
    rng = np.random.default_rng(0)
    for area, deform, s_a, s_d in ((100.0, 0.012, 2.0, 4e-4), (60.0, 0.02, 1.5, 6e-4),
                                   (200.0, 0.008, 3.0, 3e-4)):
        r = emodulus([area], [deform], t.channel, area_err=s_a, deform_err=s_d)
        drawn = emodulus(rng.normal(area, s_a, 20_000), rng.normal(deform, s_d, 20_000),
                         t.channel, check=False).emodulus_kPa
        assert np.nanstd(drawn) == pytest.approx(r.sigma_input_kPa[0], rel=0.03)
    r = emodulus([100.0], [0.004], t.channel, deform_err=1e-4)
    assert r.sigma_input_kPa[0] / r.emodulus_kPa[0] == pytest.approx(1e-4 / 0.008, rel=0.06)
    assert emodulus([100.0], [0.004], t.channel).sigma_input_kPa[0] == 0
    with pytest.raises(ValueError, match="non-negative"):
        emodulus([100.0], [0.004], t.channel, deform_err=-1.0)


def test_pixelation_correction_is_dclabs():
    """Independent route (dclab's ``get_emodulus`` with its pixelation correction at
    0.34 µm per pixel, on its own LE-2D-FEM-19): ``px_um`` corrects the deformations as
    dclab does, to 1e-6, and without it the event's modulus is the uncorrected one."""
    em = pytest.importorskip("dclab.features.emodulus")
    from dclab.features.emodulus.load import get_lut_path

    path = get_lut_path("LE-2D-FEM-19")
    rng = np.random.default_rng(1)
    area, deform = rng.uniform(60, 300, 200), rng.uniform(0.01, 0.08, 200)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        theirs = em.get_emodulus(deform=deform, area_um=area, medium=5.0, channel_width=30.0,
                                 flow_rate=0.16, px_um=0.34, temperature=None,
                                 visc_model=None, lut_data="LE-2D-FEM-19")
    ch = make_channel("30um", "0.16uL/s", "5mPa*s")
    ours = emodulus(area, deform, ch, path, scheme="dclab", px_um=0.34)
    inside = np.isfinite(theirs)
    assert inside.sum() > 100 and np.array_equal(ours.inside, inside)
    np.testing.assert_allclose(ours.emodulus_kPa[inside], theirs[inside], rtol=1e-6)
    raw = emodulus(area, deform, ch, path, scheme="dclab", check=False)
    assert np.nanmax(np.abs(raw.emodulus_kPa / ours.emodulus_kPa - 1)) > 0.05
    assert "corrected for pixelation at 0.34" in ours.report()
    with pytest.raises(ValueError, match="px_um"):
        emodulus(area, deform, ch, path, px_um=-1.0)


def test_the_model_spread_is_measured_against_LE_2D_FEM_19(tmp_path):
    """Independent route (dclab's LE-2D-FEM-19 through its ``get_emodulus``): the shipped
    model spread is what :func:`skfsi.studies.rtdc.write_spread` writes from the shipped
    table today (to 1e-7), and at every shipped point with deformation 0.005 to 0.03 it
    gives ``|E_LE / E - 1|`` within 0.01 (measured 0.007; the spread itself reaches 0.12)."""
    pytest.importorskip("dclab")
    from skfsi.cytometry.modulus import MODEL_SPREAD
    from skfsi.studies import rtdc

    t = cytometry.default_table()
    fresh = np.loadtxt(rtdc.write_spread(rtdc.run(quick=True), tmp_path / "spread.csv"),
                       delimiter=",", skiprows=1)
    np.testing.assert_allclose(fresh, np.loadtxt(MODEL_SPREAD, delimiter=",", skiprows=1),
                               rtol=1e-7, atol=1e-12)
    ratio, deform, _ = zip(*(_dclab_ratio(t, a) for a in np.unique(t.alpha)), strict=True)
    ratio, deform = np.concatenate(ratio), np.concatenate(deform)
    res = emodulus(t.area_um, t.deform, t.channel, t)
    k = (deform >= 0.005) & (deform <= 0.03) & np.isfinite(ratio) & np.isfinite(res.model_kPa)
    assert k.sum() > 80
    np.testing.assert_allclose(res.model_kPa[k] / res.emodulus_kPa[k], np.abs(ratio[k] - 1),
                               atol=0.01)
    assert np.isnan(emodulus([25.0], [0.01], t.channel).model_kPa[0])   # not measured there


def test_coverage_in_sizes_and_moduli(second_order_table):
    """Consistency check: the coverage lists every size with the moduli of its points; an
    event of a listed size softer than its softest point is outside the table, one inside
    its range is inside; the shipped table's soft end is where the branch ended at every
    size (none reaches the grid's eps = 1), the second-order table's its grid's."""
    t = cytometry.default_table()
    rows = t.coverage(t.channel)
    assert len(rows) == len(np.unique(t.alpha)) == 20
    assert {r["soft_end"] for r in rows} == {"branch"}
    assert rows[0]["diameter_um"] == pytest.approx(2 * 0.25 * 10.94, rel=1e-3)
    mid = rows[10]
    area = (mid["area_min"] + mid["area_max"]) / 2
    assert emodulus([area], [mid["deform_max"] / 2], t.channel).inside[0]
    assert not emodulus([area], [mid["deform_max"] * 1.3], t.channel, check=False).inside[0]
    assert {r["soft_end"] for r in second_order_table.coverage()} == {"grid"}
    load = pytest.importorskip("dclab.features.emodulus.load")
    with pytest.raises(ValueError, match="no grid"):
        read_table(load.get_lut_path("LE-2D-FEM-19")).coverage()
