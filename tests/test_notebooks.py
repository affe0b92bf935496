"""Every notebook executes without a cell error, and is committed without outputs."""

from __future__ import annotations

from pathlib import Path

import nbformat
import pytest

import notebook_run

ROOT = Path(__file__).resolve().parents[1]
NOTEBOOKS = sorted((ROOT / "notebooks").glob("*.ipynb"))


def test_there_are_notebooks():
    assert len(NOTEBOOKS) >= 2, "notebooks/ should hold the book's chapters"


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_notebook_committed_without_outputs(path):
    nb = nbformat.read(path, as_version=4)
    dirty = [i for i, c in enumerate(nb.cells)
             if c.cell_type == "code" and (c.get("outputs") or c.get("execution_count"))]
    assert not dirty, f"{path.name}: cells {dirty} hold outputs; clear them before committing"


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_notebook_skeleton(path):
    """Every chapter has the same skeleton: overview, prerequisites, content, summary."""
    nb = nbformat.read(path, as_version=4)
    heads = [line.strip("# ").strip().lower()
             for c in nb.cells if c.cell_type == "markdown"
             for line in c.source.splitlines() if line.startswith("## ")]
    for needed in ("overview", "prerequisites", "summary"):
        assert any(h.startswith(needed) for h in heads), f"{path.name} lacks a '## {needed}' section"


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_notebook_executes(path):
    notebook_run.executed(path)  # raises CellExecutionError, naming the cell, on any error


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_notebook_ends_with_exercises_and_folded_solutions(path):
    """Each chapter has exercises whose worked solutions run when the book builds and are
    folded in the HTML (a dropdown admonition for the text, a hide-cell tag for the code)."""
    nb = nbformat.read(path, as_version=4)
    md = "\n".join(c.source for c in nb.cells if c.cell_type == "markdown")
    assert "## Exercises" in md, f"{path.name}: no '## Exercises' section"
    assert ":class: dropdown" in md, f"{path.name}: no folded (dropdown) solution text"
    hidden = [c for c in nb.cells if c.cell_type == "code" and "hide-cell" in c.metadata.get("tags", [])]
    assert hidden, f"{path.name}: no solution code cell tagged hide-cell"
