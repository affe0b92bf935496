"""The book's notebooks executed two at a time before Sphinx reads them
(``book/_ext/preexecute.py``, issue 16): Sphinx takes every notebook from the cache, the pages
are the same bit for bit as when Sphinx executes them one by one, a notebook that fails there
(an error in a cell, a kernel that dies) is left out of the cache, so that Sphinx executes it
itself, and a pre-execution that cannot run at all leaves them all to Sphinx.
"""

from __future__ import annotations

import filecmp
import os
import sys
from pathlib import Path

import nbformat
import pytest
import yaml

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "book" / "_ext"))
import preexecute  # noqa: E402

from test_rerun import _build  # noqa: E402  (book/build.py as make book runs it)

from cbers_srp.tle import REAL_TLE_PATHS  # noqa: E402

TOC = yaml.safe_load((ROOT / "book" / "_toc.yml").read_text())
CONFIG = yaml.safe_load((ROOT / "book" / "_config.yml").read_text())
EXTENSIONS = CONFIG["parse"]["myst_enable_extensions"]


def test_the_notebook_pages_are_the_tocs_executable_pages():
    pages = [p.relative_to(ROOT).as_posix() for p in preexecute.notebook_pages(ROOT, TOC)]
    chapters = sorted(p.name for p in (ROOT / "notebooks").glob("0*.ipynb"))
    assert [p for p in pages if p.startswith("notebooks/")] == [f"notebooks/{c}" for c in chapters]
    assert pages[0] == "book/intro.md" and "book/errata.md" in pages
    # Plain Markdown pages (no jupytext top-matter) are not notebooks: nothing to execute.
    assert "book/glossary.md" not in pages and "book/bibliography.md" not in pages


def _notebook(path: Path, *sources: str) -> Path:
    nb = nbformat.v4.new_notebook()
    nb.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3", "language": "python"}
    nb.cells = [nbformat.v4.new_markdown_cell("# A page")]
    nb.cells += [nbformat.v4.new_code_cell(s) for s in sources]
    nbformat.write(nb, path)
    return path


def test_a_good_notebook_is_cached_under_myst_nbs_hash_and_a_failing_one_is_not(tmp_path,
                                                                                capsys):
    from jupyter_cache import get_cache

    good = _notebook(tmp_path / "good.ipynb", "import os\nprint(os.getcwd())", "6 * 7")
    bad = _notebook(tmp_path / "bad.ipynb", "1 / 0")
    dead = _notebook(tmp_path / "dead.ipynb", "import os\nos._exit(3)")   # the kernel dies
    cache_dir = tmp_path / "cache"
    seconds = preexecute.preexecute([good, bad, dead], cache_dir, workers=2,
                                    env=dict(os.environ), myst_extensions=EXTENSIONS, timeout=120)
    assert seconds[bad] is None and seconds[dead] is None and seconds[good] > 0
    out = capsys.readouterr().out
    # the cell's error named, for the build's log
    assert ("bad.ipynb: failed before Sphinx (CellExecutionError; ZeroDivisionError: division by "
            "zero); Sphinx executes it again") in out
    assert "dead.ipynb: failed before Sphinx (DeadKernelError); Sphinx executes it again" in out
    assert "good.ipynb: Executed notebook in" in out
    cache = get_cache(str(cache_dir))
    # Matched by the hash of the notebook as myst-nb reads it; its outputs come from the run,
    # which ran in the notebook's own folder, as myst-nb runs it.
    record = cache.match_cache_notebook(preexecute.read_notebook(good, EXTENSIONS))
    code = [c for c in cache.get_cache_bundle(record.pk).nb.cells if c.cell_type == "code"]
    assert code[0].outputs[0]["text"].strip() == str(tmp_path)
    assert code[1].outputs[0]["data"]["text/plain"] == "42"
    for failed in (bad, dead):
        with pytest.raises(KeyError):
            cache.match_cache_notebook(preexecute.read_notebook(failed, EXTENSIONS))
    assert cache.list_project_records() == []       # Sphinx's own executions would add these


@pytest.mark.skipif(not hasattr(os, "sched_setaffinity") or len(os.sched_getaffinity(0)) < 2,
                    reason="needs two usable cores and os.sched_setaffinity")
def test_the_pages_are_those_of_sphinxs_own_execution_bit_for_bit(tmp_path):
    n_pages = len(preexecute.notebook_pages(ROOT, TOC))
    two = _build(tmp_path / "two", REAL_TLE_PATHS["cbers4"])
    assert two.returncode == 0, two.stdout[-3000:] + two.stderr[-3000:]
    assert f"{n_pages} notebooks executed 2 at a time" in two.stdout
    assert f"preexecuted: {n_pages} of {n_pages} notebooks taken from the cache\n" in two.stdout
    one = _build(tmp_path / "one", REAL_TLE_PATHS["cbers4"], one_core=True)  # Sphinx executes
    assert one.returncode == 0, one.stdout[-3000:] + one.stderr[-3000:]
    assert "preexecuted:" not in one.stdout and "at a time" not in one.stdout
    a, b = tmp_path / "two" / "_build", tmp_path / "one" / "_build"
    assert not list(a.glob(".nb-cache-*")), "the build's cache was left behind"
    files = sorted(p.relative_to(a / "html") for p in (a / "html").rglob("*") if p.is_file())
    assert files == sorted(p.relative_to(b / "html") for p in (b / "html").rglob("*") if p.is_file())
    compared = [f for f in files if f.name != "_build-inputs.json"]   # it holds the build time
    _, differ, errors = filecmp.cmpfiles(a / "html", b / "html", [str(f) for f in compared],
                                         shallow=False)
    assert not differ and not errors, differ[:10] + errors[:10]


def test_a_pre_execution_that_cannot_run_leaves_the_notebooks_to_sphinx(tmp_path, monkeypatch,
                                                                      capsys):
    """It is only a speed-up: if the pool cannot run at all, book/build.py says so in one
    line and Sphinx executes the notebooks itself (no cache named); no folder is left."""
    import importlib.util

    spec = importlib.util.spec_from_file_location("book_build_pre", ROOT / "book" / "build.py")
    build = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(build)

    def cannot(*args, **kwargs):
        raise OSError("no processes here")

    monkeypatch.setattr(build.preexecute, "preexecute", cannot)
    monkeypatch.setattr(build, "usable_cores", lambda: 2)   # as on two cores
    with build._preexecuted(tmp_path, {}) as cache:
        assert cache is None
    assert "could not be executed before Sphinx (OSError: no processes here)" in capsys.readouterr().out
    assert list((tmp_path / "_build").iterdir()) == []
