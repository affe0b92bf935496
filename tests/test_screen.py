"""Many runs (issue 24 item 2): ``cbers_srp.screen`` and ``cbers-srp screen``.  Each row
against a second method (``torque_history`` and the momentum module on the same grid, one
satellite at a time), the rows bit for bit the same whatever the jobs and the engine, a
failing satellite named in its row, bad arguments refused naming them."""

from __future__ import annotations

import io
import os
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pandas as pd
import pytest
from decaying import decaying_tle
from test_workers import _children

from cbers_srp import cli
from cbers_srp.catalogue import read_tles
from cbers_srp.momentum import angular_impulse_inertial_Nms
from cbers_srp.screen import MAX_SCREEN_EPOCHS, SCREEN_COLUMNS, screen, screen_times
from cbers_srp.tle import load_tle
from cbers_srp.torque_table import run_torques

CATALOGUE = "src/cbers_srp/data/tle/celestrak_active_20200122.tle"
ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SETS = read_tles(os.path.join(ROOT, CATALOGUE), on_error="skip")[:10]
NUMBERS = [c for c in SCREEN_COLUMNS if c not in ("norad_id", "name", "note")]


def _bits(table: pd.DataFrame) -> list:
    """The rows as bits: every number's float64 bit pattern, the texts as they are."""
    return [list(table[c]) if c in ("norad_id", "name", "note")
            else table[c].to_numpy().view(np.int64).tolist() for c in SCREEN_COLUMNS]


@pytest.fixture(scope="module")
def one_job():
    return screen(SETS, days=0.5, block_size=3, jobs=1)


def test_each_row_is_torque_history_reduced(one_job):
    t = screen_times(max(np.datetime64(e.epoch_datetime64, "ns") for e in SETS), 0.5, 60.0)
    assert list(one_job.columns) == list(SCREEN_COLUMNS) and len(one_job) == len(SETS)
    for k in (0, 2, 5, 9):
        run = run_torques(SETS[k], t, ("srp",), keep=("body_frame",))
        h = run.table
        row = one_job.iloc[k]
        assert row.norad_id == SETS[k].norad_id and row.note == ""
        # The same SGP4 (SatrecArray and Satrec.sgp4_array share the C code), the same
        # geometry and torque: the same bits.
        assert row.peak_torque_Nm == h["N_norm_Nm"].max()
        assert row.mean_torque_Nm == h["N_norm_Nm"].mean()
        assert row.sunlit_fraction == h["shadow"].mean()
        torque = h[["Nx_Nm", "Ny_Nm", "Nz_Nm"]].to_numpy()
        impulse = angular_impulse_inertial_Nms(h["t_s"].to_numpy(), torque, run.kept["body_frame"])
        span_s = h["t_s"].iloc[-1] - h["t_s"].iloc[0]
        expect = np.linalg.norm(impulse[-1]) * SETS[k].period_s / span_s
        assert abs(row.impulse_per_orbit_Nms - expect) < 1e-12  # N m s, of ~1 (summed in another order)
        assert 0.0 < row.sunlit_fraction <= 1.0 and row.peak_torque_Nm >= row.mean_torque_Nm > 0


def test_the_rows_are_the_same_bit_for_bit_whatever_the_jobs_and_engine(one_job):
    before = _children(os.getpid())
    two = screen(SETS, days=0.5, block_size=3, jobs=2)   # four blocks on two processes
    assert _children(os.getpid()) == before               # the pool's processes are gone
    with ThreadPoolExecutor(3) as pool:                   # any concurrent.futures executor
        threads = screen(SETS, days=0.5, block_size=3, executor=pool)
    whole = screen(SETS, days=0.5, jobs=1)                # one block of ten
    for other in (two, threads, whole):
        assert _bits(other) == _bits(one_job)


def test_a_satellite_sgp4_gives_up_on_is_named_and_the_others_screened():
    bad = decaying_tle(0.001)  # SGP4 gives up after about 3.7 days
    t0 = np.datetime64(bad.epoch_datetime64, "ns") + np.timedelta64(3, "D")
    table = screen([SETS[0], bad, SETS[1]], days=2.0, start=t0, jobs=1)
    assert table["note"].iloc[1].startswith("SGP4 error ")
    assert table[NUMBERS[1:]].iloc[1].isna().all()
    assert (table["note"].iloc[[0, 2]] == "").all()
    alone = screen([SETS[0], SETS[1]], days=2.0, start=t0, jobs=1)
    assert _bits(alone) == _bits(table.iloc[[0, 2]].reset_index(drop=True))


def test_bad_arguments_are_refused_naming_them():
    tle = load_tle()
    for kwargs, name in (({"days": 0.0}, "days"), ({"days": 10 / 86400}, "days"),
                         ({"days": MAX_SCREEN_EPOCHS, "step_s": 60.0}, "days"),
                         ({"step_s": True}, "step_s"), ({"step_s": "60"}, "step_s"),
                         ({"jobs": 0}, "jobs"), ({"jobs": 1.5}, "jobs"),
                         ({"block_size": 0}, "block_size"), ({"start": "noon"}, "start"),
                         ({"spacecraft": "cbers"}, "spacecraft")):
        with pytest.raises(ValueError, match=f"^{name}: "):
            screen([tle], **kwargs)
    with pytest.raises(ValueError, match="^elements: "):
        screen([])
    with pytest.raises(ValueError, match="^elements: "):
        screen(42)


def test_cli_screen_writes_one_row_per_satellite(tmp_path):
    text = tmp_path / "cat.tle"
    with open(os.path.join(ROOT, CATALOGUE)) as f:
        lines = f.read().splitlines()[:12]  # four satellites
    lines[0] = "=HYPERLINK(1)"  # a name a spreadsheet would take for a formula
    text.write_text("\n".join(lines) + "\n")
    out, err = io.StringIO(), io.StringIO()
    assert cli.main(["screen", str(text), "--days", "0.25", "--jobs", "1"], out, err) == 0, err.getvalue()
    table = pd.read_csv(io.StringIO(out.getvalue()), keep_default_na=False)
    assert list(table.columns) == list(SCREEN_COLUMNS) and len(table) == 4
    assert table["name"].iloc[0] == "'=HYPERLINK(1)"
    one = out.getvalue()
    out = io.StringIO()
    assert cli.main(["screen", str(text), "--days", "0.25", "--jobs", "2", "-o",
                     str(tmp_path / "s.csv")], out, err) == 0
    assert (tmp_path / "s.csv").read_text() == one  # the same bytes with two jobs
    assert "4 satellites, 4 screened" in out.getvalue()
    for argv, word in ((["--days", "0"], "--days"), (["--jobs", "0"], "--jobs"),
                       (["--days", "0.0001"], "--days")):
        err = io.StringIO()
        assert cli.main(["screen", str(text), *argv], io.StringIO(), err) == 2
        assert word in err.getvalue() and len(err.getvalue().splitlines()) == 1


@pytest.mark.parametrize("how, status", [("group-sigint", 130), ("sigterm", 143)])
def test_cli_screen_ended_mid_run_leaves_no_process(how, status):
    """Ctrl-C (the whole group) or SIGTERM while two jobs screen the catalogue: the status,
    one line on stderr, and no process of the session left once it has ended."""
    import signal
    import subprocess
    import sys
    import time

    from test_workers import _wait_gone

    proc = subprocess.Popen([sys.executable, "-m", "cbers_srp", "screen",
                             os.path.join(ROOT, CATALOGUE), "--jobs", "2", "--days", "0.5"],
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                            start_new_session=True)
    try:
        deadline = time.monotonic() + 120
        while len(_children(proc.pid)) < 2 and time.monotonic() < deadline:
            time.sleep(0.05)  # until the pool's two processes are there
        assert len(_children(proc.pid)) >= 2 and proc.poll() is None
        if how == "group-sigint":
            os.killpg(proc.pid, signal.SIGINT)
        else:
            os.kill(proc.pid, signal.SIGTERM)
        _, err = proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:  # pragma: no cover - only when an assertion failed above
            proc.kill()
            proc.wait(60)
    assert proc.returncode == status, err
    why = "interrupted" if status == 130 else "terminated (SIGTERM)"
    assert err.splitlines() == [f"cbers-srp: {why}; nothing was written"], err
    assert _wait_gone(proc.pid) == []


def test_cli_screen_a_pool_process_killed_is_one_line(monkeypatch, tmp_path):
    """A pool process that dies (SIGKILL, the out-of-memory killer): one line, exit 2,
    nothing written, no process left."""
    import signal

    from cbers_srp import geometry

    real, parent = geometry.GeometryRun, os.getpid()

    def dies(*args, **kwargs):
        if os.getpid() != parent:
            os.kill(os.getpid(), signal.SIGKILL)
        return real(*args, **kwargs)

    monkeypatch.setattr(geometry, "GeometryRun", dies)  # the forked pool inherits it
    cat = tmp_path / "cat.tle"
    with open(os.path.join(ROOT, CATALOGUE)) as f:
        cat.write_text("".join(f.readlines()[:3 * 300]))  # 300 satellites: two blocks
    before = _children(os.getpid())
    err = io.StringIO()
    assert cli.main(["screen", str(cat), "--days", "0.1", "--jobs", "2", "-o",
                     str(tmp_path / "s.csv")], io.StringIO(), err) == 2
    assert err.getvalue().startswith("cbers-srp: error: a process of the pool ended")
    assert len(err.getvalue().splitlines()) == 1 and len(err.getvalue()) < 200
    assert not (tmp_path / "s.csv").exists()
    assert _children(os.getpid()) == before


def test_cli_screen_a_stopped_pool_process_ends_the_run_within_a_bound():
    """Issue 23: a stopped worker hung a run.  A pool process stopped with SIGSTOP: the
    screening ends with one line (exit 2) once it has been stopped for STOPPED_BOUND_S
    (1 s here), and no process of its session is left."""
    import signal
    import subprocess
    import sys
    import time

    from test_workers import _wait_gone

    script = ("import sys\nimport cbers_srp.screen as s\ns.STOPPED_BOUND_S = 1.0\n"
              "from cbers_srp.cli import main\n"
              f"sys.exit(main(['screen', {os.path.join(ROOT, CATALOGUE)!r}, '--jobs', '2', "
              "'--days', '1']))\n")
    proc = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.DEVNULL,
                            stderr=subprocess.PIPE, text=True, start_new_session=True)
    try:
        deadline = time.monotonic() + 120
        while len(_children(proc.pid)) < 2 and time.monotonic() < deadline:
            time.sleep(0.05)
        pool = _children(proc.pid)
        assert len(pool) >= 2 and proc.poll() is None
        os.kill(pool[0], signal.SIGSTOP)
        _, err = proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:  # pragma: no cover - only when an assertion failed above
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait(60)
    assert proc.returncode == 2, err
    assert err.splitlines() == ["cbers-srp: error: a process of the pool has been stopped for "
                                "more than 1 s (SIGSTOP?); the pool was ended; nothing written"]
    assert _wait_gone(proc.pid) == []
