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
page is built again from scratch, in a staging folder: every notebook is executed, and no
page of an earlier build is reused (Sphinx's own check of what is out of date does not
know about the TLE).  The new book's pages are then checked (``book/_ext/page_checks.py``:
no NaN, NaT or ``None``, tables with units, captions and alt text, no stray numbers...).

A failed build keeps the good book.  Each build stages in a folder of its own
(``_build.stage-*``, made by ``mkdtemp`` beside ``_build``) and holds the build folder's lock
(``_build.lock``, opened without following a symlink and locked with ``flock``): a second
``make book`` or ``make pdf`` on the same folder at once refuses with one line naming the
pid of the build that holds it.  A bad TLE stops before any notebook runs, with the
``TleError`` message as the last lines of the output; a notebook error, a Sphinx warning
(``-W``) or a failed page check ends the build with a non-zero status.  Either way the book
in place is left as it was, byte for byte (its "Built for" line and its record of inputs
still true of it, so the next build for the failed inputs builds again); the failed build's
pages are kept in ``_build.failed/html`` and its log in ``_build.failed/build.log``.  Only
a build that passes everything replaces ``_build``.  SIGINT, SIGTERM or SIGHUP stop the
build and every process it started (the notebooks' pool and kernels, Sphinx), and remove
its staging folder.
"""

from __future__ import annotations

import contextlib
import fcntl
import fnmatch
import hashlib
import json
import os
import shutil
import signal
import stat
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "book" / "_ext"))
import preexecute  # noqa: E402  (book/_ext: the notebooks executed before Sphinx reads them)

STAMP = "_build-inputs.json"
LOCK = "_build.lock"              # the build folder's lock, beside _build
STAGE_PREFIX = "_build.stage-"    # each build's own staging folder, beside _build
FAILED = "_build.failed"          # the last failed build's pages (html/) and log
LOG = "build.log"
EXIT_BUSY = 3                     # another build holds the folder's lock
STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)
# What the build reads besides the environment: the package, the chapters, the book.
SOURCE_DIRS = ("src/cbers_srp", "notebooks", "book")
SOURCE_FILES = ("requirements.lock", "pyproject.toml")
# Besides these, every name that starts with "_build." (the lock, staging, failed builds).
IGNORED_PARTS = {"_build", "__pycache__", ".ipynb_checkpoints", ".pytest_cache"}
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
                    and not any(part.startswith("_build.") for part in rel)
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


def usable_cores() -> int:
    """The cores this process may run on (its affinity set, where the system has one)."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:                     # macOS
        return os.cpu_count() or 1


@contextlib.contextmanager
def _preexecuted(path_output: Path, env: dict):
    """A new jupyter-cache folder under ``path_output`` holding every notebook of the book,
    executed as many at a time as there are usable cores (``book/_ext/preexecute.py``), or
    None on one core (Sphinx's own serial execution is then as fast); removed afterwards."""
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


def _relay(cmd: list[str], env: dict) -> int:
    """Run ``cmd`` in ``ROOT`` in a session of its own, so that a terminal's Ctrl-C reaches
    only this process, which then ends it and all it started (:func:`stopped_by_signals`);
    its output and errors are copied as they come to this process's standard output (and
    so into the build's log).  Its exit status."""
    with subprocess.Popen(cmd, cwd=ROOT, env=env, stdout=subprocess.PIPE,
                          stderr=subprocess.STDOUT, start_new_session=True) as proc:
        assert proc.stdout is not None
        for line in proc.stdout:
            sys.stdout.write(line.decode("utf-8", "replace"))
            sys.stdout.flush()
        return proc.wait()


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
        return _relay(cmd, env)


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


# --------------------------------------------------------------------------- one build at a time

class BuildBusy(Exception):
    """Another build holds the build folder's lock (the message is one line)."""


def _holder(fd: int) -> str:
    """The pid the lock's holder wrote into the lock file (it writes it just after locking)."""
    for _ in range(20):
        text = os.pread(fd, 32, 0).decode("ascii", "replace").strip()
        if text:
            return text
        time.sleep(0.05)
    return "unknown"


@contextlib.contextmanager
def build_lock(out: Path, what: str = "make book"):
    """Hold the lock of the build folder ``out`` (``out/_build.lock``, an ``flock`` on a
    regular file opened with ``O_NOFOLLOW``: a symlink or a device there is refused, never
    written through) for the block; :class:`BuildBusy` at once if another build holds it.
    The holder's pid is written into the file for the message of the one refused."""
    out.mkdir(parents=True, exist_ok=True)
    path = out / LOCK
    flags = os.O_RDWR | os.O_CREAT | os.O_NOFOLLOW | os.O_NONBLOCK | os.O_CLOEXEC
    try:
        fd = os.open(path, flags, 0o644)
    except OSError as exc:
        raise BuildBusy(f"{what}: cannot open the build folder's lock {path} ({exc.strerror}; "
                        f"a symlink there is refused): remove it") from None
    try:
        if not stat.S_ISREG(os.fstat(fd).st_mode):
            raise BuildBusy(f"{what}: the build folder's lock {path} is not a regular file: "
                            f"remove it")
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            raise BuildBusy(f"{what}: another build (pid {_holder(fd)}) is using {out}; wait "
                            f"for it to end, or build elsewhere (CBERS_SRP_BOOK_OUT)") from None
        os.ftruncate(fd, 0)
        os.pwrite(fd, f"{os.getpid()}\n".encode(), 0)
        yield
    finally:
        os.close(fd)


def new_staging(out: Path) -> Path:
    """A new staging folder of this build's own beside ``out/_build`` (``mkdtemp``), removed
    on a signal (:func:`stopped_by_signals`); the caller holds the lock and removes it.
    Staging folders of a build that was killed outright are removed first."""
    for old in out.glob(STAGE_PREFIX + "*"):
        _remove(old)
    stage = Path(tempfile.mkdtemp(prefix=STAGE_PREFIX, dir=out))
    _STAGING.append(stage)
    return stage


def drop_staging(stage: Path) -> None:
    _remove(stage)
    if stage in _STAGING:
        _STAGING.remove(stage)


# --------------------------------------------------------------------------- signals

_STAGING: list[Path] = []
_STOPPING: list[int] = []       # the pid that installed the handlers, while it stops


def stop_descendants(timeout_s: float = 10.0) -> int:
    """End every process this one started and theirs (a kernel that a pool worker started
    runs in a session of its own, but is still a descendant): each is frozen (SIGSTOP) as
    it is found, so that none starts another or dies leaving its own orphaned while the
    tree is walked, then killed (SIGKILL).  How many there were."""
    import psutil

    me = psutil.Process()
    found: dict[int, psutil.Process] = {}
    while True:
        try:
            new = [p for p in me.children(recursive=True) if p.pid not in found]
        except psutil.Error:
            break
        if not new:
            break
        for p in new:
            found[p.pid] = p
            with contextlib.suppress(psutil.Error):
                p.suspend()
    for p in found.values():
        with contextlib.suppress(psutil.Error):
            p.kill()
    psutil.wait_procs(list(found.values()), timeout=timeout_s)
    return len(found)


@contextlib.contextmanager
def stopped_by_signals(what: str = "make book"):
    """For the block: SIGINT, SIGTERM or SIGHUP end every process the build started
    (:func:`stop_descendants`), remove its staging folders and exit with 128 + the
    signal's number; the book in place is untouched (it is replaced only by a rename with
    these signals blocked, :func:`put_in_place`).  A forked process (the notebooks' pool)
    inherits the handler: it leaves a Ctrl-C to the builder, and ends on the others."""
    owner = os.getpid()

    def stop(signum, frame):
        if os.getpid() != owner:
            if signum != signal.SIGINT:       # a terminal's Ctrl-C is the builder's to handle
                signal.signal(signum, signal.SIG_DFL)
                os.kill(os.getpid(), signum)
            return
        if _STOPPING:
            return
        _STOPPING.append(signum)
        n = stop_descendants()
        for stage in list(_STAGING):
            shutil.rmtree(stage, ignore_errors=True)
        book = ", and the book in place is as it was" if what != "make sweep" else ""
        os.write(2, f"\n{what}: stopped by {signal.Signals(signum).name}; the {n} processes "
                    f"it started are ended{book}\n".encode())
        os._exit(128 + signum)

    previous = {s: signal.signal(s, stop) for s in STOP_SIGNALS}
    try:
        yield
    finally:
        for s, handler in previous.items():
            signal.signal(s, handler)


def put_in_place(new: Path, target: Path) -> None:
    """Replace ``target`` (a folder, or nothing) by ``new``: two renames, with the stop
    signals held back between them, so that a signal leaves the old or the new in place."""
    previous = target.with_name(target.name + ".previous")
    _remove(previous)
    mask = signal.pthread_sigmask(signal.SIG_BLOCK, STOP_SIGNALS)
    try:
        if target.exists() or target.is_symlink():
            target.rename(previous)
        new.rename(target)
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, mask)
    _remove(previous)


# --------------------------------------------------------------------------- the build

class _Tee:
    """A text stream that writes to ``stream`` and to the open log file ``log`` alike."""

    def __init__(self, stream, log):
        self._stream, self._log = stream, log

    def write(self, text: str) -> int:
        self._stream.write(text)
        self._log.write(text)
        return len(text)

    def flush(self) -> None:
        self._stream.flush()
        self._log.flush()

    def __getattr__(self, name):
        return getattr(self._stream, name)


def build_logged(stage: Path) -> tuple[int, list[str]]:
    """Jupyter Book's HTML build into ``stage/_build``, then the page checks; what it prints
    is also written to ``stage/build.log``.  (exit status, page problems)."""
    with open(stage / LOG, "w", encoding="utf-8") as log, \
            contextlib.redirect_stdout(_Tee(sys.stdout, log)), \
            contextlib.redirect_stderr(_Tee(sys.stderr, log)):
        rc = jupyter_book(stage)
        problems: list[str] = []
        if rc == 0:
            import page_checks

            problems = page_checks.check_book(stage / "_build" / "html")
        for p in problems:
            print(f"page check: {p}", file=sys.stderr)
    return rc, problems


def _kept(html: Path, old: dict | None) -> str:
    """A clause for a failure's message: the book in place, if any, is kept."""
    if not (html / "index.html").is_file():
        return ""
    return (f"; the book in place ({html}, built for {(old or {}).get('built_for', 'other inputs')})"
            f" is kept as it was")


def _keep_failed(out: Path, stage: Path, rc: int, problems: list[str], kept: str) -> int:
    """Move the failed build's pages and log to ``out/_build.failed``; say where."""
    failed = out / FAILED
    new_build = stage / "_build"
    new_build.mkdir(exist_ok=True)
    (stage / LOG).rename(new_build / LOG)
    _remove(failed)
    new_build.rename(failed)
    what = (f"{len(problems)} page check(s) failed" if rc == 0
            else f"jupyter-book exited with status {rc}")
    pages = (f"its pages are in {failed / 'html'}, " if (failed / "html").is_dir()
             else "it wrote no pages; ")
    print(f"\nmake book: the build failed ({what}){kept}. The failed build: {pages}"
          f"its log is {failed / LOG}.", file=sys.stderr)
    return rc or 1


def build_book(out: Path) -> int:
    """The HTML book for the current inputs in ``out/_build/html``, unless it is current;
    the caller holds the folder's lock (:func:`main`).  Exit status: 0, 2 for a bad TLE,
    else that of the failed build (the book in place is then kept)."""
    from cbers_srp import bookconfig

    html = out / "_build" / "html"
    old = read_stamp(html)
    kept = _kept(html, old)
    try:
        tle = bookconfig.book_tle()
    except (ValueError, OSError) as exc:  # TleError is a ValueError
        print(f"\nmake book: cannot build for this TLE{kept}:\n{exc}", file=sys.stderr)
        return 2
    inputs = build_inputs()
    key = digest(inputs)
    if old and old.get("digest") == key and (html / "index.html").is_file() and not forced():
        print(f"The book in {html} is current: built for {old.get('built_for')} "
              f"from these very inputs (CBERS_SRP_FORCE=1 builds it again).")
        return 0
    print(f"Building the book for {bookconfig.describe(tle)}", flush=True)
    print(f"  (changed since the book in place: {_changed(old, inputs)})", flush=True)
    stage = new_staging(out)
    try:
        t0 = time.monotonic()
        rc, problems = build_logged(stage)
        if rc != 0 or problems:
            return _keep_failed(out, stage, rc, problems, kept)
        stamp = {"digest": key, "built_for": bookconfig.describe(tle), "inputs": inputs,
                 "build_s": round(time.monotonic() - t0, 1)}
        (stage / "_build" / "html" / STAMP).write_text(json.dumps(stamp, indent=1, sort_keys=True))
        put_in_place(stage / "_build", out / "_build")
        _remove(out / FAILED)
        print(f"\nThe book for {bookconfig.describe(tle)} is in {html} "
              f"(built in {stamp['build_s']:.0f} s).")
        return 0
    finally:
        drop_staging(stage)


def main() -> int:
    out = output_folder()
    try:
        with stopped_by_signals("make book"), build_lock(out, "make book"):
            return build_book(out)
    except BuildBusy as exc:
        print(exc, file=sys.stderr)
        return EXIT_BUSY


if __name__ == "__main__":
    sys.exit(main())
