import ast
import os

import pytest


@pytest.fixture(autouse=True, scope="session")
def _mesh_cache(tmp_path_factory):
    """Keep test meshes out of the user's cache (``~/.cache/skfsi/meshes``): one cache for
    the run, shared by its xdist workers (writes are atomic), so that no mesh, ALE table or
    second-order coefficient is computed once per worker."""
    base = tmp_path_factory.getbasetemp()
    folder = (base.parent if "PYTEST_XDIST_WORKER" in os.environ else base) / "meshes"
    folder.mkdir(exist_ok=True)
    mp = pytest.MonkeyPatch()
    mp.setenv("SKFSI_MESH_DIR", str(folder))
    yield
    mp.undo()


def _modules_imported(paths) -> set:
    """The modules that the Python files ``paths`` import (at their tops or inside
    functions)."""
    imported = set()
    for path in paths:
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom):
                imported.add(node.module or "")
            elif isinstance(node, ast.Import):
                imported.update(a.name for a in node.names)
    return imported


@pytest.fixture
def modules_imported():
    """:func:`_modules_imported`: what a set of modules imports."""
    return _modules_imported
