"""The one cache (:mod:`skfsi.cache`): an entry that cannot be read, whatever is wrong with
it, is rebuilt with one warning, for every kind of entry."""

import json
import warnings

import numpy as np
import pytest

from skfsi import cache
from skfsi.cache import CacheWarning, entries, get_or_compute

#: What can go wrong with a file: a third of its bytes (a partial copy, a full disk),
#: garbage, an empty file, and a readable file of another kind.
DAMAGE = {
    "truncated": lambda raw: raw[: len(raw) // 3],
    "garbage": lambda raw: bytes(range(256)) * 4,
    "empty": lambda raw: b"",
    "another format": lambda raw: json.dumps({"something": "else"}).encode(),
}


@pytest.fixture
def tmp_cache(tmp_path, monkeypatch):
    monkeypatch.setenv("SKFSI_MESH_DIR", str(tmp_path))
    return tmp_path


def _damaged(kind):
    """Every entry of ``kind``, damaged as each of :data:`DAMAGE` in turn."""
    (path,) = entries()[kind]
    raw = path.read_bytes()
    for name, damage in DAMAGE.items():
        path.write_bytes(damage(raw))
        yield name, path
    path.write_bytes(raw)


def _rebuilt(call, kind, same):
    """``call()`` once, then again with its one entry of ``kind`` damaged each way: one
    :class:`CacheWarning` naming the entry, the same value as the first call (``same``),
    and the entry whole again."""
    first = call()
    for name, path in _damaged(kind):
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            again = call()
        ours = [w for w in caught if issubclass(w.category, CacheWarning)]
        assert len(ours) == 1 and str(path) in str(ours[0].message), (kind, name)
        assert same(first, again), (kind, name)
        assert path.read_bytes() and call() is not None
    return first


def test_a_damaged_mesh_is_rebuilt(tmp_cache):
    """Independent route (the mesh gmsh makes from nothing): a mesh entry truncated to a
    third of its bytes, garbage, empty or another file: the same mesh, one warning (a
    truncated mesh once ended ``skfsi rigid`` in a ``BadZipFile`` traceback)."""
    from skfsi.mesh import MeshParams, build_mesh

    _rebuilt(lambda: build_mesh(MeshParams(0.35, h=0.3)), "meshes",
             lambda a, b: np.array_equal(a.mesh.doflocs, b.mesh.doflocs)
             and np.array_equal(a.mesh.t, b.mesh.t))


def test_a_damaged_mesh_does_not_end_the_command_in_a_traceback(tmp_cache, capsys):
    """Consistency check: ``skfsi rigid --json`` on a truncated mesh entry: the answer, and
    one ``skfsi: warning:`` line."""
    from skfsi.cli import main

    assert main(["rigid", "--alpha", "0.35", "--h", "0.3", "--json"]) == 0
    first = json.loads(capsys.readouterr().out)
    (path,) = entries()["meshes"]
    path.write_bytes(path.read_bytes()[: path.stat().st_size // 3])
    assert main(["rigid", "--alpha", "0.35", "--h", "0.3", "--json"]) == 0
    out, err = capsys.readouterr()
    assert json.loads(out)["K"] == first["K"]
    assert err.count("skfsi: warning:") == 1 and "could not be read" in err


def test_damaged_second_order_coefficients_are_rebuilt(tmp_cache):
    """Independent route (the solve): a damaged second-order entry gives the same
    coefficients, solved again."""
    from skfsi.levels.perturbation import coefficients

    _rebuilt(lambda: coefficients(0.4, 0.3), "second-order",
             lambda a, b: np.array_equal(a.V2_coefficients, b.V2_coefficients))


def test_a_damaged_ale_leading_order_is_solved_again(tmp_cache):
    """Independent route (the solves): a damaged leading order of the ALE level gives the
    same ``V0`` and surface, solved again; a warm march reads it and answers the same."""
    from skfsi.fsi.level import _leading_order
    from skfsi.mesh.params import MeshParams
    from skfsi.mesh.tube import build_mesh

    tube = build_mesh(MeshParams(0.4, h=0.3, layered=True))
    _rebuilt(lambda: _leading_order(0.4, 1.0, 1.0, tube, 0.5), "leading-order",
             lambda a, b: a[0] == b[0] and all(np.array_equal(x, y)
                                               for x, y in zip(a[1:], b[1:], strict=True)))


def test_a_damaged_ale_table_is_rebuilt(tmp_cache):
    """Independent route (the march): a damaged ALE table of the inverse problem is marched
    again to the same states."""
    from skfsi.questions.inverse import ale_table

    _rebuilt(lambda: ale_table(0.4, 0.0, 1.0, h=0.3, eps_max=0.01), "ale-tables",
             lambda a, b: np.array_equal(a["V"], b["V"]))


def test_a_damaged_sweep_point_is_solved_again(tmp_cache):
    """Independent route (the solve): a damaged sweep point, or one of other inputs, is
    solved again to the same row."""
    from skfsi.questions.sweeps import grid, sweep

    def rows():
        return sweep(grid("rigid", [0.4], eps=[0.1], h=0.3), workers=1)

    def same(a, b):
        return [{k: v for k, v in r.items() if k != "seconds"} for r in a] == \
            [{k: v for k, v in r.items() if k != "seconds"} for r in b]

    first = rows()
    (path,) = entries()["points"]
    path.write_text(json.dumps({**first[0], "alpha": 0.5}))     # another point's row
    with pytest.warns(CacheWarning, match="could not be read"):
        assert same(rows(), first)
    _rebuilt(rows, "points", same)


def test_a_damaged_map_point_is_marched_again(tmp_cache):
    """Independent route (the march): a damaged stability-map point is marched again to the
    same point."""
    from skfsi.questions.reach import march_point

    def point():
        return march_point(0.4, "poiseuille", "arclength", h=0.3, check=False)

    _rebuilt(point, "map-points", lambda a, b: a.eps_reached == b.eps_reached)


def test_a_table_built_on_first_use_is_rebuilt_when_damaged(tmp_cache, monkeypatch):
    """Consistency check: the look-up table built into the cache when no shipped table is
    there is built again when its entry is damaged (here a stand-in table, written as the
    real one is)."""
    from skfsi.cytometry import build, table

    shipped = table.read_table(table.DEFAULT_TABLE)
    monkeypatch.setattr(build, "DEFAULT_TABLE", tmp_cache / "none.txt")
    def lut(channel, progress=False):
        assert channel == shipped.channel               # the shipped table's own setting
        return shipped

    monkeypatch.setattr(build, "lut", lut)
    _rebuilt(build.default_table, "tables", lambda a, b: np.array_equal(a.area, b.area))


def test_get_or_compute_serves_an_entry_only_when_it_is_accepted(tmp_cache):
    """Consistency check: an entry that reads but does not serve the request (``accept``
    false) is computed again, without a warning; ``use_cache=False`` neither reads nor
    writes."""
    path = cache.entry("points", "x.json")
    read, write = (lambda p: json.loads(p.read_text()),
                   lambda p, v: cache.store(p, text=json.dumps(v)))
    assert get_or_compute(path, lambda: 1, read, write) == 1
    assert get_or_compute(path, lambda: 2, read, write) == 1
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert get_or_compute(path, lambda: 3, read, write, accept=lambda v: v > 1) == 3
    assert get_or_compute(path, lambda: 4, read, write, use_cache=False) == 4
    assert read(path) == 3


def test_clear_empties_one_kind_or_all(tmp_cache):
    """Consistency check: ``clear_cache(kind)`` removes that kind's entries only."""
    for kind in ("points", "meshes"):
        cache.store(cache.entry(kind, "a.json"), text="{}")
    assert cache.clear_cache("points") == 1
    assert [len(v) for k, v in entries().items() if v] == [1]
    with pytest.raises(ValueError, match="kind"):
        cache.clear_cache("nonsense")
    assert cache.clear_cache() == 1 and not any(entries().values())
