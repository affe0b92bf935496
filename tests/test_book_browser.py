"""The rendered book, checked as a reader sees it, in headless Chromium with the network off.

Every HTML page of the built book is opened from ``file://`` in Debian's Chromium
(``apt-get install chromium``; ``.ci/run`` installs it).  Each page must:

- ask for nothing outside the machine (every request is recorded through the
  DevTools Protocol; MathJax and the theme's assets are served from the build);
- load every local file it asks for (a missing stylesheet, script or figure fails);
- typeset every equation: once ``MathJax.startup.promise`` has resolved, every
  Sphinx ``.math`` element holds an ``mjx-container`` and there is no ``mjx-merror``;
- show every image (``img.complete && img.naturalWidth > 0``);
- show no error output and no Python traceback;
- clip no display equation (a wide one must start inside its box and scroll) and show no
  table wider than the page (at the 1280 px window);
- log no JavaScript error at all.

The book used is ``$CBERS_SRP_BOOK_HTML`` if set, else ``book/_build/html``, which
``make book`` brings up to date first (it builds nothing when the book in place was built
from the current inputs).  A screenshot of the front page goes to
``book/_build/screenshots/index.png``.  The checks that need no layout (NaN, tables,
captions, stray numbers) are ``book/_ext/page_checks.py``'s (tests/test_book_text.py).
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
import time
from pathlib import Path

import pytest

from browser import READY_FUNCTION_JS, BrowserError, Chromium, find_chromium, is_remote

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "book" / "_ext"))
import page_checks  # noqa: E402  (the pages the build checks are the pages opened here)

DEFAULT_HTML = ROOT / "book" / "_build" / "html"
BUILD_TIMEOUT_S = 3600
PAGE_TIMEOUT_S = 20.0  # a page that needs longer than this to load or typeset is broken
REDIRECT = re.compile(r'^\s*<meta http-equiv="Refresh" content="0; url=([^"]+)"\s*/?>\s*$', re.I)

# One script per page: wait for MathJax (if the page has math), then for the images
# (browser.READY_FUNCTION_JS), then report what a reader would see as broken.
PAGE_CHECK_JS = READY_FUNCTION_JS + r"""
(async () => {
  const out = await cbersReady(Date.now() + %(timeout_ms)d);
  for (const el of document.querySelectorAll('.output.error, .output.traceback'))
    out.problems.push('error output shown: ' + el.innerText.trim().slice(0, 300));
  const outputs = [...document.querySelectorAll('.cell_output, div.output')];
  for (const el of outputs) {
    if (outputs.some(o => o !== el && o.contains(el))) continue;  // counted with its parent
    if (el.innerText.includes('Traceback'))
      out.problems.push('traceback in a cell output: ' + el.innerText.trim().slice(0, 300));
  }
  // What a layout can hide: a display equation pushed out of its box, a table cut off.
  const article = document.querySelector('article') || document.body;
  const abox = article.getBoundingClientRect();
  const scrolls = el => {
    for (let e = el; e && e !== document.body; e = e.parentElement) {
      const s = getComputedStyle(e);
      if ((s.overflowX === 'auto' || s.overflowX === 'scroll') && e.scrollWidth > e.clientWidth + 1) return true;
    }
    return false;
  };
  for (const c of article.querySelectorAll('mjx-container[display="true"]')) {
    const box = c.parentElement.getBoundingClientRect(), r = c.getBoundingClientRect();
    const math = [...(MathJax.startup.document.math || [])].find(m => m.typesetRoot === c);
    const tex = (math ? math.math : c.textContent).trim().slice(0, 100);
    if (r.left < box.left - 1)
      out.problems.push('display math clipped on the left (' + Math.round(box.left - r.left) + ' px): ' + tex);
    else if (r.right > box.right + 1 && !scrolls(c))
      out.problems.push('display math clipped on the right, and its box does not scroll: ' + tex);
  }
  // A table must fit the page: one that only fits by scrolling hides columns from a reader.
  for (const t of article.querySelectorAll('table')) {
    const r = t.getBoundingClientRect(), box = t.parentElement.getBoundingClientRect();
    if (r.left < abox.left - 1 || r.right > abox.right + 1 || r.right > box.right + 1)
      out.problems.push('a table is wider than the page (' + Math.round(r.width) + ' px): '
                        + t.innerText.trim().slice(0, 100));
  }
  if (document.body.innerText.includes('Traceback (most recent call last)'))
    out.problems.push("the page shows 'Traceback (most recent call last)'");
  if (!document.querySelector('main h1, article h1, h1'))
    out.problems.push('the page has no title (h1): did its content render?');
  out.title = document.title;
  return out;
})()
"""


def make_current(target: str) -> None:
    """Run ``make target`` (``book`` or ``pdf``) for the default book, whatever TLE, SAT,
    NORAD or FAST the caller's environment holds; it builds nothing when what is in place
    was built from the current inputs (book/build.py, book/pdf.py).  A failed build fails
    the test."""
    print(f"\nbringing the {target} up to date: make {target}", flush=True)
    t0 = time.monotonic()
    try:
        proc = subprocess.run(["make", target, "TLE=", "SAT=", "NORAD=", "FAST="], cwd=ROOT,
                              stdin=subprocess.DEVNULL, capture_output=True, text=True,
                              timeout=BUILD_TIMEOUT_S)
    except subprocess.TimeoutExpired:
        pytest.fail(f"make {target} did not finish within {BUILD_TIMEOUT_S} s")
    if proc.returncode != 0:
        tail = "\n".join((proc.stdout + proc.stderr).splitlines()[-40:])
        pytest.fail(f"make {target} failed (exit {proc.returncode}); its last lines:\n{tail}")
    print(f"make {target} took {time.monotonic() - t0:.0f} s", flush=True)


def current_book() -> Path:
    """``book/_build/html``, after ``make book`` has brought it up to date (``make book`` builds
    nothing when the book in place was built from the current inputs; book/build.py)."""
    html = DEFAULT_HTML
    make_current("book")
    assert (html / "index.html").is_file(), "make book succeeded but wrote no book/_build/html/index.html"
    return html


@pytest.fixture(scope="module")
def book_html() -> Path:
    """The built book's HTML folder: ``$CBERS_SRP_BOOK_HTML``, or the current default book."""
    env_dir = os.environ.get("CBERS_SRP_BOOK_HTML")
    if env_dir:
        html = Path(env_dir)
        assert (html / "index.html").is_file(), f"CBERS_SRP_BOOK_HTML={env_dir} holds no index.html"
        return html
    return current_book()


def _pages(html: Path) -> list[Path]:
    return page_checks.content_pages(html)


def _redirect_target(page: Path) -> Path | None:
    text = page.read_text(errors="replace")
    m = REDIRECT.match(text) if len(text) < 500 else None
    return (page.parent / m.group(1)).resolve() if m else None


@pytest.fixture(scope="module")
def chromium():
    exe = find_chromium()
    if exe is None:
        msg = ("Chromium is not installed: the book's browser test needs it "
               "(apt-get install chromium; .ci/run does this)")
        if os.environ.get("CI", "").lower() not in ("", "0", "false", "no"):
            pytest.fail(msg)
        pytest.skip(msg)
    browser = Chromium(exe)
    try:
        yield browser
    finally:
        browser.close()


def browser_problems(book_html: Path, chromium) -> dict[str, list[str]]:
    """{page: problems} of every page of the book in ``book_html``, opened in ``chromium``."""
    pages = _pages(book_html)
    assert len(pages) >= 2, f"{book_html} holds only {len(pages)} pages"
    problems: dict[str, list[str]] = {}
    timings = []
    checked = equations = images = 0
    for page in pages:
        rel = str(page.relative_to(book_html))
        target = _redirect_target(page)
        if target is not None:
            if not target.is_file():
                problems[rel] = [f"redirects to {target}, which is not there"]
            continue  # the target page is checked on its own
        found: list[str] = []
        t0 = time.monotonic()
        try:
            chromium.open(page.as_uri(), timeout=PAGE_TIMEOUT_S)
            result = chromium.evaluate(PAGE_CHECK_JS % {"timeout_ms": PAGE_TIMEOUT_S * 1000},
                                       timeout=PAGE_TIMEOUT_S + 10)
            found += result["problems"]
            equations += result["nmath"]
            images += result["nimages"]
        except BrowserError as exc:
            found.append(str(exc))
        timings.append((time.monotonic() - t0, rel))
        checked += 1
        for req in chromium.requests:
            if is_remote(req["url"]):
                found.append(f"asks the network for {req['url']} ({req['type'] or 'request'})")
        for fail in chromium.failed:
            if is_remote(fail["url"]):
                continue  # already reported above
            if fail["error"] == "net::ERR_ABORTED" and not fail["blocked"]:
                continue  # cancelled by the page itself, e.g. on navigation
            found.append(f"could not load {fail['url']}: {fail['error']} {fail['blocked']}".strip())
        for exc_text in chromium.exceptions:
            found.append(f"JavaScript error: {exc_text[:300]}")
        if found:
            problems[rel] = found
    slowest = max(timings, default=(0.0, "-"))
    print(f"\nchecked {checked} pages in Chromium ({equations} equations, {images} images), "
          f"slowest {slowest[1]} ({slowest[0]:.1f} s)")
    return problems


def assert_no_browser_problems(book_html: Path, chromium) -> None:
    problems = browser_problems(book_html, chromium)
    report = "\n".join(f"{page}:\n  - " + "\n  - ".join(items) for page, items in problems.items())
    assert not problems, f"{len(problems)} of the book's pages are broken as a reader sees them:\n{report}"


def test_every_page_renders_offline(book_html, chromium):
    """Every page, opened as a reader opens it, typesets its math, shows its images,
    shows no error, loads all its local files and asks for nothing outside the machine."""
    assert_no_browser_problems(book_html, chromium)


def test_front_page_screenshot(book_html, chromium):
    """A PNG of the front page for people to look at, in book/_build/screenshots/."""
    chromium.open((book_html / "index.html").as_uri(), timeout=PAGE_TIMEOUT_S)
    chromium.evaluate(PAGE_CHECK_JS % {"timeout_ms": PAGE_TIMEOUT_S * 1000}, timeout=PAGE_TIMEOUT_S + 10)
    out = chromium.screenshot(book_html.parent / "screenshots" / "index.png")
    print(f"\nscreenshot of the front page: {out}")
    assert out.stat().st_size > 10_000, f"{out} is suspiciously small: a blank page?"
    target = _redirect_target(book_html / "index.html")
    if target is not None:
        at = chromium.evaluate("location.href")
        assert at == target.as_uri(), f"index.html should lead to {target.as_uri()}, the browser is at {at}"


def test_every_toc_entry_has_a_page(book_html):
    """A build that stopped half-way (make book --keep-going) leaves chapters out: none may be missing."""
    import yaml

    if os.environ.get("CBERS_SRP_BOOK_HTML"):
        pytest.skip("CBERS_SRP_BOOK_HTML points at another book; its toc is not book/_toc.yml")
    toc = yaml.safe_load((ROOT / "book" / "_toc.yml").read_text())
    files = []

    def walk(node):
        if isinstance(node, dict):
            for key in ("root", "file"):
                if key in node:
                    files.append(node[key])
            for value in node.values():
                walk(value)
        elif isinstance(node, list):
            for item in node:
                walk(item)

    walk(toc)
    missing = [f for f in files
               if not (book_html / (str(Path(f).with_suffix("")) + ".html")).is_file()]
    assert not missing, f"the book's toc lists pages that were not built: {missing}"


def test_errata_and_simulation_pages_present(book_html):
    """Issue 4: the book has its errata page and its simulation chapter."""
    names = [str(p.relative_to(book_html)) for p in _pages(book_html)]
    for needed in ("errata", "04-simulation"):
        assert any(needed in n for n in names), \
            f"the built book has no page whose name contains {needed!r}; it has {names}"


# --- the figures the reader turns (cbers_srp.interactive) ---------------------------------

FIGURE_CLASS = "cbers-turnable"
# Wait until each figure on the page is drawn, then report what plotly drew.
FIGURES_JS = r"""
(async () => {
  const deadline = Date.now() + %(timeout_ms)d;
  const sleep = ms => new Promise(r => setTimeout(r, ms));
  const boxes = [...document.querySelectorAll('div.%(cls)s')];
  while (boxes.some(b => !b.classList.contains('cbers-turnable-drawn')) && Date.now() < deadline) await sleep(50);
  return {
    plotly_scripts: [...document.querySelectorAll('script[src]')].filter(s => /plotly(\.min)?\.js/.test(s.src)).map(s => s.src),
    figures: boxes.map(b => {
      const gd = b.querySelector('.js-plotly-plot');
      const img = b.querySelector('img.cbers-turnable-static');
      const canvases = gd ? [...gd.querySelectorAll('canvas')] : [];
      return {
        id: b.id, drawn: b.classList.contains('cbers-turnable-drawn'),
        svg: gd ? gd.querySelectorAll('svg.main-svg').length : 0,
        gl: canvases.filter(c => c.width > 0 && c.height > 0).length,
        traces: gd && gd._fullData ? gd._fullData.length : 0,
        no_webgl: gd ? /WebGL is not supported/i.test(gd.innerText) : false,
        static_hidden: img ? getComputedStyle(img).display === 'none' : null,
        steps: gd && gd.layout.sliders && gd.layout.sliders[0] ? gd.layout.sliders[0].steps.length : 0,
      };
    }),
  };
})()
"""
# The slider's rail, in window coordinates, after scrolling the figure into view; and a
# fingerprint of what the slider's steps change (those traces' x, y, z).
RAIL_JS = r"""
(() => {
  const b = document.getElementById(%(id)s);
  b.scrollIntoView({block: 'center'});
  const gd = b.querySelector('.js-plotly-plot');
  const rail = gd.querySelector('.slider-rail-touch-rect') || gd.querySelector('.slider-rail-rect');
  const r = rail.getBoundingClientRect();
  return {left: r.left, top: r.top, width: r.width, height: r.height};
})()
"""
STATE_JS = r"""
(() => {
  const gd = document.getElementById(%(id)s).querySelector('.js-plotly-plot');
  const slider = gd.layout.sliders[0];
  const traces = slider.steps[0].args[2];
  const values = traces.map(i => ['x', 'y', 'z'].map(c => Array.from(gd._fullData[i][c] || [])));
  return {active: slider.active, fingerprint: JSON.stringify(values)};
})()
"""


def test_interactive_figures_draw_and_their_sliders_move_them(book_html, chromium):
    """Each figure of cbers_srp.interactive draws in Chromium with the network off (plotly's
    SVG layers and its WebGL canvas, no "WebGL is not supported"), plotly.js is loaded once
    from the build on each page that has a figure and on no other page, and a click on each
    figure's slider rail moves the slider and changes the traces its steps update."""
    import json

    marker = f'class="{FIGURE_CLASS}"'
    pages = [p for p in _pages(book_html) if marker in p.read_text(errors="replace")]
    assert pages, f"no page of {book_html} holds an interactive figure (class {FIGURE_CLASS})"
    problems, n_figures = [], 0
    for page in _pages(book_html):
        rel = str(page.relative_to(book_html))
        if page in pages or _redirect_target(page) is not None:
            continue
        if "plotly" in "".join(re.findall(r'<script[^>]+src="([^"]+)"', page.read_text(errors="replace"))):
            problems.append(f"{rel}: has no interactive figure but loads plotly.js")
    for page in pages:
        rel = str(page.relative_to(book_html))
        chromium.open(page.as_uri(), timeout=PAGE_TIMEOUT_S)
        found = chromium.evaluate(FIGURES_JS % {"timeout_ms": PAGE_TIMEOUT_S * 1000, "cls": FIGURE_CLASS},
                                  timeout=PAGE_TIMEOUT_S + 10)
        scripts = found["plotly_scripts"]
        if len(scripts) != 1 or not scripts[0].startswith("file:") or "_static/plotly/" not in scripts[0]:
            problems.append(f"{rel}: plotly.js should be loaded once from _static/plotly/, found {scripts}")
        for req in chromium.requests:
            if is_remote(req["url"]):
                problems.append(f"{rel}: asks the network for {req['url']}")
        for fig in found["figures"]:
            n_figures += 1
            where = f"{rel}#{fig['id']}"
            if not fig["drawn"]:
                problems.append(f"{where}: plotly did not draw the figure within {PAGE_TIMEOUT_S:.0f} s")
                continue
            if fig["svg"] < 1 or fig["gl"] < 1 or fig["no_webgl"] or fig["traces"] < 3:
                problems.append(f"{where}: drawn but empty (svg layers {fig['svg']}, WebGL canvases "
                                f"{fig['gl']}, traces {fig['traces']}, 'WebGL not supported': {fig['no_webgl']})")
            if fig["static_hidden"] is not True:
                problems.append(f"{where}: the still picture should hide once the figure is drawn")
            if fig["steps"] < 2:
                problems.append(f"{where}: no slider with steps")
                continue
            fid = json.dumps(fig["id"])
            before = chromium.evaluate(STATE_JS % {"id": fid})
            rail = chromium.evaluate(RAIL_JS % {"id": fid})
            time.sleep(0.3)  # let the scroll settle
            rail = chromium.evaluate(RAIL_JS % {"id": fid})
            chromium.click(rail["left"] + 0.7 * rail["width"], rail["top"] + 0.5 * rail["height"])
            deadline = time.monotonic() + 10.0
            after = before
            while time.monotonic() < deadline:
                after = chromium.evaluate(STATE_JS % {"id": fid})
                if after["active"] != before["active"] and after["fingerprint"] != before["fingerprint"]:
                    break
                time.sleep(0.1)
            if after["active"] == before["active"]:
                problems.append(f"{where}: a click on the slider's rail did not move it "
                                f"(still at step {after['active']})")
            elif after["fingerprint"] == before["fingerprint"]:
                problems.append(f"{where}: the slider moved to step {after['active']} but the figure "
                                "did not change")
        for exc_text in chromium.exceptions:
            problems.append(f"{rel}: JavaScript error: {exc_text[:300]}")
    print(f"\nchecked {n_figures} interactive figures on {len(pages)} pages")
    assert n_figures >= 3, f"expected the three interactive figures, found {n_figures}"
    assert not problems, "interactive figures broken:\n  - " + "\n  - ".join(problems)
