"""Worker processes for the one pass: a run's time grid split across forked processes that
write into one table in shared memory (issue 16).

``Satrec.sgp4_array`` holds the GIL for its whole call, so threads gain nothing; processes
do.  :func:`run_tasks` runs a list of epoch ranges (tasks) either in this process, in
order, or in ``workers`` processes: this one and ``workers - 1`` children forked after the
caller has put its output arrays in memory shared with them (:func:`shared_empty`, an
anonymous ``MAP_SHARED`` mapping), so that every process writes its tasks' slices in place
and nothing is pickled back.  Tasks are claimed in increasing order from one pipe, so a busy
core takes fewer of them.

The results do not depend on the number of workers, bit for bit: each task computes the
same epochs with the same code, element-wise, wherever it runs.  Neither do the errors: a
task that fails in a child is only marked failed; once every process has stopped, the
parent runs, in order, each task that is not done (a failed one, or one whose process died)
in-process, where the first failure raises exactly the exception one process would have
raised.  The children die with the parent: Ctrl-C reaches them with the process group, and
they ask the kernel for SIGKILL when their parent exits (``PR_SET_PDEATHSIG``); an exception
in the parent (KeyboardInterrupt, SIGTERM turned into one by the command line) kills and
reaps them before it goes on.  A child that has sent everything is not waited for while
the kernel tears it down (2-3 ms of a 30-day run, measured for issue 16): it is reaped by
the next run, or at the interpreter's exit (:func:`reap_exited`).

:func:`worker_count` decides how many processes a run gets: the machine's usable cores by
default (``os.sched_getaffinity``), one where there is one core, where processes cannot be
forked safely (outside Linux), or where the span is too short to pay for a fork.
"""

from __future__ import annotations

import atexit
import mmap
import os
import pickle
import select
import signal
import struct
import sys
import warnings
from collections.abc import Callable, Sequence

import numpy as np

from ._validate import shown

__all__ = [
    "usable_cores",
    "can_fork",
    "worker_count",
    "shared_empty",
    "task_ranges",
    "run_tasks",
    "reap_exited",
    "MIN_EPOCHS_PER_WORKER",
    "MAX_TASKS",
]

MIN_EPOCHS_PER_WORKER = 16384
"""Fewer epochs than this per process and the run stays in one: forking and reaping a
worker costs about a millisecond or two, an SRP chunk of 16,384 epochs about 12 ms."""

MAX_TASKS = 4096
"""At most this many tasks in the pipe they are claimed from (4 bytes each: the pipe's
64 KiB hold 16,384); a run of more chunks groups several chunks into one task."""

_TOKEN = struct.Struct("<i")
_POLL_S = 0.1  # how often the parent shows the progress while it waits for its children


def usable_cores() -> int:
    """The cores this process may run on: ``len(os.sched_getaffinity(0))`` where the
    platform has it (Linux: a container's or ``taskset``'s limit), else ``os.cpu_count()``,
    at least 1."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except (AttributeError, OSError):
        return max(1, os.cpu_count() or 1)


def can_fork() -> bool:
    """Whether worker processes are forked here: Linux only (macOS's system libraries are
    not safe across fork, and Windows has none)."""
    return sys.platform.startswith("linux") and hasattr(os, "fork")


def worker_count(workers, n_epochs: int, *, cores: int | None = None,
                 fork: bool | None = None) -> int:
    """How many processes (this one included) a run of ``n_epochs`` epochs gets.

    ``workers``: None for the usable cores (:func:`usable_cores`, or ``cores`` when given),
    or a positive integer, taken as an upper bound.  One process where processes cannot be
    forked (``fork``, default :func:`can_fork`), and never more than one per
    ``MIN_EPOCHS_PER_WORKER`` epochs, so a short span stays in-process.  ``ValueError``
    naming ``workers`` for anything but None or an integer >= 1.
    """
    if workers is not None and (isinstance(workers, bool)
                                or not isinstance(workers, (int, np.integer)) or workers < 1):
        raise ValueError(f"workers: expected None (the usable cores) or an integer >= 1, "
                         f"got {shown(workers)}")
    wanted = (usable_cores() if cores is None else int(cores)) if workers is None else int(workers)
    if not (can_fork() if fork is None else fork):
        return 1
    return max(1, min(wanted, int(n_epochs) // MIN_EPOCHS_PER_WORKER))


def shared_empty(shape, dtype=np.float64) -> np.ndarray:
    """An uninitialised array in an anonymous shared mapping (``MAP_SHARED``): what a
    process forked afterwards writes there, its parent sees.  Its pages are the kernel's
    shared-memory pages, ordinary 4 KiB ones unless ``shmem_enabled`` asks for huge pages,
    and are returned to the system with the array's last reference."""
    shape = tuple(int(x) for x in np.atleast_1d(shape))
    dtype = np.dtype(dtype)
    nbytes = int(np.prod(shape, dtype=np.int64)) * dtype.itemsize
    if nbytes == 0:
        return np.empty(shape, dtype)
    buf = mmap.mmap(-1, nbytes, flags=mmap.MAP_SHARED | getattr(mmap, "MAP_ANONYMOUS", 0x20))
    return np.frombuffer(buf, dtype=dtype).reshape(shape)


def task_ranges(n: int, chunk_size: int, max_tasks: int = MAX_TASKS) -> list[tuple[int, int]]:
    """The epoch ranges ``(i0, i1)`` of the tasks of a run of ``n`` epochs: whole chunks of
    ``chunk_size`` (several to a task when there would be more than ``max_tasks``), the last
    two cut in four, so that the processes finish together (the same tasks whatever the
    number of processes: the chunks, and so the numbers, do not depend on it)."""
    n_chunks = -(-n // chunk_size)
    per_task = chunk_size * max(1, -(-n_chunks // max_tasks))
    tasks = [(i0, min(i0 + per_task, n)) for i0 in range(0, n, per_task)]
    if len(tasks) >= 4 and per_task >= 4:
        tail = tasks[-2:]
        del tasks[-2:]
        for i0, i1 in tail:
            cuts = np.linspace(i0, i1, 5).round().astype(int)
            tasks += [(int(a), int(b)) for a, b in zip(cuts[:-1], cuts[1:], strict=True) if b > a]
    return tasks


def _die_with_parent(parent: int) -> None:
    """In a child: SIGKILL when the parent exits (Linux prctl), default signal actions
    (Ctrl-C kills the child at once; the parent cleans up)."""
    for name in ("SIGINT", "SIGTERM", "SIGHUP", "SIGQUIT"):
        if hasattr(signal, name):
            signal.signal(getattr(signal, name), signal.SIG_DFL)
    try:
        import ctypes

        ctypes.CDLL(None, use_errno=True).prctl(1, int(signal.SIGKILL), 0, 0, 0)  # PR_SET_PDEATHSIG
    except Exception:  # pragma: no cover - not Linux: the parent's finally still kills it
        pass
    if os.getppid() != parent:  # the parent died before the request took effect
        os._exit(1)


class _Shared:
    """What the processes of one run share: a status per task (0 to do, 1 done, 2 failed),
    the epochs each process has done, and the lowest failed task (a hint to stop early)."""

    def __init__(self, n_tasks: int, n_procs: int):
        self.status = shared_empty(max(n_tasks, 1), np.int8)
        self.status[:] = 0
        self.done = shared_empty(n_procs, np.int64)
        self.done[:] = 0
        self.first_failed = shared_empty(1, np.int64)
        self.first_failed[0] = n_tasks


def _claim(fd: int) -> int | None:
    data = os.read(fd, _TOKEN.size)
    return _TOKEN.unpack(data)[0] if len(data) == _TOKEN.size else None


def _work(slot, fd, tasks, do_task, shared: _Shared, progress=None, n=0) -> None:
    """Claim tasks until the pipe is empty (or past a failed one) and run them."""
    while (k := _claim(fd)) is not None:
        if k > shared.first_failed[0]:
            continue  # a lower task failed: the run will raise from it
        i0, i1 = tasks[k]
        try:
            do_task(i0, i1)
        except Exception:
            # Only marked: a lower task may still fail in another process.  The parent
            # reruns the failed tasks in order at the end, and the first one raises.
            shared.status[k] = 2
            shared.first_failed[0] = min(int(shared.first_failed[0]), k)
            continue
        shared.status[k] = 1
        shared.done[slot] += i1 - i0
        if progress is not None:
            progress(int(shared.done.sum()) / n)


def _child(slot, fd, out_fd, tasks, do_task, shared, laps) -> None:
    """A worker's life: its tasks, then (its stage times, its warnings) to the parent."""
    if laps is not None and laps.profile is not None:
        laps.restart({})
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        _work(slot, fd, tasks, do_task, shared)
    seen, notes = set(), []
    for w in caught:
        key = (str(w.message), w.category, w.filename, w.lineno)
        if key not in seen:
            seen.add(key)
            notes.append(key)
    payload = pickle.dumps((None if laps is None else laps.profile, notes))
    with os.fdopen(out_fd, "wb") as f:
        f.write(payload)


def _fork_children(n_procs, read_fd, tasks, do_task, shared, laps):
    parent = os.getpid()
    children = []
    for slot in range(1, n_procs):
        r_out, w_out = os.pipe()
        with warnings.catch_warnings():
            # Python 3.12+ warns when a multi-threaded process (a Jupyter kernel) forks: the
            # child runs only this package's numpy and sgp4 code, imported before the fork.
            warnings.filterwarnings("ignore", ".*fork", DeprecationWarning)
            pid = os.fork()
        if pid == 0:  # pragma: no cover - runs in the child (measured by the tests' results)
            code = 0
            try:
                os.close(r_out)
                _die_with_parent(parent)
                _child(slot, read_fd, w_out, tasks, do_task, shared, laps)
            except BaseException:
                code = 1
            finally:
                os._exit(code)
        os.close(w_out)
        children.append((pid, r_out))
    return children


def _collect(children, shared, n, progress, laps) -> None:
    """Wait for every child; merge their stage times into ``laps`` and show their warnings."""
    fds = {fd: pid for pid, fd in children}
    payloads = {pid: b"" for pid, _ in children}
    while fds:
        # Woken as soon as a child writes or exits (its end of the pipe closes), or to show
        # the progress.
        ready, _, _ = select.select(list(fds), [], [], _POLL_S)
        for fd in ready:
            chunk = os.read(fd, 1 << 16)
            if chunk:
                payloads[fds[fd]] += chunk
                continue
            os.close(fd)
            _reap(fds.pop(fd))
        if progress is not None:
            progress(int(shared.done.sum()) / n)
    for data in payloads.values():
        if not data:
            continue  # a child that died: its tasks are left to do
        profile, notes = pickle.loads(data)
        if laps is not None and laps.profile is not None and profile:
            for stage, seconds in profile.items():
                laps.profile[stage] = laps.profile.get(stage, 0.0) + seconds
        for message, category, filename, lineno in notes:
            warnings.warn_explicit(message, category, filename, lineno)


class _suppress_os:
    def __enter__(self):
        return self

    def __exit__(self, kind, value, tb):
        return kind is not None and issubclass(kind, OSError)


_unreaped: list[int] = []  # children that had sent everything but were still exiting


def _reap(pid: int) -> None:
    """Reap a child that has closed its pipe, so has written all it will write: at once if
    it has exited, else later (:func:`reap_exited`), as ``multiprocessing`` reaps its
    finished children at the next start.  Its exit (the kernel tearing down its copy of the
    address space) takes a few milliseconds that the run need not wait for."""
    with _suppress_os():
        if os.waitpid(pid, os.WNOHANG)[0] == 0:
            _unreaped.append(pid)


def reap_exited(block: bool = False) -> None:
    """Reap the children of earlier runs that were still exiting when their run returned
    (:func:`_reap`); ``block``: wait for them (at the interpreter's exit)."""
    for pid in list(_unreaped):
        with _suppress_os():
            if os.waitpid(pid, 0 if block else os.WNOHANG)[0] == 0:
                continue
        _unreaped.remove(pid)


atexit.register(reap_exited, True)


def _kill(children) -> None:
    for pid, fd in children:
        with _suppress_os():
            os.kill(pid, signal.SIGKILL)
        with _suppress_os():
            os.waitpid(pid, 0)
        with _suppress_os():
            os.close(fd)


def run_tasks(tasks: Sequence[tuple[int, int]], do_task: Callable[[int, int], None],
              workers: int = 1, *, progress: Callable[[float], None] | None = None,
              laps=None) -> None:
    """Run ``do_task(i0, i1)`` for every epoch range of ``tasks`` (in increasing order,
    together covering the run): in this process when ``workers`` is 1, else in ``workers``
    processes (this one and ``workers - 1`` forked children, module docstring), every task
    once, the results written by ``do_task`` into shared arrays (:func:`shared_empty`)
    allocated before the call.  ``progress(fraction)`` after each task this process runs
    and while it waits; ``laps``: a :class:`cbers_srp._timing.Laps` whose stage times the
    children's are added to.  The first failing task's exception is raised, as in one
    process."""
    reap_exited()  # the children of earlier runs that were still exiting, whatever this run is
    tasks = list(tasks)
    n = tasks[-1][1] - tasks[0][0] if tasks else 0
    if workers <= 1 or len(tasks) < 2:
        for i0, i1 in tasks:
            do_task(i0, i1)
            if progress is not None:
                progress((i1 - tasks[0][0]) / n)
        return
    n_procs = min(int(workers), len(tasks))
    shared = _Shared(len(tasks), n_procs)
    read_fd, write_fd = os.pipe()
    children = []
    try:
        with os.fdopen(write_fd, "wb", closefd=True) as w:  # EOF once the tokens are read
            w.write(b"".join(_TOKEN.pack(k) for k in range(len(tasks))))
        children = _fork_children(n_procs, read_fd, tasks, do_task, shared, laps)
        try:
            _work(0, read_fd, tasks, do_task, shared, progress, n)
        finally:
            if sys.exc_info()[0] is not None:
                _kill(children)
                children = []
        _collect(children, shared, n, progress, laps)
        children = []
        # What is not done (a task that failed in a child, or whose child died), in order:
        # the first failure raises here, exactly as in one process.
        for k in np.flatnonzero(shared.status[:len(tasks)] != 1):
            i0, i1 = tasks[int(k)]
            do_task(i0, i1)
    finally:
        _kill(children)
        with _suppress_os():
            os.close(read_fd)
