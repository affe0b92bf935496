"""Writing result files so that no file under its final name is ever partial, and one run
owns a results folder.

Each file is written to a temporary name in the same folder, flushed to disk
(``os.fsync``) and then renamed to its final name with ``os.replace``, which is atomic on
POSIX and Windows file systems when source and target are in the same folder.  A reader
therefore sees either the old file, or the new one complete, never half of one.

:class:`Staging` does this for a set of files at once: every file is written to its
temporary name first; :meth:`Staging.prepare` flushes them all (the last step that can run
out of space); only :meth:`Staging.commit` renames them.  A run that stops before the
commit (an exception, Ctrl-C) removes its temporary files and leaves the folder as it found
it.  A process killed outright (``SIGKILL``, a power cut) cannot clean up: its temporary
files stay, under names that say what they are (:data:`TEMP_RE`), and
:func:`remove_stale_temporaries` deletes those whose writer process is gone.

One run's results, as a whole (issue 14):

* :class:`FolderLock` is held on the folder for the run's whole life (``fcntl.flock`` on
  :data:`LOCK_NAME`, which the kernel releases when the process dies, however it dies).
  A second run on the same folder gets :class:`FolderBusyError` at once, naming the
  holder (its pid, host and start time).  The lock file is removed when the run ends.
* The commit writes a manifest, :data:`MANIFEST_NAME`: the names of the files the run
  wrote.  ``commit(replaces=...)`` removes the files of the earlier run (from its manifest)
  that this run does not write, so that the folder never holds two runs' files side by
  side, and never removes a file that no run of this program wrote.
* The renames cannot be split: SIGINT, SIGTERM, SIGHUP and SIGQUIT are held from the
  first rename to the last (:func:`_signals_held`); a signal that arrives then takes
  effect when the commit is complete.  Against SIGKILL or a power cut in that
  window, the commit is journalled: :data:`JOURNAL_NAME` (renamed into place, atomically,
  before the first rename) lists every rename and removal, and :func:`recover`, which the
  next run calls under the lock, completes it.

Temporary names: ``.<final name>.cbers-srp-<pid>-<random>.tmp``, hidden (leading dot) and
ending in ``.tmp``, e.g. ``.torque.csv.cbers-srp-4711-k2j9x0ab.tmp``.
"""

from __future__ import annotations

import contextlib
import datetime as _dt
import errno
import json
import os
import re
import signal
import socket
import stat
import tempfile
import threading
import time

try:
    import fcntl
except ImportError:  # pragma: no cover - Windows: the O_EXCL lock file below
    fcntl = None  # type: ignore[assignment]

__all__ = ["TEMP_RE", "LOCK_NAME", "MANIFEST_NAME", "JOURNAL_NAME", "Staging", "FolderLock",
           "FolderBusyError", "UnsafeLockError", "atomic_open", "replace_file", "is_temporary",
           "read_manifest",
           "recover", "remove_stale_temporaries"]

TEMP_RE = re.compile(r"^\.(?P<final>.+)\.cbers-srp-(?P<pid>\d+)-[A-Za-z0-9_]+\.tmp$")
"""The names of the temporary files this module writes (group ``final``: the final name,
``pid``: the writer's process id)."""

LOCK_NAME = ".cbers-srp.lock"
"""The lock file of a folder in use (one line: the holder's pid, host and start time)."""

MANIFEST_NAME = ".cbers-srp-manifest.json"
"""The files the last committed run wrote into the folder (JSON: ``files``, ``program``...)."""

JOURNAL_NAME = ".cbers-srp-commit.json"
"""A commit under way: its renames and removals, for :func:`recover` after a SIGKILL."""

_COMMIT_SIGNALS = tuple(getattr(signal, n) for n in ("SIGINT", "SIGTERM", "SIGHUP", "SIGQUIT")
                        if hasattr(signal, n))


def is_temporary(name: str) -> bool:
    """True when ``name`` (a file name, not a path) is one of this module's temporary names."""
    return TEMP_RE.match(name) is not None


def _plain_name(name) -> bool:
    """A file name this module may create or remove: no folder part, not hidden."""
    return (isinstance(name, str) and name not in ("", ".", "..") and not name.startswith(".")
            and os.path.basename(name) == name and "/" not in name and "\\" not in name
            and "\0" not in name)


def _temp_path(folder: str, final_name: str, mode: int | None = None) -> str:
    fd, path = tempfile.mkstemp(dir=folder, prefix=f".{final_name}.cbers-srp-{os.getpid()}-",
                                suffix=".tmp")
    os.close(fd)
    # mkstemp makes the file private (0600); a result file gets the usual mode.
    os.chmod(path, 0o666 & ~_umask() if mode is None else mode)
    return path


def _umask() -> int:
    old = os.umask(0o022)
    os.umask(old)
    return old


def _fsync_dir(folder: str) -> None:
    # Makes the renames durable; not every platform can open a folder (Windows cannot).
    try:
        fd = os.open(folder, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def _fsync_path(path: str) -> None:
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)



def replace_file(path, data: bytes, mode: int | None = None) -> None:
    """Write ``data`` to ``path`` whole or not at all: a temporary file in the same folder
    (:data:`TEMP_RE`'s name, so that :func:`remove_stale_temporaries` knows it), flushed to
    disk, then renamed onto ``path``; on an error the temporary file is removed and ``path``
    is as it was.  One file, no journal or lock (``cbers-srp fetch -o``, the GP cache); a
    run's several files go through :class:`Staging`.  ``mode``: the file's permission bits
    (default: 0o666 less the umask; the GP cache's files are 0o600)."""
    folder, name = os.path.split(os.path.abspath(os.fspath(path)))
    tmp = _temp_path(folder, name, mode)
    try:
        with open(tmp, "wb") as f:
            f.write(data)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(OSError):
            os.remove(tmp)
        raise
    _fsync_dir(folder)

def _pid_alive(pid: int) -> bool:
    if pid == os.getpid():
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except (PermissionError, OSError, OverflowError):
        return True  # exists but belongs to someone else, or cannot tell: keep its files
    return True


def remove_stale_temporaries(folder) -> list[str]:
    """Delete the temporary files in ``folder`` left by writers that no longer run
    (killed before they could clean up).  Returns the names removed.  Files of a
    process that is still running are kept: it may be writing them now."""
    removed: list[str] = []
    folder = os.fspath(folder)
    try:
        names = os.listdir(folder)
    except OSError:
        return removed
    for name in names:
        m = TEMP_RE.match(name)
        if m and not _pid_alive(int(m.group("pid"))):
            with contextlib.suppress(OSError):
                os.remove(os.path.join(folder, name))
                removed.append(name)
    return removed


# --------------------------------------------------------------------------- the lock


class UnsafeLockError(OSError):
    """The folder's lock file is not one this program can use safely (a symbolic link, a
    hard link, not a regular file): nothing is written through it, nothing is removed."""

    def __init__(self, path: str, what: str):
        super().__init__(errno.EEXIST, f"its lock file {os.path.basename(path)} {what}; "
                         "remove it if no run is using the folder")
        self.filename = path


class FolderBusyError(RuntimeError):
    """Another run holds the folder's lock.  ``holder``: what its lock file says of it
    (``"pid 4711 on host x, started 2021-01-31T06:00:00Z"``), ``folder``: the folder."""

    def __init__(self, folder: str, holder: str):
        super().__init__(f"{folder} is in use by another run ({holder})")
        self.folder = folder
        self.holder = holder


def _now_utc() -> str:
    return _dt.datetime.now(_dt.UTC).strftime("%Y-%m-%dT%H:%M:%SZ")


class FolderLock:
    """An exclusive lock on ``folder`` for as long as it is held (a context manager).

    :meth:`acquire` raises :class:`FolderBusyError` at once (it does not wait) when another
    process holds it.  A lock whose process died is free (``flock`` locks die with their
    process) and is taken over; the file's text is rewritten with the new holder.
    :meth:`release` (or leaving the ``with`` block) removes the lock file.
    """

    def __init__(self, folder):
        self.folder = os.fspath(folder)
        self.path = os.path.join(self.folder, LOCK_NAME)
        self._fd = None
        self.info = f"pid {os.getpid()} on host {socket.gethostname()}, started {_now_utc()}"

    @property
    def held(self) -> bool:
        return self._fd is not None

    def acquire(self) -> FolderLock:
        if fcntl is None:  # pragma: no cover - no flock: an O_EXCL file with a live pid
            return self._acquire_exclusive_file()
        for _ in range(20):
            fd = self._open_lock_file()
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError as exc:
                if exc.errno not in (errno.EWOULDBLOCK, errno.EAGAIN, errno.EACCES):
                    os.close(fd)
                    raise
                holder = self._holder_text(fd)
                os.close(fd)
                raise FolderBusyError(self.folder, holder) from None
            # Locked; but the holder before us may have removed the file (its release) after
            # we opened it: then a third run may lock a new file at the path.  Only a lock on
            # the file that is at the path now counts.
            try:
                same = os.path.samestat(os.fstat(fd), os.lstat(self.path))
            except OSError:
                same = False
            if not same:
                os.close(fd)
                continue
            try:
                os.ftruncate(fd, 0)
                os.write(fd, (self.info + "\n").encode())
            except OSError:
                self._fd = fd
                self.release()
                raise
            self._fd = fd
            return self
        raise FolderBusyError(self.folder, "its lock file keeps being replaced")  # pragma: no cover

    def _open_lock_file(self) -> int:
        """The lock file, opened read-write without following a symbolic link: made new
        (``O_CREAT | O_EXCL``), else the one a run before left (a killed run's), which must be
        a regular file with no other name (a hard link to a file of the user's would be
        truncated) -- anything else is :class:`UnsafeLockError`."""
        flags = os.O_RDWR | getattr(os, "O_CLOEXEC", 0) | getattr(os, "O_NOFOLLOW", 0)
        try:
            return os.open(self.path, flags | os.O_CREAT | os.O_EXCL, 0o644)
        except FileExistsError:
            pass
        try:
            fd = os.open(self.path, flags | getattr(os, "O_NONBLOCK", 0))
        except OSError as exc:
            if exc.errno == errno.ELOOP or os.path.islink(self.path):
                raise UnsafeLockError(self.path, "is a symbolic link") from None
            raise
        st = os.fstat(fd)
        if not stat.S_ISREG(st.st_mode) or st.st_nlink != 1:
            os.close(fd)
            raise UnsafeLockError(self.path, "is not a regular file" if not stat.S_ISREG(st.st_mode)
                                  else f"has {st.st_nlink} names (a hard link)")
        return fd

    def _holder_text(self, fd) -> str:
        # The holder writes its line just after it locks: give it a moment.
        text = ""
        for _ in range(20):
            try:
                text = os.pread(fd, 400, 0).decode("utf-8", "replace").strip()
            except OSError:
                text = ""
            if text:
                break
            time.sleep(0.01)
        # The host only when it is another machine's (a folder shared over the network).
        text = " ".join(text.split()).replace(f" on host {socket.gethostname()},", ",")
        return text[:60] or "it is starting"

    def _acquire_exclusive_file(self):  # pragma: no cover - platforms without fcntl
        for _ in range(2):
            try:
                fd = os.open(self.path, os.O_WRONLY | os.O_CREAT | os.O_EXCL
                             | getattr(os, "O_NOFOLLOW", 0), 0o644)
            except FileExistsError:
                try:
                    with open(self.path, encoding="utf-8", errors="replace") as f:
                        text = f.read(400).strip()
                except OSError:
                    text = ""
                m = re.match(r"pid (\d+)", text)
                if m and not _pid_alive(int(m.group(1))):
                    with contextlib.suppress(OSError):
                        os.remove(self.path)
                    continue
                raise FolderBusyError(self.folder, " ".join(text.split())[:120] or "unknown") from None
            os.write(fd, (self.info + "\n").encode())
            self._fd = fd
            return self
        raise FolderBusyError(self.folder, "a stale lock could not be removed")

    def release(self) -> None:
        if self._fd is None:
            return
        fd, self._fd = self._fd, None
        try:
            # Removed while still locked, and only if it is still our file (lstat: a symbolic
            # link put at the path meanwhile is not followed, nor removed).
            if os.path.samestat(os.fstat(fd), os.lstat(self.path)):
                os.remove(self.path)
        except OSError:
            pass
        finally:
            os.close(fd)

    def __enter__(self):
        return self.acquire()

    def __exit__(self, exc_type, exc, tb):
        self.release()
        return False


# --------------------------------------------------------------------------- manifest and journal


def read_manifest(folder) -> list[str] | None:
    """The file names the last committed run wrote into ``folder`` (its manifest), or
    ``None`` when there is no manifest or it cannot be read.  Only plain, non-hidden file
    names are returned: a manifest cannot make the program remove anything outside the
    folder or any of its own hidden files."""
    try:
        with open(os.path.join(os.fspath(folder), MANIFEST_NAME), encoding="utf-8") as f:
            data = json.load(f)
    except (OSError, ValueError):
        return None
    files = data.get("files") if isinstance(data, dict) else None
    if not isinstance(files, list):
        return None
    return [n for n in files if _plain_name(n)]


@contextlib.contextmanager
def _signals_held():
    """Hold SIGINT, SIGTERM, SIGHUP and SIGQUIT for the duration of the block, then act on
    the first that came as it would have acted (its Python handler: KeyboardInterrupt for
    Ctrl-C; the default action: the process ends).

    In the main thread the signals' Python handlers are replaced by one that only notes the
    signal: blocking with ``pthread_sigmask`` alone is not enough there, since the kernel
    then hands a process-wide signal to another thread (numpy's BLAS threads) and Python
    still raises KeyboardInterrupt in the main thread.  Elsewhere (Python handlers cannot
    be set) the signals are blocked in the calling thread with ``pthread_sigmask``."""
    pending: list[int] = []
    old = {}
    mask = None
    if threading.current_thread() is threading.main_thread():
        for signum in _COMMIT_SIGNALS:
            handler = signal.getsignal(signum)
            if handler is None:  # set outside Python: cannot be put back, leave it
                continue
            try:
                signal.signal(signum, lambda sig, frame: pending.append(sig))
            except (ValueError, OSError):  # pragma: no cover
                continue
            old[signum] = handler
    elif hasattr(signal, "pthread_sigmask"):
        with contextlib.suppress(OSError, ValueError):
            mask = signal.pthread_sigmask(signal.SIG_BLOCK, _COMMIT_SIGNALS)
    try:
        yield
    finally:
        for signum, handler in old.items():
            signal.signal(signum, handler)
        if mask is not None:
            signal.pthread_sigmask(signal.SIG_SETMASK, mask)
        if pending:
            signum = pending[0]
            handler = old.get(signum)
            if callable(handler):
                handler(signum, None)  # e.g. KeyboardInterrupt, now that the commit is done
            elif handler == signal.SIG_DFL:
                os.kill(os.getpid(), signum)


def _apply_journal(folder: str, journal: dict) -> None:
    """Carry out a journalled commit: the renames whose temporary file is still there, then
    the removals; safe to run twice (each step checks what is left to do)."""
    for tmp, final in journal.get("renames", []):
        if not (is_temporary(tmp) and (_plain_name(final) or final == MANIFEST_NAME)):
            continue  # not a journal this module wrote
        src = os.path.join(folder, tmp)
        if os.path.exists(src):
            os.replace(src, os.path.join(folder, final))
    for name in journal.get("remove", []):
        if _plain_name(name):
            with contextlib.suppress(FileNotFoundError, IsADirectoryError, PermissionError):
                os.remove(os.path.join(folder, name))


def recover(folder) -> bool:
    """Complete a commit of ``folder`` that a killed run left half done (its journal is
    there).  Call it only while holding the folder's :class:`FolderLock`.  Returns True
    when there was one to complete."""
    folder = os.fspath(folder)
    path = os.path.join(folder, JOURNAL_NAME)
    try:
        with open(path, encoding="utf-8") as f:
            journal = json.load(f)
    except FileNotFoundError:
        return False
    except (OSError, ValueError):
        journal = None  # written whole before it was renamed: not ours, or damaged
    if isinstance(journal, dict):
        _apply_journal(folder, journal)
    with contextlib.suppress(OSError):
        os.remove(path)
    _fsync_dir(folder)
    return isinstance(journal, dict)


# --------------------------------------------------------------------------- staging


class Staging:
    """Write several files of one folder, then make them all appear at once.

    >>> with Staging(folder) as st:            # doctest: +SKIP
    ...     with st.open("a.csv") as f:
    ...         f.write("x\\n")
    ...     fig.savefig(st.path("b.png"), format="png")
    ...     st.prepare(replaces=old_files, manifest={"program": "x"})  # may fail: disk full
    ...     st.commit()                         # renames: a.csv and b.png appear

    Leaving the ``with`` block without :meth:`commit` (an exception, ``KeyboardInterrupt``)
    deletes every temporary file.  ``path(name)`` gives the temporary path to hand to a
    writer that wants a file name (give it the format explicitly: the name ends in ``.tmp``).
    """

    def __init__(self, folder):
        self.folder = os.fspath(folder)
        self._temps: dict[str, str] = {}
        self._remove: list[str] = []
        self._journal_tmp = None
        self._journalled = False  # past the commit point: recover() completes it, never abort
        self.prepared = False
        self.committed = False
        self.removed: list[str] = []

    def path(self, name: str) -> str:
        """The temporary path that becomes ``folder/name`` at the commit."""
        if os.path.basename(name) != name or name in ("", ".", ".."):
            raise ValueError(f"name: expected a plain file name, got {name!r}")
        if self.prepared:
            raise RuntimeError("Staging: no new file after prepare()")
        if name not in self._temps:
            self._temps[name] = _temp_path(self.folder, name)
        return self._temps[name]

    def open(self, name: str, mode: str = "w", **kwargs):
        """Open the temporary file of ``name`` for writing (``mode`` "w" or "wb")."""
        if mode not in ("w", "wb"):
            raise ValueError(f"mode: expected 'w' or 'wb', got {mode!r}")
        if "b" not in mode:
            kwargs.setdefault("encoding", "utf-8")
            kwargs.setdefault("newline", "")
        return open(self.path(name), mode, **kwargs)

    @property
    def names(self) -> list[str]:
        return [n for n in self._temps if n != MANIFEST_NAME]

    def prepare(self, replaces=(), manifest: dict | None = None) -> list[str]:
        """Everything of the commit that can fail, done first: the manifest (when
        ``manifest`` is given: a dict of what to record besides ``files``) and the journal
        are written, every file is flushed to disk, and every final name is checked not to
        be a folder.  ``replaces``: the file names of an earlier run in the folder; those
        this run does not write are removed at the commit.  Returns those names."""
        if self.prepared:
            return list(self._remove)
        new = self.names
        self._remove = sorted({n for n in replaces if _plain_name(n)} - set(new))
        if manifest is not None:
            with self.open(MANIFEST_NAME) as f:
                json.dump({**manifest, "files": new}, f, indent=1)
                f.write("\n")
        for name in self._temps:
            final = os.path.join(self.folder, name)
            if os.path.isdir(final) and not os.path.islink(final):
                raise IsADirectoryError(errno.EISDIR, "a folder is in the way of a result file",
                                        final)
        for tmp in self._temps.values():
            _fsync_path(tmp)
        renames = [[os.path.basename(tmp), name] for name, tmp in self._temps.items()
                   if name != MANIFEST_NAME]
        if MANIFEST_NAME in self._temps:  # last: the manifest names what is there
            renames.append([os.path.basename(self._temps[MANIFEST_NAME]), MANIFEST_NAME])
        self._journal_tmp = _temp_path(self.folder, JOURNAL_NAME)
        with open(self._journal_tmp, "w", encoding="utf-8") as f:
            json.dump({"renames": renames, "remove": self._remove}, f)
            f.flush()
            os.fsync(f.fileno())
        self._renames = renames
        self.prepared = True
        return list(self._remove)

    def commit(self, replaces=(), manifest: dict | None = None) -> list[str]:
        """Rename every file to its final name and remove the earlier run's files that
        this run does not write (:meth:`prepare` first, if not done); returns the final
        paths.  The commit's signals are held from the journal's rename to the last step,
        so that no signal can leave a folder with the files of two runs."""
        self.prepare(replaces, manifest)
        journal = os.path.join(self.folder, JOURNAL_NAME)
        with _signals_held():
            os.replace(self._journal_tmp, journal)  # the commit point
            self._journal_tmp = None
            self._journalled = True
            _fsync_dir(self.folder)
            _apply_journal(self.folder, {"renames": self._renames, "remove": self._remove})
            self.committed = True
            self.removed = list(self._remove)
            with contextlib.suppress(OSError):
                os.remove(journal)
            _fsync_dir(self.folder)
        return [os.path.join(self.folder, n) for n in self.names]

    def abort(self) -> None:
        """Delete the temporary files (those not yet renamed).  After the commit point (the
        journal in place) nothing is deleted: the commit is completed by :func:`recover`."""
        if self._journalled:
            return
        if self._journal_tmp is not None:
            with contextlib.suppress(FileNotFoundError):
                os.remove(self._journal_tmp)
            self._journal_tmp = None
        for tmp in self._temps.values():
            with contextlib.suppress(FileNotFoundError):
                os.remove(tmp)
        self._temps.clear()

    def __enter__(self):
        return self

    def __exit__(self, exc_type, exc, tb):
        if not self.committed:
            self.abort()
        return False


@contextlib.contextmanager
def atomic_open(path, mode: str = "w", **kwargs):
    """Open ``path`` for writing through a temporary file renamed into place on success;
    on an exception the temporary file is deleted and ``path`` is untouched."""
    path = os.fspath(path)
    folder, name = os.path.split(os.path.abspath(path))
    with Staging(folder) as st:
        with st.open(name, mode, **kwargs) as f:
            yield f
        st.commit()
