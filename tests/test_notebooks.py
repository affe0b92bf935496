"""Every notebook executes without a cell error, and is committed without outputs."""

from __future__ import annotations

import re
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


EXERCISE = re.compile(r"^(\d+)\. \*\*\((easy|medium|hard)(, on paper|, open question)?\)\*\*", re.M)
FOLDED = re.compile(r"^:::\{admonition\} (?:Solution|Discussion) (\d+)\n:class: dropdown$", re.M)


def _exercises(md: str) -> list[tuple[int, str, str]]:
    """(number, level, kind) of each exercise of the '## Exercises' section."""
    section = md.split("## Exercises", 1)[1].split("\n## ", 1)[0]
    return [(int(n), level, kind.strip(", ")) for n, level, kind in EXERCISE.findall(section)]


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_notebook_ends_with_exercises_and_folded_solutions(path):
    """Each chapter has at least four exercises for a course, each marked easy, medium or hard,
    at least one derivation on paper and one open question, and a folded solution (a dropdown
    admonition) for each; the worked solutions' code runs when the book builds and is folded
    (hide-cell). tests/test_exercises.py checks what the solutions compute."""
    nb = nbformat.read(path, as_version=4)
    md = "\n".join(c.source for c in nb.cells if c.cell_type == "markdown")
    assert "## Exercises" in md, f"{path.name}: no '## Exercises' section"
    exercises = _exercises(md)
    numbers = [n for n, _, _ in exercises]
    assert len(exercises) >= 4, f"{path.name}: {len(exercises)} graded exercises, a course needs four"
    assert numbers == list(range(1, len(numbers) + 1)), f"{path.name}: exercises numbered {numbers}"
    body = md.split("## Exercises", 1)[1].split("\n## ", 1)[0]
    listed = re.findall(r"^(\d+)\. ", body, re.M)
    assert len(listed) == len(exercises), f"{path.name}: an exercise without its easy/medium/hard label"
    kinds = [k for _, _, k in exercises]
    assert "on paper" in kinds, f"{path.name}: no derivation on paper"
    assert kinds.count("open question") == 1, f"{path.name}: needs exactly one open question"
    folded = sorted(int(n) for n in FOLDED.findall(md))
    assert folded == numbers, f"{path.name}: folded solutions {folded} for exercises {numbers}"
    hidden = [c for c in nb.cells if c.cell_type == "code" and "hide-cell" in c.metadata.get("tags", [])]
    assert hidden, f"{path.name}: no solution code cell tagged hide-cell"


def test_the_exercise_check_can_fail():
    md = "## Exercises\n\n1. **(easy)** a\n2. no label\n3. **(tough)** c\n\n## Summary\n"
    assert _exercises(md) == [(1, "easy", "")]
