"""The book's notebooks executed several at a time before Sphinx reads them (issue 16).

Sphinx reads the pages one after another (Jupyter Book's ``sphinx_multitoc_numbering``
is not parallel-safe, so ``-j`` falls back to a serial read, which ``-W`` makes an
error), and myst-nb executes each notebook as it reads it: a clean build waited for every
kernel in turn while the machine's other cores were idle.  ``book/build.py`` therefore
calls :func:`preexecute` first: every page of the table of contents that is a notebook
(an ``.ipynb``, or a MyST Markdown notebook) is executed in a pool of processes, one
kernel per process, exactly as myst-nb's ``force`` mode executes it (jupyter-cache's
``single_nb_execution``, in the notebook's own folder, the book's timeout, errors not
allowed), and each one that succeeds is put in a jupyter-cache made for this build alone.
Sphinx then runs with this extension, which switches myst-nb to its ``cache`` mode on
that folder: each notebook is matched by the hash of its code cells and takes its outputs
from the cache.  The pages are the same as in ``force`` mode, bit for bit
(``tests/test_book_preexecute.py``); only the waiting is shared.  (Sphinx's intermediate
``_build/jupyter_execute`` differs: myst-nb's ``cache`` mode writes each notebook there as
it read it, without the outputs it merged in, and the same glue data in another key order.)

Nothing can be stale: the folder is new for every build and removed after it
(``book/build.py``), and the book's ``_config.yml`` keeps ``execute_notebooks: force``,
so Jupyter Book run by hand never reads a cache.  A notebook that fails here is left out
of the cache: myst-nb executes it again while it reads it and fails the build with its
own message, as it does without this.  At the end of the read this extension reports
how many notebooks came from the cache (``preexecuted: N of M notebooks``); the tests
require all of them.
"""

from __future__ import annotations

import os
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

ENV = "CBERS_SRP_NB_CACHE"
"""The cache folder handed to the Sphinx run (unset: myst-nb's ``force`` mode as configured)."""


def notebook_pages(root: Path, toc: dict) -> list[Path]:
    """The pages of ``toc`` (Jupyter Book's ``_toc.yml``, read) that myst-nb executes, in
    the order of the table of contents: ``.ipynb`` files and MyST Markdown notebooks."""
    from myst_nb.core.read import is_myst_markdown_notebook

    files = [toc["root"]]
    stack = list(toc.get("chapters", [])) + [c for p in toc.get("parts", [])
                                            for c in p.get("chapters", [])]
    while stack:
        entry = stack.pop(0)
        if "file" in entry:
            files.append(entry["file"])
        stack[:0] = entry.get("sections", [])
    pages = []
    for name in files:
        for suffix in (".ipynb", ".md"):
            path = root / f"{name}{suffix}"
            if path.is_file():
                if suffix == ".ipynb" or is_myst_markdown_notebook(path.read_text("utf8")):
                    pages.append(path)
                break
    return pages


def read_notebook(path: Path, myst_extensions) -> object:
    """The notebook as myst-nb's Sphinx parser reads it (``myst_nb.core.read``), so that
    its code cells, and so its hash in the cache, are those myst-nb looks up."""
    import nbformat
    from myst_nb.core.read import read_myst_markdown_notebook
    from myst_parser.config.main import MdParserConfig

    text = path.read_text("utf8")
    if path.suffix == ".ipynb":
        return nbformat.reads(text, as_version=4)
    config = MdParserConfig(enable_extensions=set(myst_extensions))
    return read_myst_markdown_notebook(text, config=config, add_source_map=True, path=str(path))


def _init(env: dict) -> None:
    # The kernels inherit this environment: the one book/build.py gives Sphinx's run.
    os.environ.clear()
    os.environ.update(env)


def _execute(path: Path, myst_extensions, timeout):
    from jupyter_cache.executors.utils import single_nb_execution

    t0 = time.monotonic()
    try:
        nb = read_notebook(path, myst_extensions)
        result = single_nb_execution(nb, cwd=str(path.parent), timeout=timeout,
                                     allow_errors=False, meta_override=True)
    except Exception as exc:  # a kernel that died or did not start: Sphinx tries it again
        return path, None, time.monotonic() - t0, type(exc).__name__
    if result.err is not None:
        err = result.err
        # A cell's error as the kernel named it (its first line), for the build's log.
        said = f"{getattr(err, 'ename', '')}: {getattr(err, 'evalue', '')}".strip(": ")
        shown = type(err).__name__ + (f"; {said.splitlines()[0][:300]}" if said else "")
        return path, None, result.time, shown
    return path, nb, result.time, None


def preexecute(pages, cache_dir: Path, *, workers: int, env: dict, myst_extensions=(),
               timeout=None, root: Path | None = None) -> dict:
    """Execute ``pages`` (notebook paths) in ``workers`` processes and put each that
    succeeds in a new jupyter-cache at ``cache_dir``; {path: seconds, or None if it
    failed}.  Prints a line per notebook as it finishes, in myst-nb's words."""
    from jupyter_cache import get_cache
    from jupyter_cache.base import CacheBundleIn

    cache = get_cache(str(cache_dir))
    seconds: dict = {}
    t0 = time.monotonic()
    # Forked on Linux (nothing to import again; book/build.py has no threads), spawned
    # elsewhere (macOS's system libraries are not safe across fork).
    import multiprocessing
    import sys

    method = "fork" if sys.platform.startswith("linux") else "spawn"
    with ProcessPoolExecutor(max_workers=workers, mp_context=multiprocessing.get_context(method),
                             initializer=_init, initargs=(env,)) as pool:
        futures = [(p, pool.submit(_execute, p, tuple(myst_extensions), timeout)) for p in pages]
        for page, fut in futures:
            try:
                path, nb, took, error = fut.result()
            except Exception as exc:  # the pool itself broke: this one is left to Sphinx
                path, nb, took, error = page, None, 0.0, type(exc).__name__
            shown = path.relative_to(root) if root else path
            if nb is None:
                seconds[path] = None
                print(f"{shown}: failed before Sphinx ({error}); Sphinx executes it again",
                      flush=True)
                continue
            cache.cache_notebook_bundle(CacheBundleIn(nb, str(path),
                                                      data={"execution_seconds": took}),
                                        check_validity=False, overwrite=True)
            seconds[path] = took
            print(f"{shown}: Executed notebook in {took:.2f} seconds", flush=True)
    print(f"{len(pages)} notebooks executed {workers} at a time in "
          f"{time.monotonic() - t0:.1f} s, before Sphinx", flush=True)
    return seconds


# --- the Sphinx side --------------------------------------------------------------------

def _use_cache(app, config) -> None:
    folder = os.environ.get(ENV, "").strip()
    if folder:
        config.nb_execution_mode = "cache"
        config.nb_execution_cache_path = folder


def _report(app, env) -> None:
    folder = os.environ.get(ENV, "").strip()
    if not folder:
        return
    from jupyter_cache import get_cache

    data = getattr(env, "nb_metadata", {})
    pages = sorted(d for d, m in data.items() if m.get("exec_data"))
    # preexecute() only caches notebooks; myst-nb adds a project record for each notebook
    # it has to execute itself (one that failed before, or whose hash did not match).
    again = sorted(str(Path(r.uri).name) for r in get_cache(folder).list_project_records())
    print(f"preexecuted: {len(pages) - len(again)} of {len(pages)} notebooks taken from the "
          f"cache" + (f"; executed by Sphinx: {', '.join(again)}" if again else ""), flush=True)


def setup(app):
    app.connect("config-inited", _use_cache)
    app.connect("env-updated", _report)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
