"""The glossary in 00_start_here: every term the notebooks need, and no link that points nowhere."""

import json
import pathlib
import re

import pytest

NOTEBOOKS = pathlib.Path(__file__).resolve().parent.parent / "notebooks"
GLOSSARY = "00_start_here.ipynb"
# Issue 13's list, as headings: JupyterLab's anchor is the heading text with spaces -> '-'.
REQUIRED = ["Pseudoinverse", "Least squares", "DARE", "Jordan block", "Quadratic form", "A-posteriori",
            "Joseph form", "Spectral density", "Deadbeat", "LP feasibility", "Bang-bang", "Common mode",
            "Differential mode", "dw",
            # issue 22's list
            "Rank", "Pole", "Matrix exponential", "Stabilizable", "Band limit", "Profiled reference",
            "Latency compensation", "RMSE", "Desaturation", "Input error", "Discretization"]
LINK = re.compile(r"\]\((?:\./)?" + re.escape(GLOSSARY) + r"#([^)\s]+)\)")


def markdown(path):
    cells = json.loads(path.read_text(encoding="utf-8"))["cells"]
    return ["".join(c["source"]) for c in cells if c["cell_type"] == "markdown"]


def anchors():
    headings = [line[4:].strip() for text in markdown(NOTEBOOKS / GLOSSARY)
                for line in text.splitlines() if line.startswith("### ")]
    return {h.replace(" ", "-") for h in headings}


def test_every_listed_term_has_an_entry():
    missing = [term for term in REQUIRED if term.replace(" ", "-") not in anchors()]
    assert not missing, f"no '### term' heading in {GLOSSARY} for {missing}"


def test_every_entry_says_something():
    for text in markdown(NOTEBOOKS / GLOSSARY):
        if text.startswith("### "):
            body = text.split("\n", 1)[1] if "\n" in text else ""
            assert len(body.split()) >= 12, f"glossary entry too short: {text[:40]!r}"


@pytest.mark.parametrize("path", sorted(NOTEBOOKS.glob("*.ipynb")), ids=lambda p: p.stem)
def test_glossary_links_point_at_a_heading(path):
    targets = anchors()
    broken = [a for text in markdown(path) for a in LINK.findall(text) if a not in targets]
    assert not broken, f"{path.name} links to glossary entries that do not exist: {broken}"


def test_the_link_pattern_finds_links():
    # The test above cannot pass vacuously: the pattern matches the convention's own example.
    assert LINK.findall("[pseudoinverse](00_start_here.ipynb#Pseudoinverse)") == ["Pseudoinverse"]
    assert len([a for text in markdown(NOTEBOOKS / GLOSSARY) for a in LINK.findall(text)]) >= 5


# First use: how each entry's name is written in the prose (words joined by spaces or hyphens, plurals).
FORMS = {"Bryson rule": r"Bryson'?s?[\s-]+rule", "Van Loan method": r"Van[\s-]+Loan", "dw": r"dw",
         "Spectral density": r"spectral[\s-]+densit(?:y|ies)"}
def glossary_terms():
    cells = markdown(NOTEBOOKS / GLOSSARY)
    start = next(i for i, text in enumerate(cells) if text.startswith("## Glossary"))
    return [text.splitlines()[0][4:].strip() for text in cells[start:] if text.startswith("### ")]


def prose(text):
    """What a reader reads as words: no maths, no code, no link targets."""
    text = re.sub(r"\$\$.*?\$\$|\$[^$]*\$|`[^`]*`", " ", text, flags=re.S)
    return re.sub(r"\]\([^)]*\)", "]", text)


def first_use(term):
    """(notebook, cell id, markdown) of the first markdown cell in notebooks 01-09 that uses the term."""
    words = FORMS.get(term, r"[\s-]+".join(re.escape(w) for w in re.split(r"[\s-]", term)) + r"(?:s|es)?")
    pattern = re.compile(r"(?<![\w-])" + words + r"(?![\w-])", re.I)
    for path in sorted(NOTEBOOKS.glob("0[1-9]_*.ipynb")):
        for cell in json.loads(path.read_text(encoding="utf-8"))["cells"]:
            text = "".join(cell["source"])
            if cell["cell_type"] == "markdown" and pattern.search(prose(text)):
                return path.stem[:2], cell["id"], text
    return None


@pytest.mark.parametrize("term", glossary_terms())
def test_each_term_is_linked_where_it_is_first_used(term):
    found = first_use(term)
    if found is None:
        pytest.skip(f"{term!r} is not used in notebooks 01-09")
    notebook, cell_id, text = found
    link = f"{GLOSSARY}#{term.replace(' ', '-')})"
    assert link in text, f"{term!r} is first used in {notebook} cell {cell_id}, without a link"


def test_first_use_finds_plurals_hyphens_and_skips_maths():
    assert first_use("Eigenvalue")[:2] == ("02", "02-09")        # "eigenvalues"
    assert first_use("Settling time")[0] == "04"
    assert first_use("Rank")[:2] == ("02", "02-00")              # "ranks"
    assert prose("$dw$ and `rank` [x](00_start_here.ipynb#Rank)").split() == ["and", "[x]"]
