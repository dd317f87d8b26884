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
            "Differential mode", "dw"]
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
