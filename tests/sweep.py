"""The sweep (``make sweep``, issue 22 point 5): every chapter of the book for each satellite
of :data:`SATELLITES` (every orbit class the book promises, several of each, from the
shipped catalogue), then two whole books by Sphinx.

1. Every chapter notebook (``notebooks/0*.ipynb``) is executed for every satellite in the
   fast mode (``CBERS_SRP_FAST=1``), each in a fresh kernel, two at a time on a process pool
   (the satellites are independent runs).  A chapter fails on any cell error, which is how
   every claim check of the book fails (``prose.claim`` raises ``ClaimError`` in the
   kernel), and on what the page checks of ``book/_ext/page_checks.py`` forbid in a cell's
   outputs (:func:`output_problems`): ``nan``, ``NaT``, ``None`` or ``inf`` shown, an
   absolute path of this machine, a Python warning, a traceback.
2. Two full books (not fast) are built by Sphinx, ``book/build.py`` into a temporary
   ``CBERS_SRP_BOOK_OUT``, with the page checks: a geostationary satellite
   (:data:`BOOKS`: 28358) and a highly eccentric orbit (41032).

Every failure is one line naming the satellite, the chapter and the error's first line (a
claim's own words); all of them are listed at the end, and the exit status is 1 if there is
any.  ``python tests/sweep.py [--sat NORAD ...] [--chapter 02-orbit ...] [--no-books]
[--workers N]``; :func:`sweep` is the runner, importable (``tests/test_sweep.py``).
"""

from __future__ import annotations

import argparse
import contextlib
import multiprocessing
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

__all__ = ["SATELLITES", "CLASSES", "BOOKS", "CATALOGUE", "by_class", "chapters", "output_problems",
           "run_chapter", "sweep", "build_books", "main"]

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "book" / "_ext"))
sys.path.insert(0, str(ROOT / "book"))
import page_checks  # noqa: E402  (book/_ext: what a page may not show)

CATALOGUE = ROOT / "src" / "cbers_srp" / "data" / "tle" / "celestrak_active_20200122.tle"

# The orbit classes of issue 22 point 1; tests/test_sweep.py computes each satellite's from
# its elements and checks it is the one given here.
CLASSES = ("equatorial GEO", "inclined GEO", "GNSS / MEO", "highly eccentric", "dawn-dusk SSO",
           "SSO like CBERS-4A", "inclined LEO", "retrograde, not SSO", "equatorial LEO",
           "very low LEO")

# NORAD number: (name in the catalogue, orbit class).
SATELLITES: dict[int, tuple[str, str]] = {
    28358: ("INTELSAT 10-02", "equatorial GEO"),
    36516: ("SES-1", "equatorial GEO"),
    26624: ("ANIK F1", "equatorial GEO"),
    27378: ("ECHOSTAR 7", "equatorial GEO"),
    25924: ("ABS-6", "equatorial GEO"),
    26824: ("INTELSAT 901", "inclined GEO"),            # i 1.56 deg
    19548: ("TDRS 3", "inclined GEO"),                  # i 14.2 deg
    23331: ("ASTRA 1D", "inclined GEO"),                # i 8.9 deg
    22787: ("UFO 2", "inclined GEO"),                   # i 11.2 deg
    24876: ("NAVSTAR 43", "GNSS / MEO"),
    26360: ("NAVSTAR 47", "GNSS / MEO"),
    37846: ("GALILEO-PFM", "GNSS / MEO"),
    40001: ("GLONASS-M", "GNSS / MEO"),
    40128: ("GALILEO 5", "GNSS / MEO"),                 # e 0.166
    41032: ("COSMOS 2510", "highly eccentric"),         # Molniya-like, e 0.70
    42719: ("COSMOS 2518", "highly eccentric"),
    44552: ("COSMOS 2541", "highly eccentric"),
    27540: ("INTEGRAL", "highly eccentric"),            # e 0.89
    23802: ("POLAR", "highly eccentric"),
    30580: ("THEMIS A", "highly eccentric"),
    27640: ("CORIOLIS", "dawn-dusk SSO"),
    36037: ("PROBA-2", "dawn-dusk SSO"),
    29479: ("HINODE", "dawn-dusk SSO"),
    37781: ("HAIYANG-2A", "dawn-dusk SSO"),
    44883: ("CBERS 4A", "SSO like CBERS-4A"),
    40336: ("CBERS 4", "SSO like CBERS-4A"),
    15427: ("NOAA 9", "SSO like CBERS-4A"),
    22824: ("STELLA", "SSO like CBERS-4A"),
    25544: ("ISS", "inclined LEO"),
    7646: ("STARLETTE", "inclined LEO"),
    16908: ("AJISAI", "inclined LEO"),
    2826: ("OPS 5712", "inclined LEO"),
    8820: ("LAGEOS 1", "retrograde, not SSO"),
    25159: ("ORBCOMM FM04", "retrograde, not SSO"),
    39465: ("AEROCUBE 5A", "retrograde, not SSO"),
    36508: ("CRYOSAT 2", "retrograde, not SSO"),
    31135: ("AGILE", "equatorial LEO"),                 # i 2.5 deg
    42921: ("ORS-5", "equatorial LEO"),                 # i 0.05 deg
    41463: ("DIWATA-1", "very low LEO"),
    44246: ("STARLINK-46", "very low LEO"),
    43243: ("COSMOS 2525", "very low LEO"),
    38744: ("TELKOM 3", "very low LEO"),
    44346: ("TEPCE", "very low LEO"),
}

# The whole books built by Sphinx: a geostationary satellite and a highly eccentric orbit.
BOOKS = (28358, 41032)
WORKERS = 2
CELL_TIMEOUT_S = 600


def by_class() -> list[int]:
    """The satellites, one of each class in turn (the first of every class, then the second
    of every class...): a sweep cut short has seen every class."""
    classes = [[n for n, (_, k) in SATELLITES.items() if k == klass] for klass in CLASSES]
    return [c[i] for i in range(max(map(len, classes))) for c in classes if i < len(c)]


def chapters() -> list[Path]:
    """The book's chapter notebooks, in order."""
    return sorted((ROOT / "notebooks").glob("0*.ipynb"))


# --------------------------------------------------------------------------- one chapter

# The mime types a page shows of an output, richest first (myst-nb's order for HTML).
_SHOWN = ("text/html", "image/svg+xml", "image/png", "image/jpeg", "text/markdown", "text/latex",
          "text/plain")
_TRACEBACK = re.compile(r"Traceback \(most recent call last\)")


def _shown_texts(output) -> list[tuple[str, str]]:
    """(what, text) that a page shows of one cell output: a stream's text, a glued value's
    text (``{glue:text}`` shows its text/plain, ``{glue:md}`` its text/markdown), or the
    richest form of a display (HTML without its scripts)."""
    kind = output.get("output_type")
    if kind == "stream":
        return [(output.get("name", "stream"), output.get("text", ""))]
    if kind == "error":
        return [("error", "\n".join(output.get("traceback", [])))]
    data = output.get("data", {})
    if output.get("metadata", {}).get("scrapbook"):
        return [("glue", data[m]) for m in data if m.endswith(("text/plain", "text/markdown"))]
    for mime in _SHOWN:
        if mime in data:
            if not mime.startswith("text/"):
                return []
            text = data[mime]
            if mime == "text/html":
                from bs4 import BeautifulSoup

                soup = BeautifulSoup(text, "html.parser")
                for el in soup.select("script, style"):
                    el.decompose()
                text = soup.get_text(" ")
            return [(mime, text)]
    return []


def output_problems(nb, paths=None) -> list[str]:
    """What the page checks forbid in the executed notebook ``nb``'s outputs: ``nan``,
    ``NaT``, ``None`` or ``inf`` shown, an absolute path of this machine, a Python warning,
    a traceback; one line each, naming the cell (its number among the code cells)."""
    paths = page_checks.machine_paths() if paths is None else paths
    problems = []
    code = [c for c in nb.cells if c.cell_type == "code"]
    for n, cell in enumerate(code, 1):
        for output in cell.get("outputs", []):
            for what, text in _shown_texts(output):
                where = f"code cell {n} ({what} output)"
                m = page_checks.BAD_WORDS.search(text)
                if m and what != "error":
                    problems.append(f"{where} shows {m.group(0)!r}: {_line(text, m.start())}")
                problems += [f"{where}: {p}" for p in page_checks.machine_text(text, paths)]
                if _TRACEBACK.search(text) or what == "error":
                    problems.append(f"{where}: a traceback: {_line(text, 0)}")
    return problems


def _line(text: str, at: int) -> str:
    start = text.rfind("\n", 0, at) + 1
    end = text.find("\n", at)
    return text[start:end if end >= 0 else None].strip()[:200]


def _first_line(exc: BaseException) -> str:
    """An error's first line as the kernel named it (``ClaimError: the book says ...``)."""
    ename, evalue = getattr(exc, "ename", None), getattr(exc, "evalue", None)
    text = f"{ename}: {evalue}" if ename else f"{type(exc).__name__}: {exc}"
    lines = [ln for ln in re.sub(r"\x1b\[[0-9;]*m", "", text).splitlines() if ln.strip()]
    return (lines[0] if lines else type(exc).__name__)[:400]


def run_chapter(norad: int, chapter: Path, tle: Path = CATALOGUE) -> tuple[list[str], float]:
    """Execute ``chapter`` (a notebook path) top to bottom in a fresh kernel for the
    satellite ``norad`` of ``tle``, in the fast mode, in the notebook's own folder;
    (problems, seconds): the cell error's first line, else :func:`output_problems`."""
    import nbformat
    from nbclient import NotebookClient

    t0 = time.monotonic()
    nb = nbformat.read(chapter, as_version=4)
    try:
        with _kernel_environment(tle, norad):
            NotebookClient(nb, timeout=CELL_TIMEOUT_S, kernel_name="python3",
                           resources={"metadata": {"path": str(chapter.parent)}}).execute()
    except Exception as exc:        # a cell's error (a claim), a dead kernel, a timeout
        return [_first_line(exc)], time.monotonic() - t0
    return output_problems(nb), time.monotonic() - t0


@contextlib.contextmanager
def _kernel_environment(tle: Path, norad: int):
    """For the block, the environment a kernel started in it inherits: the satellite, the
    fast mode, matplotlib's inline backend (as in the book); restored afterwards."""
    saved = dict(os.environ)
    os.environ.update(CBERS_SRP_TLE=str(Path(tle).resolve()), CBERS_SRP_SAT=str(norad),
                      CBERS_SRP_FAST="1", PYDEVD_DISABLE_FILE_VALIDATION="1")
    for key in ("CBERS_SRP_NORAD", "CBERS_SRP_GP_ANSWER", "MPLBACKEND"):
        os.environ.pop(key, None)
    try:
        yield
    finally:
        os.environ.clear()
        os.environ.update(saved)


def _task(norad: int, chapter: Path, tle: Path):
    problems, seconds = run_chapter(norad, chapter, tle)
    return norad, chapter, problems, seconds


def _label(norad: int) -> str:
    name, klass = SATELLITES.get(norad, (f"NORAD {norad}", "?"))
    return f"{norad} {name} ({klass})"


def sweep(norads, notebooks, *, tle: Path = CATALOGUE, workers: int = WORKERS) -> list[str]:
    """Every notebook of ``notebooks`` for every satellite of ``norads`` (NORAD numbers of
    ``tle``), ``workers`` at a time; every failure, one line each ("satellite, chapter:
    first line"), in the order of the tasks.  Prints a line per task as it ends."""
    tasks = [(n, Path(c)) for n in norads for c in notebooks]
    method = "fork" if sys.platform.startswith("linux") else "spawn"
    failures: list[str] = []
    t0 = time.monotonic()
    with ProcessPoolExecutor(max_workers=workers,
                             mp_context=multiprocessing.get_context(method)) as pool:
        futures = [pool.submit(_task, n, c, Path(tle)) for n, c in tasks]
        for i, fut in enumerate(futures, 1):
            norad, chapter = tasks[i - 1]
            try:
                _, _, problems, seconds = fut.result()
            except Exception as exc:   # the pool itself broke
                problems, seconds = [_first_line(exc)], 0.0
            lines = [f"{_label(norad)}, {chapter.stem}: {p}" for p in problems]
            failures += lines
            print(f"[{i}/{len(tasks)}] {_label(norad)}, {chapter.stem}: "
                  f"{'ok' if not problems else 'FAILED'} ({seconds:.1f} s)"
                  + "".join(f"\n    {p}" for p in problems), flush=True)
    print(f"sweep: {len(tasks)} notebooks ({len(set(norads))} satellites x {len(notebooks)} "
          f"chapters) in {time.monotonic() - t0:.0f} s, {workers} at a time; "
          f"{len(failures)} failure(s)", flush=True)
    return failures


# --------------------------------------------------------------------------- whole books

def build_books(norads=BOOKS, *, tle: Path = CATALOGUE) -> list[str]:
    """A full book (not fast) for each satellite of ``norads``, built by ``book/build.py``
    (Sphinx, the page checks) into a temporary folder; every failure, one line each."""
    failures = []
    for norad in norads:
        out = tempfile.mkdtemp(prefix="cbers-srp-sweep-book-")
        env = dict(os.environ, CBERS_SRP_TLE=str(Path(tle).resolve()), CBERS_SRP_SAT=str(norad),
                   CBERS_SRP_FAST="", CBERS_SRP_BOOK_OUT=out)
        for key in ("CBERS_SRP_NORAD", "CBERS_SRP_FORCE", "CBERS_SRP_GP_ANSWER"):
            env.pop(key, None)
        t0 = time.monotonic()
        proc = subprocess.run([sys.executable, str(ROOT / "book" / "build.py")], cwd=ROOT,
                              env=env, capture_output=True, text=True)
        print(f"book for {_label(norad)} (full): exit {proc.returncode} in "
              f"{time.monotonic() - t0:.0f} s", flush=True)
        if proc.returncode == 0:
            shutil.rmtree(out, ignore_errors=True)
            continue
        # kept: the failed pages and the log that the build's last line names
        print("\n".join((proc.stdout + proc.stderr).splitlines()[-60:]), flush=True)
        failures += [f"{_label(norad)}, the book: {ln[:400]}" for ln in
                     (_book_errors(proc.stdout + proc.stderr) or [f"exit {proc.returncode}"])]
    return failures


def _book_errors(output: str) -> list[str]:
    """The lines of a failed build's output that say what failed, once each: a notebook
    that failed (its cell's error, from book/_ext/preexecute.py), an error's own line, a
    page check, and the build's last word."""
    lines = [re.sub(r"\x1b\[[0-9;]*m", "", ln).strip() for ln in output.splitlines()]
    said = [ln for ln in lines if "failed before Sphinx" in ln or ln.startswith(("page check:", "make book:"))
            or re.match(r"[A-Z]\w*(Error|Exception): ", ln)]
    return list(dict.fromkeys(said))[:20]


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--sat", type=int, action="append", help="a NORAD number (repeatable)")
    parser.add_argument("--chapter", action="append", help="a chapter, e.g. 02-orbit (repeatable)")
    parser.add_argument("--no-books", action="store_true", help="skip the two whole books")
    parser.add_argument("--workers", type=int, default=WORKERS)
    args = parser.parse_args(argv)
    norads = args.sat or by_class()
    notebooks = ([ROOT / "notebooks" / f"{c}.ipynb" for c in args.chapter] if args.chapter
                 else chapters())
    import build   # book/build.py: a signal ends every process the sweep started

    t0 = time.monotonic()
    with build.stopped_by_signals("make sweep"):
        failures = sweep(norads, notebooks, workers=args.workers)
        if not args.no_books:
            failures += build_books([n for n in BOOKS if args.sat is None or n in args.sat])
    print(f"\nsweep: {time.monotonic() - t0:.0f} s in all", flush=True)
    if failures:
        print(f"\nmake sweep: {len(failures)} failure(s):", file=sys.stderr)
        for line in failures:
            print(f"  {line}", file=sys.stderr)
        return 1
    print("make sweep: every chapter holds for every satellite, and both books build")
    return 0


if __name__ == "__main__":
    sys.exit(main())
