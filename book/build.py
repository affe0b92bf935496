"""Build the HTML book: check the chosen TLE, run Jupyter Book in a fresh folder, check the
pages, and only then put the new book in place.

``make book [TLE=path] [SAT=name|NORAD]`` calls this with the choice in the environment
variables ``CBERS_SRP_TLE`` and ``CBERS_SRP_SAT`` (the notebooks read the same variables,
so a notebook opened in JupyterLab builds for the same satellite); ``CBERS_SRP_FAST``
shortens the spans, ``CBERS_SRP_BOOK_OUT`` (a folder) moves the output from
``book/_build`` to ``$CBERS_SRP_BOOK_OUT/_build`` (the tests use both).

A rebuild rebuilds.  The build's inputs are every ``CBERS_SRP_*`` variable (and the
content of each file one of them names), the package's sources, the notebooks, the files
under ``book/``, the lock file and the Python version.  Their digest is written into the
book (``_build/html/_build-inputs.json``); when it equals the current one the book is
already current and nothing runs (``CBERS_SRP_FORCE=1`` builds anyway).  Otherwise every
page is built again from scratch, in ``_build.new``: every notebook is executed, and no
page of an earlier build is reused (Sphinx's own check of what is out of date does not
know about the TLE).  The new book's pages are then checked (``book/_ext/page_checks.py``:
no NaN, NaT or ``None``, tables with units, captions and alt text, no stray numbers...).

A failed build leaves no book that looks current: a bad TLE stops before any notebook
runs, with the ``TleError`` message as the last lines of the output; a notebook error, a
Sphinx warning (``-W``) or a failed page check ends the build, the previous book is
removed (it was built from other inputs) and the failed build's pages are kept in
``_build.failed`` for inspection.  Only a build that passes everything replaces
``_build``.
"""

from __future__ import annotations

import contextlib
import fnmatch
import hashlib
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "book" / "_ext"))
import preexecute  # noqa: E402  (book/_ext: the notebooks executed before Sphinx reads them)

STAMP = "_build-inputs.json"
# What the build reads besides the environment: the package, the chapters, the book.
SOURCE_DIRS = ("src/cbers_srp", "notebooks", "book")
SOURCE_FILES = ("requirements.lock", "pyproject.toml")
IGNORED_PARTS = {"_build", "_build.new", "_build.failed", "__pycache__", ".ipynb_checkpoints",
                 ".pytest_cache"}
# What the build itself writes among the sources (git ignores them too): chapter 04's
# download, written next to the notebook for the page's link.  An output, not an input: a
# build for one satellite must not make the book of another look out of date.
GENERATED = ("notebooks/*.csv",)


def _sha256(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def source_files(root: Path = ROOT) -> list[Path]:
    """Every file whose content the book depends on, sorted."""
    files = [root / f for f in SOURCE_FILES if (root / f).is_file()]
    for d in SOURCE_DIRS:
        for p in sorted((root / d).rglob("*")):
            rel = p.relative_to(root).parts
            if (p.is_file() and not IGNORED_PARTS.intersection(rel)
                    and not any(part.endswith(".egg-info") for part in rel)
                    and p.suffix not in (".pyc", ".pyo")
                    and not any(fnmatch.fnmatch("/".join(rel), g) for g in GENERATED)):
                files.append(p)
    return sorted(set(files))


def build_inputs(root: Path = ROOT, environ=None) -> dict:
    """The inputs of a build: ``env`` (every ``CBERS_SRP_*`` variable but the output
    folder and the force switch, with the sha256 of any file it names), ``sources``
    ({path: sha256}) and ``python``."""
    environ = os.environ if environ is None else environ
    env = {}
    for key in sorted(environ):
        if not key.startswith("CBERS_SRP_") or key in ("CBERS_SRP_BOOK_OUT", "CBERS_SRP_FORCE",
                                                       preexecute.ENV):
            continue
        value = environ[key].strip()
        if not value:
            continue                       # unset and empty mean the same
        entry = {"value": value}
        path = Path(value).expanduser()
        path = path if path.is_absolute() else root / path
        if path.is_file():
            entry["sha256"] = _sha256(path)
        env[key] = entry
    sources = {str(p.relative_to(root)): _sha256(p) for p in source_files(root)}
    return {"env": env, "sources": sources, "python": sys.version.split()[0]}


def digest(inputs: dict) -> str:
    return hashlib.sha256(json.dumps(inputs, sort_keys=True).encode()).hexdigest()


def read_stamp(folder: Path) -> dict | None:
    """The stamp a build wrote into ``folder`` (``digest``, ``built_for``, ``inputs``), or
    None; ``book/pdf.py`` reads the HTML book's and writes its own beside the PDF."""
    try:
        return json.loads((folder / STAMP).read_text())
    except (OSError, ValueError):
        return None


def output_folder() -> Path:
    """The folder that holds ``_build``: ``$CBERS_SRP_BOOK_OUT``, else ``book/``."""
    return Path(os.environ.get("CBERS_SRP_BOOK_OUT", "").strip() or ROOT / "book").resolve()


def forced() -> bool:
    """``CBERS_SRP_FORCE`` set: build even when the inputs are those of the build in place."""
    return bool(os.environ.get("CBERS_SRP_FORCE", "").strip())


def kernel_environment() -> dict:
    """The environment the notebooks run in, for every builder (``make book``, ``make pdf``)."""
    from cbers_srp import bookconfig

    env = dict(os.environ, PYDEVD_DISABLE_FILE_VALIDATION="1")
    # A non-interactive backend (MPLBACKEND=Agg, as tests set it) would make the kernel
    # draw no figure at all: the book's figures need matplotlib's inline backend.
    env.pop("MPLBACKEND", None)
    # Only jupyter_book() names a cache, one made for its run: never one from outside.
    env.pop(preexecute.ENV, None)
    if bookconfig.tle_path() is not None:
        # Notebooks run in notebooks/: hand them the path made absolute.
        env["CBERS_SRP_TLE"] = str(bookconfig.tle_path().resolve())
    return env


@contextlib.contextmanager
def _preexecuted(path_output: Path, env: dict):
    """A new jupyter-cache folder under ``path_output`` holding every notebook of the book,
    executed as many at a time as there are usable cores (``book/_ext/preexecute.py``), or
    None on one core (Sphinx's own serial execution is then as fast); removed afterwards."""
    from cbers_srp.workers import usable_cores

    cores = usable_cores()
    if cores < 2:
        yield None
        return
    import yaml

    config = yaml.safe_load((ROOT / "book" / "_config.yml").read_text())
    toc = yaml.safe_load((ROOT / "book" / "_toc.yml").read_text())
    pages = preexecute.notebook_pages(ROOT, toc)
    # Under _build, beside the builder's output: never among the book's sources.
    (path_output / "_build").mkdir(parents=True, exist_ok=True)
    folder = Path(tempfile.mkdtemp(prefix=".nb-cache-", dir=path_output / "_build"))
    try:
        try:
            preexecute.preexecute(pages, folder, workers=min(cores, len(pages)), env=env,
                                  myst_extensions=config["parse"]["myst_enable_extensions"],
                                  timeout=config["execute"]["timeout"], root=ROOT)
        except Exception as exc:  # only a speed-up: without it Sphinx executes them itself
            print(f"make book: the notebooks could not be executed before Sphinx "
                  f"({type(exc).__name__}: {exc}); Sphinx executes them one by one", flush=True)
            yield None
        else:
            yield folder
    finally:
        shutil.rmtree(folder, ignore_errors=True)


def jupyter_book(path_output: Path, builder: str = "html") -> int:
    """Run Jupyter Book on the whole book (warnings are errors) with ``builder``, writing
    ``path_output/_build/<builder>``, the notebooks executed beforehand as many at a time
    as there are cores (:func:`_preexecuted`); its exit status."""
    cmd = [
        str(Path(sys.executable).parent / "jupyter-book"), "build", ".",
        "--config", "book/_config.yml", "--toc", "book/_toc.yml",
        "--path-output", str(path_output), "--builder", builder, "-W", "-n", "--keep-going",
    ]
    env = kernel_environment()
    with _preexecuted(path_output, env) as cache:
        if cache is not None:
            env[preexecute.ENV] = str(cache)
        return subprocess.call(cmd, cwd=ROOT, env=env)


def _remove(path: Path) -> None:
    if path.is_symlink() or path.is_file():
        path.unlink()
    elif path.exists():
        shutil.rmtree(path)


def _changed(old: dict | None, new: dict) -> str:
    """A short description of what differs between two builds' inputs."""
    if old is None:
        return "no earlier book"
    o, n = old.get("inputs", {}), new
    parts = []
    if o.get("env") != n["env"]:
        keys = sorted(set(o.get("env", {})) | set(n["env"]))
        parts.append("settings " + ", ".join(k for k in keys
                                             if o.get("env", {}).get(k) != n["env"].get(k)))
    src_o, src_n = o.get("sources", {}), n["sources"]
    changed = sorted(k for k in set(src_o) | set(src_n) if src_o.get(k) != src_n.get(k))
    if changed:
        parts.append(f"{len(changed)} source file(s), e.g. {', '.join(changed[:3])}")
    if o.get("python") != n["python"]:
        parts.append("the Python version")
    return "; ".join(parts) or "nothing"


def main() -> int:
    from cbers_srp import bookconfig

    out = output_folder()
    build = out / "_build"
    html = build / "html"
    try:
        tle = bookconfig.book_tle()
    except (ValueError, OSError) as exc:  # TleError is a ValueError
        removed = _retire(build)
        print(f"\nmake book: cannot build for this TLE{removed}:\n{exc}", file=sys.stderr)
        return 2
    inputs = build_inputs()
    key = digest(inputs)
    old = read_stamp(html)
    if old and old.get("digest") == key and (html / "index.html").is_file() and not forced():
        print(f"The book in {html} is current: built for {old.get('built_for')} "
              f"from these very inputs (CBERS_SRP_FORCE=1 builds it again).")
        return 0
    print(f"Building the book for {bookconfig.describe(tle)}", flush=True)
    print(f"  (changed since the book in place: {_changed(old, inputs)})", flush=True)

    staging = out / "_build.new"
    failed = out / "_build.failed"
    _remove(staging)
    # jupyter-book writes <path-output>/_build/...: build into a fresh staging folder.
    t0 = time.monotonic()
    rc = jupyter_book(staging)
    new_build = staging / "_build"
    problems: list[str] = []
    if rc == 0:
        import page_checks

        problems = page_checks.check_book(new_build / "html")
    if rc != 0 or problems:
        for p in problems:
            print(f"page check: {p}", file=sys.stderr)
        _remove(failed)
        if new_build.exists():
            new_build.rename(failed)
        _remove(staging)
        removed = _retire(build)
        what = (f"{len(problems)} page check(s) failed" if rc == 0
                else f"jupyter-book exited with status {rc}")
        print(f"\nmake book: the build failed ({what}){removed}. The failed build's pages "
              f"are in {failed} for inspection.", file=sys.stderr)
        return rc or 1

    stamp = {"digest": key, "built_for": bookconfig.describe(tle), "inputs": inputs,
             "build_s": round(time.monotonic() - t0, 1)}
    (new_build / "html" / STAMP).write_text(json.dumps(stamp, indent=1, sort_keys=True))
    # Swap: the old book goes only once the new one is complete.
    previous = out / "_build.previous"
    _remove(previous)
    if build.exists():
        build.rename(previous)
    new_build.rename(build)
    _remove(previous)
    _remove(staging)
    _remove(failed)
    print(f"\nThe book for {bookconfig.describe(tle)} is in {html} "
          f"(built in {stamp['build_s']:.0f} s).")
    return 0


def _retire(build: Path) -> str:
    """Remove a book built from other inputs; say so (a clause for the message)."""
    if not (build / "html").exists():
        return ""
    _remove(build)
    return f"; the previous book in {build / 'html'} was removed, since it was built from other inputs"


if __name__ == "__main__":
    sys.exit(main())
