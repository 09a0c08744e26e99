"""Sphinx configuration of skfsi's documentation (``python -m sphinx -W docs docs/_build``).

MyST Markdown for the pages (the guide is Markdown), myst-nb for the notebook (executed at
build time), autodoc with numpydoc for the API reference, sphinx-argparse for the command
line. No extension fetches anything: the build needs no network.
"""

from pathlib import Path

import skfsi

project = "skfsi"
author = "the skfsi developers"
copyright = "2026, the skfsi developers"
release = version = skfsi.__version__

extensions = ["myst_nb", "sphinx.ext.autodoc", "numpydoc", "sphinxarg.ext"]
source_suffix = {".md": "myst-nb", ".ipynb": "myst-nb"}
exclude_patterns = ["_build", "**.ipynb_checkpoints"]
myst_enable_extensions = ["dollarmath"]
myst_heading_anchors = 3
nb_execution_mode = "force"
nb_execution_timeout = 600
nb_execution_raise_on_error = True
nb_execution_in_temp = True

autodoc_member_order = "bysource"
autodoc_typehints = "none"
numpydoc_show_class_members = False
numpydoc_class_members_toctree = False
numpydoc_xref_param_type = False

html_theme = "furo"
html_title = f"skfsi {release}"

HERE = Path(__file__).parent


def _api_page() -> None:
    """``api.md``: every name of the public namespace (``skfsi.__all__``), from its
    docstring; written at build time, so the reference cannot fall behind the package."""
    import inspect

    lines = ["# API reference", "", "The public namespace, `skfsi.__all__`. Each result "
             "type has `summary()`, `save(path)` and `load(path)`.", ""]
    for name in skfsi.__all__:
        obj = getattr(skfsi, name)
        if inspect.ismodule(obj):
            directive = f"automodule:: {obj.__name__}"
        elif inspect.isclass(obj):
            directive = f"autoclass:: skfsi.{name}"
        elif callable(obj):
            directive = f"autofunction:: skfsi.{name}"
        else:
            continue
        lines += ["```{eval-rst}", f".. {directive}", "```", ""]
    (HERE / "_generated").mkdir(exist_ok=True)
    (HERE / "_generated" / "api.md").write_text("\n".join(lines))


_api_page()


def _architecture_figure() -> None:
    """``_generated/architecture.png``: the package's units (subpackages and top-level
    modules) on their layers, each arrow an import the code makes (module tops and function
    bodies alike; an arrow implied by a chain of others left out), drawn at build time from
    the code itself."""
    import ast

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    root = Path(skfsi.__file__).parent
    units = sorted({p.stem if p.is_file() else p.name for p in root.iterdir()
                    if (p.suffix == ".py" and p.stem != "__init__")
                    or (p.is_dir() and (p / "__init__.py").exists() and p.name != "data")})
    edges = set()
    for path in root.rglob("*.py"):
        parts = path.relative_to(root.parent).with_suffix("").parts
        if len(parts) < 2 or parts[1] not in units:
            continue
        for node in ast.walk(ast.parse(path.read_text())):
            names = []
            if isinstance(node, ast.ImportFrom) and (node.module or "").startswith("skfsi."):
                names = [node.module]
            elif isinstance(node, ast.Import):
                names = [a.name for a in node.names if a.name.startswith("skfsi.")]
            for name in names:
                other = name.split(".")[1]
                if other in units and other != parts[1]:
                    edges.add((parts[1], other))
    level = {}

    def depth(u):
        if u not in level:
            level[u] = 1 + max((depth(v) for a, v in edges if a == u), default=-1)
        return level[u]

    for u in units:
        depth(u)

    def reaches(a, b, skip):
        todo, seen = [a], set()
        while todo:
            x = todo.pop()
            for s, t in edges:
                if s == x and (s, t) != skip and t not in seen:
                    if t == b:
                        return True
                    seen.add(t)
                    todo.append(t)
        return False

    shown = [e for e in edges if not reaches(*e, skip=e)]
    rows = {}
    for u in units:
        rows.setdefault(level[u], []).append(u)
    pos = {}
    for k, names in rows.items():
        for i, u in enumerate(sorted(names)):
            pos[u] = ((i + 1) / (len(names) + 1), k)
    fig, ax = plt.subplots(figsize=(11, 7.5))
    for a, b in shown:
        (x0, y0), (x1, y1) = pos[a], pos[b]
        ax.annotate("", xy=(x1, y1 + 0.18), xytext=(x0, y0 - 0.18),
                    arrowprops=dict(arrowstyle="-|>", color="0.55", lw=0.9, shrinkA=0,
                                    shrinkB=0, connectionstyle="arc3,rad=0.06"))
    for u, (x, y) in pos.items():
        ax.text(x, y, u + ("/" if (root / u).is_dir() else ".py"), ha="center", va="center",
                fontsize=11, bbox=dict(boxstyle="round,pad=0.35", fc="#dbe7f3", ec="#5b7fa6"))
    ax.set_xlim(0, 1)
    ax.set_ylim(-0.6, max(rows) + 0.6)
    ax.axis("off")
    ax.set_title("skfsi: each arrow an import, from the higher layer to the lower", fontsize=12)
    fig.tight_layout()
    (HERE / "_generated").mkdir(exist_ok=True)
    fig.savefig(HERE / "_generated" / "architecture.png", dpi=150)
    plt.close(fig)


_architecture_figure()
