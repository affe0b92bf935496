"""Each chapter notebook executed once per test session (fast mode, no display), shared by
tests/test_notebooks.py (does it run?) and tests/test_exercises.py (are its worked solutions
right?), so that the five chapters run once, not twice; and what a built page glued
(:func:`book_glue`), for the tests that read the built book."""

from __future__ import annotations

import ast
import functools
import json
import os
from pathlib import Path

import nbformat
from nbclient import NotebookClient

_ENV = {"CBERS_SRP_FAST": "1", "MPLBACKEND": "Agg"}


def _run(path: Path, env: dict[str, str]) -> nbformat.NotebookNode:
    """The notebook at ``path`` run top to bottom in a fresh kernel that starts with ``env``
    added to this process's environment (which is restored afterwards)."""
    nb = nbformat.read(path, as_version=4)
    saved = {k: os.environ.get(k) for k in env}
    os.environ.update(env)               # the kernel inherits the environment it starts in
    try:
        NotebookClient(nb, timeout=600, kernel_name="python3",
                       resources={"metadata": {"path": str(path.parent)}}).execute()
    finally:
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v
    return nb


@functools.cache
def executed(path: Path) -> nbformat.NotebookNode:
    """The notebook at ``path`` run top to bottom in a fresh kernel (fast mode); raises
    nbclient's CellExecutionError, naming the cell, on any error."""
    return _run(path, _ENV)


@functools.cache
def executed_for(path: Path, tle_path: Path, sat: str) -> nbformat.NotebookNode:
    """:func:`executed` for another satellite: the kernel starts with ``CBERS_SRP_TLE`` and
    ``CBERS_SRP_SAT`` set to ``tle_path`` and ``sat`` (a name or a NORAD number), as
    ``make book TLE=... SAT=...`` sets them."""
    return _run(path, {**_ENV, "CBERS_SRP_TLE": str(tle_path), "CBERS_SRP_SAT": sat})


def glued(nb: nbformat.NotebookNode) -> dict[str, object]:
    """Every value the executed notebook glued (myst-nb ``glue``), by name: numbers and
    strings as Python values read back from their text/plain form."""
    out: dict[str, object] = {}
    for cell in nb.cells:
        for o in cell.get("outputs", []):
            name = o.get("metadata", {}).get("scrapbook", {}).get("name")
            if name is None:
                continue
            meta = o["metadata"]["scrapbook"]
            text = o.get("data", {}).get(meta.get("mime_prefix", "") + "text/plain", "")
            try:
                out[name] = ast.literal_eval(text)
            except (ValueError, SyntaxError):
                out[name] = text
    return out


def book_glue(executed: Path) -> dict[str, str]:
    """{key: text} that a page of the built book glued: myst-nb writes each page's glue
    outputs to ``_build/jupyter_execute/<page>.glue.json``; ``executed`` is that page's
    path there (``.../jupyter_execute/notebooks/06-momentum.ipynb``), whatever its suffix."""
    data = json.loads(executed.with_suffix(".glue.json").read_text(encoding="utf-8"))
    return {k: v["data"]["text/plain"] for k, v in data.items()}
