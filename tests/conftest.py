import pytest


@pytest.fixture(autouse=True, scope="session")
def _mesh_cache(tmp_path_factory):
    """Keep test meshes out of the user's cache (``~/.cache/skfsi/meshes``)."""
    mp = pytest.MonkeyPatch()
    mp.setenv("SKFSI_MESH_DIR", str(tmp_path_factory.mktemp("meshes")))
    yield
    mp.undo()
