"""The reader's apparatus: each chapter links its words to the glossary at their first use
({term}, which also puts them in the index), names its topics in the index ({index}), and its
Prerequisites link the notation page and the glossary."""

from __future__ import annotations

import re
from pathlib import Path

import nbformat
import pytest

ROOT = Path(__file__).resolve().parents[1]
CHAPTERS = [ROOT / "notebooks" / f"{n}.ipynb" for n in
            ("01-frames", "02-orbit", "03-srp-theory", "04-simulation", "05-environment",
             "06-momentum")]
TERM = re.compile(r"\{term\}`(?:[^`<]*<([^>`]+)>|([^`]+))`")


def _glossary_terms() -> set[str]:
    text = (ROOT / "book" / "glossary.md").read_text(encoding="utf-8")
    block = text.split("```{glossary}", 1)[1].split("```", 1)[0]
    return {line.strip().lower() for line in block.splitlines() if line.strip() and not line.startswith(" ")}


def _markdown(path: Path) -> str:
    nb = nbformat.read(path, as_version=4)
    return "\n\n".join(c.source for c in nb.cells if c.cell_type == "markdown")


@pytest.mark.parametrize("path", CHAPTERS, ids=lambda p: p.name)
def test_chapter_links_its_terms_to_the_glossary(path):
    md = _markdown(path)
    targets = [(a or b).strip().lower() for a, b in TERM.findall(md)]
    assert len(targets) >= 4, f"{path.name}: only {len(targets)} {{term}} links"
    unknown = sorted(set(targets) - _glossary_terms())
    assert not unknown, f"{path.name}: {{term}} targets missing from the glossary: {unknown}"
    assert len(targets) == len(set(targets)), f"{path.name}: a term linked twice (link the first use only)"


@pytest.mark.parametrize("path", CHAPTERS, ids=lambda p: p.name)
def test_chapter_has_index_entries_and_links_notation_and_glossary(path):
    md = _markdown(path)
    assert "```{index}" in md, f"{path.name}: no index entries"
    prereq = md.split("## Prerequisites", 1)[1].split("\n## ", 1)[0]
    assert "{doc}`../book/notation`" in prereq and "{doc}`../book/glossary`" in prereq, \
        f"{path.name}: the Prerequisites should link the notation page and the glossary"
