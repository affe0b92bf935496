"""One run, one process (issue 24 item 1, issue 23 item 5): a run computes in its caller's
process, chunk by chunk, and the chunks change no bit; it starts no process, so nothing
outlives it (in a script, a thread pool or a Jupyter kernel) and Ctrl-C or SIGTERM on the
command line leaves no process behind; six runs from three threads at once finish.  Every
wait here has a bound; none depends on how fast the machine is."""

from __future__ import annotations

import inspect
import os
import signal
import subprocess
import sys
import textwrap
import time

import numpy as np
import pytest
from decaying import decaying_tle

from cbers_srp import cli, environment, srp, workers
from cbers_srp.orbit import PropagationError
from cbers_srp.tle import load_tle
from cbers_srp.torque_models import TorqueModel, register_torque, unregister_torque
from cbers_srp.torque_table import run_torques

TLE = load_tle()
N = 2 * 16384 + 5000  # a few chunks of the default size, and a short last one
T = np.arange(N) * 10.0
PY = sys.executable


def _same(a, b):
    """The same table bit for bit: columns, index, and every column's dtype and bits."""
    assert list(a.columns) == list(b.columns)
    assert a.index.equals(b.index)
    for c in a.columns:
        x, y = a[c].to_numpy(), b[c].to_numpy()
        assert x.dtype == y.dtype, c
        assert np.array_equal(x.view(np.uint8), y.view(np.uint8)), c  # -0.0 and NaN too


def _processes(field: int, value: int) -> list[int]:
    """The processes whose ``/proc/<pid>/stat`` field number ``field`` (as proc(5) counts
    them from 1) is ``value``, zombies included."""
    out = []
    for name in os.listdir("/proc"):
        if name.isdigit():
            try:
                with open(f"/proc/{name}/stat") as f:
                    fields = f.read().rsplit(")", 1)[1].split()  # from field 3, the state
            except OSError:  # gone meanwhile
                continue
            if int(fields[field - 3]) == value:
                out.append(int(name))
    return out


def _children(pid: int) -> list[int]:
    """The processes whose parent is ``pid``."""
    return _processes(4, pid)


def _in_session(sid: int) -> list[int]:
    """The processes of session ``sid``."""
    return _processes(6, sid)


def test_usable_cores_is_the_affinity_set():
    assert workers.usable_cores() == len(os.sched_getaffinity(0))


def test_a_chunked_run_equals_an_unchunked_one_bit_for_bit():
    keep = ("r_km", "shadow", "t_utc", "body_frame")
    whole = run_torques(TLE, T, keep=keep, chunk_size=N)
    for chunk in (16384, 999):
        part = run_torques(TLE, T, keep=keep, chunk_size=chunk)
        _same(whole.table, part.table)
        for k in keep:
            assert whole.kept[k].dtype == part.kept[k].dtype
            assert np.array_equal(whole.kept[k].view(np.uint8), part.kept[k].view(np.uint8)), k
    # UTC times rather than seconds: the same table, the index written chunk by chunk.
    utc = TLE.epoch_datetime64 + (T * 1e9).astype("timedelta64[ns]")
    _same(srp.torque_history(TLE, utc, chunk_size=N), srp.torque_history(TLE, utc, chunk_size=777))
    _same(srp.torque_history(TLE, T), whole.table)
    t = T[:2 * 16384 + 10]  # every torque, the coarse grid's nodes across chunk ends
    _same(environment.environment_torques(TLE, t, chunk_size=t.size),
          environment.environment_torques(TLE, t, chunk_size=4000))


def test_the_removed_workers_argument_is_refused_naming_it(tmp_path, capsys):
    for call in (srp.torque_history, environment.environment_torques, run_torques):
        with pytest.raises(ValueError, match="^workers: "):
            call(TLE, T[:10], workers=2)
    assert cli.main(["simulate", "--workers", "2", "--out", str(tmp_path / "o")]) == 2
    assert "--workers" in capsys.readouterr().err
    assert not (tmp_path / "o").exists()


def test_an_sgp4_failure_is_the_same_error_whatever_the_chunks():
    bad = decaying_tle(0.001)  # SGP4 gives up after about 3.7 days
    t = np.arange(6 * 8640) * 10.0
    errors = []
    for chunk in (t.size, 16384, 2048, 999):
        with pytest.raises(PropagationError) as exc:
            srp.torque_history(bad, t, chunk_size=chunk)
        errors.append((exc.value.index, str(exc.value)))
    assert errors[0][0] > 3 * 8640  # the failure is in the middle of the run
    assert all(e == errors[0] for e in errors)
    assert f"of {t.size} times fail" in errors[0][1]


def test_a_model_error_is_the_first_failing_chunks():
    def late(g, spacecraft, opts):
        if g.t_s[-1] >= 3.0e5:
            raise ValueError(f"late: fails from chunk starting at t = {g.t_s[0]:.0f} s")
        return np.zeros((len(g), 3))

    register_torque(TorqueModel("late", "late_", late, "late"))
    try:
        with pytest.raises(ValueError, match="^late: ") as exc:
            run_torques(TLE, T, ("srp", "late"), chunk_size=1000)
    finally:
        unregister_torque("late")
    assert str(exc.value) == "late: fails from chunk starting at t = 300000 s"  # chunks of 10,000 s


def test_profile_and_progress_of_a_run():
    prof, seen = {}, []
    run_torques(TLE, T, chunk_size=5000, profile=prof, progress=seen.append)
    assert set(prof) <= set(srp.PROFILE_STAGES) and prof["sgp4"] > 0
    assert seen == [min(k * 5000, N) / N for k in range(1, -(-N // 5000) + 1)]


def test_a_run_starts_no_process(monkeypatch):
    def refuse(*args, **kwargs):
        raise AssertionError("a process was started")

    for name in ("fork", "forkpty", "posix_spawn", "posix_spawnp"):
        if hasattr(os, name):
            monkeypatch.setattr(os, name, refuse)
    monkeypatch.setattr(subprocess, "Popen", refuse)
    before = _children(os.getpid())
    srp.torque_history(TLE, T)
    environment.environment_torques(TLE, T[:5000])
    assert _children(os.getpid()) == before


def test_six_runs_from_three_threads_finish_and_agree():
    """Issue 23's hang: six ``torque_history`` calls of 86,400 epochs from
    ``ThreadPoolExecutor(3)``.  In a fresh interpreter with a bound of 300 s (each run is a
    fraction of a second of CPU); the tables are the serial ones bit for bit, and the
    interpreter has no child process after them."""
    script = textwrap.dedent('''
        from concurrent.futures import ThreadPoolExecutor
        from cbers_srp import srp
        from cbers_srp.tle import load_tle
        tle = load_tle()
        t = np.arange(86400) * 10.0
        serial = [srp.torque_history(tle, t + 600.0 * k) for k in range(6)]
        with ThreadPoolExecutor(3) as pool:
            tables = list(pool.map(lambda k: srp.torque_history(tle, t + 600.0 * k), range(6)))
        for a, b in zip(serial, tables, strict=True):
            _same(a, b)
        print("children", _children(os.getpid()))
        print("done", len(tables))
    ''')
    source = "\n".join(["import os", "import numpy as np", inspect.getsource(_same),
                        inspect.getsource(_processes), inspect.getsource(_children), script])
    res = subprocess.run([PY, "-c", source], capture_output=True, text=True, timeout=300)
    assert res.returncode == 0, res.stderr[-2000:]
    assert res.stdout.splitlines()[-2:] == ["children []", "done 6"]


def test_a_jupyter_kernel_holds_no_other_process_after_a_run():
    jupyter_client = pytest.importorskip("jupyter_client")
    km, kc = jupyter_client.manager.start_new_kernel(startup_timeout=120)
    try:
        lines: list[str] = []

        def keep(msg):
            if msg["msg_type"] == "stream":
                lines.append(msg["content"]["text"])

        code = ("import os, numpy as np\n"
                "from cbers_srp import srp\nfrom cbers_srp.tle import load_tle\n"
                "table = srp.torque_history(load_tle(), np.arange(86400) * 10.0)\n"
                "print(os.getpid(), len(table))\n")
        reply = kc.execute_interactive(code, timeout=300, output_hook=keep)
        assert reply["content"]["status"] == "ok", reply["content"]
        pid, rows = map(int, "".join(lines).split())
        assert rows == 86400
        assert _children(pid) == []
    finally:
        kc.stop_channels()
        km.shutdown_kernel(now=True)


def _wait_gone(sid: int, bound_s: float = 30.0) -> list[int]:
    """The processes left in session ``sid`` once they are gone or ``bound_s`` has passed."""
    deadline = time.monotonic() + bound_s
    while (left := _in_session(sid)) and time.monotonic() < deadline:
        time.sleep(0.05)
    return left


@pytest.mark.parametrize("how, status", [("group-sigint", 130), ("sigterm", 143)])
def test_simulate_ended_mid_run_leaves_no_process_and_the_earlier_results(tmp_path, how,
                                                                          status, capsys):
    """Ctrl-C (SIGINT to the whole foreground group) or SIGTERM while the torque is being
    computed: the run ends with its status, no process of its session is left, and the
    results of the earlier run in the folder are untouched."""
    out = tmp_path / "out"
    assert cli.main(["simulate", "--step", "60", "--no-figures", "--out", str(out)]) == 0
    capsys.readouterr()
    earlier = {p.name: p.read_bytes() for p in out.iterdir()}
    cmd = [PY, "-m", "cbers_srp", "simulate", "--days", "60", "--step", "10", "--no-figures",
           "--progress", "on", "--force", "--out", str(out)]
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                            start_new_session=True, text=True)
    try:
        seen = []
        for line in proc.stderr:  # the progress lines; the pipe closes if the run ends
            seen.append(line)
            if "computing the torque" in line:
                break
        assert any("computing the torque" in x for x in seen), "".join(seen)
        if how == "group-sigint":
            os.killpg(proc.pid, signal.SIGINT)
        else:
            os.kill(proc.pid, signal.SIGTERM)
        proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:  # pragma: no cover - only when an assertion failed above
            proc.kill()
            proc.wait(60)
    assert proc.returncode == status
    assert _wait_gone(proc.pid) == []
    assert {p.name: p.read_bytes() for p in out.iterdir()} == earlier
