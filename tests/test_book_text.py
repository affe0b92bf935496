"""Every number in the book's prose is computed or quoted from the report, and the pages
that state the same fact agree.

The chapters' Markdown (notebooks/*.ipynb) and the Markdown pages (book/*.md) are scanned
for numbers, and for words that state a counted or compared result ("eight entries", "an
order of magnitude"), that come neither from a glue (``{glue:text}`key```, filled in by the
build from the computation) nor from a marked quotation of the report (``{report}`97,25
minutos```); references (Eq. 3.4, Fig. 6.10), citations' years and names with digits (SGP4)
are allowed.  The same rules run on the built HTML in ``book/build.py`` (the page checks),
and here on the default book, which also shows that the errata page and the chapters, built
for the same TLE, glue the same values under the same names.
"""

from __future__ import annotations

import sys
from pathlib import Path

import nbformat
import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "book" / "_ext"))
import page_checks  # noqa: E402
from notebook_run import book_glue  # noqa: E402

NOTEBOOKS = sorted((ROOT / "notebooks").glob("*.ipynb"))
# Every Markdown page of the book but the bibliography, a page of data (volumes, pages, years).
PAGES = sorted(p for p in (ROOT / "book").glob("*.md") if p.name != "bibliography.md")


def _markdown_of(path: Path) -> str:
    if path.suffix == ".ipynb":
        nb = nbformat.read(path, as_version=4)
        return "\n\n".join(c.source for c in nb.cells if c.cell_type == "markdown")
    text = path.read_text(encoding="utf-8")
    return text.split("---", 2)[2] if text.startswith("---") else text   # drop the front matter


@pytest.mark.parametrize("path", NOTEBOOKS + PAGES, ids=lambda p: p.name)
def test_no_number_in_the_prose_is_typed_by_hand(path):
    prose, math = page_checks.markdown_prose(_markdown_of(path))
    stray = page_checks.stray_numbers(prose, math)
    assert not stray, (f"{path.name}: numbers in the prose that are neither glued from the "
                       f"computation nor marked as the report's:\n  " + "\n  ".join(stray))


@pytest.mark.parametrize("text, found", [
    ("the shadow lasts 33.7 min of 98.8 min", ["33.7", "98.8"]),
    ("eight entries disagree", ["eight entries"]),
    ("an order of magnitude below SRP", ["an order of magnitude"]),
    ("about a third of each orbit", ["a third of"]),
    ("a lever arm of $6.5$ m and $4.6\\times10^{-4}$ N m", ["6.5", "10^{-4}"]),
    ("epoch 2021-01-31 00:00 UTC", ["2021"]),
])
def test_the_scan_finds_typed_numbers(text, found):
    stray = " ".join(page_checks.stray_numbers(*page_checks.markdown_prose(text)))
    for f in found:
        assert repr(f) in stray or f in stray, (f, stray)


@pytest.mark.parametrize("text", [
    "the umbra lasts {glue:text}`umbra_min` of the {glue:text}`orbit_min` orbit",
    "the report's {report}`97,25 minutos` (Eq. 3.4, Figs 6.6-6.8, Table 6.2, chapter 5)",
    "SGP4, J2, WGS84, IGRF-14, NRLMSIS 2.1 (Vallado 2013; Montenbruck & Gill 2000, Sec. 3.4.2)",
    "1. an ordered list item\n2. and another, with $\\sin 2\\alpha$ and $E_{k+1}$ in it",
    "a rotation of $\\alpha - 270°$ about $OZ$; `test_errata_eq_3_6a_e_x_sign` in `tests/x.py`",
])
def test_the_scan_allows_computed_quoted_and_structural_numbers(text):
    assert page_checks.stray_numbers(*page_checks.markdown_prose(text)) == []


@pytest.fixture(scope="module")
def default_book():
    from test_book_browser import current_book

    html = current_book()
    return html.parent / "jupyter_execute", html


def test_chapters_and_the_errata_page_state_the_same_values(default_book):
    """Built for the report's TLE (the default), a fact glued under one name on the errata
    page and in a chapter is one value: they call the same cbers_srp.facts functions."""
    executed, _ = default_book
    errata = book_glue(executed / "book" / "errata.ipynb")
    assert len(errata) > 40
    shared = {}
    for nb in sorted((executed / "notebooks").glob("*.ipynb")):
        g = book_glue(nb)
        for key in set(g) & set(errata):
            shared[f"{nb.stem}:{key}"] = (g[key], errata[key])
    for must in ("04-simulation:umbra_min", "04-simulation:umbra_share", "04-simulation:orbit_min",
                 "05-environment:verdict_4a", "05-environment:density_change", "02-orbit:mu_egm96"):
        assert must in shared, f"{must} is not glued on both pages: {sorted(shared)}"
    differ = {k: v for k, v in shared.items() if v[0] != v[1]}
    assert not differ, f"the chapters and the errata page disagree: {differ}"


def test_the_default_book_passes_the_page_checks(default_book):
    _, html = default_book
    assert page_checks.check_book(html) == []


def test_page_checks_catch_bad_figures_nan_and_stray_numbers(tmp_path):
    """The page checks on a page that has each fault once (so the checks can fail)."""
    page = tmp_path / "p.html"
    page.write_text(
        '<html><body><article class="bd-article"><h1>T</h1>'
        '<p>The shadow lasts 33.7 min; the report says <span class="report-value">97,25 minutos</span>, '
        'we compute <span class="pasted-text">97.2 min</span> (Eq. 3.4).</p>'
        '<figure><img alt="3f2a9c0d4b1e7a6c5d8e9f0a1b2c3d4e.png" src="3f2a9c0d4b1e7a6c5d8e9f0a1b2c3d4e.png">'
        '<figcaption><span class="caption-number">Fig. 1 </span>A plot.</figcaption></figure>'
        '<figure><figcaption><span class="caption-number">Fig. 2 </span>Nothing (not in the report).'
        '</figcaption></figure>'
        '<img alt="A line plot of the torque against time over one orbit." src="x.png">'
        '<div class="cell_output"><pre>mean = nan N m\n[1, 2, ..., 9]</pre></div>'
        '</article></body></html>', encoding="utf-8")
    problems = "\n".join(page_checks.check_page(page, "p.html"))
    for what in ("'33.7'", "alt text does not describe", "does not end by naming the report figure",
                 "a figure with no image", "an image outside a figure", "shows 'nan'", "clipped text output"):
        assert what in problems, (what, problems)
    assert "97.2" not in problems and "97,25" not in problems and "3.4" not in problems
