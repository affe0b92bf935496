"""Numbering that cannot confuse: the book's chapters are numbered 01-06, the report's
chapters 1-7, and both have equations, figures and tables with numbers like 3.4 and 6.1.

Each chapter's title names the report's chapter in one form, "(Report ch. N ...)" (or
"(not in the report)" for the book's own momentum chapter), and
wherever the prose means the report it says so: "report Eq. 5.5", "report Fig. 6.10",
"report ch. 4", "the report's Table 6.1". A bare "Eq. 5.5" or "chapter 5" in the prose of a
chapter, the introduction or the errata page fails here; textbook references (a citation's
year or role just before, or the textbook's own "Eq. 9-41" numbering) are left alone, and a
link to one of the book's own chapters is a {doc} role, not a number.
"""

from __future__ import annotations

import re
import sys
from pathlib import Path

import nbformat
import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "book" / "_ext"))
import page_checks  # noqa: E402

CHAPTERS = [ROOT / "notebooks" / f"{n}.ipynb" for n in
            ("01-frames", "02-orbit", "03-srp-theory", "04-simulation", "05-environment",
             "06-momentum")]
PAGES = [ROOT / "book" / "intro.md", ROOT / "book" / "errata.md"]

_KW = r"(?:Eqs?\.|Equations?|Figs?\.?|Figures?|Tables?|Secs?\.|Sections?|[Cc]hapters?|ch\.)"
_NUM = r"\d+(?:\.\d+)*[a-i]?(?:-[a-i])?"
REF = re.compile(rf"(?<![\w.]){_KW}\s{_NUM}(?:\s*(?:-|–|,|and|to)\s*(?:{_KW}\s)?{_NUM})*")
SAYS_REPORT = re.compile(r"(?:[Rr]eport(?:'s)?\s*\(?|[Rr]eport(?:'s)?\s(?:own\s)?"
                         r"|[Rr]eport(?:'s)?\b[^.]{0,160}\bits\s)$")
CITED = re.compile(r"(?:(?:19|20)\d\d[a-z]?\)?,?\s*\(?\s*"
                   r"(?:(?:Sec\.|Eq\.|Table|Fig\.|Algorithm)\s[\d.\-]+,?\s*)?"
                   r"|Curtis\s|Vallado\s)$")
TEXTBOOK = re.compile(r"^\S+\s\d+-\d+")          # Vallado's Eq. 9-41: a textbook's numbering
TITLE = re.compile(r"^# .+\((?:Report ch\. \d(?: and Sec\. \d\.\d)?(?:: [^)]+)?|not in the report)\)$", re.M)


def bare_report_references(md: str) -> list[str]:
    """The references in the prose of ``md`` to a numbered equation, figure, table, section or
    chapter that neither say "report" nor belong to a cited textbook."""
    # A citation role counts as a year: "{cite:t}`vallado2013`, Eq. 9-41" is the textbook's.
    prose, _ = page_checks.markdown_prose(re.sub(r"\{cite:\w+\}`[^`]*`", "Cited 2000", md))
    bare = []
    for m in REF.finditer(prose):
        before = prose[max(0, m.start() - 200):m.start()]
        if SAYS_REPORT.search(before) or CITED.search(before) or TEXTBOOK.match(m.group(0)):
            continue
        if re.match(r"[Cc]hapters?\s0", m.group(0)):          # the book's own "chapter 05"
            continue
        bare.append(f"...{' '.join(before[-40:].split())} [{m.group(0)}]")
    return bare


def _markdown(path: Path) -> str:
    if path.suffix == ".ipynb":
        nb = nbformat.read(path, as_version=4)
        return "\n\n".join(c.source for c in nb.cells if c.cell_type == "markdown")
    return path.read_text(encoding="utf-8")


@pytest.mark.parametrize("path", CHAPTERS + PAGES, ids=lambda p: p.name)
def test_references_to_the_report_say_report(path):
    bare = bare_report_references(_markdown(path))
    assert not bare, (f"{path.name}: references that do not say they are the report's "
                      f"(write 'report Eq. 5.5', or link the book's chapter with {{doc}}):\n  "
                      + "\n  ".join(bare))


@pytest.mark.parametrize("path", CHAPTERS, ids=lambda p: p.name)
def test_chapter_title_names_the_report_chapter(path):
    first = nbformat.read(path, as_version=4).cells[0].source
    assert TITLE.search(first), f"{path.name}: title should end (Report ch. N): {first.splitlines()[0]!r}"


@pytest.mark.parametrize("text, found", [
    ("as Eq. 5.5 shows", 1), ("from chapter 5 on", 1), ("(Figs 6.6-6.8)", 1), ("## Table 4.1: x", 1),
    ("report Eq. 5.5 and Eq. 6.2", 0), ("the report's Table 6.1", 0), ("(Vallado 2013, Eq. 9-41)", 0),
    ("Markley & Crassidis 2014, Eq. 3.167", 0), ("{cite:p}`x`, Sec. 3.4", 0), ("see chapter 05", 0),
    ("the report draws its Figs 6.1-6.5", 0), ("the code `Eq. 5.5`", 0),
])
def test_the_numbering_scan_finds_bare_references(text, found):
    assert len(bare_report_references(text)) == found, bare_report_references(text)
