"""What a page of the built book shows, checked: the build (``book/build.py``) and the
tests (``tests/test_book_text.py``, ``tests/test_rerun.py``) run :func:`check_book` on the HTML.

Each content page must show

- no ``NaN``, ``NaT``, ``None``, ``<NA>`` or ``inf`` in its text or tables;
- no clipped output: no ``...`` in a table or a text output (pandas and numpy
  shorten long outputs that way);
- only tables made by :mod:`cbers_srp.tables` in cell outputs (``table.cbers-table``),
  and in every table: a unit in the header of each column (or row, for
  ``units-in-rows`` tables) that holds numbers, unless it is declared dimensionless;
  no label that reads like code (``perigee_radius_km``); no number with six or more
  decimals (unless it has at most four significant figures, like ``0.0001522``); no time
  with fractions of a second; no ``-0.0``;
- every image in a figure with a numbered caption (``Fig. N``) that names the report
  figure it reproduces (``report Fig. 6.1``) or says it is not in the report, and an
  alt text that describes the image (not a file name or a hash); no figure without an
  image;
- no number in the prose that comes from neither the computation (a ``glue``, a cell's
  output) nor a marked quotation of the report (the ``{report}`` role): see
  :func:`stray_numbers`, which the tests also run on the chapters' Markdown sources;
- nothing of the builder's machine (:func:`check_machine`): no absolute path of its disk
  (the project, the home folder, the temporary folder, Python's installation, the build's
  own folder, or any ``/home/...``, ``/Users/...``, ``/root/...``, ``/tmp/...``) anywhere in
  the page's HTML, and no Python warning text (``UserWarning: ...``, a ``Warning:`` line,
  ``warnings.warn``) in its prose or its cells' outputs.

And the build ships no source maps (``*.map``, ``sourceMappingURL``).

The browser test (``tests/test_book_browser.py``) checks what needs a layout: display
math that scrolls instead of clipping, tables that fit, no console error.
"""

from __future__ import annotations

import re
from pathlib import Path

__all__ = ["check_book", "check_page", "content_pages", "stray_numbers", "markdown_prose", "SKIP_PAGES",
           "check_machine", "machine_paths", "machine_text"]

SKIP_PAGES = {"genindex.html", "search.html"}
# Pages of data, not prose: the bibliography lists volumes, pages and years.
NO_PROSE_CHECK = {"book/bibliography.html"}
BAD_WORDS = re.compile(r"(?<![\w-])(nan|NaN|NaT|None|<NA>|inf|-inf)(?![\w-])")
SNAKE = re.compile(r"^[a-z][a-z0-9]*(_[a-z0-9]+)+$")
MANY_DECIMALS = re.compile(r"(?<![\d.])\d+\.\d{6,}(?!\d)")


def _six_decimals(text: str) -> str | None:
    """A number shown with six or more decimals and more than four significant figures
    (pandas' ``0.123457``; ``0.0001522`` is four figures, and fine)."""
    for m in MANY_DECIMALS.finditer(text):
        if len(m.group(0).replace(".", "").lstrip("0")) > 4:
            return m.group(0)
    return None
SUBSECOND_TIME = re.compile(r"\d{2}:\d{2}:\d{2}\.\d+")
NEG_ZERO = re.compile(r"^[-\u2212]0(\.0+)?$")
NUMBER_CELL = re.compile(r"^[\u2212-]?\d[\d,]*(\.\d+)?( × 10[⁻⁰¹²³⁴⁵⁶⁷⁸⁹]+)?( .*)?$")
DATE = re.compile(r"^\d{4}-\d\d-\d\d")
HASHLIKE = re.compile(r"^[\w./-]*[0-9a-f]{16,}[\w./-]*$")

# --------------------------------------------------------------------------- numbers in prose

# "Eq. 3.4", "Figs 6.6-6.8", "Table 6.2", "Sec. 5.4", "chapters 4 and 6.1", "Example 2-1",
# "Eq. 3.16a-e and g", "Figures 6.11, 6.12 and 6.13": references, not values.
_REF_WORD = (r"(?:Eqs?|Equations?|Figs?|Figures?|Tables?|Secs?|Sections?|Chapters?|Ch|"
             r"Examples?|Algorithms?|Appendix|Problems?|Exercises?|Solutions?|Discussions?|Notes?|"
             r"Columns?|Lines?|Rows?|"
             # Portuguese, in the report's own words
             r"Equaç(?:ão|ões)|Figuras?|Tabelas?|Seç(?:ão|ões)|Capítulos?)")
_REF_ITEM = r"\d+(?:[.-]\d+)*[a-z]?(?:-[a-z]|-\d+(?:\.\d+)*[a-z]?)?"
REFERENCE = re.compile(
    rf"(?i:\b{_REF_WORD})\.?\s*{_REF_ITEM}(?:\s*(?:,|-|–|and|to|or|&|e)\s*(?:{_REF_ITEM}|[a-z]\b))*")
# "Vallado 2013", "Montenbruck & Gill 2000", "Mikkola's (1987)", "Ribeiro, 2021",
# "Knocke et al. 1988", "(Kopp & Lean 2011; ...)": the year of a citation.
CITATION = re.compile(
    r"(?:[A-Z][\w\u00c0-\u017f'’-]+(?:\s+et\s+al\.)?(?:'s|’s)?,?\s*\(?\s*|&\s+[A-Z][\w-]+\s*\(?)"
    r"(?:19|20)\d\d[a-z]?\b")
# Names of models, standards and tools that contain a number.
ALLOWED_PHRASES = ("1 AU", "NRLMSIS 2.1", "NRLMSIS 2.0", "NRLMSISE-00", "IGRF-14", "Natural Earth 1:110m",
                   "IAU 2015", "IAU 2012", "jupyter-book 1.0", "Jupyter Book 1.0", "Python 3.11",
                   "Spacetrack Report #3", "MathJax 3", "IAU-82", "GRS80", "1:110m")
_NUMBER = re.compile(r"(?<![\w.,\u2212-])[\u2212-]?\d+(?:[.,]\d+)*")
# Words that state a counted or compared result: they must be computed, like digits.
RESULT_WORDS = re.compile(
    r"\b(?:(?:one|two|three|four|five|six|seven|eight|nine|ten|eleven|twelve)\s+"
    r"(?:entries|maxima|minima|cycles|corrections|errors|mistakes|findings|iterations|"
    r"eclipses|seasons|decades|orders)|an order of magnitude|orders of magnitude|"
    r"a third of|two thirds of|a quarter of|a fifth of|a sixth of|a tenth of)\b", re.I)
# Angles that are part of a construction (R1(90° - δ), α - 270°), not results.
STRUCTURAL_ANGLES = re.compile(r"(?<![\d.])(?:90|180|270|360)\s*°")


def _numbers_outside_math(text: str) -> list[str]:
    found = []
    for m in _NUMBER.finditer(text):
        tok = m.group(0)
        before = text[max(0, m.start() - 1):m.start()]
        after = text[m.end():m.end() + 1]
        if before.isalpha() or before == "_" or after.isalpha() or after == "_":
            continue                            # SGP4, J2, WGS84, 3D, x_1
        if before == "-" and m.start() >= 2 and text[m.start() - 2].isalpha():
            continue                            # IGRF-14, IAU-82 (the hyphen was not a minus)
        line_start = text.rfind("\n", 0, m.start()) + 1
        if re.match(r"^\s*\d+\.\s", text[line_start:m.end() + 2]) and \
                text[line_start:m.start()].strip() == "":
            continue                            # "1. " starts an ordered list item
        ctx = re.sub(r"\s+", " ", text[max(0, m.start() - 40):m.end() + 25])
        found.append(f"{tok!r} in '...{ctx}...'")
    return found


def _numbers_in_math(tex: str) -> list[str]:
    """Numbers in inline math that are values: decimals, powers of ten, and integers of
    two or more digits that are not sub/superscripts; single digits are a formula's own
    constants ($1 - e^2$, $\\frac{2}{3}$)."""
    t = re.sub(r"\\tag\{[^}]*\}", "", tex)
    found = []
    for m in re.finditer(r"\d+(?:\.\d+)?", t):
        tok = m.group(0)
        before = t[max(0, m.start() - 2):m.start()]
        if before.endswith(("_", "^")) or before in ("_{", "^{"):
            continue
        if m.start() >= 1 and t[m.start() - 1].isalpha():
            continue                            # J2, x1
        if "." not in tok and len(tok) == 1:
            continue
        if tok in ("90", "180", "270", "360") and t[m.end():m.end() + 1] in ("°", "^") or \
                (tok in ("90", "180", "270", "360") and t[m.end():m.end() + 7].startswith("^\\circ")):
            continue
        if tok == "10" and t[m.end():m.end() + 1] == "^":
            found.append("10^" + t[m.end() + 1:m.end() + 8].split("}")[0] + "}")
            continue
        found.append(tok)
    return found


def stray_numbers(text: str, math: list[str] = ()) -> list[str]:
    """The numbers (and result words) in ``text`` that no rule allows: prose from which
    glued values, report quotations, code and display math have been removed already.
    ``math``: the inline math expressions of the same prose, checked by their own rule.

    Allowed: references (``Eq. 3.4``, ``Figs 6.6-6.8``, ``chapter 5``), years of
    citations (``Vallado 2013``), names with digits (``SGP4``, ``IGRF-14``,
    ``NRLMSIS 2.1``), the markers of ordered lists, the constructions' right angles
    (``90°``), and in math single digits and sub/superscripts.
    """
    t = text
    for phrase in ALLOWED_PHRASES:
        t = t.replace(phrase, " ")
    t = REFERENCE.sub(" ", t)
    t = CITATION.sub(" ", t)
    t = STRUCTURAL_ANGLES.sub(" ", t)
    found = _numbers_outside_math(t)
    found += [f"{w.group(0)!r} in '...{re.sub(chr(92) + 's+', ' ', t[max(0, w.start() - 40):w.end() + 25])}...'"
              for w in RESULT_WORDS.finditer(t)]
    for tex in math:
        found += [f"${tex}$: {tok}" for tok in _numbers_in_math(tex)]
    return found


# Roles whose content is computed or quoted: {glue:text}`key`, {glue:md}`key`, {glue}`key`,
# {report}`97.25 min`; roles whose content is code or a reference: {cite:p}`x`, {numref}`x`...
_ROLE = re.compile(r"\{[\w:.-]+\}`[^`]*`")
_CODE_SPAN = re.compile(r"(`+)(?:(?!\1).)+?\1", re.S)
_FENCE = re.compile(r"^(```|~~~|:::)[^\n]*\n.*?^\1\s*$", re.S | re.M)
_DISPLAY = re.compile(r"\$\$.*?\$\$|\\begin\{(\w+\*?)\}.*?\\end\{\1\}", re.S)
_INLINE_MATH = re.compile(r"(?<![\\$])\$(?!\$)([^$]+?)(?<!\\)\$")
_HTML_COMMENT = re.compile(r"<!--.*?-->", re.S)
_LINK_TARGET = re.compile(r"\]\([^)]*\)")


def markdown_prose(md: str) -> tuple[str, list[str]]:
    """The prose of a MyST Markdown text with what :func:`stray_numbers` does not judge
    taken out (fenced blocks, display math, code spans, roles, link targets, HTML
    comments), and its inline math expressions."""
    t = _HTML_COMMENT.sub(" ", md)
    # Admonitions open with ":::{admonition} Title" and hold prose: keep their content.
    t = re.sub(r"^:::\{[^}]*\}.*$|^:::\s*$|^:[\w-]+:.*$", " ", t, flags=re.M)
    t = _FENCE.sub(" ", t)
    t = _DISPLAY.sub(" ", t)
    t = _ROLE.sub(" ", t)
    t = _CODE_SPAN.sub(" ", t)
    t = _LINK_TARGET.sub("]", t)
    math = _INLINE_MATH.findall(t)
    t = _INLINE_MATH.sub(" ", t)
    t = re.sub(r"\*\*|(?<!\w)\*(?=\S)|(?<=\S)\*(?!\w)", "", t)     # emphasis marks
    t = _INLINE_MATH.sub(" ", t)
    return t, math


# --------------------------------------------------------------------------- one page

def _text(el) -> str:
    return re.sub(r"\s+", " ", el.get_text(" ")).strip()


def _check_table(table, where: str, in_output: bool) -> list[str]:
    problems = []
    classes = table.get("class") or []
    if in_output and "cbers-table" not in classes and any(
            NUMBER_CELL.match(_text(td)) and not DATE.match(_text(td)) for td in table.select("td")):
        problems.append(f"{where}: a table of numbers not made by cbers_srp.tables (units and "
                        f"rounding unchecked): {_text(table)[:120]}")
        return problems
    rows = table.select("tr")
    head = [th for th in table.select("thead th")]
    for td in table.select("td, th"):
        text = _text(td)
        if BAD_WORDS.search(text):
            problems.append(f"{where}: a table shows {BAD_WORDS.search(text).group(0)!r}: {text[:80]}")
        if text in ("...", "…"):
            problems.append(f"{where}: a clipped table (a '...' cell)")
        if td.name == "th" and SNAKE.match(text):
            problems.append(f"{where}: a label that reads like code: {text!r}")
        if NEG_ZERO.match(text):
            problems.append(f"{where}: a table shows {text!r}")
        if _six_decimals(text):
            problems.append(f"{where}: a number with six or more decimals: {text!r}")
        if SUBSECOND_TIME.search(text):
            problems.append(f"{where}: a time with fractions of a second: {text!r}")
    if "cbers-table" not in classes:
        return problems
    body = [r for r in rows if r.find_parent("tbody") is not None]
    if "units-in-rows" in classes:
        for r in body:
            th = r.find("th")
            nums = [td for td in r.find_all("td") if NUMBER_CELL.match(_text(td)) and not DATE.match(_text(td))]
            if th is not None and nums and "[" not in _text(th) and not th.has_attr("data-dimensionless"):
                problems.append(f"{where}: the row {_text(th)!r} holds numbers but its label "
                                f"has no unit")
    else:
        cols = [th for th in head if "row-label" not in (th.get("class") or [])]
        for j, th in enumerate(cols):
            cells = [r.find_all("td")[j] for r in body if len(r.find_all("td")) > j]
            if any(NUMBER_CELL.match(_text(c)) and not DATE.match(_text(c)) for c in cells) \
                    and "[" not in _text(th) and not th.has_attr("data-dimensionless"):
                problems.append(f"{where}: the column {_text(th)!r} holds numbers but its "
                                f"header has no unit")
    return problems


def _check_figure(img, where: str) -> list[str]:
    problems = []
    alt = (img.get("alt") or "").strip()
    src = img.get("src") or ""
    if len(alt) < 20 or HASHLIKE.match(alt) or alt.endswith((".png", ".svg", ".jpg")) \
            or Path(src).name in alt:
        problems.append(f"{where}: an image whose alt text does not describe it: {alt[:80]!r}")
    fig = img.find_parent("figure")
    if fig is None:
        problems.append(f"{where}: an image outside a figure (no numbered caption): {src}")
        return problems
    cap = fig.find("figcaption")
    if cap is None or cap.select_one(".caption-number") is None:
        problems.append(f"{where}: a figure without a numbered caption: {src}")
        return problems
    text = _text(cap)
    if not re.search(r"\(report Figs?\.? \d[^)]*\)|\(not in the report[^)]*\)", text):
        problems.append(f"{where}: a caption that does not end by naming the report figure it "
                        f"reproduces, '(report Fig. 6.1)', or '(not in the report)': {text[:100]!r}")
    return problems


def _prose_numbers(article) -> list[str]:
    """Numbers in the page's prose that are neither computed nor quoted."""
    import copy

    art = copy.copy(article)
    for sel in (".cell_input", ".cell_output", "pre", "code", ".math", "span.math",
                "div.math", ".pasted-text", ".pasted-inline", ".report-value", ".bibtex-citation",
                ".caption-number", "script", "style", ".headerlink", "table.cbers-table",
                ".toctree-wrapper", ".bd-toc", "nav"):
        for el in art.select(sel):
            el.decompose()
    # MathJax source of inline math is \( ... \) text in the HTML before typesetting.
    text = art.get_text(" ")
    math = re.findall(r"\\\((.+?)\\\)", text)
    text = re.sub(r"\\\((.+?)\\\)|\\\[(.+?)\\\]", " ", text, flags=re.S)
    return stray_numbers(text, math)


def check_page(path: Path, rel: str) -> list[str]:
    from bs4 import BeautifulSoup

    soup = BeautifulSoup(path.read_text(encoding="utf-8"), "html.parser")
    article = soup.select_one("article.bd-article") or soup.select_one("article")
    if article is None:
        return []
    problems = []
    # Text shown: everything but the code a reader runs.
    shown = _without(article, (".cell_input", "code", "pre.literal-block", "script",
                                        "style", ".math"))
    for m in BAD_WORDS.finditer(shown.get_text(" ")):
        ctx = shown.get_text(" ")[max(0, m.start() - 60):m.end() + 40]
        problems.append(f"{rel}: the page shows {m.group(0)!r}: ...{re.sub(chr(10), ' ', ctx)}...")
        break
    for out in article.select(".cell_output pre, .cell_output .output.text_plain"):
        text = out.get_text()
        if re.search(r"(?<!\.)\.\.\.(?!\.)|…", text) and not re.search(r"\.\.\.\s*\]\(", text):
            problems.append(f"{rel}: a clipped text output ('...'): {text.strip()[:120]!r}")
    for i, table in enumerate(article.select("table")):
        problems += _check_table(table, f"{rel}, table {i + 1}",
                                 table.find_parent(class_="cell_output") is not None)
    for img in article.select("img"):
        problems += _check_figure(img, rel)
    for fig in article.select("figure"):
        # an image, a vector drawing, or an interactive (plotly) figure
        if fig.find("img") is None and fig.find("svg") is None and fig.select_one(".plotly-graph-div") is None:
            problems.append(f"{rel}: a figure with no image (did its cell draw nothing?): "
                            f"{_text(fig)[:100]!r}")
    for tok in ([] if rel in NO_PROSE_CHECK else _prose_numbers(article)):
        problems.append(f"{rel}: a number in the prose that is neither computed (glue) nor "
                        f"the report's (marked): {tok}")
    return problems


def _without(el, remove):
    import copy

    c = copy.copy(el)
    for sel in remove:
        for x in c.select(sel):
            x.decompose()
    return c


def content_pages(html: Path) -> list[Path]:
    """The built book's pages a reader reads (not its static files, sources, images, the
    index or the search page), sorted; the browser test opens the same pages."""
    html = Path(html)
    return [p for p in sorted(html.rglob("*.html"))
            if p.relative_to(html).parts[0] not in ("_static", "_sources", "_images")
            and str(p.relative_to(html)) not in SKIP_PAGES]


def check_book(html: Path) -> list[str]:
    """Every problem of every content page of the built book in ``html``, and of its
    static files (source maps)."""
    html = Path(html)
    if not (html / "index.html").is_file():
        return [f"{html}: no index.html (no book)"]
    problems = []
    paths = machine_paths(html)
    for p in content_pages(html):
        problems += check_page(p, str(p.relative_to(html)))
        problems += check_machine(p, str(p.relative_to(html)), paths)
    for p in sorted((html / "_static").rglob("*")):
        if p.suffix == ".map":
            problems.append(f"a source map is shipped: {p.relative_to(html)}")
        elif p.suffix in (".js", ".css") and b"sourceMappingURL" in p.read_bytes():
            problems.append(f"{p.relative_to(html)} points at a source map")
    problems += book_script_problems(html)
    return problems


# --- scripts the book did not put there (issue 23 item 1) -----------------------------------
# A name is data, escaped wherever it lands; this check is the net under that: any executable
# <script> or on* event-handler attribute in a built page that is not one of the book's own
# fails the build.  The book's own: scripts loaded from the book's files (a relative src),
# data blocks (JSON, Thebe's configuration), the inline scripts Sphinx and the theme write
# (matched whole, below) and cbers_srp.interactive's figure script.

_DATA_SCRIPT_TYPES = {"application/json", "text/x-thebe-config"}
# The theme's buttons (sphinx-book-theme: print, full screen), the only handlers it writes.
_BOOK_HANDLERS = {("button", "onclick", "window.print()"), ("button", "onclick", "toggleFullScreen()")}
_BOOK_INLINE_SCRIPTS = [re.compile(p, re.S) for p in (
    r"document\.documentElement\.dataset\.mode = localStorage\.getItem\(\"mode\"\) \|\| \"\"; "
    r"document\.documentElement\.dataset\.theme = localStorage\.getItem\(\"theme\"\) \|\| \"\";",
    r"let toggleHint(Show|Hide) = 'Click to (show|hide)';",
    r"let toggleOpenOnPrint = '(true|false)';",
    r"var togglebuttonSelector = '[.\w, -]+';",
    r"window\.MathJax = \{[^<>]*\}",
    r"DOCUMENTATION_OPTIONS\.pagename = '[\w/.-]+';",
    r"DOCUMENTATION_OPTIONS\.search_as_you_type = (true|false);",
    r"kernelName = '\w+'",
    r"// Activate the search field on page load let searchInput = document\.querySelector\("
    r"\"form\.bd-search input\"\); if \(searchInput\) \{ searchInput\.focus\(\); "
    r"searchInput\.select\(\); console\.log\(\"\[PST\]: Set focus on search field\.\"\); \}",
)]


def _book_figure_script(body: str) -> bool:
    """True for cbers_srp.interactive's script of one turnable figure (its template, one id)."""
    from cbers_srp.interactive import HTML_CLASS, figure_script

    m = re.match(rf"\(function \(\) \{{\s*var id = \"({HTML_CLASS}-[0-9a-f]{{12}})\";", body)
    return m is not None and body.strip() == figure_script(m.group(1)).strip()


def _foreign_script(attrs: dict, body: str) -> bool:
    src = attrs.get("src")
    if src is not None:
        return re.match(r"^([a-zA-Z][\w+.-]*:|//)", src.strip()) is not None  # not a book file
    if (attrs.get("type") or "").strip().lower() in _DATA_SCRIPT_TYPES:
        return False
    flat = " ".join(body.split())
    if any(p.fullmatch(flat) for p in _BOOK_INLINE_SCRIPTS):
        return False
    return not _book_figure_script(body)


def script_problems(page_html: str, where: str) -> list[str]:
    """The executable ``<script>`` elements and ``on*=`` event-handler attributes of one
    page's HTML that the book did not put there, one problem each, naming ``where``."""
    from html.parser import HTMLParser

    problems: list[str] = []

    class _Scan(HTMLParser):
        def __init__(self):
            super().__init__(convert_charrefs=True)
            self.script: dict | None = None
            self.body: list[str] = []

        def handle_starttag(self, tag, attrs):
            for name, value in attrs:
                if name.lower().startswith("on") and (tag, name, value) not in _BOOK_HANDLERS:
                    problems.append(f"{where}: an event-handler attribute the book did not "
                                    f"write: <{tag} {name}={(value or '')[:40]!r}>")
            if tag == "script":
                self.script, self.body = {k.lower(): v or "" for k, v in attrs}, []

        def handle_data(self, data):
            if self.script is not None:
                self.body.append(data)

        def handle_endtag(self, tag):
            if tag == "script" and self.script is not None:
                body = "".join(self.body)
                if _foreign_script(self.script, body):
                    problems.append(f"{where}: a <script> the book did not write: "
                                    f"{' '.join(body.split())[:60]!r}")
                self.script = None

    scan = _Scan()
    scan.feed(page_html)
    scan.close()
    return problems


def book_script_problems(html: Path) -> list[str]:
    """:func:`script_problems` of every HTML page of the built book in ``html`` (the index
    and the search page too)."""
    html = Path(html)
    out: list[str] = []
    for p in sorted(html.rglob("*.html")):
        if p.relative_to(html).parts[0] not in ("_static", "_sources"):
            out += script_problems(p.read_text(encoding="utf-8"), str(p.relative_to(html)))
    return out


__all__ += ["script_problems", "book_script_problems"]


# --------------------------------------------------------------------------- the builder's machine

# Folders that name a user or a machine's scratch space, whoever builds (a path that starts
# after a word character or a dot is part of a URL or a relative path, not a path of a disk).
_PATH_START = r"(?<![\w.~-])"
GENERIC_PATHS = re.compile(_PATH_START + r"(?:/home/|/Users/|/root/|/tmp/|/var/tmp/|/var/folders/"
                           r"|/private/var/|/private/tmp/)|\b[A-Za-z]:\\(?:Users|Documents and Settings)\\")
# A Python warning as warnings.showwarning prints it ("x.py:12: UserWarning: text"), a line
# that a stderr stream opens with "Warning:", or the call itself.
WARNING_TEXT = re.compile(r"\b(?:[A-Z][a-z]+)+Warning: |^\s*Warning: |\bwarnings\.warn\(", re.M)


def machine_paths(html: Path | None = None) -> list[str]:
    """The absolute paths of the builder's disk that no page may show: the project (this
    file's repository), the working folder, the home folder, the temporary folder,
    Python's installation, and the built book's folder ``html`` with its parents (but
    ``/`` and one-level folders such as ``/usr``), longest first."""
    import os
    import sys
    import tempfile

    found = {Path(__file__).resolve().parents[2], Path.cwd(), Path.home(),
             Path(tempfile.gettempdir()), Path(sys.prefix), Path(sys.base_prefix),
             Path(sys.exec_prefix)}
    if html is not None:
        h = Path(html).resolve()
        found.update([h, *h.parents])
    shown = set()
    for p in found:
        for q in (p, p.resolve()):
            if len(q.parts) > 2:                # not "/" nor "/usr"
                shown.add(str(q).rstrip(os.sep))
    return sorted(shown, key=len, reverse=True)


def machine_text(text: str, paths=(), *, warnings: bool = True) -> list[str]:
    """What ``text`` shows of the builder's machine: absolute paths (``paths``, from
    :func:`machine_paths`, and :data:`GENERIC_PATHS`) and, with ``warnings``, Python warning
    text (:data:`WARNING_TEXT`); each problem with its context."""
    found = []

    def ctx(m) -> str:
        return re.sub(r"\s+", " ", text[max(0, m.start() - 50):m.end() + 50])

    for path in paths:
        m = re.search(_PATH_START + re.escape(path) + r"(?![\w.-])", text)
        if m:
            found.append(f"an absolute path of the builder's disk ({path}): ...{ctx(m)}...")
    if not found:
        m = GENERIC_PATHS.search(text)
        if m:
            found.append(f"an absolute path of a user's or a scratch folder: ...{ctx(m)}...")
    m = WARNING_TEXT.search(text) if warnings else None
    if m:
        found.append(f"a Python warning: ...{ctx(m)}...")
    return found


def check_machine(path: Path, rel: str, paths=None) -> list[str]:
    """The page ``path`` names no machine: no absolute path of the builder's disk anywhere in
    its HTML (text, links, image sources), and no Python warning in what it shows (its
    prose and its cells' outputs, not the code a reader runs)."""
    from bs4 import BeautifulSoup

    raw = path.read_text(encoding="utf-8")
    paths = machine_paths(path.parent) if paths is None else paths
    problems = [f"{rel}: {p}" for p in machine_text(raw, paths, warnings=False)]
    article = BeautifulSoup(raw, "html.parser")
    article = article.select_one("article.bd-article") or article.select_one("article") or article
    shown = _without(article, (".cell_input", "script", "style"))
    problems += [f"{rel}: {p}" for p in machine_text(shown.get_text("\n"), warnings=True)
                 if p.startswith("a Python warning")]
    return problems
