"""Cytometry in a shear-thinning medium (:mod:`skfsi.cytometry` with a
:class:`skfsi.rheology.Medium`): channels, tables per flow index, moduli, the command line."""

import json

import numpy as np
import pytest

from skfsi.cli.app import main
from skfsi.cytometry import LutGrid, emodulus, lut, make_channel, read_table
from skfsi.parallel import Pool
from skfsi.rheology import Medium, medium

LAW = Medium("power law", 0.6, 1.0)


@pytest.fixture(scope="module")
def table(tmp_path_factory):
    """A small power-law table (two sizes, three moduli, the quick mesh): every point from
    the ALE."""
    root = tmp_path_factory.mktemp("points")
    channel = make_channel("20um", "0.04uL/s", medium=LAW)
    return lut(channel, LutGrid((0.4, 0.6), (0.08, 0.2, 0.5), 0.16), accuracy=False,
               pool=Pool(workers=1, cache=root))


def test_a_power_law_channel():
    """Independent route (the closed forms of :mod:`skfsi.rheology`): the channel's speed
    scale is the power-law centre-line speed ``Q (3n + 1) / ((n + 1) pi rho0^2)``, its
    modulus ``3 K (U_c / rho0)^n / eps``; a medium of index 1 is the Newtonian channel of
    its viscosity, bit for bit; the viscosity and a medium together are refused."""
    ch = make_channel("20um", "0.04uL/s", medium=Medium("x", 0.6, 0.4057))
    R, Q = 1.094e-5, 0.04e-9
    U = Q * 2.8 / (1.6 * np.pi * R**2)
    assert ch.speed_scale == pytest.approx(U, rel=1e-14)
    assert ch.youngs_modulus(0.1) == pytest.approx(3 * 0.4057 * (U / R) ** 0.6 / 0.1, rel=1e-14)
    assert make_channel("20um", "0.04uL/s", medium=Medium("y", 1.0, 0.015)) == make_channel(
        "20um", "0.04uL/s", "15mPa*s")
    with pytest.raises(ValueError, match="not both"):
        make_channel("20um", "0.04uL/s", "15mPa*s", medium=LAW)


def test_one_table_per_flow_index_scales_exactly(table, tmp_path):
    """Consistency check: every point of a power-law table is the ALE's; the table names
    its flow index and carries the medium through dclab's format; moved to another
    channel, flow rate and consistency of the same index its areas scale as ``rho0^2`` and
    its moduli are that channel's ``3 K (U_c / rho0)^n / eps`` at the same points (to
    round-off: one table per index serves them all); a medium of another index is
    refused."""
    assert set(table.level) == {"ale"} and table.identifier == "skfsi-NH-2D-FEM-n0.6"
    back = read_table(table.write(tmp_path / "lut.txt"))
    assert back.channel == table.channel and back.channel.flow_index == 0.6
    other = make_channel("30um", "0.16uL/s", medium=Medium("z", 0.6, 0.4057))
    area, deform, E = table.scaled(other)
    np.testing.assert_allclose(E, other.youngs_modulus(table.eps[table.ok]) / 1e3, rtol=1e-12)
    np.testing.assert_allclose(area, other.area_um2(table.area[table.ok]), rtol=1e-12)
    np.testing.assert_array_equal(deform, table.deform)
    with pytest.raises(ValueError, match="a table per flow index"):
        table.scaled(make_channel("20um", "0.04uL/s", medium=Medium("w", 0.7, 1.0)))


def test_the_modulus_of_a_table_point_is_its_own(table):
    """Consistency check: ``emodulus`` at a table point's own area and deformation returns
    its modulus, in the table's channel and in another of the same index; its JSON carries
    the medium."""
    ch = make_channel("20um", "0.04uL/s", medium=medium("0.59% MC-PBS", 23.0))
    far = make_channel("20um", "0.04uL/s", medium=Medium("q", 0.6, 0.4057))
    area, deform, E = table.scaled(far)
    res = emodulus(area[:3], deform[:3], far, table)
    np.testing.assert_allclose(res.emodulus_kPa, E[:3], rtol=1e-9)
    assert res.summary()["medium"]["flow_index"] == 0.6
    with pytest.raises(ValueError, match="flow index"):
        emodulus(area[:1], deform[:1], ch, table)


@pytest.mark.parametrize("args, message", [
    (["--medium", "honey", "--temperature", "23degC"], "unknown medium"),
    (["--medium", "0.59% MC-PBS", "--temperature", "45degC"], "holds from 22 to 37 degC"),
    (["--medium", "0.59% MC-PBS"], "needs --temperature"),
    (["--medium", "0.83% MC-PBS", "--temperature", "23degC", "--viscosity-model",
      "herold-2017"], "has no 0.83% MC-PBS"),
    (["--viscosity", "15mPa*s", "--medium", "water", "--temperature", "23degC"],
     "one way"),
    (["--consistency", "0.4057Pa*s**0.6039"], "needs --flow-index"),
    (["--consistency", "0.4057Pa*s", "--flow-index", "0.6039"], "consistency"),
    (["--medium", "water", "--temperature", "hot"], "temperature"),
])
def test_media_by_name_have_one_line_errors(args, message, capsys, tmp_path):
    """Consistency check: each way of naming a medium wrongly is a one-line error."""
    assert main(["emodulus", "--channel-width", "20um", "--flow-rate", "0.04uL/s",
                 "--area-um", "60", "--deform", "0.01", *args]) == 2
    err = capsys.readouterr().err.strip()
    assert message in err and len(err.splitlines()) == 1, err


def test_cli_emodulus_in_a_named_medium(table, tmp_path, capsys):
    """Consistency check: ``skfsi emodulus --medium '0.59% MC-PBS' --temperature 23degC``
    (or ``--consistency K --flow-index n``) is ``emodulus`` in the channel of that medium
    (dclab's ``K`` and ``n``: ``tests/test_rheology.py``), its JSON with the medium; water
    is Newtonian."""
    path = table.write(tmp_path / "lut.txt")
    law = Medium("power law", 0.6, 0.4057)
    ch = make_channel("20um", "0.04uL/s", medium=law)
    area, deform, _ = table.scaled(ch)
    a, d = float(np.mean(area[:2])), float(np.exp(np.mean(np.log(deform[:2]))))
    assert main(["emodulus", "--channel-width", "20um", "--flow-rate", "0.04uL/s",
                 "--consistency", "0.4057Pa*s**0.6", "--flow-index", "0.6", "--table",
                 str(path), "--area-um", str(a), "--deform", str(d), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["medium"] == law.as_dict()
    assert out["emodulus_kPa"] == list(emodulus(a, d, ch, path).emodulus_kPa)
    water = make_channel("20um", "0.04uL/s", medium=medium("water", 23.0))
    assert water.medium is None and water.flow_index == 1


def test_the_tables_volume_and_inertia_ratio_columns(table, tmp_path):
    """Independent route (incompressibility: the particle keeps the undeformed sphere's
    volume ``4 pi (alpha rho0)^3 / 3``): every point of the shipped table and of a power-law
    table has that volume to 1e-5 (measured 3.4e-6 over the shipped 287 points), written in
    µm³ as dclab's ``volume`` column and read back; the inertia ratio (of the convex contour,
    dclab's ``inert_ratio_cvx``) leaves 1 with the deformation (within 1 % of it below
    deformation 1e-3); dclab still reads the first three columns."""
    from skfsi.cytometry import default_table

    for t in (default_table(), read_table(table.write(tmp_path / "lut.txt"))):
        a = t.alpha[t.ok]
        np.testing.assert_allclose(t.volume[t.ok], 4 * np.pi * a**3 / 3, rtol=1e-5)
        ratio = t.inertia_ratio[t.ok]
        assert np.all(np.isfinite(ratio)) and np.all(np.abs(ratio[t.deform < 1e-3] - 1) < 0.01)
        assert np.abs(ratio - 1).max() > 0.005
    dclab = pytest.importorskip("dclab.features.emodulus")
    path = str(tmp_path / "lut.txt")
    lut_data, meta = dclab.load_lut(path)
    assert lut_data.shape[1] == 8 and meta["extra_columns"][-2:] == ["volume", "inertia_ratio"]
    a, d = float(np.mean(table.area_um)), float(np.mean(table.deform))   # inside the hull
    E = dclab.get_emodulus(deform=d, area_um=a, medium=meta["fluid_viscosity"],
                           channel_width=20.0, flow_rate=0.04, px_um=0, temperature=None,
                           visc_model=None, lut_data=path)
    assert np.isfinite(E)
