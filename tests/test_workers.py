"""Tests of cbers_srp.workers and of the runs split across worker processes: the numbers and
the errors the same bit for bit as in one process, the decision of how many processes a
run gets, shared memory, a worker that fails or dies, and Ctrl-C / SIGTERM on the command
line leaving no process and no file behind."""

from __future__ import annotations

import contextlib
import os
import signal
import subprocess
import sys
import time
import warnings

import numpy as np
import pytest
from decaying import decaying_tle

from cbers_srp import cli, environment, srp, workers
from cbers_srp.orbit import PropagationError
from cbers_srp.tle import load_tle
from cbers_srp.torque_models import TorqueModel, register_torque, unregister_torque
from cbers_srp.torque_table import run_torques
from cbers_srp.workers import MIN_EPOCHS_PER_WORKER, task_ranges, worker_count

TLE = load_tle()
N2 = 2 * MIN_EPOCHS_PER_WORKER + 5000  # enough epochs for two workers
T2 = np.arange(N2) * 10.0

pytestmark = pytest.mark.skipif(not workers.can_fork(), reason="workers are forked on Linux only")


def _same(a, b):
    """The same table bit for bit: columns, index, and every column's dtype and values."""
    assert list(a.columns) == list(b.columns)
    assert a.index.equals(b.index)
    for c in a.columns:
        x, y = a[c].to_numpy(), b[c].to_numpy()
        assert x.dtype == y.dtype, c
        assert np.array_equal(x, y), c  # NaN would fail: there is none
        if x.dtype.kind == "f":  # and the bits: -0.0 against 0.0 too
            assert np.array_equal(x.view(np.int64), y.view(np.int64)), c


def test_worker_count_decides_from_cores_span_and_platform():
    n = 10 * MIN_EPOCHS_PER_WORKER
    assert worker_count(None, n, cores=2) == 2
    assert worker_count(None, n, cores=1) == 1          # a one-core machine: in-process
    assert worker_count(None, n, cores=16) == 10        # at least MIN_EPOCHS_PER_WORKER each
    assert worker_count(4, n, cores=1) == 4             # asked for: an upper bound, not the cores
    assert worker_count(1, n, cores=8) == 1
    assert worker_count(None, 2 * MIN_EPOCHS_PER_WORKER - 1, cores=8) == 1  # a short span
    assert worker_count(None, 2 * MIN_EPOCHS_PER_WORKER, cores=8) == 2
    assert worker_count(8, n, cores=8, fork=False) == 1  # no safe fork (not Linux)
    assert worker_count(None, 0, cores=4) == 1
    assert worker_count(None, n) == min(workers.usable_cores(), 10)
    for bad in (0, -1, 1.5, True, "2", np.nan):
        with pytest.raises(ValueError, match="^workers: "):
            worker_count(bad, n)
    with pytest.raises(ValueError, match="^workers: "):
        srp.torque_history(TLE, T2[:100], workers=0)


def test_usable_cores_is_the_affinity_set():
    assert workers.usable_cores() == len(os.sched_getaffinity(0))


def test_task_ranges_cover_the_run_in_whole_chunks_and_bound_the_pipe():
    for n, chunk in ((100, 7), (5, 16384), (1_000_000, 1), (16384 * 3, 16384), (10**6, 16384)):
        tasks = task_ranges(n, chunk)
        assert tasks[0][0] == 0 and tasks[-1][1] == n
        assert all(a[1] == b[0] and b[1] > b[0] for a, b in zip(tasks, tasks[1:], strict=False))
        assert all(i0 % chunk == 0 and (i1 - i0) % chunk == 0 for i0, i1 in tasks[:-1])
        assert len(tasks) <= workers.MAX_TASKS
        per = tasks[0][1] - tasks[0][0]  # chunks grouped evenly when there are too many
        assert all(i1 - i0 == per for i0, i1 in tasks[:-1]) and tasks[-1][1] - tasks[-1][0] <= per
    assert task_ranges(10 * 16384 + 5, 16384)[-2:] == [(9 * 16384, 10 * 16384), (10 * 16384, 10 * 16384 + 5)]
    assert task_ranges(0, 10) == []


def test_shared_empty_is_seen_across_fork():
    a = workers.shared_empty((3, 5))
    a[:] = 0.0
    pid = os.fork()
    if pid == 0:  # pragma: no cover - the child
        a[1, 2] = 42.0
        os._exit(0)
    os.waitpid(pid, 0)
    assert a[1, 2] == 42.0 and a.sum() == 42.0
    assert workers.shared_empty((0, 3)).shape == (0, 3)


def test_a_finished_worker_is_reaped_by_the_next_run_or_at_exit():
    """A child that has sent everything is not waited for while it exits: the next run
    reaps it, and ``reap_exited(block=True)`` (registered for the interpreter's exit) any
    that are left; no zombie outlives either."""
    pids = workers.shared_empty(8, np.int64)
    pids[:] = 0

    def task(i0, i1):
        time.sleep(0.01)  # long enough that the child takes some of the tasks
        pids[i0] = os.getpid()

    workers.run_tasks([(k, k + 1) for k in range(8)], task, 2)
    first = set(pids.tolist()) - {0, os.getpid()}
    assert len(first) == 1, pids                     # one child did part of the work
    time.sleep(0.2)                                  # it has exited by now
    pids[:] = 0
    workers.run_tasks([(k, k + 1) for k in range(8)], task, 2)
    for pid in first:                                # reaped by the second run
        with pytest.raises(ChildProcessError):
            os.waitpid(pid, os.WNOHANG)
    second = set(pids.tolist()) - {0, os.getpid()}
    workers.reap_exited(block=True)
    for pid in second:
        with pytest.raises(ChildProcessError):
            os.waitpid(pid, os.WNOHANG)


def test_two_workers_give_the_one_process_table_bit_for_bit():
    one = run_torques(TLE, T2, keep=("r_km", "shadow", "t_utc", "body_frame"), workers=1)
    two = run_torques(TLE, T2, keep=("r_km", "shadow", "t_utc", "body_frame"), workers=2)
    _same(one.table, two.table)
    for k in one.kept:
        assert one.kept[k].dtype == two.kept[k].dtype and np.array_equal(one.kept[k], two.kept[k])
    # Small chunks: many tasks, claimed in turn by both processes.
    _same(srp.torque_history(TLE, T2, chunk_size=999, workers=1),
          srp.torque_history(TLE, T2, chunk_size=999, workers=2))
    _same(srp.torque_history(TLE, T2, workers=1),
          srp.torque_history(TLE, T2, workers=3))


def test_environment_torques_with_workers_equal_one_process():
    t = T2[:2 * 16384 + 10]
    _same(environment.environment_torques(TLE, t, workers=1),
          environment.environment_torques(TLE, t, workers=2))


def test_profile_and_progress_with_workers():
    prof, seen = {}, []
    run_torques(TLE, T2, workers=2, profile=prof, progress=seen.append)
    assert set(prof) <= set(srp.PROFILE_STAGES) and prof["sgp4"] > 0
    assert seen and seen[-1] == 1.0 and all(0 < x <= 1 for x in seen)
    assert all(a <= b for a, b in zip(seen, seen[1:], strict=False))


def test_an_sgp4_failure_is_the_one_process_error_whatever_the_workers():
    bad = decaying_tle(0.001)  # SGP4 gives up after about 3.7 days
    t = np.arange(6 * 8640) * 10.0
    errors = []
    for w, chunk in ((1, 16384), (2, 2048), (2, 16384), (3, 999)):
        with pytest.raises(PropagationError) as exc:
            srp.torque_history(bad, t, chunk_size=chunk, workers=w)
        errors.append((exc.value.index, str(exc.value)))
    assert errors[0][0] > 3 * 8640  # the failure is in the middle of the run
    assert all(e == errors[0] for e in errors)
    assert f"of {t.size} times fail" in errors[0][1]


@pytest.fixture
def toy():
    """Register torques named by the test; unregister them afterwards."""
    names = []

    def add(name, function):
        register_torque(TorqueModel(name, name + "_", function, name))
        names.append(name)

    yield add
    for name in names:
        unregister_torque(name)


def test_a_model_error_is_the_lowest_failing_chunks(toy):
    def late(g, spacecraft, opts):
        if g.t_s[-1] >= 3.0e5:
            raise ValueError(f"late: fails from chunk starting at t = {g.t_s[0]:.0f} s")
        return np.zeros((len(g), 3))

    toy("late", late)
    messages = set()
    for w in (1, 2, 3):
        with pytest.raises(ValueError, match="^late: ") as exc:
            run_torques(TLE, T2, ("srp", "late"), chunk_size=1000, workers=w)
        messages.add(str(exc.value))
    assert len(messages) == 1


def test_a_task_that_fails_or_dies_in_a_worker_is_done_again_here(toy):
    parent = os.getpid()

    def flaky(g, spacecraft, opts):
        if os.getpid() != parent and g.t_s[0] // 10 % 3000 == 0:
            raise RuntimeError("only in a worker")
        return np.ones((len(g), 3))

    def fragile(g, spacecraft, opts):
        if os.getpid() != parent and g.t_s[0] >= 2.0e5:
            os.kill(os.getpid(), signal.SIGKILL)
        return np.ones((len(g), 3))

    toy("flaky", flaky)
    toy("fragile", fragile)
    for name in ("flaky", "fragile"):
        one = run_torques(TLE, T2, ("srp", name), chunk_size=1000, workers=1).table
        two = run_torques(TLE, T2, ("srp", name), chunk_size=1000, workers=2).table
        _same(one, two)


def test_a_workers_warning_reaches_the_caller(toy):
    parent = os.getpid()

    def noisy(g, spacecraft, opts):
        if os.getpid() != parent:
            warnings.warn("said in a worker", UserWarning, stacklevel=1)
        return np.zeros((len(g), 3))

    toy("noisy", noisy)
    with pytest.warns(UserWarning, match="said in a worker"):
        run_torques(TLE, T2, ("srp", "noisy"), chunk_size=1000, workers=2)


def test_one_process_never_forks(monkeypatch):
    def no_fork():
        raise AssertionError("forked")

    monkeypatch.setattr(os, "fork", no_fork)
    srp.torque_history(TLE, T2, workers=1)
    srp.torque_history(TLE, T2[:2 * MIN_EPOCHS_PER_WORKER - 1])  # short: in-process
    monkeypatch.setattr(workers, "usable_cores", lambda: 1)
    srp.torque_history(TLE, T2)  # one core: in-process


def _no_process_left(pgid):
    for _ in range(100):
        try:
            os.killpg(pgid, 0)
        except ProcessLookupError:
            return True
        time.sleep(0.05)
    return False


@pytest.mark.parametrize("how", ["group-sigint", "parent-sigterm"])
def test_cli_interrupted_with_workers_leaves_no_process_and_no_file(tmp_path, how):
    out = tmp_path / "out"
    cmd = [sys.executable, "-m", "cbers_srp", "simulate", "--days", "60", "--step", "10",
           "--workers", "2", "--no-figures", "--progress", "on", "--out", str(out)]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            start_new_session=True, text=True)
    # Wait until the torque is being computed (its progress line on stderr).
    deadline = time.monotonic() + 60
    seen = ""
    while "computing the torque" not in seen and time.monotonic() < deadline:
        seen += os.read(proc.stderr.fileno(), 4096).decode()
    assert "computing the torque" in seen
    time.sleep(0.3)
    if how == "group-sigint":  # Ctrl-C in a terminal: the whole foreground group
        os.killpg(proc.pid, signal.SIGINT)
    else:
        os.kill(proc.pid, signal.SIGTERM)
    rc = proc.wait(60)
    assert rc == (130 if how == "group-sigint" else 143)
    assert _no_process_left(proc.pid)
    assert not out.exists() or sorted(p.name for p in out.iterdir()) == []


def test_cli_workers_option(tmp_path, capsys):
    base = ["simulate", "--days", "4", "--step", "10", "--no-figures"]
    assert cli.main(base + ["--workers", "1", "--out", str(tmp_path / "one")]) == 0
    assert cli.main(base + ["--workers", "2", "--out", str(tmp_path / "two")]) == 0
    capsys.readouterr()
    assert (tmp_path / "one" / "torque.csv").read_bytes() == (tmp_path / "two" / "torque.csv").read_bytes()
    for bad in ("0", "-2", "1.5", "x"):
        assert cli.main(["simulate", "--workers", bad, "--out", str(tmp_path / "bad")]) == 2
        assert "--workers" in capsys.readouterr().err
    assert "--workers N" in subprocess.run([sys.executable, "-m", "cbers_srp", "simulate", "--help"],
                                           capture_output=True, text=True).stdout


# --- workers kept between runs (a task that pickles: run_torques's) ---------------------

_PYTEST = os.getpid()  # the test process: a torque below acts only in a worker


def _kill_in_worker(g, spacecraft, opts):
    """A module-level torque (it pickles, so the run goes to kept workers) whose worker
    dies at its second half."""
    if os.getpid() != _PYTEST and g.t_s[0] >= 2.0e5:
        os.kill(os.getpid(), signal.SIGKILL)
    return np.ones((len(g), 3))


def _warn_in_worker(g, spacecraft, opts):
    if os.getpid() != _PYTEST:
        warnings.warn("said in a kept worker", UserWarning, stacklevel=1)
    return np.zeros((len(g), 3))


def _memfds(pid):
    """The memory files (shared arrays) a process holds, by descriptor or mapping."""
    fds = []
    for name in os.listdir(f"/proc/{pid}/fd"):
        with contextlib.suppress(OSError):  # a descriptor closed meanwhile
            fds.append(os.readlink(f"/proc/{pid}/fd/{name}"))
    with open(f"/proc/{pid}/maps") as f:
        maps = f.read()
    return [x for x in fds if "memfd:cbers-srp" in x] + [x for x in maps.splitlines()
                                                         if "memfd:cbers-srp" in x]


def _pool_pids():
    return [w.pid for w in workers._pool]


def test_a_kept_worker_serves_run_after_run_and_holds_nothing_between():
    workers.stop_workers()
    one = srp.torque_history(TLE, T2, workers=1)
    two = srp.torque_history(TLE, T2, workers=2)
    pids = _pool_pids()
    assert len(pids) == 1 and pids[0] != os.getpid()
    _same(one, two)
    # The worker did part of the run (the progress counts its epochs) and is kept.
    seen = []
    again = run_torques(TLE, T2, workers=2, progress=seen.append).table
    _same(one, again)
    assert _pool_pids() == pids and seen[-1] == 1.0
    # Between runs it maps and holds none of the runs' memory, and none of the parent's
    # shared arrays that were alive when it was forked (``two`` and ``again`` are).
    assert _memfds(pids[0]) == []
    # Kept workers stop on request (and at exit), leaving no process.
    workers.stop_workers()
    assert _pool_pids() == []
    with pytest.raises(ChildProcessError):
        os.waitpid(pids[0], os.WNOHANG)


def test_a_kept_worker_that_died_between_or_during_runs_is_replaced(toy):
    one = srp.torque_history(TLE, T2, workers=1)
    srp.torque_history(TLE, T2, workers=2)
    (pid,) = _pool_pids()
    os.kill(pid, signal.SIGKILL)
    time.sleep(0.05)
    _same(one, srp.torque_history(TLE, T2, workers=2))  # between runs: a new one serves
    assert _pool_pids() and _pool_pids() != [pid]
    register_torque(TorqueModel("killer", "killer_", _kill_in_worker, "killer"))
    try:
        expect = run_torques(TLE, T2, ("srp", "killer"), chunk_size=1000, workers=1).table
        before = _pool_pids()
        got = run_torques(TLE, T2, ("srp", "killer"), chunk_size=1000, workers=2).table
        _same(expect, got)                    # its tasks were done again here
        assert before[0] not in _pool_pids()  # and the dead worker was let go
    finally:
        unregister_torque("killer")


def test_a_task_a_kept_worker_cannot_load_is_done_here_and_the_worker_renewed():
    import types

    srp.torque_history(TLE, T2, workers=2)
    before = _pool_pids()
    # A module made after the worker was forked: the worker cannot unpickle its function.
    mod = types.ModuleType("_cbers_srp_late_module")
    exec("import numpy as np\n"
         "def late(g, spacecraft, opts):\n"
         "    return np.full((len(g), 3), 2.0)\n", mod.__dict__)
    sys.modules[mod.__name__] = mod
    register_torque(TorqueModel("late2", "late2_", mod.late, "late2"))
    try:
        one = run_torques(TLE, T2, ("srp", "late2"), workers=1).table
        two = run_torques(TLE, T2, ("srp", "late2"), workers=2).table
        _same(one, two)
        assert before[0] not in _pool_pids()
        # The next run has a worker forked after the module, which knows the function.
        _same(one, run_torques(TLE, T2, ("srp", "late2"), workers=2).table)
    finally:
        unregister_torque("late2")
        del sys.modules[mod.__name__]


def test_a_kept_workers_warning_reaches_the_caller():
    register_torque(TorqueModel("warner", "warner_", _warn_in_worker, "warner"))
    try:
        with pytest.warns(UserWarning, match="said in a kept worker"):
            run_torques(TLE, T2, ("srp", "warner"), chunk_size=1000, workers=2)
        assert _pool_pids()
    finally:
        unregister_torque("warner")


def test_runs_in_two_threads_at_once_share_no_worker_and_agree():
    """One run at a time uses the kept workers; a run in another thread meanwhile forks its
    own children.  Both tables are the one-process table bit for bit."""
    import threading

    one = srp.torque_history(TLE, T2, workers=1)
    out, errors = {}, []

    def run(k):
        try:
            out[k] = [srp.torque_history(TLE, T2, workers=2) for _ in range(3)]
        except BaseException as exc:  # pragma: no cover - shown by the assertion below
            errors.append(exc)

    threads = [threading.Thread(target=run, args=(k,)) for k in range(2)]
    for th in threads:
        th.start()
    for th in threads:
        th.join(120)
    assert not errors and sorted(out) == [0, 1]
    for tables in out.values():
        for table in tables:
            _same(one, table)
    # The workers are free again (the lock released) and serve the next run.
    assert workers._POOL_LOCK.acquire(blocking=False)
    workers._POOL_LOCK.release()
    pids = _pool_pids()
    seen = []
    run_torques(TLE, T2, workers=2, progress=seen.append)
    assert pids and _pool_pids() == pids and seen[-1] == 1.0
