"""book/build.py: what counts as an input of the book, so that a rebuild rebuilds.

The digest of a build's inputs (every CBERS_SRP_* setting and the content of the file it
names, the package, the notebooks, the book's files, the lock file) must change when any
of them changes, and only then.  The builds themselves are tests/test_rerun.py's.
"""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
_spec = importlib.util.spec_from_file_location("book_build", ROOT / "book" / "build.py")
build = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(build)


@pytest.fixture
def tree(tmp_path):
    """A small copy of the repository's layout."""
    (tmp_path / "src" / "cbers_srp").mkdir(parents=True)
    (tmp_path / "src" / "cbers_srp" / "srp.py").write_text("A = 1\n")
    (tmp_path / "src" / "cbers_srp" / "__pycache__").mkdir()
    (tmp_path / "src" / "cbers_srp" / "__pycache__" / "srp.cpython-311.pyc").write_bytes(b"x")
    (tmp_path / "notebooks").mkdir()
    (tmp_path / "notebooks" / "01-frames.ipynb").write_text("{}")
    (tmp_path / "notebooks" / "torque_history.csv").write_text("t_s\n0\n")   # a build's output
    (tmp_path / "book" / "_ext").mkdir(parents=True)
    (tmp_path / "book" / "errata.md").write_text("# Errata\n")
    (tmp_path / "book" / "_build" / "html").mkdir(parents=True)
    (tmp_path / "book" / "_build" / "html" / "index.html").write_text("old")
    (tmp_path / "requirements.lock").write_text("numpy==2\n")
    (tmp_path / "my.tle").write_text("line\n")
    return tmp_path


def _digest(tree, env=None):
    return build.digest(build.build_inputs(tree, env or {}))


def test_the_inputs_are_the_sources_not_the_build(tree):
    files = {str(p.relative_to(tree)) for p in build.source_files(tree)}
    assert files == {"src/cbers_srp/srp.py", "notebooks/01-frames.ipynb", "book/errata.md",
                     "requirements.lock"}


@pytest.mark.parametrize("change", [
    lambda t: (t / "src" / "cbers_srp" / "srp.py").write_text("A = 2\n"),        # the package
    lambda t: (t / "notebooks" / "01-frames.ipynb").write_text('{"cells": []}'),  # a chapter
    lambda t: (t / "book" / "errata.md").write_text("# Errata, corrected\n"),     # a book page
    lambda t: (t / "book" / "_ext" / "new.py").write_text(""),                    # an extension
    lambda t: (t / "requirements.lock").write_text("numpy==3\n"),                 # the pins
])
def test_any_source_change_changes_the_digest(tree, change):
    before = _digest(tree)
    change(tree)
    assert _digest(tree) != before


def test_what_the_build_writes_is_not_an_input(tree):
    before = _digest(tree)
    (tree / "book" / "_build" / "html" / "index.html").write_text("new")
    (tree / "src" / "cbers_srp" / "__pycache__" / "srp.cpython-311.pyc").write_bytes(b"y")
    (tree / "book" / "_build.failed").mkdir()
    (tree / "book" / "_build.failed" / "x.html").write_text("")
    # chapter 04's download, which every build (for any satellite) writes next to the notebook
    (tree / "notebooks" / "torque_history.csv").write_text("t_s\n0\n10\n")
    assert _digest(tree) == before


def test_settings_and_the_tle_file_they_name_are_inputs(tree):
    base = _digest(tree)
    with_tle = _digest(tree, {"CBERS_SRP_TLE": "my.tle"})
    assert with_tle != base
    assert _digest(tree, {"CBERS_SRP_TLE": "my.tle", "CBERS_SRP_SAT": "CBERS 4"}) != with_tle
    assert _digest(tree, {"CBERS_SRP_TLE": "my.tle", "CBERS_SRP_FAST": "1"}) != with_tle
    # a setting added later (e.g. a NORAD number) counts without a change here
    assert _digest(tree, {"CBERS_SRP_NORAD": "40336"}) != base
    (tree / "my.tle").write_text("another line\n")                                # same path, new content
    assert _digest(tree, {"CBERS_SRP_TLE": "my.tle"}) != with_tle
    # empty means unset; where the book goes and the force switch are not inputs
    assert _digest(tree, {"CBERS_SRP_SAT": " ", "CBERS_SRP_BOOK_OUT": "/x", "CBERS_SRP_FORCE": "1"}) == base


def test_the_change_is_described(tree):
    old = {"digest": "x", "inputs": build.build_inputs(tree, {})}
    (tree / "book" / "errata.md").write_text("changed\n")
    text = build._changed(old, build.build_inputs(tree, {"CBERS_SRP_SAT": "CBERS 4"}))
    assert "CBERS_SRP_SAT" in text and "book/errata.md" in text
    assert build._changed(None, build.build_inputs(tree, {})) == "no earlier book"


def test_the_stamp_of_the_book_in_place_is_read(tree):
    html = tree / "book" / "_build" / "html"
    assert build.read_stamp(html) is None
    (html / build.STAMP).write_text(json.dumps({"digest": "abc"}))
    assert build.read_stamp(html) == {"digest": "abc"}
