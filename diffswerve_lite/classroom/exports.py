"""Self-contained exports: reveal.js decks and reading pages that open with no network.

nbconvert's default templates load reveal.js, MathJax, require.js, jQuery and mermaid from CDNs, so a
deck opened offline is one long page of raw TeX. Here every script, stylesheet and font a page loads
is copied under OUTDIR/_static: reveal.js from diffswerve_lite/classroom/vendor (versions and licences
in its README.md) and MathJax 2 from the jupyter-server-mathjax package. The pages need neither require.js
nor jQuery (no widget state is stored, and the deck is started without them), nor mermaid.

    write(nb, path, outdir, kind)   one notebook as OUTDIR/NN_name.html or OUTDIR/NN_name.slides.html
    write_linked_pages(...)         the pages a deck links to (the glossary), written beside the decks
    finish(outdir, paths)           copy the assets and write OUTDIR/index.html

For the class (the default) an export shows each exercise's question, its empty answer cell and its
checker's code, but no solution and no verdict; with ``with_solutions`` (the instructor's key) it shows
the solutions and the verdicts, each solution marked as such. Prompt numbers count the cells shown.

Every file is written atomically (files.write_text_atomically, files.replace_folder).
"""

from __future__ import annotations

import copy
import html
import importlib.util
import os
import pathlib
import re
import urllib.parse
from collections.abc import Iterable, Sequence
from typing import TYPE_CHECKING

from .files import ClassroomError, replace_folder, shown, write_text_atomically

if TYPE_CHECKING:  # for the annotations only: nbformat and nbconvert load on first use
    from nbconvert import HTMLExporter
    from nbformat import NotebookNode

VENDOR = pathlib.Path(__file__).resolve().parent / "vendor"
STATIC = "_static"                       # folder under OUTDIR holding the assets
REVEAL = f"{STATIC}/reveal.js"           # reveal.js 5: the dist/ and plugin/ paths nbconvert expects of 4
SUFFIX = {"slides": ".slides.html", "html": ".html"}
# A markdown link to another notebook, e.g. [pseudoinverse](00_start_here.ipynb#Pseudoinverse).
NOTEBOOK_LINK = re.compile(r"\]\((?!\w+://)([^)\s#]+)\.ipynb(#[^)\s]*)?\)")
SLIDER_CELL = re.compile(r"\binteractive\.\w+\([^)]*\)\.widget\(\)")
SOLUTION_TAG = "solution"                # a cell holding an exercise's answer
# A checker cell: its stored verdict says what the answer is. Any call form counts (ds.exercises.check_x(a),
# ex.check_x(a), check_x(a) after an import, getattr(exercises, "check_x")): any mention of a checker's name;
# and so does a cell whose output holds a verdict (a checker called under another name).
CHECKER_CELL = re.compile(r"check_\w+")
VERDICT = re.compile(r"^\s*(Correct[:.]|Close:|Not yet:|Not answered yet:|That cannot be checked)", re.MULTILINE)
KEY_BANNER = ("**Instructor's key.** This copy shows the solutions of the \"Try it\" exercises and the "
              "checkers' verdicts. Do not hand it out: export the class's copy without `--with-solutions`.")
KEY_MARK = "**Solution (instructor's key):**"

# MathJax 2 as jupyter-server-mathjax ships it: its HTML-CSS output has the STIX web fonts only (no
# TeX fonts), so it must use those and not look for fonts installed on the machine. The hidden
# copy of each equation for screen readers (assistive MathML) is off: in a browser that renders
# MathML it asks for the TeX fonts the package leaves out (the equation's TeX stays in the page, and
# the MathJax menu shows it). Set before MathJax.js loads; nbconvert's configuration adds to it.
MATHJAX = f"{STATIC}/mathjax/MathJax.js?config=TeX-AMS-MML_HTMLorMML-full,Safe"
MATHJAX_CONFIG = r"""<script>
window.MathJax = {
    "HTML-CSS": {availableFonts: [], preferredFont: null, webFont: "STIX-Web", imageFont: null},
    tex2jax: {inlineMath: [["$", "$"], ["\\(", "\\)"]], processEscapes: true},
    menuSettings: {assistiveMML: false},
    messageStyle: "none"
};
</script>"""

# On a slide, a long code line wraps instead of running off the right edge (nbconvert's <pre> does not
# scroll on a slide). nbconvert's slide CSS gives a <pre> its parent's width plus 0.4em of padding on
# each side, so its right end (the last characters of a wrapped line) stood past the frame's edge:
# border-box keeps the padding inside the width. break-spaces, not pre-wrap: a run of spaces at a line's
# end wraps too, instead of hanging past the frame.
SLIDE_CSS = """<style>
.reveal pre { white-space: break-spaces; overflow-wrap: anywhere; box-sizing: border-box; max-width: 100%; }
.reveal .jp-Cell { max-width: 100%; box-sizing: border-box; }
</style>"""

# Every slide fits the frame. Once the equations are typeset (their size is known), a slide taller
# than the frame is split at its cells into sub-slides below it, each filled up to the frame's height;
# a single cell still taller than the frame (a long cell with its figure) is scaled down to fit. Heights
# are measured in the browser, as the fonts and equations are only known there. When it is done, the
# deck's <html> element gets data-slides-fit="done" (the tests wait for it). Written here because
# reveal.js has no per-slide fit: its own option scales the whole deck, not one slide.
FIT_SLIDES_JS = """
function fitSlides() {
    var frame = Reveal.getConfig().height;
    function leaves() {
        return Array.prototype.filter.call(document.querySelectorAll(".reveal .slides section"),
                                           function (s) { return s.querySelector("section") === null; });
    }
    function outer(element) {  // height with the vertical margins, in the slide's own pixels
        var style = getComputedStyle(element);
        return element.offsetHeight + parseFloat(style.marginTop) + parseFloat(style.marginBottom);
    }
    function room(slide) {
        var style = getComputedStyle(slide);
        return frame - parseFloat(style.paddingTop) - parseFloat(style.paddingBottom) - 4;  // 4 px: rounding
    }
    leaves().forEach(function (slide) {
        var limit = room(slide), used = 0, part = slide;
        Array.prototype.slice.call(slide.children).forEach(function (child) {
            var height = outer(child);
            if (used > 0 && used + height > limit) {
                var next = document.createElement("section");
                Array.prototype.forEach.call(slide.attributes, function (a) { next.setAttribute(a.name, a.value); });
                part.after(next);
                part = next;
                used = 0;
            }
            if (part !== slide) part.appendChild(child);
            used += height;
        });
    });
    Reveal.sync();
    leaves().forEach(function (slide) {
        var limit = room(slide), height = slide.scrollHeight;
        if (height > limit) {
            Array.prototype.forEach.call(slide.children, function (child) { child.style.zoom = limit / height; });
        }
    });
    Reveal.layout();
    document.documentElement.setAttribute("data-slides-fit", "done");
}
window.addEventListener("load", function () {
    if (window.MathJax && MathJax.Hub) {
        MathJax.Hub.Register.StartupHook("End", function () { MathJax.Hub.Queue(fitSlides); });
    } else {
        fitSlides();
    }
});"""

# nbconvert's lab and reveal templates with the CDN-only scripts left out. The deck is started as
# nbconvert starts it, without require.js and jQuery (reveal.js defines the global Reveal).
TEMPLATES = {
    "offline_html.j2": """{%- extends 'index.html.j2' -%}
{%- block html_head_js -%}{%- endblock html_head_js -%}
{%- block html_head_js_mermaidjs -%}{%- endblock html_head_js_mermaidjs -%}
{%- block html_head_js_mathjax -%}""" + MATHJAX_CONFIG + """{{ super() }}{%- endblock html_head_js_mathjax -%}
""",
    "offline_slides.j2": """{%- extends 'index.html.j2' -%}
{%- block html_head_js -%}""" + SLIDE_CSS + """{%- endblock html_head_js -%}
{%- block html_head_js_mathjax -%}""" + MATHJAX_CONFIG + """{{ super() }}{%- endblock html_head_js_mathjax -%}
{% block footer_js %}
<script src="{{ resources.reveal.url_prefix }}/dist/reveal.js"></script>
<script>
// "linear": the right arrow (and a presenter's clicker) steps through the sub-slides too, instead of
// jumping to the next column of the deck. viewDistance: every slide is laid out (none is display:none),
// so that MathJax typesets each equation at its size and fitSlides can measure every slide.
Reveal.initialize({
    controls: true, progress: true, history: true, transition: "{{ resources.reveal.transition }}",
    navigationMode: "linear", viewDistance: 1000, mobileViewDistance: 1000,
    width: {{ resources.reveal.width | default('960', true) }},
    height: {{ resources.reveal.height | default('700', true) }},
});
""" + FIT_SLIDES_JS + """
</script>
{% endblock footer_js %}
""",
}


def mathjax_folder() -> pathlib.Path:
    """MathJax 2 as the jupyter-server-mathjax package ships it (found without importing the server).

    Returns
    -------
    pathlib.Path
        The folder holding MathJax.js.

    Raises
    ------
    ClassroomError
        If jupyter-server-mathjax is not installed.
    """
    spec = importlib.util.find_spec("jupyter_server_mathjax")
    if spec is None or not spec.submodule_search_locations:
        raise ClassroomError("the exports need MathJax from jupyter-server-mathjax: "
                             "python -m pip install jupyter-server-mathjax")
    return pathlib.Path(list(spec.submodule_search_locations)[0]) / "static"


def exporter(kind: str) -> HTMLExporter:
    """nbconvert's exporter for ``kind``, every URL pointing under OUTDIR/_static.

    Parameters
    ----------
    kind : str
        "slides" or "html".

    Returns
    -------
    nbconvert.HTMLExporter
        A SlidesExporter or an HTMLExporter with the offline templates.

    Raises
    ------
    ValueError
        If kind is neither.
    """
    import jinja2
    from nbconvert import HTMLExporter, SlidesExporter
    common = dict(extra_loaders=[jinja2.DictLoader(TEMPLATES)], mathjax_url=MATHJAX)
    if kind == "slides":
        return SlidesExporter(template_file="offline_slides.j2", reveal_url_prefix=REVEAL,
                              reveal_theme="white", reveal_scroll=True, **common)
    if kind == "html":
        return HTMLExporter(template_file="offline_html.j2", **common)
    raise ValueError(f"kind: expected 'slides' or 'html', got {kind!r}")


# The page of a notebook whose name could be taken for another file's (index.ipynb's page would be the
# index; a.slides.ipynb's page a.ipynb's deck) ends in .page.html: the names of every notebook's
# page and deck, and the index, are all different (a.page.ipynb's page is a.page.page.html).
ESCAPED_STEMS = (".slides", ".page")
INDEX = "index.html"


def page_name(path: pathlib.Path, kind: str) -> str:
    """The file name of a notebook's export: NN_name.html or NN_name.slides.html.

    No two notebooks' pages and decks, nor the index, share a name: the page of ``index.ipynb``,
    or of a notebook named ``*.slides.ipynb`` or ``*.page.ipynb``, is ``<name>.page.html``.

    Parameters
    ----------
    path : pathlib.Path
        The notebook.
    kind : str
        "slides" or "html".

    Returns
    -------
    str
        The file name.
    """
    stem = path.stem
    folded = stem.casefold()  # as a case-insensitive file system compares them
    if kind == "html" and (folded == INDEX[:-5] or folded.endswith(ESCAPED_STEMS)):
        return stem + ".page" + SUFFIX["html"]
    return stem + SUFFIX[kind]


def linked_to_pages(source: str, kind: str = "html") -> str:
    """Markdown with its links to other notebooks pointing at their exports.

    NN_name.ipynb#Anchor goes to the page NN_name.html#Anchor (a glossary entry, say); on a slide,
    a link without an anchor goes to the notebook's deck.

    Parameters
    ----------
    source : str
        A markdown cell's source.
    kind : str
        "slides" or "html".

    Returns
    -------
    str
        The source with its links rewritten.
    """
    def target(match):
        stem, anchor = match.group(1), match.group(2) or ""
        folder, slash, name = stem.rpartition("/")
        page_kind = "slides" if kind == "slides" and not anchor else "html"
        page = page_name(pathlib.PurePosixPath(name + ".ipynb"), page_kind)
        return f"]({folder}{slash}{page}{anchor})"
    return NOTEBOOK_LINK.sub(target, source)


def linked_pages(nb: NotebookNode, kind: str) -> set[str]:
    """File names of the notebooks (NN_name.ipynb) whose page an export of ``nb`` links to.

    Parameters
    ----------
    nb : nbformat.NotebookNode
        The notebook.
    kind : str
        "slides" or "html".

    Returns
    -------
    set of str
        The notebooks' file names.
    """
    names = set()
    for cell in nb.cells:
        if cell.cell_type == "markdown":
            names |= {m.group(1) + ".ipynb" for m in NOTEBOOK_LINK.finditer(cell.source)
                      if m.group(2) or kind == "html"}
    return names


def slider_pointer(path: pathlib.Path) -> NotebookNode:
    """A markdown cell that sends the reader of an export to the live notebook for the sliders.

    Parameters
    ----------
    path : pathlib.Path
        The notebook.

    Returns
    -------
    nbformat.NotebookNode
        The cell, on the slide of the cell before it.
    """
    import nbformat
    cell = nbformat.v4.new_markdown_cell(
        # The file name is the user's: escaped, in an HTML code element (a backtick in it would end a
        # markdown code span).
        f"*The sliders run in the live notebook: open <code>{html.escape(shown(path.name))}</code> in JupyterLab, "
        "or present it there with RISE.*")
    cell.metadata["slideshow"] = {"slide_type": "-"}
    return cell


def is_solution(cell: NotebookNode) -> bool:
    """True for a cell tagged ``solution`` (an exercise's answer).

    Parameters
    ----------
    cell : nbformat.NotebookNode
        A cell.

    Returns
    -------
    bool
        Whether it is a solution cell.
    """
    return SOLUTION_TAG in cell.get("metadata", {}).get("tags", [])


def output_text(output: NotebookNode) -> str:
    """The text an output shows: a stream's text, or a result's text/plain.

    Parameters
    ----------
    output : nbformat.NotebookNode
        A code cell's output.

    Returns
    -------
    str
        Its text ("" for none).
    """
    text = output.get("text", "") if output.get("output_type") == "stream" else \
        output.get("data", {}).get("text/plain", "")
    return "".join(text) if isinstance(text, list) else str(text)


def is_checker(cell: NotebookNode) -> bool:
    """True for a code cell that calls an exercise's checker in any form, or shows a checker's verdict.

    Parameters
    ----------
    cell : nbformat.NotebookNode
        A cell.

    Returns
    -------
    bool
        Whether it is a checker cell.
    """
    if cell.cell_type != "code":
        return False
    outputs = cell.get("outputs", [])
    return bool(CHECKER_CELL.search(cell.source)) or any(VERDICT.search(output_text(o)) for o in outputs)


def marked(text: str) -> NotebookNode:
    """A markdown cell on the slide of the cell it precedes.

    Parameters
    ----------
    text : str
        Its markdown.

    Returns
    -------
    nbformat.NotebookNode
        The cell.
    """
    import nbformat
    cell = nbformat.v4.new_markdown_cell(text)
    cell.metadata["slideshow"] = {"slide_type": "-"}
    return cell


def renumbered(cells: Iterable[NotebookNode], kind: str) -> None:
    """Prompt numbers 1, 2, 3... over the code cells shown, in place.

    A slide skips its "skip" cells; no gap in the numbers shows where a cell was left out.

    Parameters
    ----------
    cells : iterable of nbformat.NotebookNode
        The cells exported.
    kind : str
        "slides" or "html".
    """
    count = 0
    for cell in cells:
        if cell.cell_type != "code" or cell.get("execution_count") is None:
            continue
        if kind == "slides" and cell.metadata.get("slideshow", {}).get("slide_type") == "skip":
            cell.execution_count = None
            continue
        count += 1
        cell.execution_count = count
        for output in cell.outputs:
            if "execution_count" in output:
                output["execution_count"] = count


def prepared(nb: NotebookNode, path: pathlib.Path, kind: str, with_solutions: bool = False) -> NotebookNode:
    """The notebook as it is exported.

    Links go to pages (and decks); a slider cell (its widget runs only in a kernel, so its stored
    output is empty) is replaced on a slide, or followed on a page, by a pointer to the live
    notebook. For the class: no solution cell and no checker verdict; for the instructor's key
    (``with_solutions``): a banner, and each solution shown and marked.

    Parameters
    ----------
    nb : nbformat.NotebookNode
        The notebook.
    path : pathlib.Path
        Its file.
    kind : str
        "slides" or "html".
    with_solutions : bool
        The instructor's key: solutions and verdicts shown, marked.

    Returns
    -------
    nbformat.NotebookNode
        A prepared copy (nb is left as it is).
    """
    nb = copy.deepcopy(nb)
    cells = []
    for cell in nb.cells:
        if cell.cell_type == "markdown":
            cell.source = linked_to_pages(cell.source, kind)
        if is_solution(cell):
            if with_solutions:
                cell.metadata["slideshow"] = {"slide_type": "-"}
                cells += [marked(KEY_MARK), cell]
            continue
        if is_checker(cell) and not with_solutions:
            cell.outputs = []
        if cell.cell_type == "code" and SLIDER_CELL.search(cell.source) and not cell.outputs:
            if kind == "html":
                cells.append(cell)
            cells.append(slider_pointer(path))
        else:
            cells.append(cell)
    if with_solutions:  # on the first slide, below its heading
        cells.insert(1, marked(KEY_BANNER))
    renumbered(cells, kind)
    nb.cells = cells
    return nb


def write(nb: NotebookNode, path: pathlib.Path, outdir: pathlib.Path, kind: str,
          with_solutions: bool = False) -> pathlib.Path:
    """Export one notebook (read from ``path``) into ``outdir``, atomically.

    Parameters
    ----------
    nb : nbformat.NotebookNode
        The notebook.
    path : pathlib.Path
        Its file.
    outdir : pathlib.Path
        The export's folder.
    kind : str
        "slides" or "html".
    with_solutions : bool
        The instructor's key: solutions and verdicts shown, marked.

    Returns
    -------
    pathlib.Path
        The file written.

    Raises
    ------
    ClassroomError
        If nbconvert cannot export it.
    """
    import jinja2
    name = f"{shown(path.stem)} (instructor's key)" if with_solutions else shown(path.stem)
    try:
        body, _ = exporter(kind).from_notebook_node(prepared(nb, path, kind, with_solutions),
                                                    resources={"metadata": {"name": name}})
    except (ValueError, jinja2.TemplateError) as error:  # e.g. nbconvert's templates not found
        reason = (str(error).strip().splitlines() or [type(error).__name__])[0]
        raise ClassroomError(f"{shown(path)}: nbconvert could not export it ({reason})") from error
    target = outdir / page_name(path, kind)
    write_text_atomically(body, target)
    return target


def pages_linked_from_decks(notebooks: Sequence[tuple[pathlib.Path, NotebookNode]]
                            ) -> list[tuple[pathlib.Path, NotebookNode]]:
    """The notebooks whose pages the decks link to, and those the pages link to.

    The glossary in 00, say: written beside the decks, so that a deck exported alone has no broken
    link. A link to a notebook that is not among them stays as it is.

    Parameters
    ----------
    notebooks : sequence of (pathlib.Path, nbformat.NotebookNode)
        The notebooks exported, with their files.

    Returns
    -------
    list of (pathlib.Path, nbformat.NotebookNode)
        The pairs among them whose pages are written too.
    """
    by_name = {path.name: (path, nb) for path, nb in notebooks}
    wanted = set().union(*(linked_pages(nb, "slides") for _, nb in notebooks)) & set(by_name)
    done, pages = set(), []
    while wanted - done:
        name = sorted(wanted - done)[0]
        done.add(name)
        pages.append(by_name[name])
        wanted |= linked_pages(by_name[name][1], "html") & set(by_name)
    return pages


def write_linked_pages(notebooks: Sequence[tuple[pathlib.Path, NotebookNode]], outdir: pathlib.Path,
                       with_solutions: bool = False) -> list[pathlib.Path]:
    """Write the pages_linked_from_decks(notebooks) into ``outdir``.

    Parameters
    ----------
    notebooks : sequence of (pathlib.Path, nbformat.NotebookNode)
        The notebooks exported, with their files.
    outdir : pathlib.Path
        The export's folder.
    with_solutions : bool
        The instructor's key: solutions and verdicts shown, marked.

    Returns
    -------
    list of pathlib.Path
        The files written.
    """
    return [write(nb, path, outdir, "html", with_solutions) for path, nb in pages_linked_from_decks(notebooks)]


# What finish() writes into OUTDIR, relative to it: files, and folders each replaced as a whole.
ASSET_FILES = (f"{STATIC}/README.md", INDEX)
ASSET_FOLDERS = (f"{STATIC}/reveal.js", f"{STATIC}/mathjax")


def asset_targets(outdir: pathlib.Path) -> list[pathlib.Path]:
    """The files (not folders) finish() writes into OUTDIR.

    Parameters
    ----------
    outdir : pathlib.Path
        The export's folder.

    Returns
    -------
    list of pathlib.Path
        The assets' README.md and index.html.
    """
    return [outdir / name for name in ASSET_FILES]


def asset_folders(outdir: pathlib.Path) -> list[pathlib.Path]:
    """The folders finish() writes into OUTDIR.

    Parameters
    ----------
    outdir : pathlib.Path
        The export's folder.

    Returns
    -------
    list of pathlib.Path
        _static and its reveal.js and mathjax folders.
    """
    return [outdir / STATIC] + [outdir / name for name in ASSET_FOLDERS]


def copy_assets(outdir: pathlib.Path) -> None:
    """reveal.js and MathJax (with their licences) into OUTDIR/_static.

    Each replaces an older copy only once the new one is complete.

    Parameters
    ----------
    outdir : pathlib.Path
        The export's folder.

    Raises
    ------
    ClassroomError
        If jupyter-server-mathjax is not installed.
    """
    static = outdir / STATIC
    mathjax = mathjax_folder()
    static.mkdir(exist_ok=True)
    for source, name in ((VENDOR / "reveal.js", "reveal.js"), (mathjax, "mathjax")):
        replace_folder(source, static / name)
    write_text_atomically((VENDOR / "README.md").read_text(encoding="utf-8"), static / "README.md")


def opening(nb: NotebookNode) -> tuple[str, str]:
    """The title (the first heading) and the opening line (the paragraph after it), as markdown.

    Parameters
    ----------
    nb : nbformat.NotebookNode
        The notebook.

    Returns
    -------
    title, line : str
        The first markdown cell's heading and next paragraph ("" where there is none).
    """
    first = next((c.source for c in nb.cells if c.cell_type == "markdown"), "")
    paragraphs = [p.strip() for p in re.split(r"\n\s*\n", first) if p.strip()]
    title = paragraphs[0].lstrip("#").strip() if paragraphs else ""
    return title, (paragraphs[1] if len(paragraphs) > 1 else "")


def write_index(outdir: pathlib.Path, paths: Iterable[pathlib.Path]) -> pathlib.Path:
    """OUTDIR/index.html: the notebooks in paper order, each with its opening line, page and deck.

    Only the pages and decks that are in OUTDIR are linked.

    Parameters
    ----------
    outdir : pathlib.Path
        The export's folder.
    paths : iterable of pathlib.Path
        The notebooks, in order.

    Returns
    -------
    pathlib.Path
        The index written.
    """
    import nbformat
    from nbconvert.filters import markdown2html
    items = []
    for path in paths:
        title, line = opening(nbformat.read(path, as_version=4))
        # A file name is the user's: quoted as a URL path, then escaped for the attribute.
        # A name that is not UTF-8 is quoted byte for byte, as the browser reads the file system's names.
        links = [f'<a href="{html.escape(urllib.parse.quote(os.fsencode(name)))}">{label}</a>' for label, name in
                 (("read", page_name(path, "html")), ("slides", page_name(path, "slides")))
                 if (outdir / name).exists()]
        items.append(f'<li><h2>{html.escape(title)}</h2>\n{markdown2html(linked_to_pages(line))}\n'
                     f'<p class="links">{" · ".join(links)}</p></li>')
    target = outdir / INDEX
    write_text_atomically(INDEX_PAGE.format(mathjax=MATHJAX_CONFIG + f'\n<script src="{MATHJAX}"></script>',
                                       items="\n".join(items)), target)
    return target


INDEX_PAGE = """<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1.0">
<title>diffswerve-lite notebooks</title>
<style>
body {{ font-family: system-ui, sans-serif; max-width: 50em; margin: 2em auto; padding: 0 1em; line-height: 1.4; }}
ol {{ list-style: none; padding: 0; }} li {{ margin-bottom: 1.5em; }} h2 {{ font-size: 1.2em; margin: 0; }}
li p {{ margin: 0.3em 0; }} .links a {{ font-weight: bold; }}
</style>
{mathjax}
</head>
<body>
<h1>diffswerve-lite: the notebooks</h1>
<p>A companion to the paper "Differential Swerve State Space Controller Design", one notebook per section,
in the paper's order. "read" opens the page with every output; "slides" opens the deck (arrow keys to move,
Esc for the overview). Everything here works with no network.</p>
<ol>
{items}
</ol>
</body>
</html>
"""


def finish(outdir: pathlib.Path, paths: Iterable[pathlib.Path]) -> pathlib.Path:
    """Copy the assets and write the index.

    Parameters
    ----------
    outdir : pathlib.Path
        The export's folder.
    paths : iterable of pathlib.Path
        The notebooks exported, in order.

    Returns
    -------
    pathlib.Path
        The index.
    """
    copy_assets(outdir)
    return write_index(outdir, paths)
