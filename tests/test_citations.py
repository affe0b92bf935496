"""Citations: every source in book/references.bib is cited with {cite} where the book uses
it (so the bibliography page can list only what is cited, ``:cited:``), every key cited
exists, and the chapters cite in one way: no author-year typed by hand for a source that
has an entry (the role renders every citation in the bibliography's one style)."""

from __future__ import annotations

import re
import sys
from pathlib import Path

import nbformat
import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "book" / "_ext"))
import page_checks  # noqa: E402

BIB = ROOT / "book" / "references.bib"
SOURCES = sorted((ROOT / "notebooks").glob("*.ipynb")) + sorted((ROOT / "book").glob("*.md"))
CITE = re.compile(r"\{cite(?::\w+)?\}`([^`]*)`")


def _text(path: Path) -> str:
    """The Markdown of a page, figure captions included (myst-nb parses them as MyST)."""
    if path.suffix != ".ipynb":
        return path.read_text(encoding="utf-8")
    nb = nbformat.read(path, as_version=4)
    parts = [c.source for c in nb.cells if c.cell_type == "markdown"]
    parts += [c.metadata.get("mystnb", {}).get("figure", {}).get("caption", "") for c in nb.cells]
    return "\n\n".join(parts)


def _cited() -> set[str]:
    return {k.strip() for p in SOURCES for m in CITE.finditer(_text(p)) for k in m.group(1).split(",")}


def _keys() -> list[str]:
    return re.findall(r"^@\w+\{([^,\s]+),", BIB.read_text(encoding="utf-8"), re.M)


def test_every_bibliography_entry_is_cited_where_it_is_used():
    uncited = sorted(set(_keys()) - _cited())
    assert not uncited, f"entries of references.bib that no page cites with {{cite}}: {uncited}"
    assert ":cited:" in (ROOT / "book" / "bibliography.md").read_text(encoding="utf-8")


def test_every_cited_key_has_an_entry():
    unknown = sorted(_cited() - set(_keys()))
    assert not unknown, f"{{cite}} keys missing from references.bib: {unknown}"


def test_each_entry_once():
    keys = _keys()
    assert len(keys) == len(set(keys)), sorted(k for k in keys if keys.count(k) > 1)


def _surname(entry_key: str) -> str:
    return re.match(r"[a-z]+", entry_key).group(0)


@pytest.mark.parametrize("path", SOURCES, ids=lambda p: p.name)
def test_no_author_year_typed_by_hand(path):
    """'Markley & Crassidis 2014' typed in the prose of a page, for a source that has an
    entry, should be {cite:t}`markley2014` (the bibliography page names its sources in its
    own words)."""
    if path.name == "bibliography.md":
        return
    surnames = {_surname(k) for k in _keys()}
    prose, _ = page_checks.markdown_prose(_text(path))
    for phrase in page_checks.ALLOWED_PHRASES:            # "IAU 2015" names a resolution
        prose = prose.replace(phrase, " ")
    typed = [m.group(0) for m in page_checks.CITATION.finditer(prose)
             if m.group(0).split()[0].strip("&(,'’s").lower() in surnames
             or re.split(r"[\s,(']", m.group(0))[0].lower() in surnames]
    assert not typed, f"{path.name}: author-year typed by hand: {typed}"
