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
            "Latency compensation", "RMSE", "Desaturation", "Input error", "Discretization",
            # issue 28's list
            "Monte Carlo", "Saturation", "Natural motion", "Open and closed loop", "Nominal",
            "Resistance and torque constant", "R squared", "Central difference", "sinh", "Newton step",
            # issue 28's leftovers
            "CAN status frame", "Gain margin",
            # the student walkthrough review
            "Damping ratio", "Geometric mean", "Duty cycle", "Delay line", "4x decoding", "Filter form"]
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
FORMS = {"Bryson rule": r"Bryson'?s?[\s-]+rule", "Van Loan method": r"Van[\s-]+Loan",
         "Spectral density": r"spectral[\s-]+densit(?:y|ies)",
         "LP feasibility": r"LP[\s-]+feasibility|LPs?|linear[\s-]+programs?",
         "RMSE": r"RMSE|RMS[\s-]+errors?|root[\s-]+mean[\s-]+square(?:[\s-]+errors?)?",
         "Saturation": r"saturat(?:ion|es|ed|ing|e)",
         "Open and closed loop": r"open[\s-]+(?:and[\s-]+closed[\s-]+)?loops?|closed[\s-]+loops?",
         "Natural motion": r"natural[\s-]+motions?|eigenmodes?|eigen[\s-]+modes?",
         "Damping ratio": r"damping[\s-]+ratios?|(?:lightly|heavily|critically)[\s-]+damped",
         "4x decoding": r"4x[\s-]+decod(?:ing|ed)"}
# Symbols, read in the maths and code too (case matters: r^2 in m r^2 is not R^2).
SYMBOLS = {"dw": r"(?<![\w-])dw(?![\w-])", "R squared": r"R\^2|R²|R\^\{2\}|(?i:R[\s-]+squared)",
           "sinh": r"(?<![A-Za-z])sinh(?![A-Za-z])",
           "Resistance and torque constant": r"R\s*/\s*K_t|K_t|(?i:torque[\s-]+constants?)"}


def glossary_terms():
    cells = markdown(NOTEBOOKS / GLOSSARY)
    start = next(i for i, text in enumerate(cells) if text.startswith("## Glossary"))
    return [text.splitlines()[0][4:].strip() for text in cells[start:] if text.startswith("### ")]


def prose(text):
    """What a reader reads as words: no maths, no code, no link targets."""
    text = re.sub(r"\$\$.*?\$\$|\$[^$]*\$|`[^`]*`", " ", text, flags=re.S)
    return re.sub(r"\]\([^)]*\)", "]", text)


def reading_order():
    """(notebook, cell) of every markdown cell a student reads, in order: 00 up to its glossary, then 01, 02, ..."""
    for path in sorted(NOTEBOOKS.glob("[0-9][0-9]_*.ipynb")):
        for cell in json.loads(path.read_text(encoding="utf-8"))["cells"]:
            if cell["cell_type"] != "markdown":
                continue
            if path.name == GLOSSARY and "".join(cell["source"]).startswith("## Glossary"):
                break
            yield path.stem[:2], cell


def first_use(term):
    """(notebook, cell id, markdown) of the first markdown cell in any notebook that uses the term."""
    if term in SYMBOLS:
        pattern, read = re.compile(SYMBOLS[term]), lambda text: re.sub(r"\]\([^)]*\)", "]", text)
    else:
        words = FORMS.get(term, r"[\s-]+".join(re.escape(w) for w in re.split(r"[\s-]", term)) + r"(?:s|es)?")
        pattern, read = re.compile(r"(?<![\w-])(?:" + words + r")(?![\w-])", re.I), prose
    for notebook, cell in reading_order():
        text = "".join(cell["source"])
        if pattern.search(read(text)):
            return notebook, cell["id"], text
    return None


@pytest.mark.parametrize("term", glossary_terms())
def test_each_term_is_linked_where_it_is_first_used(term):
    found = first_use(term)
    if found is None:
        pytest.skip(f"{term!r} is not used in any notebook")
    notebook, cell_id, text = found
    link = f"{GLOSSARY}#{term.replace(' ', '-')})"
    assert link in text, f"{term!r} is first used in {notebook} cell {cell_id}, without a link"


def test_first_use_finds_plurals_hyphens_and_skips_maths():
    assert first_use("Eigenvalue")[:2] == ("02", "02-09")        # "eigenvalues"
    assert first_use("Settling time")[0] == "04"
    assert first_use("Rank")[:2] == ("02", "02-00")              # "ranks"
    assert prose("$dw$ and `rank` [x](00_start_here.ipynb#Rank)").split() == ["and", "[x]"]


def test_first_use_reads_every_notebook_and_symbols_in_maths():
    # Issue 28: notebooks 10-12 were not read, nor symbols written in maths, nor an entry's other names.
    assert first_use("Central difference")[0] == "11"
    assert first_use("sinh")[0] == "11"                             # only ever written $\\sinh$
    assert first_use("Resistance and torque constant")[0] == "10"  # "$R/K_t$ times the inertia"
    assert first_use("Newton step")[0] == "04"
    assert first_use("Saturation")[0] == "06"                      # "saturation", not "desaturation"
    assert first_use("LP feasibility")[0] == "06"                  # "the LP solver"
    assert first_use("Open and closed loop")[0] == "02"            # "open-loop stability"
    assert re.search(SYMBOLS["R squared"], "$m r^2$") is None and re.search(SYMBOLS["R squared"], "R^2 = 0.6")


def test_every_entry_is_linked_from_a_lesson():
    # An entry no notebook links to is one no student reaches by clicking (issue 28: Monte Carlo, Joseph form).
    linked = {anchor for path in sorted(NOTEBOOKS.glob("[0-9][0-9]_*.ipynb")) if path.name != GLOSSARY
              for text in markdown(path) for anchor in LINK.findall(text)}
    linked |= {anchor for _, cell in reading_order() for anchor in LINK.findall("".join(cell["source"]))}
    orphans = [term for term in glossary_terms() if term.replace(" ", "-") not in linked]
    assert not orphans, f"glossary entries no notebook links to: {orphans}"


# The eigen sense of "mode" clashes with the common and differential mode: the notebooks say "natural motion".
EIGEN_MODE = re.compile(r"\b(?:unstable|marginal|stable|damped|decaying|growing)\W+(?:(?:or|and)\W+\w+\W+|\w+\W+)?"
                        r"modes?\b", re.I)


@pytest.mark.parametrize("path", sorted(NOTEBOOKS.glob("[0-9][0-9]_*.ipynb")), ids=lambda p: p.stem)
def test_mode_is_never_used_in_its_eigen_sense(path):
    quoted = re.compile(r'"[^"]*"')  # a quotation of the other usage, as the glossary's entry makes
    found = [m.group(0) for text in markdown(path) for m in EIGEN_MODE.finditer(quoted.sub(" ", prose(text)))]
    assert not found, f"{path.name} uses 'mode' for an eigenvalue's motion ({found}): say 'natural motion'"


def test_the_eigen_mode_pattern_finds_the_old_wording():
    assert EIGEN_MODE.search("every **unstable or marginal** mode be controllable")
    assert EIGEN_MODE.search("A lightly damped loop mode overshoots")
    assert not EIGEN_MODE.search("the common mode steers; Phoenix's closed-loop modes")
