"""The exported decks and pages, opened from file:// in Chromium with every other request blocked:
nothing is fetched from another host, every equation renders, every deck moves on the arrow key,
shows no empty slide and fits every slide into the frame at 1280x800; walked with the right arrow
alone at 1280x720 and 1920x1080, a deck shows every slide, sub-slide and fragment in order, each
with nothing outside the frame, no code line cut and no two blocks overlapping; index.html links
every page and deck, and typesets $...$ but not a parenthesis in prose."""

import json
import pathlib
import re

import nbformat
import pytest

import browser_harness
from diffswerve_lite import classroom

NOTEBOOKS = classroom.notebook_paths(browser_harness.NOTEBOOKS)
TIMEOUT = 60_000  # ms, for any one state
# MathJax 2's HTML-CSS output declares a font at about:blank to test font loading; Chromium refuses it
# before any request is made. It is not a file and not a host.
NOT_A_REQUEST = ("about:blank",)

# A promise: wait_for_function waits for it, within its timeout (evaluate would wait for ever).
MATHJAX_DONE_JS = """() => new Promise(resolve => {
    const wait = () => (window.MathJax && MathJax.Hub && MathJax.isReady)
        ? MathJax.Hub.Queue(() => resolve(true)) : setTimeout(wait, 20);  // polling, not a fixed wait
    wait();
})"""
# Equations MathJax could not typeset (a TeX error is an merror node), equations with no rendered
# frame, "[Math Processing Error]", and prose still holding TeX ($...$ or a \command). reveal.js's
# hidden status line for screen readers (.aria-status) repeats the slide's text with the TeX source.
MATH_REPORT_JS = r"""() => {
    const bad = node => !!node && (node.type === 'merror' || (node.data || []).some(bad));
    const scripts = [...document.querySelectorAll('script[type^="math/tex"]')];
    const walker = document.createTreeWalker(document.body, NodeFilter.SHOW_TEXT, {acceptNode: n =>
        n.parentElement.closest('script, style, pre, code, .jp-InputArea, .jp-OutputArea, .aria-status')
            ? NodeFilter.FILTER_REJECT : NodeFilter.FILTER_ACCEPT});
    const raw = [];
    for (let n; (n = walker.nextNode());) {
        if (/\$|\\[a-zA-Z(\[]/.test(n.textContent)) raw.push(n.textContent.trim().slice(0, 80));
    }
    return {equations: scripts.length,
            errors: MathJax.Hub.getAllJax().filter(jax => bad(jax.root)).map(jax => jax.originalText),
            unrendered: scripts.filter(s => !document.getElementById(s.id + '-Frame')).map(s => s.textContent),
            processing_error: document.body.textContent.includes('Math Processing Error'),
            raw_tex: raw};
}"""
# The slides reveal.js shows (sections without nested sections) with what a viewer would see on them.
SLIDES_JS = """() => [...document.querySelectorAll('.reveal .slides section')]
    .filter(s => !s.querySelector('section')).map(s => {
        const copy = s.cloneNode(true);
        copy.querySelectorAll('script, style').forEach(e => e.remove());
        return {text: copy.textContent.trim().slice(0, 60), pictures: s.querySelectorAll('img, svg').length,
                indices: Reveal.getIndices(s)};
    })"""


@pytest.fixture(scope="module")
def outdir(tmp_path_factory):
    """The decks and the pages exported into one folder, as the README says."""
    folder = tmp_path_factory.mktemp("export")
    classroom.export(NOTEBOOKS, folder, "slides")
    classroom.export(NOTEBOOKS, folder, "html")
    return folder


class Offline:
    """A page that may load file:// URLs only: any other request is aborted and recorded."""

    def __init__(self, browser, outdir: pathlib.Path, viewport: tuple[int, int] = (1280, 800)):
        self.context = browser.new_context(viewport={"width": viewport[0], "height": viewport[1]})
        self.page = self.context.new_page()
        self.outdir = outdir.resolve().as_uri() + "/"
        self.blocked, self.files, self.failed, self.errors = [], [], [], []
        self.page.route("**/*", self._route)
        self.page.on("requestfailed", lambda r: r.url not in NOT_A_REQUEST and self.failed.append(r.url))
        self.page.on("pageerror", lambda error: self.errors.append(str(error)))

    def _route(self, route):
        url = route.request.url
        if url.startswith("file://"):
            self.files.append(url)
            route.continue_()
        else:
            self.blocked.append(url)
            route.abort()

    def open(self, name: str) -> None:
        self.page.goto(self.outdir + name)
        self.page.wait_for_function(MATHJAX_DONE_JS, timeout=TIMEOUT)
        if name.endswith(".slides.html"):  # the deck has split and scaled its slides to the frame
            self.page.wait_for_function("() => document.documentElement.dataset.slidesFit === 'done'",
                                        timeout=TIMEOUT)

    def assert_self_contained(self):
        assert self.blocked == [], f"requests to other hosts: {self.blocked}"
        assert self.failed == [], f"failed to load: {self.failed}"
        outside = [url for url in self.files if not url.startswith(self.outdir)]
        assert outside == [], f"loaded from outside OUTDIR: {outside}"
        assert self.errors == [], f"script errors: {self.errors}"

    def assert_math_rendered(self, expect_equations=True):
        report = self.page.evaluate(MATH_REPORT_JS)
        assert report["errors"] == [], f"MathJax errors in: {report['errors']}"
        assert not report["processing_error"], "[Math Processing Error] on the page"
        assert report["unrendered"] == [], f"equations not rendered: {report['unrendered'][:5]}"
        assert report["raw_tex"] == [], f"TeX left in the text: {report['raw_tex'][:5]}"
        if expect_equations:
            assert report["equations"] > 0, "no equation found: was the TeX processed at all?"
        return report


@pytest.fixture
def offline(browser, outdir):
    offline = Offline(browser, outdir)
    yield offline
    offline.context.close()


# The state a deck is in once loaded, which a test starting on a shared deck must find: at the first slide,
# no fragment shown anywhere, the slides as fitSlides left them, the transitions the deck was exported with,
# not in the overview nor paused, and reveal.js laid out for the window's size.
START_JS = """() => {
    const leaves = [...document.querySelectorAll('.reveal .slides section')].filter(s => !s.querySelector('section'));
    const size = Reveal.getComputedSlideSize(), config = Reveal.getConfig();
    const scale = Math.min(Math.max(Math.min(size.presentationWidth / size.width,
        size.presentationHeight / size.height), config.minScale), config.maxScale);
    return {at: Reveal.getIndices(), first: Reveal.getCurrentSlide() === leaves[0],
            fragments: document.querySelectorAll('.reveal .fragment.visible, .reveal .current-fragment').length,
            slides: leaves.length, zoomed: leaves.filter(s => [...s.children].some(c => c.style.zoom)).length,
            config: [config.transition, config.backgroundTransition],
            overview: Reveal.isOverview(), paused: Reveal.isPaused(),
            laid_out: Math.abs(Reveal.getScale() - scale) < 1e-9};
}"""


class Decks:
    """Each notebook's deck loaded once, in its own page, for every deck test of the module (a load typesets
    every equation and fits every slide: most of a deck test's time).

    ``shown(path, screen)`` gives the deck back as a load leaves it (START_JS), in a window of that size,
    after moving reveal.js back to the first slide with every fragment hidden. A deck whose page is not in
    that state then, or that recorded a request elsewhere, a failed load or a script error (an earlier
    test's failure), is loaded again, so no test reads what another one left. The layout does not depend on
    the window's size at load: measured for every notebook, a deck loaded at 1280x800, walked, reset and
    resized lays out each element as one loaded at 1280x720 or 1920x1080."""

    def __init__(self, browser, outdir: pathlib.Path):
        self.browser, self.outdir, self.loaded = browser, outdir, {}

    def shown(self, path: pathlib.Path, screen: tuple[int, int] = (1280, 800)) -> Offline:
        offline = self.loaded.pop(path.stem, None)
        if offline is not None and not self._back_to_start(offline, screen):
            offline.context.close()
            offline = None
        if offline is None:
            offline = Offline(self.browser, self.outdir, screen)
            offline.open(f"{path.stem}.slides.html")
            offline.page.wait_for_function("() => window.Reveal && Reveal.isReady()", timeout=TIMEOUT)
            offline.at_load = offline.page.evaluate(START_JS)
        self.loaded[path.stem] = offline
        return offline

    @staticmethod
    def _back_to_start(offline: Offline, screen: tuple[int, int]) -> bool:
        page = offline.page
        if page.is_closed() or offline.blocked or offline.failed or offline.errors or \
                [url for url in offline.files if not url.startswith(offline.outdir)]:
            return False
        try:
            # Back with no slide transition (the style is computed before the deck's transitions are set
            # again: the slides do not move), then the transitions the deck had at load (a test may change them).
            page.evaluate("""config => { Reveal.configure({transition: 'none', backgroundTransition: 'none'});
                Reveal.slide(0, 0, -1);
                void document.body.offsetHeight;
                Reveal.configure({transition: config[0], backgroundTransition: config[1]}); }""",
                          offline.at_load["config"])
            if page.viewport_size != {"width": screen[0], "height": screen[1]}:
                page.set_viewport_size({"width": screen[0], "height": screen[1]})
            # At rest: the window at its size, reveal.js laid out for it, no fragment still fading out.
            page.wait_for_function(f"""() => innerWidth === {screen[0]} && innerHeight === {screen[1]}
                && document.getAnimations().every(a => !(a instanceof CSSTransition))
                && ({START_JS})().laid_out""", timeout=TIMEOUT)
            return page.evaluate(START_JS) == offline.at_load
        except Exception:  # a page that no longer answers (crashed, or stuck in a failed test's wait)
            return False

    def close(self) -> None:
        for offline in self.loaded.values():
            offline.context.close()


@pytest.fixture(scope="module")
def decks(browser, outdir):
    decks = Decks(browser, outdir)
    yield decks
    decks.close()


@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.stem for p in NOTEBOOKS])
def test_page_renders_offline(offline, outdir, path):
    offline.open(f"{path.stem}.html")
    offline.assert_math_rendered()
    links = offline.page.evaluate("() => [...document.querySelectorAll('a[href]')].map(a => a.getAttribute('href'))")
    assert not [href for href in links if ".ipynb" in href], "a link still points to a notebook"
    local = {href.split("#")[0] for href in links if not href.startswith(("#", "http:", "https:", "mailto:"))}
    assert [href for href in local if not (outdir / href).is_file()] == [], "broken links between pages"
    offline.assert_self_contained()


@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.stem for p in NOTEBOOKS])
def test_deck_renders_offline_and_moves_on_the_arrow_key(decks, path):
    offline = decks.shown(path)  # the page is 1280x800
    page = offline.page
    page.wait_for_function("() => window.Reveal && Reveal.isReady()", timeout=TIMEOUT)
    slides = page.evaluate(SLIDES_JS)
    assert len(slides) >= 2, "the deck is one slide: reveal.js did not split it"
    empty = [s["indices"] for s in slides if not s["text"] and not s["pictures"]]
    assert empty == [], f"empty slides at {empty}"
    offline.assert_math_rendered()  # every slide, shown or not, was typeset

    where = "() => { const i = Reveal.getIndices(); return JSON.stringify({h: i.h, v: i.v}); }"
    visited = {page.evaluate(where)}
    for _ in range(500):  # bound: more key presses than any deck has slides and fragments
        if page.evaluate("() => Reveal.isLastSlide() && !Reveal.availableFragments().next"):
            break
        before = page.evaluate("JSON.stringify(Reveal.getIndices())")
        page.keyboard.press("ArrowRight")
        page.wait_for_function(f"() => JSON.stringify(Reveal.getIndices()) !== {json.dumps(before)}",
                               timeout=TIMEOUT)
        visited.add(page.evaluate(where))
    assert page.evaluate("Reveal.isLastSlide()"), "ArrowRight did not reach the last slide"
    shown = {json.dumps({"h": s["indices"]["h"], "v": s["indices"]["v"]}, separators=(",", ":")) for s in slides}
    assert shown == visited, f"ArrowRight skipped slides: {sorted(shown - visited)}"
    offline.page.wait_for_function(MATHJAX_DONE_JS, timeout=TIMEOUT)  # slides re-typeset when shown
    offline.assert_math_rendered()
    offline.assert_self_contained()


def test_index_lists_and_links_every_notebook_in_order(offline, outdir):
    offline.open("index.html")
    items = offline.page.evaluate("""() => [...document.querySelectorAll('li')].map(li => ({
        title: li.querySelector('h2').textContent, opening: li.querySelector('p').textContent.trim(),
        links: [...li.querySelectorAll('.links a')].map(a => a.getAttribute('href'))}))""")
    assert [item["links"] for item in items] == [[f"{p.stem}.html", f"{p.stem}.slides.html"] for p in NOTEBOOKS]
    for item, path in zip(items, NOTEBOOKS):
        assert item["title"].startswith(path.stem.split("_")[0]), (item["title"], path.name)
        assert len(item["opening"]) > 20, f"no opening line for {path.name}"
        assert all((outdir / href).is_file() for href in item["links"])
    offline.assert_math_rendered()
    offline.assert_self_contained()


# Each slide's content height (as shown, zoom included) against the frame, and every code box whose
# text is wider than the box (cut off: a <pre> on a slide does not scroll).
FIT_JS = """() => {
    const frame = Reveal.getComputedSlideSize().height;
    const leaves = [...document.querySelectorAll('.reveal .slides section')].filter(s => !s.querySelector('section'));
    return {frame, slides: leaves.length,
            tall: leaves.map(s => ({at: Reveal.getIndices(s), height: s.scrollHeight}))
                        .filter(s => s.height > frame),
            cut: [...document.querySelectorAll('.reveal .slides pre')].filter(p => p.scrollWidth > p.clientWidth)
                     .map(p => p.textContent.slice(0, 60))};
}"""


@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.stem for p in NOTEBOOKS])
def test_every_slide_fits_the_frame_at_1280x800(decks, path):
    offline = decks.shown(path)  # the page is 1280x800
    report = offline.page.evaluate(FIT_JS)
    assert report["tall"] == [], f"slides taller than the {report['frame']} px frame: {report['tall']}"
    assert report["cut"] == [], f"code lines cut off at the right edge: {report['cut'][:5]}"
    assert report["slides"] >= 2


# A projector's two usual sizes.
SCREENS = [(1280, 720), (1920, 1080)]
# What the slide shown holds, measured in the page at rest. "outside": a visible element whose box
# leaves the frame (reveal.js's scaled .slides box), unless it sits in a scroll container that is inside
# the frame and can reach it. An equation is measured as a whole (MathJax's struts inside it reach past
# its box but draw nothing). "overlap": two visible sibling blocks (in flow) whose boxes intersect, or two
# visible content blocks (paragraphs, code, figures, equations), neither inside the other, that do. "cut":
# a code box whose text is wider than the box (a <pre> on a slide does not scroll). "verdict": a checker's
# verdict in an output shown.
SHOWN_JS = r"""() => {
    const tol = 1;  // px: sub-pixel rounding
    const frame = document.querySelector('.reveal .slides').getBoundingClientRect();
    const slide = Reveal.getCurrentSlide();
    const visible = e => { const s = getComputedStyle(e);
        return s.display !== 'none' && s.visibility !== 'hidden' && parseFloat(s.opacity) > 0; };
    const inFrame = r => r.left >= frame.left - tol && r.right <= frame.right + tol &&
                         r.top >= frame.top - tol && r.bottom <= frame.bottom + tol;
    const reachable = e => {
        for (let p = e.parentElement; p && p !== slide; p = p.parentElement) {
            const s = getComputedStyle(p);
            if (/auto|scroll/.test(s.overflowX + s.overflowY) && inFrame(p.getBoundingClientRect())) return true;
        }
        return false;
    };
    const name = e => e.tagName.toLowerCase() + (e.className && e.className.baseVal === undefined ?
        '.' + e.className.trim().split(/\s+/).slice(0, 2).join('.') : '');
    const text = e => (e.textContent || '').trim().slice(0, 50);
    const MATH = '.MathJax, .MathJax_Display, .MathJax_Preview, mjx-container';
    const CONTENT = 'p, li, h1, h2, h3, h4, h5, h6, pre, img, svg, table, .MathJax_Display';  // what draws
    const outside = [], overlap = [], cut = [];
    for (const e of slide.querySelectorAll('*')) {
        if (e.matches('script, style') || (e.parentElement.closest(MATH)) || !visible(e)) continue;
        const r = e.getBoundingClientRect();
        if ((r.width || r.height) && !inFrame(r) && !reachable(e)) {
            outside.push(`${name(e)} [${Math.round(r.left)}, ${Math.round(r.top)}, ${Math.round(r.right)}, ` +
                         `${Math.round(r.bottom)}] "${text(e)}"`);
        }
    }
    for (const parent of [slide, ...slide.querySelectorAll('*')]) {
        if (parent.closest(MATH + ', pre, svg')) continue;
        const blocks = [...parent.children].filter(e => visible(e) && getComputedStyle(e).position === 'static' &&
            /^(block|flex|grid|table|list-item|flow-root)$/.test(getComputedStyle(e).display));
        for (let i = 0; i < blocks.length; i++) {
            for (let j = i + 1; j < blocks.length; j++) {
                const a = blocks[i].getBoundingClientRect(), b = blocks[j].getBoundingClientRect();
                if (Math.min(a.bottom, b.bottom) - Math.max(a.top, b.top) > tol &&
                    Math.min(a.right, b.right) - Math.max(a.left, b.left) > tol) {
                    overlap.push(`${name(blocks[i])} "${text(blocks[i])}" over ` +
                                 `${name(blocks[j])} "${text(blocks[j])}"`);
                }
            }
        }
    }
    // Drawn content over drawn content: two visible content blocks, neither inside the other, whose boxes
    // intersect. An output that spills past its cell's box draws over the next cell while the two cells'
    // boxes (the siblings above) do not meet.
    const content = [...slide.querySelectorAll(CONTENT)].filter(e => visible(e) && !e.parentElement.closest(MATH)
        && e.getBoundingClientRect().width > 0 && e.getBoundingClientRect().height > 0);
    for (let i = 0; i < content.length; i++) {
        for (let j = i + 1; j < content.length; j++) {
            const a = content[i].getBoundingClientRect(), b = content[j].getBoundingClientRect();
            if (!content[i].contains(content[j]) && !content[j].contains(content[i]) &&
                Math.min(a.bottom, b.bottom) - Math.max(a.top, b.top) > tol &&
                Math.min(a.right, b.right) - Math.max(a.left, b.left) > tol) {
                overlap.push(`drawn: ${name(content[i])} "${text(content[i])}" over ` +
                             `${name(content[j])} "${text(content[j])}"`);
            }
        }
    }
    for (const pre of slide.querySelectorAll('pre')) {
        if (visible(pre) && pre.scrollWidth > pre.clientWidth + tol) cut.push(text(pre));
    }
    const verdict = [...slide.querySelectorAll('.jp-OutputArea')].some(e => visible(e) &&
        /^\s*(Correct[:.]|Close:|Not yet:)/m.test(e.innerText));  // in an output: prose may say "Correct."
    const i = Reveal.getIndices();
    return {at: [i.h, i.v || 0, i.f === undefined ? -1 : i.f], outside, overlap, cut,
            verdict};
}"""
# Every step the right arrow should show, in document order: each leaf slide, then each of its fragments.
STEPS_JS = """() => [...document.querySelectorAll('.reveal .slides section')].filter(s => !s.querySelector('section'))
    .flatMap(s => { const i = Reveal.getIndices(s);
        const n = new Set([...s.querySelectorAll('.fragment')].map(f => f.dataset.fragmentIndex)).size;
        return [...Array(n + 1).keys()].map(f => [i.h, i.v || 0, f - 1]); })"""


@pytest.mark.parametrize("screen", SCREENS, ids=[f"{w}x{h}" for w, h in SCREENS])
@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.stem for p in NOTEBOOKS])
def test_the_right_arrow_alone_shows_every_step_inside_the_frame(decks, path, screen):
    offline = decks.shown(path, screen)
    page = offline.page
    page.wait_for_function("() => window.Reveal && Reveal.isReady()", timeout=TIMEOUT)
    # Measured at rest: with no transition, the slide is in place as soon as reveal.js has moved on.
    page.evaluate("() => Reveal.configure({transition: 'none', backgroundTransition: 'none'})")
    steps = page.evaluate(STEPS_JS)
    seen, problems = [], []
    for _ in range(len(steps) + 5):  # a few presses past the end: the last step must stay the last
        shown = page.evaluate(SHOWN_JS)
        if not seen or shown["at"] != seen[-1]:
            seen.append(shown["at"])
            for kind in ("outside", "overlap", "cut"):
                problems += [f"{kind} at {shown['at']}: {item}" for item in shown[kind]]
            if shown["verdict"]:
                problems.append(f"a checker's verdict at {shown['at']}")
        if page.evaluate("() => Reveal.isLastSlide() && !Reveal.availableFragments().next"):
            break
        page.keyboard.press("ArrowRight")
        page.wait_for_function(f"""() => {{ const i = Reveal.getIndices(), was = {json.dumps(shown["at"])};
            return i.h !== was[0] || (i.v || 0) !== was[1] || (i.f === undefined ? -1 : i.f) !== was[2]; }}""",
                               timeout=TIMEOUT)
    assert seen == steps, (f"the right arrow showed {len(seen)} of {len(steps)} steps; "
                           f"missed {[s for s in steps if s not in seen][:5]}")
    assert problems == [], f"{len(problems)} problems at {screen}: {problems[:8]}"
    offline.assert_self_contained()


def test_index_typesets_dollar_maths_and_leaves_parentheses_in_prose_alone(offline):
    """MathJax's \\( \\) delimiters must reach the page as backslash-parenthesis: as plain round brackets
    every bracketed phrase of the opening lines, "(LQR)" say, would be typeset as maths."""
    openings = [classroom.exports.opening(nbformat.read(p, as_version=4))[1] for p in NOTEBOOKS]
    # The maths the opening lines hold ($...$), and their bracketed phrases outside it.
    maths = [m for line in openings for m in re.findall(r"\$([^$]+)\$", line)]
    prose_lines = [re.sub(r"[*`]", "", re.sub(r"\[([^\]]*)\]\([^)]*\)", r"\1", re.sub(r"\$[^$]+\$", "", line)))
                   for line in openings]  # a link's text only, no emphasis marks: the text the page shows
    phrases = [" ".join(m.split()) for line in prose_lines for m in re.findall(r"\([^()]*\)", line)]
    assert maths and phrases, "the opening lines no longer hold both $...$ maths and a (phrase): test neither"
    offline.open("index.html")
    typeset = offline.page.evaluate("() => MathJax.Hub.getAllJax().map(jax => jax.originalText)")
    assert sorted(t.strip() for t in typeset) == sorted(m.strip() for m in maths)
    prose = offline.page.evaluate("""() => { const c = document.body.cloneNode(true);
        c.querySelectorAll('script, .MathJax, .MathJax_Preview, .MathJax_Display').forEach(e => e.remove());
        return c.textContent; }""")
    prose = " ".join(prose.split())
    assert [p for p in phrases if p not in prose] == [], "a bracketed phrase in prose was typeset"
    offline.assert_math_rendered()
