"""The printed edition (``make pdf``): one PDF with every page of the book, its figures,
its numbered equations, every font embedded and no missing glyph.

Read with Debian's poppler-utils (``pdftotext``, ``pdffonts``, ``pdfimages``; ``.ci/run``
installs them) and checked against the book's own sources: the title of every page in
``book/_toc.yml``, the equation numbers and images of the printed single page, and
fontconfig (which Chromium draws its text with) for every character of the PDF's text.

The PDF is ``$CBERS_SRP_BOOK_PDF`` if set, else ``book/_build/pdf/cbers-srp.pdf``, which
``make pdf`` brings up to date first (it prints nothing again when the PDF in place was
printed from a book built from the current inputs; book/pdf.py).
"""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
from pathlib import Path

import pytest
import yaml

from test_book_browser import make_current

ROOT = Path(__file__).resolve().parents[1]
DEFAULT_PDF = ROOT / "book" / "_build" / "pdf" / "cbers-srp.pdf"
PRINT_PAGE = ROOT / "book" / "_build" / "singlehtml" / "print.html"
TOOLS = ("pdftotext", "pdffonts", "pdfimages", "fc-list")
# Private-use code points are the theme's icon font (FontAwesome), drawn from the web font
# the page ships, which fontconfig does not know.
PRIVATE_USE = (0xE000, 0xF8FF)


def _need_tools():
    missing = [t for t in TOOLS if shutil.which(t) is None]
    if missing:
        msg = (f"{', '.join(missing)} missing: the PDF check needs Debian's poppler-utils and "
               "fontconfig (apt-get install poppler-utils fontconfig; .ci/run does this)")
        if os.environ.get("CI", "").lower() not in ("", "0", "false", "no"):
            pytest.fail(msg)
        pytest.skip(msg)


@pytest.fixture(scope="module")
def pdf() -> Path:
    _need_tools()
    env_pdf = os.environ.get("CBERS_SRP_BOOK_PDF")
    if env_pdf:
        assert Path(env_pdf).is_file(), f"CBERS_SRP_BOOK_PDF={env_pdf} is not a file"
        return Path(env_pdf)
    make_current("pdf")
    assert DEFAULT_PDF.is_file() and PRINT_PAGE.is_file(), "make pdf succeeded but wrote no PDF"
    return DEFAULT_PDF


@pytest.fixture(scope="module")
def text(pdf) -> str:
    return subprocess.run(["pdftotext", "-enc", "UTF-8", str(pdf), "-"], check=True,
                          capture_output=True).stdout.decode("utf-8")


def _flat(s: str) -> str:
    return " ".join(s.split())


def _toc_titles() -> dict[str, str]:
    """Each page of book/_toc.yml and its title (the first '# ' heading of its source)."""
    toc = yaml.safe_load((ROOT / "book" / "_toc.yml").read_text())
    files = [toc["root"]] + [c["file"] for c in toc.get("chapters", [])]
    titles = {}
    for f in files:
        for suffix in (".ipynb", ".md"):
            src = ROOT / (f + suffix)
            if src.is_file():
                break
        if src.suffix == ".ipynb":
            cells = json.loads(src.read_text())["cells"]
            lines = [ln for c in cells if c["cell_type"] == "markdown"
                     for ln in "".join(c["source"]).splitlines()]
        else:
            lines = src.read_text().splitlines()
        heading = next(ln for ln in lines if ln.startswith("# "))
        titles[f] = re.sub(r"[`*]", "", heading[2:]).strip()
    return titles


def test_pdf_holds_every_page_of_the_book(pdf, text):
    """Every page of the toc (every chapter, the errata page, the bibliography...) is in
    the PDF under its title, and the PDF has at least one page per toc entry."""
    flat = _flat(text)
    titles = _toc_titles()
    missing = {f: t for f, t in titles.items() if _flat(t) not in flat}
    assert not missing, f"the PDF lacks these pages (file: title): {missing}"
    pages = int(re.search(r"^Pages:\s+(\d+)", subprocess.run(
        ["pdfinfo", str(pdf)], capture_output=True, text=True, check=True).stdout, re.M).group(1))
    assert pages >= len(titles), f"{pages} pages for {len(titles)} toc entries"
    assert "Bibliography" in flat and "Errata" in flat


def test_pdf_has_the_numbered_equations_and_the_figures(pdf, text):
    """Each equation number of the printed page (Sphinx's and MathJax's \\tag{...}) is in the
    PDF's text, and the PDF holds at least as many images as the page shows."""
    page = PRINT_PAGE.read_text(errors="replace") if not os.environ.get("CBERS_SRP_BOOK_PDF") else None
    if page is None:
        pytest.skip("CBERS_SRP_BOOK_PDF points at another PDF; its page is unknown")
    flat = _flat(text)
    numbers = re.findall(r'class="eqno">\((\d+(?:\.\d+)*)\)', page)
    tags = re.findall(r"\\tag\{([0-9.]+)\}", page)
    assert numbers or tags, "the printed page has no numbered equation"
    missing = [n for n in numbers + tags if f"({n})" not in flat]
    assert not missing, f"equation numbers missing from the PDF: {missing}"
    shown = len(re.findall(r"<img\b", page))
    listing = subprocess.run(["pdfimages", "-list", str(pdf)], capture_output=True, text=True,
                             check=True).stdout.splitlines()[2:]
    images = sum(1 for row in listing if row.split()[2] == "image")
    assert shown > 0 and images >= shown, f"the page shows {shown} images, the PDF holds {images}"


def test_pdf_embeds_every_font(pdf):
    rows = subprocess.run(["pdffonts", str(pdf)], capture_output=True, text=True,
                          check=True).stdout.splitlines()[2:]
    assert rows, "pdffonts lists no font"
    not_embedded = [r for r in rows if r.split()[-5] != "yes"]
    assert not not_embedded, "fonts not embedded:\n" + "\n".join(not_embedded)


def test_pdf_has_no_missing_glyph(text):
    """No replacement character, and every character of the PDF's text is covered by a font
    that fontconfig knows (Chromium's fallback on Linux: a character no font covers prints
    as an empty box)."""
    assert "\ufffd" not in text, "the PDF's text holds the replacement character U+FFFD"
    chars = sorted({c for c in text if ord(c) > 127 and not PRIVATE_USE[0] <= ord(c) <= PRIVATE_USE[1]})
    assert chars, "no non-ASCII character at all: is the text extraction working?"
    uncovered = [f"{c!r} U+{ord(c):04X}" for c in chars
                 if not subprocess.run(["fc-list", f":charset={ord(c):x}", "family"],
                                       capture_output=True, text=True).stdout.strip()]
    assert not uncovered, f"no installed font has these characters: {uncovered}"
