"""Every result type saves, reloads equal and describes itself (``skfsi.results``)."""

import dataclasses
import json
from pathlib import Path

import numpy as np
import pytest

import skfsi
from skfsi.fsi.options import AleMesh
from skfsi.levels.perturbation import SecondOrder, SecondOrderTable, second_order_table
from skfsi.questions.comparison import LevelAnswer
from skfsi.questions.inverse import Estimate
from skfsi.questions.reach import MapPoint, ScalesRow
from skfsi.results import Result, same

H = 0.2


def _compare():
    rows = (LevelAnswer("rigid", 0.77, 0.0, 0.0, 0.8, 1.3e-3),
            LevelAnswer("ale", 0.7755, 0.01, -0.02, 7.4, 3.4e-6, "a note"))
    return skfsi.CompareResult(alpha=0.6, f=0.0, poiseuille=1.0, eps=0.2, tol=1e-3, h=None,
                               levels=rows, chosen="second-order", reason="why",
                               reference="ale", seconds=10.0)


def _problem():
    return skfsi.physical("10um", "6um", "15mPa*s", shear_modulus="1kPa",
                          mean_speed="1cm/s")


def _fit():
    est = [Estimate("front", 1e-7, 1e-8, 0.1, 0.01, "second-order")]
    return skfsi.FitResult(eps=0.1, eps_sigma=0.01, shear_modulus_Pa=1e3,
                           shear_modulus_sigma_Pa=100.0, estimates=est, problem=_problem(),
                           observations={"front": (1e-7, 1e-8)}, h=H, seconds=0.5)


def _predict():
    return skfsi.PredictResult(level="second-order", reason="why", alpha=0.6, eps=0.1, f=0.0,
                               poiseuille=1.0, V0=0.77, V2=-0.02, V=0.7698,
                               error_estimate=1e-5, velocity_m_per_s=0.01, front_m=1e-7,
                               rear_m=-1e-7, h=H)


def _map():
    return skfsi.StabilityMap(
        points=[MapPoint(0.6, "poiseuille", "arclength", 0.0, 1.0, 0.5, 0.77, "fold")],
        scales=[ScalesRow(0.6, "poiseuille", 0.0, 1.0, 0.77, -0.02, 0.1, 0.3, 0.5, 1e-4)],
        h=H, seconds=3.0, meta={"note": "x"})


def _table():
    a, e = np.repeat([0.4, 0.5, 0.6], 3), np.tile([0.1, 0.2, 0.3], 3)
    return skfsi.LookupTable(
        channel=skfsi.cytometry.make_channel("20um", "0.04uL/s", "15mPa*s"), alpha=a, eps=e,
        level=["ale"] * 9,
        stop=["ok"] * 8 + ["not reached"], V=0.7 + 0 * a, area=np.pi * a**2,
        deformation=0.1 * e**2 * (1 + a), accuracy={"max_rel": 0.003}, h=H, seconds=1.0)


def _modulus():
    t = _table()
    return skfsi.emodulus(t.area_um[:3] * 1.01, t.deform[:3], t.channel, t)


BUILDERS = {
    skfsi.RigidResult: lambda: skfsi.rigid_sphere(0.6, f=-3.0, h=H),
    skfsi.RigidFlowResult: lambda: skfsi.rigid_sphere(0.6, f=-3.0, h=H,
                                                      medium=skfsi.rheology.PowerLaw(0.6)),
    skfsi.SeriesResult: lambda: skfsi.reflections.direct(0.6, f=2.0),
    skfsi.OneWayResult: lambda: skfsi.one_way(0.6, f=-3.0, eps=0.1, h=H),
    skfsi.PhaseDiagram: lambda: skfsi.phase_diagram_series([0.4, 0.6]),
    skfsi.SecondOrderResult: lambda: skfsi.second_order(0.6, f=-3.0, eps=0.1, h=H),
    SecondOrderTable: lambda: second_order_table([0.4, 0.6], f=-3.0, h=H),
    SecondOrder: lambda: skfsi.second_order_coefficients(0.6, h=H),
    skfsi.AleResult: lambda: skfsi.ale(0.6, eps=[0.05], mesh=AleMesh(h=H)),
    skfsi.CompareResult: _compare,
    skfsi.PredictResult: _predict,
    skfsi.FitResult: _fit,
    skfsi.StabilityMap: _map,
    skfsi.LookupTable: _table,
    skfsi.ModulusResult: _modulus,
}


def _kind(value):
    """The type of a value, numpy scalars as the Python scalars they equal."""
    return type(value.item()) if isinstance(value, np.generic) else type(value)


def _subclasses(cls):
    for sub in cls.__subclasses__():
        yield sub
        yield from _subclasses(sub)


def test_every_result_type_is_checked_here():
    """Consistency check: each ``*Result`` of the package (subclass of
    :class:`skfsi.results.Result`, but the shared base ``WallFactors``) has a builder below."""
    found = {c for c in _subclasses(Result) if c.__module__.startswith("skfsi")}
    assert found - {skfsi.WallFactors} == set(BUILDERS)


@pytest.mark.parametrize("cls", list(BUILDERS), ids=lambda c: c.__name__)
@pytest.mark.parametrize("suffix", [".npz", ".json"])
def test_load_of_save_is_equal_on_every_field(cls, suffix, tmp_path):
    """Consistency check of the file format: ``load(save(r)) == r`` field by field (arrays
    bit for bit, NaN equal to NaN, tuples and nested results with their types), in both
    formats; the summary is plain JSON and carries the version."""
    r = BUILDERS[cls]()
    path = r.save(tmp_path / f"r{suffix}")
    assert path.suffix == suffix
    back = cls.load(path)
    assert back == r
    for f in dataclasses.fields(r):
        if f.compare:
            assert same(getattr(back, f.name), getattr(r, f.name)), f.name
            assert _kind(getattr(back, f.name)) is _kind(getattr(r, f.name)), f.name
    s = json.loads(json.dumps(r.summary()))
    assert s == json.loads(json.dumps(back.summary()))
    assert s["version"] == skfsi.__version__ and "seconds" in s


def test_equality_and_file_errors(tmp_path):
    """Consistency check: a changed number makes results unequal; a path without a suffix
    gets the type's own; a file of another type is refused with a one-line reason."""
    a = _predict()
    assert a != dataclasses.replace(a, V=a.V + 1e-15)
    assert a != _fit()
    path = a.save(tmp_path / "p")
    assert path.name == "p.npz" and skfsi.PredictResult.load(tmp_path / "p") == a
    assert _map().save(tmp_path / "m").name == "m.json"
    with pytest.raises(ValueError, match="holds a skfsi.questions.prediction:PredictResult"):
        skfsi.FitResult.load(path)
    np.savez(tmp_path / "other.npz", x=np.zeros(2))
    with pytest.raises(ValueError, match="not written by"):
        skfsi.PredictResult.load(tmp_path / "other.npz")


def test_every_result_renders_itself():
    """Consistency check: each result type's ``report()`` (what the command line prints) is
    text naming its numbers, for results saved by the package (``tests/data/before``)."""
    import sys

    sys.path.insert(0, str(Path(__file__).parent / "data"))
    from reference_calls import HERE

    types = {"rigid": skfsi.RigidResult, "series": skfsi.SeriesResult,
             "one_way": skfsi.OneWayResult, "phase": skfsi.PhaseDiagram,
             "second_order": skfsi.SecondOrderResult, "ale": skfsi.AleResult,
             "compare": skfsi.CompareResult, "predict": skfsi.PredictResult,
             "fit": skfsi.FitResult, "lut": skfsi.LookupTable, "map_point": skfsi.StabilityMap}
    for name, cls in types.items():
        r = cls.load(HERE / f"{name}.json")
        text = r.report()
        assert isinstance(text, str) and len(text.strip()) > 40, name
    ale = skfsi.AleResult.load(HERE / "ale.json")
    assert f"{ale.V[-1]:12.8f}" in ale.report()
