"""The public namespace: ``skfsi.__all__`` and each module's ``__all__``."""

import ast
import importlib
import inspect
import pkgutil
from pathlib import Path

import pytest

import skfsi
import skfsi.studies

ROOT = Path(__file__).resolve().parents[1]
#: Every module of the package (``__main__`` aside: running it is the command line).
MODULES = sorted(m.name for m in pkgutil.walk_packages(skfsi.__path__, "skfsi.")
                 if not m.name.endswith("__main__"))


def test_every_public_name_exists_and_is_documented():
    """Consistency check: each name of ``skfsi.__all__``, and each name of the public
    modules in it (``skfsi.reflections``, ``skfsi.contour``, ...), resolves and carries a
    docstring (the API reference is made of them); the level functions are the functions,
    not the same-named modules."""
    for name in skfsi.__all__:
        obj = getattr(skfsi, name)
        assert name == "__version__" or obj.__doc__, name
        if inspect.ismodule(obj):
            for entry in obj.__all__:
                member = getattr(obj, entry)
                if callable(member):
                    assert (inspect.getdoc(member) or "").strip(), (name, entry)
    for name in ("ale", "compare", "predict", "fit", "sweep", "second_order"):
        assert callable(getattr(skfsi, name)), name


def test_every_module_lists_its_names_and_defines_them():
    """Consistency check: every module has ``__all__``; each entry is defined there and each
    public function or class it defines is listed."""
    for name in MODULES:
        mod = importlib.import_module(name)
        assert hasattr(mod, "__all__"), name
        for entry in mod.__all__:
            assert hasattr(mod, entry), (name, entry)
        tree = ast.parse(Path(mod.__file__).read_text())
        own = {n.name for n in tree.body if isinstance(n, (ast.FunctionDef, ast.ClassDef))
               and not n.name.startswith("_")}
        assert own <= set(mod.__all__), (name, own - set(mod.__all__))


def test_the_notebook_and_readme_import_only_public_names():
    """Consistency check: the walkthrough and the README import from ``skfsi`` itself or its
    public modules (``skfsi.plotting``, ``skfsi.post``, ``skfsi.reflections``) only."""
    import nbformat

    nb = nbformat.read(ROOT / "docs" / "walkthrough.ipynb", as_version=4)
    code = [c.source for c in nb.cells if c.cell_type == "code"]
    readme = (ROOT / "README.md").read_text().split("```")
    code += [block.removeprefix("python\n") for block in readme[1::2]
             if block.startswith("python\n")]
    public_modules = {"skfsi", "skfsi.plotting", "skfsi.post", "skfsi.reflections"}
    for src in code:
        for node in ast.walk(ast.parse(src)):
            if isinstance(node, ast.ImportFrom) and node.module.startswith("skfsi"):
                assert node.module in public_modules, node.module
                if node.module == "skfsi":
                    assert {a.name for a in node.names} <= set(skfsi.__all__)


def _documented(obj) -> set[str]:
    """The names a numpydoc docstring's ``Parameters`` and ``Attributes`` sections give,
    over the class and its bases for a class (names may be grouped, ``h, L``)."""
    from numpydoc.docscrape import NumpyDocString

    owners = [k for k in obj.__mro__ if k is not object] if inspect.isclass(obj) else [obj]
    return {n.strip() for k in owners if k.__doc__
            for section in ("Parameters", "Attributes")
            for p in NumpyDocString(inspect.getdoc(k))[section] for n in p.name.split(",")}


def test_every_name_of_the_namespace_documents_its_parameters():
    """Consistency check: each function of ``skfsi.__all__`` and of the public modules in
    it (``skfsi.reflections``, ``skfsi.post``, ``skfsi.contour``, ``skfsi.cytometry``,
    ``skfsi.plotting``) names every parameter of its signature in its numpydoc
    ``Parameters`` section, and each dataclass every field in its ``Attributes`` (or a
    base class's: ``version`` is :class:`skfsi.results.Result`'s): the API reference's
    tables; the short ones carry examples, run as doctests (below)."""
    import dataclasses

    names = [(name, getattr(skfsi, name)) for name in skfsi.__all__]
    names += [(f"{obj.__name__}.{entry}", getattr(obj, entry)) for _, obj in list(names)
              if inspect.ismodule(obj) for entry in obj.__all__]
    checked = 0
    for name, obj in names:
        if inspect.isfunction(obj):
            wanted = {n for n, p in inspect.signature(obj).parameters.items()
                      if p.kind not in (p.VAR_POSITIONAL, p.VAR_KEYWORD)}
        elif inspect.isclass(obj) and dataclasses.is_dataclass(obj):
            wanted = {f.name for f in dataclasses.fields(obj) if not f.name.startswith("_")}
        else:
            continue
        checked += 1
        assert wanted <= _documented(obj), (name, sorted(wanted - _documented(obj)))
    assert checked > 80


def test_the_docstring_examples_run():
    """Independent route (the examples' printed values, worked out by hand: a circle's area
    ``pi / 4``, ``2 Q / (pi R^2)``, ``J_2 = (1 - mu^2) / 2``): every module's doctests pass,
    and there are some."""
    import doctest

    attempted = 0
    for name in MODULES:
        result = doctest.testmod(importlib.import_module(name),
                                 optionflags=doctest.NORMALIZE_WHITESPACE)
        assert result.failed == 0, name
        attempted += result.attempted
    assert attempted >= 8


def _readme_python() -> list[str]:
    blocks = (ROOT / "README.md").read_text().split("```")
    return [b.removeprefix("python\n") for b in blocks[1::2] if b.startswith("python\n")]


def test_the_readme_is_a_front_page():
    """Consistency check: the README stays under 200 lines, opens with the install-and-run
    and the test commands (the ones CI runs), and names no file outside the repository."""
    text = (ROOT / "README.md").read_text()
    assert len(text.splitlines()) < 200
    commands = [b.strip() for b in text.split("```")[1::2]][:2]
    assert commands == ["pip install . && skfsi compare --alpha 0.6 --eps 0.2",
                        'pip install ".[test]" && python -m pytest -q']
    assert 'pip install ".[test]" && python -m pytest -q' in (ROOT / ".ci" / "run").read_text()
    assert "MODEL.md" not in text and "reference folder" not in text
    assert _readme_python()


@pytest.mark.slow
def test_the_readmes_examples_run():
    """Consistency check: the README's example of every level runs as written (27 s)."""
    for src in _readme_python():
        exec(compile(src, "README.md", "exec"), {})


def test_every_test_says_what_it_checks_against():
    """Consistency check of the suite: each test's docstring opens with ``Independent route``
    (a closed form, published numbers, another level or method, an observed order) or
    ``Consistency check`` (the code agreeing with itself: knobs that should not matter,
    round trips, refusals)."""
    for path in sorted((ROOT / "tests").glob("test_*.py")):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.FunctionDef) and node.name.startswith("test_"):
                doc = ast.get_docstring(node) or ""
                assert doc.startswith(("Independent route", "Consistency check")), \
                    f"{path.name}::{node.name}"


def test_the_distribution_carries_every_subpackage():
    """Consistency check of the packaging: ``pyproject.toml`` has setuptools find the
    packages, and what it finds is every folder of ``skfsi`` (an explicit list once missed
    the series' and the second order's packages: the tests, run from the source tree,
    passed, while an installed ``skfsi`` could not import them)."""
    import tomllib

    from setuptools import find_namespace_packages

    config = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]
    assert set(config["packages"]) == {"find"}, "list no packages by hand"
    found = set(find_namespace_packages(where=str(ROOT), **config["packages"]["find"]))
    folders = {".".join(p.relative_to(ROOT).parts) for p in [ROOT / "skfsi",
               *(ROOT / "skfsi").rglob("*")] if p.is_dir() and p.name != "__pycache__"}
    assert found == folders, found ^ folders
