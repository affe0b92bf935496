"""Worker processes for the one pass: a run's time grid split across forked processes that
write into one table in shared memory (issue 16).

``Satrec.sgp4_array`` holds the GIL for its whole call, so threads gain nothing; processes
do.  :func:`run_tasks` runs a list of epoch ranges (tasks) either in this process, in
order, or in ``workers`` processes: this one and ``workers - 1`` others, every one writing
its tasks' slices in place into output arrays the caller put in shared memory
(:func:`shared_empty`: a ``MAP_SHARED`` mapping of a memory file), so that nothing is
pickled back.  Tasks are claimed in increasing order from one pipe, so a busy core takes
fewer of them.

The other processes are kept between runs where the task pickles (the one pass of
:mod:`cbers_srp.torque_table` does): forked once, at the first run that needs them, each is
sent every run's task with its shared arrays pickled as references to their memory files,
whose descriptors go with it (``SCM_RIGHTS``), maps them for the run and drops them after.
Forking for each run cost a 30-day run about 5 ms of its 90 (the fork, the start, and the
copy-on-write faults of both processes' first chunk; measured for issue 16).  A kept worker
lets go of the parent's shared memory when it starts, never runs a garbage collection of
the parent's objects, keeps its heap between chunks (glibc's trimming off), and holds a
copy of the pages the parent has changed since it was forked: :func:`stop_workers` returns
them (it runs at exit).  A worker that cannot load a task (a function defined after it was
forked) does none of it and is replaced by the next run; a task that does not pickle (a
closure), or a run while another thread's run has the kept workers, gets ``workers - 1``
children forked for it, which exit after it.

The results do not depend on the number of workers, bit for bit: each task computes the
same epochs with the same code, element-wise, wherever it runs.  Neither do the errors: a
task that fails in a child is only marked failed; once every process has stopped, the
parent runs, in order, each task that is not done (a failed one, or one whose process died)
in-process, where the first failure raises exactly the exception one process would have
raised.  The children die with the parent: Ctrl-C reaches them with the process group, and
they ask the kernel for SIGKILL when their parent exits (``PR_SET_PDEATHSIG``); an exception
in the parent (KeyboardInterrupt, SIGTERM turned into one by the command line) kills and
reaps them before it goes on (kept workers too: the next run forks new ones).  A child
that has sent everything is not waited for while the kernel tears it down (2-3 ms of a
30-day run, measured for issue 16): it is reaped by the next run, or at the interpreter's
exit (:func:`reap_exited`).

:func:`worker_count` decides how many processes a run gets: the machine's usable cores by
default (``os.sched_getaffinity``), one where there is one core, where processes cannot be
forked safely (outside Linux), or where the span is too short to pay for a fork.
"""

from __future__ import annotations

import atexit
import contextlib
import gc
import io
import mmap
import os
import pickle
import select
import signal
import socket
import struct
import sys
import threading
import warnings
import weakref
from collections.abc import Callable, Sequence
from typing import NamedTuple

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
    "stop_workers",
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
_MEMFD_NAME = "cbers-srp"  # shared_empty's memory files: a new kept worker finds them by it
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


# The shared mappings made here that a worker can map too: id(mmap) -> (its memory file's
# descriptor, the mapping's address, its size, a weak reference to it).
_SHARED: dict[int, tuple[int, int, int, weakref.ref]] = {}


def _forget(key: int, fd: int) -> None:
    entry = _SHARED.get(key)
    if entry is not None and entry[0] == fd:  # not a worker's copy, already let go of
        del _SHARED[key]
        with _suppress_os():
            os.close(fd)


def shared_empty(shape, dtype=np.float64) -> np.ndarray:
    """An uninitialised array in shared memory (a ``MAP_SHARED`` mapping of a memory file,
    ``os.memfd_create``, where Linux has it; else an anonymous one): what a process forked
    afterwards writes there, its parent sees, and a worker started earlier maps the same
    memory when the array reaches it in a task (:func:`run_tasks`).  Its pages are the
    kernel's shared-memory pages, ordinary 4 KiB ones unless ``shmem_enabled`` asks for huge
    pages, and are returned to the system with the array's last reference (and the
    worker's mapping, dropped after each run)."""
    shape = tuple(int(x) for x in np.atleast_1d(shape))
    dtype = np.dtype(dtype)
    nbytes = int(np.prod(shape, dtype=np.int64)) * dtype.itemsize
    if nbytes == 0:
        return np.empty(shape, dtype)
    if hasattr(os, "memfd_create"):
        fd = os.memfd_create(_MEMFD_NAME, getattr(os, "MFD_CLOEXEC", 0))
        try:
            os.ftruncate(fd, nbytes)
            buf = mmap.mmap(fd, nbytes, flags=mmap.MAP_SHARED)
        except BaseException:
            os.close(fd)
            raise
        out = np.frombuffer(buf, dtype=dtype)
        _SHARED[id(buf)] = (fd, out.ctypes.data, nbytes, weakref.ref(buf))
        weakref.finalize(buf, _forget, id(buf), fd)
        return out.reshape(shape)
    buf = mmap.mmap(-1, nbytes, flags=mmap.MAP_SHARED | getattr(mmap, "MAP_ANONYMOUS", 0x20))
    return np.frombuffer(buf, dtype=dtype).reshape(shape)


def task_ranges(n: int, chunk_size: int, max_tasks: int = MAX_TASKS) -> list[tuple[int, int]]:
    """The epoch ranges ``(i0, i1)`` of the tasks of a run of ``n`` epochs: whole chunks of
    ``chunk_size`` (several to a task when there would be more than ``max_tasks``), the same
    tasks whatever the number of processes (the chunks, and so the numbers, do not depend
    on it).  The last chunks are not cut smaller to even out the processes' ends: with the
    workers kept between runs they start together, and a quarter chunk's fixed costs made a
    30-day run 3 % slower than whole chunks (measured for issue 16; a year's run the same)."""
    n_chunks = -(-n // chunk_size)
    per_task = chunk_size * max(1, -(-n_chunks // max_tasks))
    return [(i0, min(i0 + per_task, n)) for i0 in range(0, n, per_task)]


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
    notes = _worked(slot, fd, tasks, do_task, shared)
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
        _merge(laps, *pickle.loads(data))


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


# --- workers kept between runs --------------------------------------------------------

_HEADER = struct.Struct("<iQ")  # a job: the worker's slot, the length of the pickled task
_LEN = struct.Struct("<Q")      # a reply: its length


class _SharedPickler(pickle.Pickler):
    """Pickles a task with its arrays in shared memory (:func:`shared_empty`) as references
    into the memory files they lie in; the files' descriptors go with the task."""

    def __init__(self, f):
        super().__init__(f, protocol=pickle.HIGHEST_PROTOCOL)
        self.files: dict[int, int] = {}  # id(mmap) -> its index in fds
        self.fds: list[int] = []

    def persistent_id(self, obj):
        if type(obj) is not np.ndarray:
            return None
        base = obj.base
        while isinstance(base, np.ndarray):
            base = base.base
        if isinstance(base, memoryview):  # np.frombuffer's view of the mmap
            base = base.obj
        entry = None if base is None else _SHARED.get(id(base))
        if entry is None or entry[3]() is not base:
            return None
        fd, address, nbytes, _ = entry
        k = self.files.get(id(base))
        if k is None:
            k = self.files[id(base)] = len(self.fds)
            self.fds.append(fd)
        return (k, nbytes, obj.ctypes.data - address, obj.shape, obj.strides, obj.dtype)


class _SharedUnpickler(pickle.Unpickler):
    """The worker's side of :class:`_SharedPickler`: each memory file mapped once."""

    def __init__(self, f, fds):
        super().__init__(f)
        self.fds = fds
        self.maps: dict[int, mmap.mmap] = {}

    def persistent_load(self, pid):
        k, nbytes, offset, shape, strides, dtype = pid
        mm = self.maps.get(k)
        if mm is None:
            mm = self.maps[k] = mmap.mmap(self.fds[k], nbytes, flags=mmap.MAP_SHARED)
        return np.ndarray(shape, dtype, buffer=mm, offset=offset, strides=strides)


class _Worker(NamedTuple):
    pid: int
    sock: socket.socket


_pool: list[_Worker] = []
_pool_owner: int | None = None
_POOL_LOCK = threading.Lock()


def _release_inherited() -> None:
    """In a worker just forked: let go of the parent's shared memory, whose mappings and
    descriptors would otherwise keep it alive as long as the worker.  The mappings are
    replaced in place by untouched private memory (the parent's arrays that still point
    there are never used here), the descriptors pointed at /dev/null (their numbers stay
    taken, so that an inherited mmap's own close later cannot close another file)."""
    import ctypes

    gc.freeze()  # the parent's objects: never collected (nor their pages copied) here
    libc = ctypes.CDLL(None, use_errno=True)
    with contextlib.suppress(AttributeError):  # glibc: a chunk's temporaries reuse the heap
        _keep_heap(libc)
    libc.mmap.restype = ctypes.c_void_p
    libc.mmap.argtypes = [ctypes.c_void_p, ctypes.c_size_t, ctypes.c_int, ctypes.c_int,
                          ctypes.c_int, ctypes.c_long]
    page = mmap.PAGESIZE
    fixed = 0x02 | 0x20 | 0x10 | 0x4000  # MAP_PRIVATE | MAP_ANONYMOUS | MAP_FIXED | MAP_NORESERVE
    for _, address, nbytes, _ in list(_SHARED.values()):
        libc.mmap(address, -(-nbytes // page) * page, mmap.PROT_READ | mmap.PROT_WRITE, fixed, -1, 0)
    _SHARED.clear()
    null = os.open(os.devnull, os.O_RDWR)
    try:
        for name in os.listdir("/proc/self/fd"):
            with _suppress_os():
                if os.readlink(f"/proc/self/fd/{name}").startswith(f"/memfd:{_MEMFD_NAME}"):
                    os.dup2(null, int(name))
    finally:
        os.close(null)


def _keep_heap(libc) -> None:
    """glibc's malloc in a kept worker: no heap trimming, and chunk-sized arrays from the
    heap, not a new mapping each.  Its heap otherwise shrinks after every job and every
    chunk's temporaries come back as fresh pages, each a page fault (measured for issue 16:
    2,300 faults and 11.7 ms a 16,384-epoch chunk against 650 and 9.7 ms in the parent).
    The worker keeps its peak heap (a chunk's temporaries) between runs."""
    libc.mallopt(-1, 1 << 30)  # M_TRIM_THRESHOLD
    libc.mallopt(-3, 1 << 25)  # M_MMAP_THRESHOLD: 32 MiB, glibc's largest


def _recv_exact(sock: socket.socket, n: int) -> bytes:
    buf = bytearray(n)
    view, got = memoryview(buf), 0
    while got < n:
        k = sock.recv_into(view[got:])
        if k == 0:
            raise EOFError
        got += k
    return bytes(buf)


def _serve(sock: socket.socket) -> None:
    """A kept worker's life: jobs from ``sock`` until it closes."""
    _release_inherited()
    while True:
        try:
            msg, fds, _, _ = socket.recv_fds(sock, _HEADER.size, 256)
            if not msg:
                return
            slot, n = _HEADER.unpack(msg + _recv_exact(sock, _HEADER.size - len(msg)))
            payload = _recv_exact(sock, n)
        except EOFError:
            return
        _run_job(sock, slot, payload, fds)


def _run_job(sock, slot: int, payload: bytes, fds: list[int]) -> None:
    """One run's tasks in a kept worker (``fds``: the run's pipe of tasks, then its memory
    files), then the reply (:func:`_answer`), sent before the run's mappings are dropped
    (unmapping a year's table takes milliseconds the parent need not wait for)."""
    loader = _SharedUnpickler(io.BytesIO(payload), fds[1:])
    try:
        _answer(sock, slot, loader, fds[0])
    finally:
        for fd in fds:
            with _suppress_os():
                os.close(fd)
        maps = loader.maps
        del loader  # its memo holds the job's objects, and they the arrays
        for mm in maps.values():
            with contextlib.suppress(BufferError):  # an array of the job still alive: later
                mm.close()


def _answer(sock, slot: int, loader: _SharedUnpickler, fd: int) -> None:
    """Load the job, run its tasks, reply ``(loaded, stage times, warnings)``."""
    try:
        tasks, do_task, shared, laps = loader.load()
    except Exception:  # e.g. a function defined in the caller after this worker
        reply = pickle.dumps((False, None, []))
    else:
        if laps is not None and laps.profile is not None:
            laps.restart({})
        notes = _worked(slot, fd, tasks, do_task, shared)
        reply = pickle.dumps((True, None if laps is None else laps.profile, notes))
    sock.sendall(_LEN.pack(len(reply)) + reply)


def _worked(slot, fd, tasks, do_task, shared) -> list:
    """:func:`_work` in a worker, its warnings recorded: the distinct ones, to be shown
    by the parent."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        _work(slot, fd, tasks, do_task, shared)
    seen, notes = set(), []
    for w in caught:
        key = (str(w.message), w.category, w.filename, w.lineno)
        if key not in seen:
            seen.add(key)
            notes.append(key)
    return notes


def _start_worker() -> _Worker:
    parent = os.getpid()
    ours, theirs = socket.socketpair()
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", ".*fork", DeprecationWarning)  # see _fork_children
        pid = os.fork()
    if pid == 0:  # pragma: no cover - runs in the worker (measured by the tests' results)
        code = 0
        try:
            ours.close()
            for w in _pool:  # the other workers' ends are the parent's alone
                w.sock.close()
            _die_with_parent(parent)
            _serve(theirs)
        except BaseException:
            code = 1
        finally:
            os._exit(code)
    theirs.close()
    return _Worker(pid, ours)


def _kept_workers(k: int) -> list[_Worker]:
    """``k`` kept workers, started where there are fewer alive (this process's own: a
    process forked from it starts its own)."""
    global _pool, _pool_owner
    if _pool_owner != os.getpid():
        _pool, _pool_owner = [], os.getpid()
    alive = []
    for w in _pool:
        try:
            gone = os.waitpid(w.pid, os.WNOHANG)[0] != 0
        except ChildProcessError:
            gone = True
        if gone:
            w.sock.close()
        else:
            alive.append(w)
    _pool = alive
    while len(_pool) < k:
        _pool.append(_start_worker())
    return _pool[:k]


def _drop_worker(w: _Worker) -> None:
    """Stop a kept worker (SIGKILL: it may be in the middle of a task) and let it go."""
    global _pool
    _pool = [x for x in _pool if x.pid != w.pid]
    with _suppress_os():
        w.sock.close()
    with _suppress_os():
        os.kill(w.pid, signal.SIGKILL)
    _reap(w.pid)


def stop_workers() -> None:
    """Stop the worker processes kept between runs (:func:`run_tasks`), returning the
    memory they hold; the next run that needs them starts new ones.  Called at exit."""
    for w in list(_pool if _pool_owner == os.getpid() else []):
        _drop_worker(w)
    reap_exited(block=True)


def _send_job(k, tasks, do_task, shared, read_fd, laps) -> list[_Worker]:
    """The run's task to ``k`` kept workers (:func:`_kept_workers`): those that got it, none
    where it does not pickle (then the caller forks children for it, as for a closure)."""
    buf = io.BytesIO()
    pickler = _SharedPickler(buf)
    try:
        pickler.dump((tasks, do_task, shared, laps))
    except Exception:
        return []
    payload, fds = buf.getvalue(), [read_fd] + pickler.fds
    sent = []
    for slot, w in enumerate(_kept_workers(k), 1):
        try:
            socket.send_fds(w.sock, [_HEADER.pack(slot, len(payload))], fds)
            w.sock.sendall(payload)
            sent.append(w)
        except OSError:  # a worker that died since: its tasks go to the others
            _drop_worker(w)
        except BaseException:  # e.g. Ctrl-C: a job half sent would confuse the next
            _drop_worker(w)
            for other in sent:
                _drop_worker(other)
            raise
    return sent


def _collect_kept(pool, shared, n, progress, laps) -> None:
    """Wait for every kept worker's reply; merge its stage times into ``laps`` and show
    its warnings.  A worker that died, or could not load the task, is dropped."""
    socks = {w.sock.fileno(): w for w in pool if w in _pool}
    bufs = {fd: b"" for fd in socks}
    while socks:
        ready, _, _ = select.select(list(socks), [], [], _POLL_S)
        for fd in ready:
            w = socks[fd]
            try:
                chunk = w.sock.recv(1 << 16)
            except OSError:
                chunk = b""
            if not chunk:
                del socks[fd]
                _drop_worker(w)
                continue
            bufs[fd] += chunk
            data = bufs[fd]
            if len(data) < _LEN.size or len(data) < _LEN.size + _LEN.unpack(data[:_LEN.size])[0]:
                continue
            del socks[fd]
            loaded, profile, notes = pickle.loads(data[_LEN.size:])
            if not loaded:
                _drop_worker(w)  # the next run starts one that knows this run's code
            _merge(laps, profile, notes)
        if progress is not None:
            progress(int(shared.done.sum()) / n)


def _merge(laps, profile, notes) -> None:
    if laps is not None and laps.profile is not None and profile:
        for stage, seconds in profile.items():
            laps.profile[stage] = laps.profile.get(stage, 0.0) + seconds
    for message, category, filename, lineno in notes:
        warnings.warn_explicit(message, category, filename, lineno)


def run_tasks(tasks: Sequence[tuple[int, int]], do_task: Callable[[int, int], None],
              workers: int = 1, *, progress: Callable[[float], None] | None = None,
              laps=None) -> None:
    """Run ``do_task(i0, i1)`` for every epoch range of ``tasks`` (in increasing order,
    together covering the run): in this process when ``workers`` is 1, else in ``workers``
    processes (this one and ``workers - 1`` kept workers, or forked children where
    ``do_task`` does not pickle; module docstring), every task once, the results written by
    ``do_task`` into shared arrays (:func:`shared_empty`) allocated before the call.
    ``progress(fraction)`` after each task this process runs and while it waits; ``laps``: a
    :class:`cbers_srp._timing.Laps` whose stage times the other processes' are added to.
    The first failing task's exception is raised, as in one process."""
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
    children: list = []
    kept: list[_Worker] = []
    holding = False
    try:
        with os.fdopen(write_fd, "wb", closefd=True) as pipe:  # EOF once the tokens are read
            pipe.write(b"".join(_TOKEN.pack(k) for k in range(len(tasks))))
        # One run at a time uses the kept workers (another thread's run forks its own).
        if hasattr(os, "memfd_create") and _POOL_LOCK.acquire(blocking=False):
            holding = True
            kept = _send_job(n_procs - 1, tasks, do_task, shared, read_fd, laps)
        if not kept:
            children = _fork_children(n_procs, read_fd, tasks, do_task, shared, laps)
        try:
            _work(0, read_fd, tasks, do_task, shared, progress, n)
        finally:
            if sys.exc_info()[0] is not None:
                _kill(children)
                children = []
                for w in kept:
                    _drop_worker(w)  # it may be in the middle of a task: started anew
                kept = []
        _collect_kept(kept, shared, n, progress, laps)
        kept = []
        _collect(children, shared, n, progress, laps)
        children = []
        # What is not done (a task that failed in a child, or whose child died), in order:
        # the first failure raises here, exactly as in one process.
        for k in np.flatnonzero(shared.status[:len(tasks)] != 1):
            i0, i1 = tasks[int(k)]
            do_task(i0, i1)
    finally:
        _kill(children)
        for w in kept:
            _drop_worker(w)
        if holding:
            _POOL_LOCK.release()
        with _suppress_os():
            os.close(read_fd)


atexit.register(stop_workers)  # after reap_exited's: runs before it
