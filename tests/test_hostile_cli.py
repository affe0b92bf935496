"""Hostile input to the command line (issue 14): one run owns a results folder, and every
bad input gets one line under 200 characters and exit 2 (the fuzz harness of the same
contract: tests/test_fuzz_cli.py).

Each case of the issue that is the CLI's is a test here, named after what it protects.
Most runs call ``cli.main(argv)`` in the test process; subprocesses only where the process
itself matters (two runs at once, stdout on /dev/full or closed).
"""

from __future__ import annotations

import errno
import json
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

from cbers_srp import atomic, cli
from cbers_srp.atomic import LOCK_NAME, MANIFEST_NAME, FolderLock, Staging, read_manifest, recover
from cbers_srp.tle import DATA_DIR

from clirun import run  # the CLI in this process, and what it wrote


PY = sys.executable
CBERS4 = DATA_DIR / "cbers4_real.tle"
FAST = ["--step", "600", "--no-figures"]  # 10 rows: a run of a few tens of milliseconds


def one_error_line(rc, out, err):
    """Exit 2, nothing on stdout, one line on stderr under 200 characters: that line."""
    lines = err.splitlines()
    assert rc == 2 and out == "", (rc, out, err)
    assert len(lines) == 1 and lines[0].startswith("cbers-srp: error: "), err
    assert len(lines[0]) < 200, f"{len(lines[0])} characters: {lines[0]}"
    assert "Traceback" not in err
    return lines[0]


def listing(folder):
    return sorted(p.name for p in Path(folder).iterdir())


# ----------------------------------------------------------------------- --force replaces a run as a whole


def test_force_no_figures_over_a_run_with_figures_leaves_none_of_its_files(tmp_path, capsys):
    """Was: the PNGs of the earlier run stayed beside the new CSVs."""
    out = tmp_path / "o"
    assert run(["simulate", "--step", "600", "--out", out], capsys)[0] == 0
    assert set(cli.FIGURES) <= set(listing(out))
    (out / "notes.txt").write_text("mine\n")  # a user's own file
    rc, stdout, _ = run(["simulate", "--tle", CBERS4, "--force", *FAST, "--out", out], capsys)
    assert rc == 0
    assert listing(out) == sorted([*cli.DATA_FILES, MANIFEST_NAME, "notes.txt"])
    assert (out / "notes.txt").read_text() == "mine\n"
    assert read_manifest(out) == list(cli.DATA_FILES)
    assert f"removed its {len(cli.FIGURES)} other file(s): " in stdout and "ground_track.png" in stdout
    # The folder is one run's: the other satellite's, in every file.
    assert "40336" in (out / "orbit_summary.csv").read_text()


def test_force_removes_what_the_earlier_manifest_names_and_nothing_else(tmp_path, capsys):
    out = tmp_path / "o"
    assert run(["simulate", *FAST, "--out", out], capsys)[0] == 0
    # An earlier version of the program wrote a file this one does not know.
    (out / "old_extra.csv").write_text("old\n")
    m = json.loads((out / MANIFEST_NAME).read_text())
    m["files"] += ["old_extra.csv", "../escape.txt", ".hidden", "a/b", 7]
    (out / MANIFEST_NAME).write_text(json.dumps(m))
    (tmp_path / "escape.txt").write_text("outside\n")
    (out / ".hidden").write_text("hidden\n")
    (out / "mine.csv").write_text("mine\n")
    assert read_manifest(out) == [*cli.DATA_FILES, "old_extra.csv"]  # odd names dropped
    assert run(["simulate", "--force", *FAST, "--out", out], capsys)[0] == 0
    assert not (out / "old_extra.csv").exists()
    assert (tmp_path / "escape.txt").exists() and (out / ".hidden").exists()
    assert (out / "mine.csv").read_text() == "mine\n"


def test_force_over_a_run_without_manifest_removes_the_known_result_files(tmp_path, capsys):
    """A folder written before manifests existed: the program's own file names count."""
    out = tmp_path / "o"
    out.mkdir()
    for name in cli.OUTPUT_FILES:
        (out / name).write_bytes(b"old")
    (out / "mine.png").write_bytes(b"mine")
    rc, _, err = run(["simulate", *FAST, "--out", out], capsys)
    n_more = len(cli.OUTPUT_FILES) - 1
    assert f"already holds results (eclipses.csv and {n_more} more)" in one_error_line(rc, "", err)
    assert run(["simulate", "--force", *FAST, "--out", out], capsys)[0] == 0
    assert listing(out) == sorted([*cli.DATA_FILES, MANIFEST_NAME, "mine.png"])


def test_a_failed_force_run_keeps_the_earlier_run_whole(tmp_path, capsys, monkeypatch):
    out = tmp_path / "o"
    assert run(["simulate", "--step", "600", "--out", out], capsys)[0] == 0
    before = {n: (out / n).read_bytes() for n in listing(out)}

    def fail(*a, **k):
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
    monkeypatch.setattr(cli, "_write_eclipses", fail)
    rc, out_text, err = run(["simulate", "--force", *FAST, "--out", out], capsys)
    one_error_line(rc, out_text, err)
    assert {n: (out / n).read_bytes() for n in listing(out)} == before


# --------------------------------------------------------------------------- one run holds the folder


def test_a_second_run_on_a_held_folder_is_refused_at_once_naming_the_holder(tmp_path, capsys):
    out = tmp_path / "o"
    out.mkdir()
    with FolderLock(out):  # another run (flock locks are per open file: this counts)
        t0 = time.monotonic()
        rc, stdout, err = run(["simulate", *FAST, "--out", out], capsys)
        assert time.monotonic() - t0 < 2.0  # at once, no waiting
    line = one_error_line(rc, stdout, err)
    assert f"is held by another run (pid {os.getpid()}, started " in line
    assert listing(out) == []  # its lock is gone with it, and nothing was written


def test_a_stale_lock_of_a_dead_process_is_taken_over(tmp_path, capsys):
    out = tmp_path / "o"
    out.mkdir()
    (out / LOCK_NAME).write_text("pid 999999999 on host gone, started 2001-01-01T00:00:00Z\n")
    assert run(["simulate", *FAST, "--out", out], capsys)[0] == 0
    assert LOCK_NAME not in listing(out)


def test_the_lock_lives_as_long_as_the_run(tmp_path, capsys, monkeypatch):
    out = tmp_path / "o"
    seen = {}
    real = cli._compute

    def spy(*a, **k):
        lock = out / LOCK_NAME
        seen["text"] = lock.read_text()
        with pytest.raises(atomic.FolderBusyError):
            FolderLock(out).acquire()
        return real(*a, **k)
    monkeypatch.setattr(cli, "_compute", spy)
    assert run(["simulate", *FAST, "--out", out], capsys)[0] == 0
    assert seen["text"].startswith(f"pid {os.getpid()} on host ")
    assert LOCK_NAME not in listing(out)


def test_lock_release_never_removes_another_runs_lock(tmp_path):
    a = FolderLock(tmp_path).acquire()
    os.remove(tmp_path / LOCK_NAME)  # (a user tidying up) ...
    b = FolderLock(tmp_path).acquire()  # ... and a new run locks a new file
    a.release()
    assert (tmp_path / LOCK_NAME).read_text().startswith(f"pid {os.getpid()}")
    with pytest.raises(atomic.FolderBusyError):
        FolderLock(tmp_path).acquire()
    b.release()
    assert not (tmp_path / LOCK_NAME).exists()


def _start(out, *extra, tle=None):
    argv = [PY, "-m", "cbers_srp", "simulate", "--step", "60", "--no-figures", *extra,
            "--out", str(out)]
    if tle:
        argv[4:4] = ["--tle", str(tle)]
    return subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def test_two_runs_started_together_never_both_succeed(tmp_path):
    """Was: both passed the 'already holds results' check; the folder ended with one
    satellite's CSVs and the other's PNGs."""
    for k in range(3):
        out = tmp_path / f"o{k}"
        a, b = _start(out), _start(out, tle=CBERS4)
        (_, ae), (_, be) = a.communicate(timeout=120), b.communicate(timeout=120)
        codes = sorted([a.returncode, b.returncode])
        assert codes == [0, 2], (ae, be)
        loser = ae if a.returncode == 2 else be
        assert ("is held by another run (pid " in loser or "already holds results" in loser), loser
        assert len(loser.splitlines()) == 1
        # The folder is the winner's alone.
        norad = "44883" if a.returncode == 0 else "40336"
        assert f"norad_id,{norad}" in (out / "orbit_summary.csv").read_text()
        assert listing(out) == sorted([*cli.DATA_FILES, MANIFEST_NAME])


# --------------------------------------------------------------------------- the commit cannot be split


def _commit_with_a_signal_inside(monkeypatch, signum):
    """Make the commit send ``signum`` to this process after its first rename."""
    real = atomic._apply_journal

    def apply(folder, journal):
        renames = journal["renames"]
        os.replace(os.path.join(folder, renames[0][0]), os.path.join(folder, renames[0][1]))
        os.kill(os.getpid(), signum)
        time.sleep(0.05)  # the signal would be handled here, mid-commit
        real(folder, journal)
    monkeypatch.setattr(atomic, "_apply_journal", apply)


@pytest.mark.skipif(threading.current_thread() is not threading.main_thread(),
                    reason="signal handlers need the main thread")
def test_ctrl_c_during_the_commit_waits_for_it(tmp_path, capsys, monkeypatch):
    """Was: a Ctrl-C in the rename loop left old and new files side by side."""
    out = tmp_path / "o"
    assert run(["simulate", "--step", "600", "--out", out], capsys)[0] == 0
    _commit_with_a_signal_inside(monkeypatch, signal.SIGINT)
    rc, _, err = run(["simulate", "--tle", CBERS4, "--force", *FAST, "--out", out], capsys)
    assert rc == 130
    assert err.splitlines()[-1].startswith("cbers-srp: interrupted after the results were complete")
    # One run's folder: the new one, whole; no journal, no temporary file, no lock.
    assert listing(out) == sorted([*cli.DATA_FILES, MANIFEST_NAME])
    assert "40336" in (out / "orbit_summary.csv").read_text()


@pytest.mark.skipif(threading.current_thread() is not threading.main_thread(),
                    reason="signal handlers need the main thread")
def test_the_commit_test_can_fail_without_holding_the_signals(tmp_path, capsys, monkeypatch):
    """The test above is not vacuous: with the signals not held, the same Ctrl-C splits the
    commit (the interrupt lands between two renames)."""
    import contextlib

    out = tmp_path / "o"
    assert run(["simulate", "--step", "600", "--out", out], capsys)[0] == 0
    _commit_with_a_signal_inside(monkeypatch, signal.SIGINT)
    monkeypatch.setattr(atomic, "_signals_held", contextlib.nullcontext)
    rc, _, _ = run(["simulate", "--tle", CBERS4, "--force", *FAST, "--out", out], capsys)
    assert rc == 130
    assert atomic.JOURNAL_NAME in listing(out)  # half done: only recover() can finish it
    assert any(atomic.is_temporary(n) for n in listing(out))


def test_a_commit_killed_half_way_is_completed_by_the_next_run(tmp_path, capsys, monkeypatch):
    """SIGKILL (or a power cut) between two renames: the journal lets the next run
    complete the commit, so the folder is again one run's."""
    out = tmp_path / "o"
    assert run(["simulate", "--step", "600", "--out", out], capsys)[0] == 0
    real = atomic._apply_journal

    def killed(folder, journal):
        first = journal["renames"][0]
        os.replace(os.path.join(folder, first[0]), os.path.join(folder, first[1]))
        raise SystemExit("killed")  # nothing after this point runs, as under SIGKILL
    monkeypatch.setattr(atomic, "_apply_journal", killed)
    with pytest.raises(SystemExit):
        cli.main(["simulate", "--tle", str(CBERS4), "--force", *FAST, "--out", str(out)])
    capsys.readouterr()
    monkeypatch.setattr(atomic, "_apply_journal", real)
    assert atomic.JOURNAL_NAME in listing(out)  # half: the old PNGs, one new CSV
    # The next run, even one that is refused, first completes the killed run's commit.
    rc, stdout, err = run(["simulate", *FAST, "--out", out], capsys)
    assert "already holds results" in one_error_line(rc, stdout, err)
    assert listing(out) == sorted([*cli.DATA_FILES, MANIFEST_NAME])
    assert "40336" in (out / "orbit_summary.csv").read_text()


def test_recover_is_idempotent_and_stays_in_the_folder(tmp_path):
    (tmp_path / "keep.txt").write_text("x")
    (tmp_path / atomic.JOURNAL_NAME).write_text(json.dumps(
        {"renames": [["keep.txt", "moved.txt"], ["/etc/hostname", "h"]],
         "remove": ["../x", "keep.txt"]}))
    assert recover(tmp_path)
    assert not recover(tmp_path)  # nothing left to do
    # keep.txt is not a temporary name: not renamed; it is a plain name: removed.
    assert listing(tmp_path) == []


# ------------------------------------------------------------------ stdout is the last write that can fail


@pytest.mark.skipif(not Path("/dev/full").exists(), reason="no /dev/full")
def test_stdout_on_a_full_device_commits_nothing(tmp_path):
    out = tmp_path / "o"
    with open("/dev/full", "w") as full:
        r = subprocess.run([PY, "-m", "cbers_srp", "simulate", *FAST, "--out", str(out)],
                           stdout=full, stderr=subprocess.PIPE, text=True, timeout=60)
    assert r.returncode == 2
    assert r.stderr.splitlines() == [
        f"cbers-srp: error: cannot write the summary to stdout (No space left on device); "
        f"nothing is kept in {cli._display(out)}; send stdout to a file or /dev/null"]
    assert listing(out) == []


def test_stdout_closed_is_one_line_not_a_traceback(tmp_path):
    """Was: AttributeError after committing."""
    out = tmp_path / "o"
    r = subprocess.run([PY, "-m", "cbers_srp", "simulate", *FAST, "--out", str(out)],
                       stderr=subprocess.PIPE, text=True, timeout=60,
                       preexec_fn=lambda: os.close(1))
    assert r.returncode == 2
    assert r.stderr.startswith("cbers-srp: error: stdout is closed")
    assert len(r.stderr.splitlines()) == 1
    assert not out.exists() or listing(out) == []


def test_stdout_that_fails_in_process_keeps_the_earlier_results(tmp_path, capsys):
    out = tmp_path / "o"
    assert run(["simulate", *FAST, "--out", out], capsys)[0] == 0
    before = {n: (out / n).read_bytes() for n in listing(out)}

    class Broken:
        def write(self, text):
            raise BrokenPipeError(errno.EPIPE, os.strerror(errno.EPIPE))

        def flush(self):
            pass
    rc = cli.main(["simulate", "--step", "300", "--no-figures", "--force", "--out", str(out)],
                  stdout=Broken())
    line = one_error_line(rc, "", capsys.readouterr().err)
    assert "cannot write the summary to stdout (Broken pipe)" in line
    assert {n: (out / n).read_bytes() for n in listing(out)} == before


def test_stderr_closed_or_failing_is_not_a_traceback(tmp_path):
    class Full:
        def write(self, text):
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

        def flush(self):
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
    assert cli.main(["simulate", "--step", "x", "--out", str(tmp_path)], stderr=Full()) == 2
    r = subprocess.run([PY, "-m", "cbers_srp", "simulate", "--step", "x", "--out", str(tmp_path)],
                       capture_output=True, text=True, timeout=60, preexec_fn=lambda: os.close(2))
    assert r.returncode == 2 and r.stdout == ""


@pytest.mark.skipif(not Path("/dev/full").exists(), reason="no /dev/full")
def test_help_on_a_full_device_says_so():
    with open("/dev/full", "w") as full:
        r = subprocess.run([PY, "-m", "cbers_srp", "--help"], stdout=full,
                           stderr=subprocess.PIPE, text=True, timeout=60)
    assert r.returncode == 2
    assert r.stderr == "cbers-srp: error: cannot write to stdout (No space left on device)\n"


# --------------------------------------------------------------------------- a full disk


def test_a_full_disk_names_the_file_and_keeps_nothing(tmp_path, capsys, monkeypatch):
    """Was: 'cbers-srp: error: No space left on device', without the path."""
    out = tmp_path / "o"
    real_open = Staging.open

    class FullFile:
        def __init__(self, f):
            self.f = f

        def write(self, text):
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

        def __enter__(self):
            return self

        def __exit__(self, *exc):
            self.f.close()
            return False

    def full_open(self, name, mode="w", **kw):
        f = real_open(self, name, mode, **kw)
        return FullFile(f) if name == "orbit_summary.csv" else f
    monkeypatch.setattr(Staging, "open", full_open)
    line = one_error_line(*run(["simulate", *FAST, "--out", out], capsys))
    assert line == (f"cbers-srp: error: cannot write {cli._display(out / 'orbit_summary.csv', 80)}: "
                    "No space left on device; nothing is kept; free some space or choose "
                    "another --out")
    assert line.endswith("/o/orbit_summary.csv: No space left on device; nothing is kept; free "
                         "some space or choose another --out")
    assert listing(out) == []


def test_a_full_disk_while_drawing_a_figure_names_the_folder(tmp_path, capsys, monkeypatch):
    from matplotlib.figure import Figure

    def full(self, *a, **k):
        raise OSError(errno.EDQUOT, os.strerror(errno.EDQUOT))
    monkeypatch.setattr(Figure, "savefig", full)
    out = tmp_path / "o"
    line = one_error_line(*run(["simulate", "--step", "600", "--out", out], capsys))
    assert line.startswith(f"cbers-srp: error: cannot write {cli._display(out, 80)}: Disk "
                           "quota exceeded; ")
    assert "free some space" in line and listing(out) == []


def test_a_full_disk_when_flushing_names_the_folder(tmp_path, capsys, monkeypatch):
    def no_space(path):
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
    monkeypatch.setattr(atomic, "_fsync_path", no_space)
    out = tmp_path / "o"
    rc, stdout, err = run(["simulate", *FAST, "--out", out], capsys)
    assert f"cannot write {cli._display(out, 80)}: No space left on device" in \
        one_error_line(rc, stdout, err)
    assert listing(out) == []


# --------------------------------------------------------------------------- each input of the issue


CASES = [
    # (id, argv, words the line must hold, words it must not)
    ("days-1e6-step-1e6", ["--days", "1e6", "--step", "1e6"], "at most 73,049 days", "Overflow"),
    ("days-1e300-step-1e300", ["--days", "1e300", "--step", "1e300"], "at most 73,049 days", ""),
    ("step-3e-10-days-3e-14", ["--step", "3e-10", "--days", "3e-14"], "at least 0.001 s", ""),
    ("start-3000", ["--start", "3000-01-01"], "'3000-01-01' is outside 1900-2100", "1830"),
    ("start-0001", ["--start", "0001-01-01"], "'0001-01-01' is outside 1900-2100", "1754"),
    ("start-1899", ["--start", "1899-12-31T23:59:59Z"], "is outside 1900-2100", ""),
    ("start-2100", ["--start", "2100-01-01"], "is outside 1900-2100", ""),
    ("start-leap-second", ["--start", "2016-12-31T23:59:60Z"],
     "'2016-12-31T23:59:60Z' is a leap second, which numpy's UTC time scale cannot hold; "
     "give :59.999 or the next minute's :00", ""),
    ("start-year-alone", ["--start", "2021"], "cannot read '2021' as a UTC date and time", ""),
    ("start-now", ["--start", "now"], "ISO 8601", ""),
    ("span-past-2100", ["--start", "2099-12-31T23:00:00Z"],
     "ends after 2100-01-01 (this program supports 1900-2100)", ""),
    ("step-1e-300", ["--step", "1e-300"], "at least 0.001 s", "0000000000"),
    ("step-underscore", ["--step", "1_0"], "write numbers without '_'", ""),
    ("days-underscore", ["--days", "0_5"], "write numbers without '_'", ""),
    ("orbits-underscore", ["--orbits", "1_0"], "write numbers without '_'", ""),
    ("chunk-underscore", ["--chunk-size", "1_000"], "write numbers without '_'", ""),
    ("step-arabic-digits", ["--step", "\u0661\u0660"], "expected a number of seconds", ""),
    ("step-fullwidth-digits", ["--step", "\uff11\uff10"], "expected a number of seconds", ""),
    ("step-hex", ["--step", "0x10"], "expected a number of seconds", ""),
    ("step-overflows", ["--step", "1e999"], "finite", ""),
    ("orbits-huge", ["--orbits", "9" * 400], "at most 10,000,000", "9" * 41),
    ("chunk-huge", ["--chunk-size", "10000000000"], "at most 5,000,000", ""),
    ("many-steps", ["--days", "73049", "--step", "1"], "6,311,433,601 time steps", ""),
    ("out-empty", ["--out", ""], "--out: an empty path", ""),
    ("out-blank", ["--out", "  "], "--out: an empty path", ""),
]


@pytest.mark.parametrize("case", CASES, ids=[c[0] for c in CASES])
def test_each_input_of_the_issue_gets_one_line(case, tmp_path, capsys, monkeypatch):
    _, argv, words, not_words = case
    monkeypatch.chdir(tmp_path)
    if "--out" not in argv:
        argv = [*argv, "--out", tmp_path / "o"]
    line = one_error_line(*run(["simulate", "--no-figures", *argv], capsys))
    assert words in line
    assert not not_words or not_words not in line
    assert listing(tmp_path) in ([], ["o"])
    assert not (tmp_path / "o").exists() or listing(tmp_path / "o") == []


@pytest.mark.parametrize("propagator", ["kepler", "sgp4"])
def test_a_tle_whose_orbit_passes_through_the_earth_is_one_line(propagator, tmp_path, capsys):
    """Found by tests/fuzz_cli.py: a valid TLE (e = 0.1 at 14.8 rev/day: a = 7007 km,
    perigee 6307 km) made the Kepler run stop in a traceback ('r_sat_km: ... inside the
    Earth')."""
    import datetime as dt

    from cbers_srp.tle import format_tle

    f = tmp_path / "low.tle"
    f.write_text(format_tle("LOW", 99002, "21001A", dt.datetime(2021, 1, 31, tzinfo=dt.UTC),
                            98.0, 10.0, 0.1, 20.0, 30.0, 14.8))
    line = one_error_line(*run(["simulate", "--tle", f, "--propagator", propagator, *FAST,
                                "--out", tmp_path / "o"], capsys))
    assert line.startswith("cbers-srp: error: the TLE's orbit (LOW) passes inside the Earth: its "
                           "perigee is 71.4 km below the surface")  # 6378.137 - 6306.715 km
    assert not (tmp_path / "o").exists()


def test_the_edges_of_1900_2100(tmp_path, capsys):
    """Found by tests/fuzz_cli.py: --start 1900-01-01 came back from float64 seconds since a
    2021 epoch (-3.8e9 s, spaced 4.8e-7 s) as 1899-12-31T23:59:59.999999488, which the Sun
    model refused with a traceback.  The first time is now the limit itself."""
    rc, _, err = run(["simulate", "--start", "1900-01-01", *FAST, "--out", tmp_path / "a"], capsys)
    assert rc == 0, err
    first = (tmp_path / "a" / "torque.csv").read_text().splitlines()[1].split(",")[0]
    assert first == "1900-01-01T00:00:00.000Z"
    # A span that ends on 2100-01-01T00:00:00 exactly is outside [1900-01-01, 2100-01-01).
    line = one_error_line(*run(["simulate", "--start", "2099-12-31T23:50:00Z", "--days",
                                repr(600 / 86400), "--step", "600", "--no-figures",
                                "--out", tmp_path / "b"], capsys))
    assert "ends after 2100-01-01" in line or "ends at 2100-01-01 or after" in line
    rc, _, _ = run(["simulate", "--start", "2099-12-31T23:49:59.999Z", "--days",
                    repr(600 / 86400), "--step", "600", "--no-figures", "--out", tmp_path / "c"],
                   capsys)
    assert rc == 0


def test_numbers_and_dates_written_the_usual_ways_still_work(tmp_path, capsys):
    for k, argv in enumerate([["--step", " 600 ", "--days", ".5"], ["--step", "6e2", "--orbits", "+2"],
                              ["--step", "600.", "--start", "2021-01-31T06:00:00+02:00"],
                              ["--step", "600", "--start", "2021-01-31 04:00"]]):
        rc, stdout, err = run(["simulate", "--no-figures", *argv, "--out", tmp_path / str(k)], capsys)
        assert rc == 0, err
    assert "2021-01-31T04:00:00.000Z" in (tmp_path / "2" / "torque.csv").read_text()
    assert (tmp_path / "2" / "torque.csv").read_bytes()[:200] == \
        (tmp_path / "3" / "torque.csv").read_bytes()[:200]


def test_paths_that_are_not_utf8_are_shown_escaped(tmp_path, capsys):
    bad = os.fsdecode(bytes(tmp_path) + b"/caf\xe9")
    line = one_error_line(*run(["simulate", "--tle", bad + ".tle", "--out", bad], capsys))
    assert "caf\\xe9.tle: no such file" in line
    rc, stdout, _ = run(["simulate", *FAST, "--out", bad], capsys)
    assert rc == 0 and "caf\\xe9" in stdout and os.path.isdir(os.fsencode(bad))


def test_long_paths_are_cut_to_keep_the_line_short(tmp_path, capsys):
    deep = tmp_path / ("d" * 120) / ("e" * 120)
    deep.parent.mkdir()
    deep.parent.joinpath("e" * 120).write_text("a file\n")
    line = one_error_line(*run(["simulate", *FAST, "--out", deep / "x"], capsys))
    assert line.endswith("is a file, not a folder; choose another folder")
