"""book/build.py: what counts as an input of the book, so that a rebuild rebuilds; the build
folder's lock and staging; and the page check that pages name no machine.

The digest of a build's inputs (every CBERS_SRP_* setting and the content of the file it
names, the package, the notebooks, the book's files, the lock file) must change when any
of them changes, and only then.  The builds themselves are tests/test_rerun.py's.
"""

from __future__ import annotations

import importlib.util
import json
import os
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "book" / "_ext"))
import page_checks  # noqa: E402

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
    (tree / "book" / "_build.lock").write_text("123\n")                  # the build's lock
    (tree / "book" / "_build.stage-abc" / "_build").mkdir(parents=True)  # another build's staging
    (tree / "book" / "_build.stage-abc" / "_build" / "x.html").write_text("")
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


# --------------------------------------------------------------------------- one build at a time

def test_a_second_lock_on_the_build_folder_is_refused_naming_the_holder(tmp_path):
    """flock locks an open file: a second build, even in this very process, is refused with
    one line naming the pid written by the holder; once the holder is done it is free."""
    with build.build_lock(tmp_path):
        assert (tmp_path / build.LOCK).read_text() == f"{os.getpid()}\n"
        with pytest.raises(build.BuildBusy) as busy, build.build_lock(tmp_path, "make pdf"):
            pass
        assert str(busy.value).startswith(f"make pdf: another build (pid {os.getpid()}) is using")
        assert "\n" not in str(busy.value)
    with build.build_lock(tmp_path):
        pass


def test_the_lock_never_follows_a_symlink(tmp_path):
    victim = tmp_path / "victim.txt"
    victim.write_text("mine\n")
    out = tmp_path / "out"
    out.mkdir()
    (out / build.LOCK).symlink_to(victim)
    with pytest.raises(build.BuildBusy, match="symlink there is refused"), build.build_lock(out):
        pass
    assert victim.read_text() == "mine\n" and (out / build.LOCK).is_symlink()
    (out / build.LOCK).unlink()
    os.mkfifo(out / build.LOCK)                    # nor a FIFO (open would not even block)
    with pytest.raises(build.BuildBusy, match="not a regular file"), build.build_lock(out):
        pass


def test_each_build_stages_in_a_folder_of_its_own(tmp_path):
    (tmp_path / (build.STAGE_PREFIX + "killed")).mkdir()       # left by a build killed outright
    a = build.new_staging(tmp_path)
    assert not (tmp_path / (build.STAGE_PREFIX + "killed")).exists()
    b = build.new_staging(tmp_path)
    assert a != b and a.parent == b.parent == tmp_path and a.name.startswith(build.STAGE_PREFIX)
    build.drop_staging(a)
    build.drop_staging(b)
    assert not a.exists() and not b.exists()


def test_put_in_place_replaces_the_folder_whole(tmp_path):
    (tmp_path / "_build" / "html").mkdir(parents=True)
    (tmp_path / "_build" / "html" / "old.html").write_text("old")
    (tmp_path / "new" / "html").mkdir(parents=True)
    (tmp_path / "new" / "html" / "new.html").write_text("new")
    build.put_in_place(tmp_path / "new", tmp_path / "_build")
    assert [p.name for p in (tmp_path / "_build" / "html").iterdir()] == ["new.html"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["_build"]


# --------------------------------------------------------------------------- pages name no machine

def _page(tmp_path, body: str) -> Path:
    page = tmp_path / "_build" / "html" / "notebooks" / "x.html"
    page.parent.mkdir(parents=True, exist_ok=True)
    page.write_text(f"<html><head><title>x</title></head><body><article class='bd-article'>{body}"
                    f"</article></body></html>", encoding="utf-8")
    return page


def _machine(tmp_path, body):
    page = _page(tmp_path, body)
    return page_checks.check_machine(page, "notebooks/x.html")


@pytest.mark.parametrize("shown", [
    f"<p>Built for X, from the TLE file {ROOT}/src/cbers_srp/data/tle/x.tle.</p>",   # the project
    f"<p>read from {Path.home()}/elements/my.tle</p>",                              # the home folder
    "<p>cached in /tmp/cbers-srp-gp/answer.json</p>",                               # the temporary folder
    "<p>see /home/ana/sat.tle</p>", "<p>see /Users/ana/sat.tle</p>",                # anyone's
    r"<p>see C:\Users\ana\sat.tle</p>",
    "<p><a href='file:///tmp/x/y.csv'>the table</a></p>",                           # in a link
    f"<img src='{ROOT}/book/_build/html/_images/a.png' alt='x'>",                   # in an image
])
def test_a_page_that_shows_an_absolute_path_fails(tmp_path, shown):
    problems = _machine(tmp_path, shown)
    assert len(problems) == 1 and "absolute path" in problems[0], problems


def test_a_page_that_shows_the_builds_own_folder_fails(tmp_path):
    """The build's output folder counts wherever it is (here under pytest's temporary folder)."""
    out = tmp_path / "_build" / "html"
    problems = _machine(tmp_path, f"<p>written to {out}/notebooks/torque_history.csv</p>")
    assert problems and "absolute path of the builder's disk" in problems[0], problems


@pytest.mark.parametrize("shown", [
    # warnings.showwarning's format, in a cell's stderr output, with or without the path
    "<div class='cell_output'><div class='output stderr'><pre>orbit.py:88: UserWarning: "
    "the span passes 30 days\n  warnings.warn(</pre></div></div>",
    "<div class='cell_output'><div class='output stream'><pre>RuntimeWarning: invalid value "
    "encountered in divide</pre></div></div>",
    "<div class='cell_output'><pre>Warning: the TLE is 40 days old</pre></div>",
    "<p>DeprecationWarning: this function is going away</p>",
])
def test_a_page_that_shows_a_python_warning_fails(tmp_path, shown):
    problems = _machine(tmp_path, shown)
    assert len(problems) == 1 and "a Python warning" in problems[0], problems


def test_a_page_without_the_machine_passes(tmp_path):
    """Relative paths, file names, URLs whose path holds /tmp/, the word "warning" in prose,
    an admonition titled Warning and code that a reader runs (which may call warnings) pass;
    an absolute path fails even in code (it is strict: the book's code names no disk)."""
    assert _machine(tmp_path, (
        "<p>Built for X, from the TLE file celestrak_active_20200122.tle "
        "(src/cbers_srp/data/tle/celestrak_active_20200122.tle).</p>"
        "<p>See <a href='https://example.org/tmp/home/x'>https://example.org/tmp/home/x</a>.</p>"
        "<div class='admonition warning'><p class='admonition-title'>Warning</p>"
        "<p>This model holds only for CBERS-4A; the code warns when the span is long.</p></div>"
        "<div class='cell_input'><pre>warnings.warn('x')  # RuntimeWarning: y</pre></div>")) == []


def test_the_book_check_runs_the_machine_check(tmp_path):
    html = tmp_path / "_build" / "html"
    _page(tmp_path, f"<p>from {ROOT}/my.tle</p>")
    (html / "index.html").write_text("<html><body><article class='bd-article'><p>Index.</p>"
                                     "</article></body></html>")
    problems = page_checks.check_book(html)
    assert any("absolute path of the builder's disk" in p and "notebooks/x.html" in p
               for p in problems), problems
