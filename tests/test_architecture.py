"""The package's architecture (docs/architecture.md) as the code has it: its folders are
layers, and every import, at a module's top or inside a function, runs from a layer to
the same or a lower one."""

import ast
from pathlib import Path

import skfsi

ROOT = Path(skfsi.__file__).parent

#: The layers, lowest first: a unit (a subpackage or a top-level module) imports only from
#: its own layer and those below it.
LAYERS = [("checks", "parallel", "reference", "linalg", "contour", "units", "cache", "results",
           "rheology"),
          ("mesh", "continuation"), ("fem",), ("levels",), ("fsi",), ("registry",),
          ("questions",), ("cytometry", "plotting"), ("studies",), ("cli",)]
LAYER = {name: i for i, names in enumerate(LAYERS) for name in names}


def _unit(module: str) -> str | None:
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else None


def _imports(path: Path):
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom) and node.module and node.module.startswith("skfsi"):
            if node.module == "skfsi":
                yield from (f"skfsi.{a.name}" for a in node.names)
            else:
                yield node.module
        elif isinstance(node, ast.Import):
            yield from (a.name for a in node.names if a.name.startswith("skfsi"))


def test_every_unit_has_a_layer_and_imports_flow_down():
    """Consistency check: each subpackage and top-level module of ``skfsi`` is in one of
    :data:`LAYERS`, and no import of any module (lazy ones included) reaches a higher
    layer."""
    units = {p.stem if p.is_file() else p.name for p in ROOT.iterdir()
             if (p.suffix == ".py" and p.stem != "__init__")
             or (p.is_dir() and (p / "__init__.py").exists())}
    assert units - {"data"} == set(LAYER), units ^ set(LAYER)
    upward = []
    for path in ROOT.rglob("*.py"):
        me = _unit(".".join(path.relative_to(ROOT.parent).with_suffix("").parts))
        if me is None or me == "__init__":
            continue
        upward += [(path.name, other) for other in map(_unit, _imports(path))
                   if other in LAYER and LAYER[other] > LAYER[me]]
    assert not upward, upward


def test_no_module_is_named_like_a_public_function_or_class():
    """Consistency check: no module or package of ``skfsi`` shares its name with a public
    function or class of the package (``skfsi.ale`` is the function, and nothing else)."""
    import importlib
    import inspect
    import pkgutil

    modules = [m.name for m in pkgutil.walk_packages(skfsi.__path__, "skfsi.")
               if not m.name.endswith("__main__")]
    public = set()
    for name in modules:
        mod = importlib.import_module(name)
        public |= {n for n in getattr(mod, "__all__", ())
                   if inspect.isfunction(getattr(mod, n)) or inspect.isclass(getattr(mod, n))}
    assert not {m.rsplit(".", 1)[1] for m in modules} & public


def test_no_module_is_over_700_lines():
    """Consistency check: every module reads in one sitting (about 700 lines at most)."""
    long = {p.relative_to(ROOT).as_posix(): n for p in ROOT.rglob("*.py")
            if (n := len(p.read_text().splitlines())) > 700}
    assert not long, long


def test_no_two_modules_import_each_other_round_a_circle():
    """Consistency check: the modules' imports (lazy ones included, a package's
    ``__init__`` aside: it gathers its modules' names) form no circle, inside a layer
    either; ``cytometry/table.py`` once built the shipped table with ``build.lut`` while
    ``build.py`` read the table's moduli through ``modulus.py``, which reads ``table.py``."""
    modules = {".".join(p.relative_to(ROOT.parent).with_suffix("").parts): p
               for p in ROOT.rglob("*.py") if p.stem != "__init__"}
    graph = {m: {o for o in _imports(p) if o in modules and o != m}
             for m, p in modules.items()}
    state, circle = {}, []

    def visit(m, stack):
        state[m] = "open"
        for o in sorted(graph[m]):
            if state.get(o) == "open":
                circle.append(stack[stack.index(o):] + [o])
            elif o not in state:
                visit(o, stack + [o])
        state[m] = "done"

    for m in sorted(graph):
        if m not in state:
            visit(m, [m])
    assert not circle, circle
