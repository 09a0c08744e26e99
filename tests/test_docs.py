"""The documentation's pointers and notation: what Sphinx's own warnings do not check
(the build runs with ``-W``, so a broken internal link already fails it)."""

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).parents[1]
DOCS = ROOT / "docs"
PAGES = sorted(DOCS.glob("*.md")) + [ROOT / "README.md", ROOT / "benchmarks" / "README.md"]
NOTEBOOK = DOCS / "walkthrough.ipynb"
#: The docstrings; the series subpackage states its own notation, the paper's (its module
#: docstring maps it to the model page's).
SOURCES = sorted(p for p in (ROOT / "skfsi").rglob("*.py") if "series" not in p.parts)


def _text(path: Path) -> str:
    return path.read_text(encoding="utf-8")


def _headings(path: Path) -> set[str]:
    """The page's headings and its paragraphs' bold leads (``**Title.**``), as written."""
    text = _text(path)
    heads = {m.group(1).strip() for m in re.finditer(r"^#+\s+(.+)$", text, re.M)}
    heads |= {m.group(1).strip().rstrip(".") for m in re.finditer(r"^\*\*([^*]+)\*\*", text,
                                                                    re.M)}
    return heads


def _quoted_sections():
    """Every ``(page.md, "Section")`` quoted in a page, the notebook or a docstring."""
    pattern = re.compile(r"([\w/.-]+\.md)[`']*,\s*\"([^\"]+)\"")
    for path in [*PAGES, NOTEBOOK, *SOURCES]:
        for m in pattern.finditer(_text(path)):
            yield path, m.group(1), " ".join(re.sub(r"\n\s*(#:)?", " ", m.group(2)).split())


def test_quoted_section_names_resolve():
    """Consistency check: every section quoted by name beside its page (``docs/model.md,
    "Notation"``) is a heading of that page (the pages were once full of names of
    sections that had moved or never existed)."""
    found = list(_quoted_sections())
    assert found, "no quoted section found: the pattern is broken"
    missing = []
    for where, page, section in found:
        target = DOCS / Path(page).name if not (ROOT / page).is_file() else ROOT / page
        if not target.is_file() or section.strip() not in _headings(target):
            missing.append(f"{where.relative_to(ROOT)}: {page}, {section!r}")
    assert not missing, "\n".join(missing)


@pytest.mark.parametrize("path", [*PAGES, NOTEBOOK], ids=lambda p: p.name)
def test_no_issue_numbers_and_no_vague_pointers(path):
    """Consistency check: a page names no issue (the tracker is not the reader's), and
    points with a link, not with "above" or "below" (which point nowhere once a page is
    reorganised)."""
    text = _text(path)
    assert not re.search(r"\bissues? #?\d+", text, re.I), "an issue number"
    vague = re.findall(r"\((?:see )?(?:above|below)\)|\btables? (?:above|below)\b|"
                       r"\bfigures? (?:above|below)\b|\bsee (?:above|below)\b", text, re.I)
    assert not vague, vague


def _notation() -> dict[str, str]:
    """The symbol table of the model page: the symbol cell's names to the meaning cell."""
    text = _text(DOCS / "model.md")
    table = text[text.index("## Notation"):text.index("## Scalings and frames")]
    rows = {}
    for line in table.splitlines():
        cells = [c.strip() for c in re.split(r"\s\|\s", line.strip().strip("|"))]
        if len(cells) != 2 or set(cells[0]) <= {"-"} or cells[0] == "symbol":
            continue
        for sym in re.findall(r"`([^`]+)`", cells[0]):
            rows[sym] = cells[1]
    return rows


#: The formulas the symbol table gives (each must be in its row), and the definitions no
#: page may give the same symbol.
DEFINED = {"alpha": "a0 / rho0", "eps": "mu_f U_c / (mu_s rho0)",
           "delta": "(1 - alpha) / alpha", "s0": "eps max|u0| / alpha", "V_hat": "D / K",
           "tau": "e_R . sigma0 e_theta", "lambda": "2 nu / (1 - 2 nu)"}

#: Other meanings these symbols once had on some page (the table gives them one).
OTHER_MEANINGS = {
    "lambda": r"Fourier[^.]{0,60}`lambda`|`lambda`[^.]{0,60}(?:Fourier|Bessel)",
    "delta": r"inflat\w*[^.]{0,40}`1 \+ delta`|`1 \+ delta`[^.]{0,40}inflat",
    "tau (the shear traction)": r"sigma_f,rtheta",
    "K (the wall factor)": r"`K[01]`",
    "D (the wall factor)": r"`D_n`",
    "rho0 (the tube's radius)": r"`R = 1\.094|`R = w / 2`",
    "mu_f (the viscosity)": r"`eta U_c|eta Q /",
}


def test_the_symbol_table_is_the_one_notation():
    """Consistency check: the model page's symbol table defines each symbol once, with the
    formula the pages use; no page, docstring or notebook cell defines one of its symbols
    by another formula (a backticked ``sym = formula``), and the meanings the symbols once
    had elsewhere are gone."""
    table = _notation()
    assert {"z", "r", "R", "theta", "alpha", "eps", "f", "V", "D", "K", "u0", "u1", "tau",
            "delta", "s0", "mu_f", "mu_s", "rho0"} <= set(table)
    assert "sqrt(z^2 + r^2)" in table["R"] and "3 mu_s" in table["E"]
    for sym, rhs in DEFINED.items():
        assert rhs in table[sym], (sym, table[sym])
    clashes = []
    for path in [*PAGES, NOTEBOOK, *SOURCES]:
        text = _text(path)
        for sym, rhs in DEFINED.items():
            for m in re.finditer(rf"`{re.escape(sym)} = ([^`]+)`", text):
                given = " ".join(m.group(1).split())
                formula = re.search(r"[-+*/^(]", given) and not re.match(r"[-\d.]", given)
                if formula and not given.replace(" ", "").startswith(rhs.replace(" ", "")):
                    clashes.append(f"{path.relative_to(ROOT)}: `{sym} = {given}`")
        for what, pattern in OTHER_MEANINGS.items():
            if re.search(pattern, text):
                clashes.append(f"{path.relative_to(ROOT)}: {what} used otherwise")
    assert not clashes, "\n".join(clashes)
