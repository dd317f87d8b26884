"""Self-contained exports: reveal.js decks and reading pages that open with no network.

nbconvert's default templates load reveal.js, MathJax, require.js, jQuery and mermaid from CDNs, so a
deck opened offline is one long page of raw TeX. Here every script, stylesheet and font a page loads
is copied under OUTDIR/_static: reveal.js from diffswerve_lite/classroom/vendor (versions and licences
in its README.md) and MathJax 2 from the jupyter-server-mathjax package. The pages need neither require.js
nor jQuery (no widget state is stored, and the deck is started without them), nor mermaid.

    write(nb, path, outdir, kind)   one notebook as OUTDIR/NN_name.html or OUTDIR/NN_name.slides.html
    finish(outdir, paths)           copy the assets and write OUTDIR/index.html

Every file is written atomically (files.write_text_atomically, files.replace_folder).
"""

from __future__ import annotations

import copy
import html
import importlib.util
import pathlib
import re
import urllib.parse

from .files import ClassroomError, replace_folder, write_text_atomically

VENDOR = pathlib.Path(__file__).resolve().parent / "vendor"
STATIC = "_static"                       # folder under OUTDIR holding the assets
REVEAL = f"{STATIC}/reveal.js"           # reveal.js 5: the dist/ and plugin/ paths nbconvert expects of 4
SUFFIX = {"slides": ".slides.html", "html": ".html"}
# A markdown link to another notebook, e.g. [pseudoinverse](00_start_here.ipynb#Pseudoinverse).
NOTEBOOK_LINK = re.compile(r"\]\((?!\w+://)([^)\s#]+)\.ipynb(#[^)\s]*)?\)")
SLIDER_CELL = re.compile(r"\binteractive\.\w+\([^)]*\)\.widget\(\)")

# MathJax 2 as jupyter-server-mathjax ships it: its HTML-CSS output has the STIX web fonts only (no
# TeX fonts), so it must use those and not look for fonts installed on the machine. The hidden
# copy of each equation for screen readers (assistive MathML) is off: in a browser that renders
# MathML it asks for the TeX fonts the package leaves out (the equation's TeX stays in the page, and
# the MathJax menu shows it). Set before MathJax.js loads; nbconvert's configuration adds to it.
MATHJAX = f"{STATIC}/mathjax/MathJax.js?config=TeX-AMS-MML_HTMLorMML-full,Safe"
MATHJAX_CONFIG = r"""<script>
window.MathJax = {
    "HTML-CSS": {availableFonts: [], preferredFont: null, webFont: "STIX-Web", imageFont: null},
    tex2jax: {inlineMath: [["$", "$"], ["\(", "\)"]], processEscapes: true},
    menuSettings: {assistiveMML: false},
    messageStyle: "none"
};
</script>"""

# nbconvert's lab and reveal templates with the CDN-only scripts left out. The deck is started as
# nbconvert starts it, without require.js and jQuery (reveal.js defines the global Reveal).
TEMPLATES = {
    "offline_html.j2": """{%- extends 'index.html.j2' -%}
{%- block html_head_js -%}{%- endblock html_head_js -%}
{%- block html_head_js_mermaidjs -%}{%- endblock html_head_js_mermaidjs -%}
{%- block html_head_js_mathjax -%}""" + MATHJAX_CONFIG + """{{ super() }}{%- endblock html_head_js_mathjax -%}
""",
    "offline_slides.j2": """{%- extends 'index.html.j2' -%}
{%- block html_head_js -%}{%- endblock html_head_js -%}
{%- block html_head_js_mathjax -%}""" + MATHJAX_CONFIG + """{{ super() }}{%- endblock html_head_js_mathjax -%}
{% block footer_js %}
<script src="{{ resources.reveal.url_prefix }}/dist/reveal.js"></script>
<script>
// "linear": the right arrow (and a presenter's clicker) steps through the sub-slides too, instead of
// jumping to the next column of the deck.
Reveal.initialize({
    controls: true, progress: true, history: true, transition: "{{ resources.reveal.transition }}",
    navigationMode: "linear",
    width: {{ resources.reveal.width | default('960', true) }},
    height: {{ resources.reveal.height | default('700', true) }},
});
// MathJax lays out hidden slides with no size: typeset the slide again when it is shown.
Reveal.on("slidechanged", function (event) {
    if (window.MathJax && MathJax.Hub && MathJax.Hub.getAllJax(event.currentSlide).length) {
        MathJax.Hub.Queue(["Rerender", MathJax.Hub, event.currentSlide]);
    }
});
// A slide taller than the screen scrolls (nbconvert's reveal_scroll, without jQuery).
function scrollTallSlides() {
    var limit = document.querySelector(".reveal").offsetHeight * 0.95;
    document.querySelectorAll("section.present section, section.present").forEach(function (s) {
        if (s.querySelector("section") === null && s.scrollHeight > limit) {
            s.style.height = "calc(95vh)";
            s.style.overflowY = "scroll";
            s.style.marginTop = "20px";
        }
    });
}
Reveal.on("ready", scrollTallSlides);
Reveal.on("slidechanged", scrollTallSlides);
</script>
{% endblock footer_js %}
""",
}


def mathjax_folder() -> pathlib.Path:
    """MathJax 2 as the jupyter-server-mathjax package ships it (found without importing the server)."""
    spec = importlib.util.find_spec("jupyter_server_mathjax")
    if spec is None or not spec.submodule_search_locations:
        raise ClassroomError("the exports need MathJax from jupyter-server-mathjax: "
                             "python -m pip install jupyter-server-mathjax")
    return pathlib.Path(list(spec.submodule_search_locations)[0]) / "static"


def exporter(kind: str):
    """nbconvert's exporter for ``kind`` ("slides" or "html"), every URL pointing under OUTDIR/_static."""
    import jinja2
    from nbconvert import HTMLExporter, SlidesExporter
    common = dict(extra_loaders=[jinja2.DictLoader(TEMPLATES)], mathjax_url=MATHJAX)
    if kind == "slides":
        return SlidesExporter(template_file="offline_slides.j2", reveal_url_prefix=REVEAL,
                              reveal_theme="white", reveal_scroll=True, **common)
    if kind == "html":
        return HTMLExporter(template_file="offline_html.j2", **common)
    raise ValueError(f"kind: expected 'slides' or 'html', got {kind!r}")


def page_name(path: pathlib.Path, kind: str) -> str:
    return path.stem + SUFFIX[kind]


def linked_to_pages(source: str) -> str:
    """Markdown with its links to other notebooks (NN_name.ipynb#Anchor) pointing at their pages."""
    return NOTEBOOK_LINK.sub(lambda m: f"]({m.group(1)}.html{m.group(2) or ''})", source)


def slider_pointer(path: pathlib.Path):
    """A markdown cell that sends the reader of an export to the live notebook for the sliders."""
    import nbformat
    cell = nbformat.v4.new_markdown_cell(
        # The file name is the user's: escaped, in an HTML code element (a backtick in it would end a
        # markdown code span).
        f"*The sliders run in the live notebook: open <code>{html.escape(path.name)}</code> in JupyterLab, "
        "or present it there with RISE.*")
    cell.metadata["slideshow"] = {"slide_type": "-"}
    return cell


def prepared(nb, path: pathlib.Path, kind: str):
    """The notebook as it is exported: links to pages; a slider cell (its widget runs only in a
    kernel, so its stored output is empty) replaced on a slide, or followed on a page, by a pointer
    to the live notebook."""
    nb = copy.deepcopy(nb)
    cells = []
    for cell in nb.cells:
        if cell.cell_type == "markdown":
            cell.source = linked_to_pages(cell.source)
        if cell.cell_type == "code" and SLIDER_CELL.search(cell.source) and not cell.outputs:
            if kind == "html":
                cells.append(cell)
            cells.append(slider_pointer(path))
        else:
            cells.append(cell)
    nb.cells = cells
    return nb


def write(nb, path: pathlib.Path, outdir: pathlib.Path, kind: str) -> pathlib.Path:
    """Export one notebook (read from ``path``) into ``outdir``; returns the file written."""
    import jinja2
    try:
        body, _ = exporter(kind).from_notebook_node(prepared(nb, path, kind),
                                                    resources={"metadata": {"name": path.stem}})
    except (ValueError, jinja2.TemplateError) as error:  # e.g. nbconvert's templates not found
        reason = (str(error).strip().splitlines() or [type(error).__name__])[0]
        raise ClassroomError(f"{path}: nbconvert could not export it ({reason})") from error
    target = outdir / page_name(path, kind)
    write_text_atomically(body, target)
    return target


def asset_targets(outdir: pathlib.Path) -> list[pathlib.Path]:
    """The files (not folders) finish() writes into OUTDIR."""
    return [outdir / STATIC / "README.md", outdir / "index.html"]


def asset_folders(outdir: pathlib.Path) -> list[pathlib.Path]:
    """The folders finish() writes into OUTDIR."""
    return [outdir / STATIC, outdir / STATIC / "reveal.js", outdir / STATIC / "mathjax"]


def copy_assets(outdir: pathlib.Path) -> None:
    """reveal.js and MathJax (with their licences) into OUTDIR/_static, each replacing an older copy
    only once the new one is complete."""
    static = outdir / STATIC
    mathjax = mathjax_folder()
    static.mkdir(exist_ok=True)
    for source, name in ((VENDOR / "reveal.js", "reveal.js"), (mathjax, "mathjax")):
        replace_folder(source, static / name)
    write_text_atomically((VENDOR / "README.md").read_text(encoding="utf-8"), static / "README.md")


def opening(nb) -> tuple[str, str]:
    """The title (the first heading) and the opening line (the paragraph after it), as markdown."""
    first = next((c.source for c in nb.cells if c.cell_type == "markdown"), "")
    paragraphs = [p.strip() for p in re.split(r"\n\s*\n", first) if p.strip()]
    title = paragraphs[0].lstrip("#").strip() if paragraphs else ""
    return title, (paragraphs[1] if len(paragraphs) > 1 else "")


def write_index(outdir: pathlib.Path, paths) -> pathlib.Path:
    """OUTDIR/index.html: the notebooks in paper order, each with its opening line, its page and its
    deck (those that are in OUTDIR)."""
    import nbformat
    from nbconvert.filters import markdown2html
    items = []
    for path in paths:
        title, line = opening(nbformat.read(path, as_version=4))
        # A file name is the user's: quoted as a URL path, then escaped for the attribute.
        links = [f'<a href="{html.escape(urllib.parse.quote(name))}">{label}</a>' for label, name in
                 (("read", page_name(path, "html")), ("slides", page_name(path, "slides")))
                 if (outdir / name).exists()]
        items.append(f'<li><h2>{html.escape(title)}</h2>\n{markdown2html(linked_to_pages(line))}\n'
                     f'<p class="links">{" · ".join(links)}</p></li>')
    target = outdir / "index.html"
    write_text_atomically(INDEX.format(mathjax=MATHJAX_CONFIG + f'\n<script src="{MATHJAX}"></script>',
                                       items="\n".join(items)), target)
    return target


INDEX = """<!DOCTYPE html>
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


def finish(outdir: pathlib.Path, paths) -> pathlib.Path:
    """Copy the assets and write the index; returns the index."""
    copy_assets(outdir)
    return write_index(outdir, paths)
