"""The book rebuilds for every real TLE the repository ships and for every kind of orbit in
the shipped catalogue, refuses a bad TLE early, rebuilds whenever its inputs change, builds one at a time in a
folder, keeps the good book when a build fails, and leaves no process behind when a build is
ended by a signal.

Each build runs ``book/build.py`` exactly as ``make book TLE=... SAT=...`` does, in a
temporary output folder; most in the fast mode (shorter spans), one in full.  Every build
ends with the page checks of ``book/_ext/page_checks.py`` (no NaN, units in the tables,
captions, no number in the prose that is not computed or quoted...), so a build that
passes has pages that pass them; the tests then read the pages for what must be true of
that orbit.  The time of each build is printed (``pytest -s``).
"""

from __future__ import annotations

import contextlib
import os
import re
import signal
import subprocess
import sys
import time
from html import unescape
from pathlib import Path

import pytest

from cbers_srp.tle import REAL_TLE_PATHS, load_tle

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "book" / "_ext"))
import page_checks  # noqa: E402
import test_book_browser  # noqa: E402
from test_book_browser import assert_no_browser_problems  # noqa: E402

chromium = test_book_browser.chromium  # the browser fixture, shared

CATALOGUE = REAL_TLE_PATHS["celestrak_active_20200122"]
CHAPTERS = ("01-frames", "02-orbit", "03-srp-theory", "04-simulation", "05-environment", "06-momentum")

# One satellite of each kind of orbit in the catalogue of 2020-01-22 (name, NORAD number).
ORBIT_KINDS = {
    "sun-synchronous LEO": ("CBERS 4", 40336),
    "high-drag LEO": ("DIWATA-1", 41463),       # 280 km, B* 1.2e-4: SGP4 has it decay in 2020
    "retrograde": ("LAGEOS 1", 8820),           # 109.8 deg
    "GPS": ("NAVSTAR 43 (USA 132)", 24876),     # 12 h, no eclipse in its first weeks
    "GEO": ("TDRS 3", 19548),
    "eccentric": ("INTEGRAL", 27540),           # e = 0.89
}


def _one_core():
    os.sched_setaffinity(0, {min(os.sched_getaffinity(0))})


def _env(out, tle_path, sat="", fast=True):
    env = dict(os.environ, CBERS_SRP_TLE=str(tle_path), CBERS_SRP_SAT=sat,
               CBERS_SRP_FAST="1" if fast else "", CBERS_SRP_BOOK_OUT=str(out))
    env.pop("CBERS_SRP_FORCE", None)
    return env


def _build(out, tle_path, sat="", fast=True, one_core=False):
    """``book/build.py`` as ``make book`` runs it, into ``out``; ``one_core``: pinned to one
    core (the build's usable cores, so Sphinx executes the notebooks itself)."""
    t0 = time.monotonic()
    proc = subprocess.run([sys.executable, str(ROOT / "book" / "build.py")], cwd=ROOT,
                          env=_env(out, tle_path, sat, fast), capture_output=True, text=True,
                          timeout=3600, preexec_fn=_one_core if one_core else None)
    proc.seconds = time.monotonic() - t0
    print(f"\nbook for {sat or Path(tle_path).name} ({'fast' if fast else 'full'}): "
          f"exit {proc.returncode} in {proc.seconds:.0f} s", flush=True)
    return proc


def _start(out, tle_path, sat=""):
    """``book/build.py`` started in a session of its own (as a terminal starts ``make``)."""
    return subprocess.Popen([sys.executable, str(ROOT / "book" / "build.py")], cwd=ROOT,
                            env=_env(out, tle_path, sat), stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, start_new_session=True)


def _files(folder: Path) -> dict[str, bytes]:
    """Every file under ``folder``, by relative path, with its bytes."""
    return {str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*"))
            if p.is_file()}


def _until(condition, timeout_s: float, what: str):
    """Poll ``condition`` until it returns something true (returned), else fail naming ``what``."""
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        got = condition()
        if got:
            return got
        time.sleep(0.2)
    raise AssertionError(f"not within {timeout_s:.0f} s: {what}")


def _text(html: Path) -> str:
    """A page's text, tags stripped, entities and typographic quotes undone."""
    text = unescape(re.sub(r"<[^>]+>", " ", html.read_text(encoding="utf-8")))
    return re.sub(r"\s+", " ", text.replace("\u2019", "'").replace("\u201c", '"').replace("\u201d", '"'))


def _prose(html: Path) -> str:
    """:func:`_text` of a page without its code cells' source: what a reader reads."""
    from bs4 import BeautifulSoup

    soup = BeautifulSoup(html.read_text(encoding="utf-8"), "html.parser")
    for tag in soup.select(".cell_input, script, style"):
        tag.decompose()
    text = " ".join(soup.get_text(" ").split())
    return text.replace("\u2019", "'").replace("\u201c", '"').replace("\u201d", '"')


def _bad_tle(folder: Path) -> Path:
    """CBERS 4's TLE with line 1's checksum broken."""
    bad = folder / "bad.tle"
    good = REAL_TLE_PATHS["cbers4"].read_text().splitlines()
    bad.write_text("\n".join([good[0], good[1][:-1] + "0", good[2]]) + "\n")
    return bad


def _ok(proc):
    assert proc.returncode == 0, proc.stdout[-4000:] + proc.stderr[-4000:]


def _check_orbit_book(html: Path, kind: str, fast: bool):
    """What every page of a book built for the satellite of ``kind`` must say."""
    name, norad = ORBIT_KINDS[kind]
    assert page_checks.check_book(html) == []
    figures = {p: (html / "notebooks" / f"{p}.html").read_text().count("<img") for p in CHAPTERS}
    assert all(figures.values()), f"chapters without figures: {figures}"
    pages = {p: _text(html / "notebooks" / f"{p}.html") for p in CHAPTERS}
    for p, text in pages.items():
        assert f"NORAD {norad}" in text, p
        assert "These elements are not CBERS-4A's" in text, p
        assert "NORAD 44883" not in text, p
    sim, orbit, theory, env = (pages["04-simulation"], pages["02-orbit"], pages["03-srp-theory"],
                               pages["05-environment"])
    assert "CBERS-4A's facets, flown on" in sim              # the facet model is CBERS-4A's
    assert "CBERS-4A's facets, flown on" in pages["06-momentum"]
    # What the reader reads (the folded solutions' code holds both wordings).
    said = _prose(html / "notebooks" / "02-orbit.html")
    sso = "the orbit is sun-synchronous" in said
    assert sso == (kind == "sun-synchronous LEO"), kind
    assert ("not sun-synchronous" in said) != sso, kind
    if kind == "GPS" and fast:
        # no eclipse in the first month: the chapters say so instead of failing
        assert "has no eclipse in the 30.0 days from its TLE epoch" in theory
        assert "has no eclipse in its first three orbits" in sim
    if kind == "GEO":
        assert "The track barely moves from one orbit to the next" in orbit
    high = kind in ("retrograde", "GPS", "GEO", "eccentric")    # LAGEOS 1 flies at 5900 km
    assert ("is above that for" in env) == high, kind          # the drag model's range, said
    assert ("stays below" in env) != high, kind
    if kind == "eccentric":
        assert "Each orbit crosses the equator" in orbit and "less" in orbit


# --------------------------------------------------------------------------- real TLEs

@pytest.mark.parametrize("key", ["cbers4a", "cbers4", "amazonia1"])
def test_book_rebuilds_for_each_real_tle(tmp_path, key):
    proc = _build(tmp_path, REAL_TLE_PATHS[key])
    _ok(proc)
    html = tmp_path / "_build" / "html"
    tle = load_tle(REAL_TLE_PATHS[key])
    front = _text(html / "book" / "intro.html")
    assert f"NORAD {tle.norad_id}" in front and f"{tle.epoch:%Y-%m-%d}" in front, front[:600]
    assert str(REAL_TLE_PATHS[key].name) in front
    sim = _text(html / "notebooks" / "04-simulation.html")
    cbers4a = tle.norad_id == 44883
    assert ("not CBERS-4A" in sim) != cbers4a
    for page in CHAPTERS:
        assert f"NORAD {tle.norad_id}" in _text(html / "notebooks" / f"{page}.html"), page


# --------------------------------------------------------------------------- every kind of orbit

@pytest.mark.parametrize("kind", ["sun-synchronous LEO", "high-drag LEO", "retrograde", "eccentric"])
def test_book_builds_for_every_kind_of_orbit(tmp_path, kind):
    name, norad = ORBIT_KINDS[kind]
    proc = _build(tmp_path, CATALOGUE, name)               # one set by name from a catalogue
    _ok(proc)
    html = tmp_path / "_build" / "html"
    assert f"NORAD {norad}" in _text(html / "book" / "intro.html")
    _check_orbit_book(html, kind, fast=True)


def _decaying(folder: Path) -> Path:
    """A TLE that passes every check of the elements but whose orbit decays after about 3.7
    days (tests/decaying.py): SGP4 gives up inside chapter 02's span, a notebook error."""
    from decaying import decaying_text

    path = folder / "decaying.tle"
    path.write_text(decaying_text(0.001) + "\n")
    return path


FIRST, SECOND = "sun-synchronous LEO", "high-drag LEO"


def test_a_rebuild_rebuilds_one_build_at_a_time_and_a_failed_build_keeps_the_good_book(tmp_path):
    """CBERS 4, with a second build (DIWATA-1) started while it runs (refused, naming the
    first's pid); then CBERS 4 again (nothing to do), then DIWATA-1 in the same folder (every
    page rebuilt for it), then a bad TLE and then elements whose orbit decays (a chapter
    fails): the DIWATA-1 book stays, byte for byte, and is not taken for the failed inputs'."""
    html = tmp_path / "_build" / "html"
    first = _start(tmp_path, CATALOGUE, ORBIT_KINDS[FIRST][0])
    lock = tmp_path / "_build.lock"
    _until(lambda: lock.is_file() and lock.read_text().strip() == str(first.pid), 120,
           "the first build holds the lock")
    second = _build(tmp_path, CATALOGUE, ORBIT_KINDS[SECOND][0])
    assert second.returncode == 3
    assert second.stderr.splitlines() == [
        f"make book: another build (pid {first.pid}) is using {tmp_path}; wait for it to end, "
        f"or build elsewhere (CBERS_SRP_BOOK_OUT)"], second.stderr
    out, err = first.communicate(timeout=3600)
    assert first.returncode == 0, out[-4000:] + err[-4000:]
    _check_orbit_book(html, FIRST, fast=True)          # pages and record alike
    assert f"NORAD {ORBIT_KINDS[FIRST][1]}" in build_module().read_stamp(html)["built_for"]
    assert [p.name for p in tmp_path.iterdir() if p.name.startswith("_build.stage")] == []
    stamp = (html / "index.html").stat().st_mtime_ns

    again = _build(tmp_path, CATALOGUE, ORBIT_KINDS[FIRST][0])
    _ok(again)
    assert "is current" in again.stdout and again.seconds < 60
    assert (html / "index.html").stat().st_mtime_ns == stamp    # not rebuilt

    other = _build(tmp_path, CATALOGUE, ORBIT_KINDS[SECOND][0])
    _ok(other)
    assert "changed since the book in place: settings CBERS_SRP_SAT" in other.stdout
    _check_orbit_book(html, SECOND, fast=True)
    for page in CHAPTERS:
        assert f"NORAD {ORBIT_KINDS[FIRST][1]}" not in _text(html / "notebooks" / f"{page}.html")
    good = _files(tmp_path / "_build")

    for _ in range(2):          # a bad TLE, twice: refused each time, never "current"
        proc = _build(tmp_path, _bad_tle(tmp_path))
        assert proc.returncode == 2 and "is current" not in proc.stdout
        assert f"the book in place ({html}, built for DIWATA-1" in proc.stderr
        assert _files(tmp_path / "_build") == good

    decaying = _decaying(tmp_path)
    proc = _build(tmp_path, decaying)
    assert proc.returncode != 0
    assert _files(tmp_path / "_build") == good, "a failed build changed the book in place"
    failed = tmp_path / "_build.failed"
    assert (f"its pages are in {failed / 'html'}, its log is {failed / 'build.log'}."
            in proc.stderr), proc.stderr[-2000:]
    assert "is kept as it was" in proc.stderr
    assert "02-orbit" in (failed / "build.log").read_text()
    assert "PropagationError" in (failed / "build.log").read_text()
    assert (failed / "html").is_dir()
    # The book in place keeps its own record: the next build for the failed inputs builds.
    b = build_module()
    assert b.read_stamp(html)["digest"] != b.digest(b.build_inputs(environ=_env(tmp_path, decaying)))
    assert [p.name for p in tmp_path.iterdir() if p.name.startswith("_build.stage")] == []


def build_module():
    import importlib.util

    spec = importlib.util.spec_from_file_location("book_build_rerun", ROOT / "book" / "build.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGINT])
def test_no_process_outlives_a_build_ended_by_a_signal(tmp_path, sig):
    """SIGTERM to the builder, or SIGINT to its process group (a terminal's Ctrl-C), once
    its notebooks' kernels run: the build ends with 128 + the signal's number, every
    process it started (pool workers, kernels in sessions of their own, Sphinx) is gone
    within 30 s, its staging folder is removed, and the book in place is as it was."""
    import psutil

    html = tmp_path / "_build" / "html"
    html.mkdir(parents=True)
    (html / "index.html").write_text("<html>a book built before</html>")
    (html / "_build-inputs.json").write_text('{"digest": "other inputs"}')
    before = _files(tmp_path / "_build")
    proc = _start(tmp_path, CATALOGUE, ORBIT_KINDS["GPS"][0])
    seen: dict[int, float] = {}

    def kernels_up():
        with contextlib.suppress(psutil.Error):
            for p in psutil.Process(proc.pid).children(recursive=True):
                with contextlib.suppress(psutil.Error):
                    seen[p.pid] = p.create_time()
                    if "ipykernel_launcher" in " ".join(p.cmdline()):
                        return True
        return proc.poll() is not None

    _until(kernels_up, 300, "a kernel of the build started")
    assert proc.poll() is None, proc.communicate()
    time.sleep(1.0)
    kernels_up()                                # every process up to now
    if sig == signal.SIGINT:
        os.killpg(proc.pid, sig)
    else:
        proc.send_signal(sig)
    out, err = proc.communicate(timeout=60)
    assert proc.returncode == 128 + sig, out[-2000:] + err[-2000:]
    assert f"make book: stopped by {signal.Signals(sig).name}" in err

    def alive():
        left = []
        for pid, created in seen.items():
            with contextlib.suppress(psutil.Error):
                if psutil.Process(pid).create_time() == created:
                    left.append(pid)
        session = [p.pid for p in psutil.process_iter()
                   if _sid(p.pid) == proc.pid]
        return left + session

    _until(lambda: not alive(), 30, f"the build's processes ended: {alive()} of {sorted(seen)}")
    assert len(seen) >= 2, seen                 # at least the kernel and its starter
    assert _files(tmp_path / "_build") == before
    assert [p.name for p in tmp_path.iterdir() if p.name.startswith("_build.stage")] == []


def _sid(pid: int) -> int | None:
    try:
        return os.getsid(pid)
    except OSError:
        return None


def test_full_build_of_a_geostationary_satellite(tmp_path, chromium):
    """The spans are not shortened: a year of seasons with GEO's eclipse seasons, a hundred
    orbits of Kepler against SGP4 (a hundred days); and its pages pass the browser's checks
    too (no console error, no clipped equation, no table wider than the page)."""
    proc = _build(tmp_path, CATALOGUE, ORBIT_KINDS["GEO"][0], fast=False)
    _ok(proc)
    html = tmp_path / "_build" / "html"
    _check_orbit_book(html, "GEO", fast=False)
    assert_no_browser_problems(html, chromium)
    sim = _text(html / "notebooks" / "04-simulation.html")
    assert "365 days at a" in sim
    # an inclined GEO orbit: eclipsed in some orbits, not every one; the seasons are named
    # as eclipse seasons, or, where eclipses are the rule (TDRS 3's beta stays within 9.4
    # deg, the shadow's 8.7 deg edge), as the eclipse-free spells between them
    m = re.search(r"(\d+) orbits of (\d+) are eclipsed(, in (two|three|four) eclipse seasons|: "
                  r"eclipses are the rule, and the other (\d+) orbits fall in (one|two|three|four) "
                  r"eclipse-free spells?)", sim)
    assert m, re.findall(r"orbits of \d+ are eclipsed.{0,200}", sim)
    assert 0 < int(m.group(1)) < int(m.group(2))
    assert m.group(5) is None or int(m.group(1)) + int(m.group(5)) == int(m.group(2))


def test_bad_tle_stops_the_build_early_with_the_tle_error_last(tmp_path):
    proc = _build(tmp_path, _bad_tle(tmp_path))
    assert proc.returncode == 2
    last = (proc.stdout + proc.stderr).strip().splitlines()[-3:]
    assert any("checksum" in line for line in last), last
    assert "Traceback" not in proc.stdout + proc.stderr
    assert not (tmp_path / "_build").exists()       # stopped before any notebook ran
