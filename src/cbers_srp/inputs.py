"""Opening element files as people have them: paths, ``-`` (standard input), pipes, gzip.

:func:`read_input` turns a source into text:

* ``-`` is standard input; a path may be a regular file, a named pipe (FIFO), ``/dev/stdin``
  fed by a pipe or a file, or a process substitution (``<(cat f)``, i.e. ``/dev/fd/63``);
* a pipe or FIFO is read until its writer closes it, and given up with a clear
  :class:`TleError` when no data comes for :data:`READ_TIMEOUT_S` seconds (a FIFO that nobody
  writes to never hangs the program); a terminal, a device, a socket or a folder is refused
  with a line saying what it is;
* gzip data (by its magic bytes, not the ``.gz`` name) is unpacked transparently; gzip data
  cut off mid-download gives what it holds, with a note; other archives (zip, xz, bzip2,
  zstd) are refused with "unpack it first";
* text is UTF-8, with or without a byte-order mark (UTF-16 with a BOM is read too); bytes that
  are not UTF-8 are kept (``surrogateescape``) so that the readers can name them;
* at most :data:`MAX_INPUT_BYTES` bytes (after unpacking).
"""

from __future__ import annotations

import dataclasses
import io
import os
import select
import stat
import sys
import zlib

from ._validate import env_seconds
from .element_errors import TleError, TleFileNotFoundError

__all__ = ["Input", "read_input", "TleSourceTypeError", "MAX_INPUT_BYTES", "READ_TIMEOUT_S",
           "is_text"]

MAX_INPUT_BYTES = 256 * 2 ** 20
"""Largest input read, after unpacking (CelesTrak's whole catalogue as JSON is about 25 MB)."""

READ_TIMEOUT_S = 30.0
"""Seconds a pipe or FIFO may stay silent before the read is given up.  The environment
variable ``CBERS_SRP_READ_TIMEOUT_S`` replaces it."""

_OMM_STARTS = ("[", "{", "<", "CCSDS_OMM_VERS")
_ARCHIVES = {b"PK\x03\x04": "a zip archive", b"\xfd7zXZ\x00": "an xz file",
             b"BZh": "a bzip2 file", b"\x28\xb5\x2f\xfd": "a zstd file"}
_WANT = "a TLE or OMM file (text, or gzip of it)"


class TleSourceTypeError(TleError, TypeError):
    """A source of a type the readers do not take (None, a number, ...): a ``TleError`` (so
    a ``ValueError``) and a ``TypeError``."""

    def __init__(self, source=None, *, reason=None):
        if reason is None:
            reason = (f"expected a path (str or pathlib.Path, '-' for standard input), TLE or "
                      f"OMM text, or bytes; got {type(source).__name__} {source!r:.60}")
        TleError.__init__(self, reason, text_kind="source")

    def __reduce__(self):
        return (_source_error, (self.reason,))


def _source_error(reason):
    return TleSourceTypeError(reason=reason)


@dataclasses.dataclass(frozen=True)
class Input:
    """Text read from a source: ``path`` names it in messages (None for text given as a
    string, ``'<stdin>'`` for standard input); ``notes`` are things a reader should be told
    (e.g. gzip data that ends early)."""

    text: str
    path: str | None
    notes: tuple = ()


def is_text(source: str) -> bool:
    """A ``str`` source is text (not a path) when it holds a line break or starts like TLE
    or OMM text (``'1 '``, ``'['``, ``'{'``, ``'<'``, ``'CCSDS_OMM_VERS'``)."""
    if "\n" in source or "\r" in source:
        return True
    s = source.lstrip(" \ufeff")
    return s.startswith("1 ") or s.startswith(_OMM_STARTS)


def _timeout_s(path: str) -> float:
    # At most a day: poll() takes whole milliseconds that fit in a C int (inf and 1e300 gave
    # OverflowError).
    try:
        return env_seconds("CBERS_SRP_READ_TIMEOUT_S", READ_TIMEOUT_S, 86400.0)
    except ValueError as exc:
        raise TleError(str(exc), path=path) from None


def _too_big(path):
    return TleError(f"more than {MAX_INPUT_BYTES // 2 ** 20} MiB: not a file of orbital elements",
                    path=path, expected=_WANT)


def _read_stream(fd: int, path: str) -> bytes:
    """Everything a pipe or FIFO delivers until its writer closes it; a silence of more than
    the timeout (no writer yet, or a writer that stopped) is a TleError."""
    timeout = _timeout_s(path)
    poller = select.poll()
    poller.register(fd, select.POLLIN | select.POLLHUP | select.POLLERR)
    chunks: list[bytes] = []
    total = 0
    while True:
        if not poller.poll(timeout * 1000.0):
            got = f" after {total} bytes" if total else ""
            raise TleError(f"no data for {timeout:g} s{got}: nothing is writing to this pipe "
                           "or FIFO", path=path,
                           expected="a writer (CBERS_SRP_READ_TIMEOUT_S=seconds waits longer)")
        try:
            data = os.read(fd, 1 << 16)
        except BlockingIOError:
            continue
        if not data:
            return b"".join(chunks)
        chunks.append(data)
        total += len(data)
        if total > MAX_INPUT_BYTES:
            raise _too_big(path)


def _read_stdin() -> bytes:
    path = "<stdin>"
    stream = sys.stdin
    try:
        fd = stream.fileno()
        mode = os.fstat(fd).st_mode
    except (AttributeError, ValueError, OSError, io.UnsupportedOperation) as exc:
        raise TleError(f"standard input cannot be read ({exc})", path=path,
                       expected="the elements piped in: ... --tle - < FILE") from None
    if os.isatty(fd):
        raise TleError("standard input is a terminal: pipe the elements in instead of typing "
                       "them", path=path, expected="... --tle - < FILE, or cat FILE | ... --tle -")
    if stat.S_ISREG(mode):
        with os.fdopen(os.dup(fd), "rb") as f:
            data = f.read(MAX_INPUT_BYTES + 1)
        if len(data) > MAX_INPUT_BYTES:
            raise _too_big(path)
        return data
    return _read_stream(fd, path)


def _stat(path: str):
    try:
        return os.stat(path)
    except FileNotFoundError:
        raise TleFileNotFoundError(path) from None
    except NotADirectoryError:
        raise TleError("no such file (a part of the path is a file, not a folder)",
                       path=path, expected=_WANT) from None
    except PermissionError as exc:
        raise TleError(f"cannot read the file ({exc.strerror})", path=path) from None
    except (OSError, ValueError) as exc:  # a name too long, a NUL in the name
        raise TleError(f"not a usable path ({exc})", path=path[:200],
                       expected="a TLE or OMM file, or text containing a newline") from None


def _refuse_special(path: str, mode: int):
    if stat.S_ISDIR(mode):
        raise TleError("is a folder, not a file", path=path, expected=_WANT)
    if stat.S_ISCHR(mode):
        try:
            null = os.path.samefile(path, os.devnull)
        except OSError:
            null = False
        if null:
            raise TleError("is the null device, which is always empty", path=path,
                           expected=_WANT)
        what = "a terminal" if _is_tty(path) else "a character device, not a file"
        raise TleError(f"is {what}", path=path, expected=_WANT)
    if stat.S_ISBLK(mode):
        raise TleError("is a block device (a disk), not a file", path=path, expected=_WANT)
    if stat.S_ISSOCK(mode):
        raise TleError("is a socket, not a file", path=path, expected=_WANT)


def _is_tty(path: str) -> bool:
    try:
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK | os.O_NOCTTY)
    except OSError:
        return False
    try:
        return os.isatty(fd)
    finally:
        os.close(fd)


def _read_path(path: str) -> bytes:
    mode = _stat(path).st_mode
    _refuse_special(path, mode)
    try:
        if stat.S_ISFIFO(mode):
            # Non-blocking open: a FIFO without a writer would block open() itself.
            fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK)
            try:
                return _read_stream(fd, path)
            finally:
                os.close(fd)
        with open(path, "rb") as f:
            data = f.read(MAX_INPUT_BYTES + 1)
    except OSError as exc:
        raise TleError(f"cannot read the file ({exc.strerror or exc})", path=path) from None
    if len(data) > MAX_INPUT_BYTES:
        raise _too_big(path)
    return data


def _gunzip(data: bytes, path):
    """Unpack gzip data (several members too); (bytes, notes)."""
    out: list[bytes] = []
    notes: list[str] = []
    rest = data
    total = 0
    while rest[:2] == b"\x1f\x8b":
        d = zlib.decompressobj(wbits=31)
        try:
            chunk = d.decompress(rest, MAX_INPUT_BYTES + 1 - total)
        except zlib.error as exc:
            if out:
                break
            raise TleError(f"gzip data that cannot be unpacked ({exc})", path=path,
                           expected=_WANT) from None
        out.append(chunk)
        total += len(chunk)
        if total > MAX_INPUT_BYTES or d.unconsumed_tail:
            raise _too_big(path)
        if not d.eof:
            notes.append("the gzip data ends early (was the file cut off?)")
            break
        rest = d.unused_data
    return b"".join(out), tuple(notes)


def _decode(data: bytes, path):
    """Bytes -> (text, notes): gzip unpacked, archives refused, BOM dropped, NUL refused."""
    notes = ()
    if data[:2] == b"\x1f\x8b":
        data, notes = _gunzip(data, path)
    for magic, what in _ARCHIVES.items():
        if data.startswith(magic):
            raise TleError(f"{what}, not text: unpack it first", path=path, expected=_WANT)
    if not data.strip(b" \t\r\n"):
        raise TleError("empty file" if path else "empty text", path=path,
                       expected="TLE sets (two or three lines each) or OMM records")
    if data[:2] in (b"\xff\xfe", b"\xfe\xff"):
        try:
            return data.decode("utf-16"), notes
        except UnicodeDecodeError:
            pass
    nul = data.find(b"\x00")
    if nul >= 0:
        line = data.count(b"\n", 0, nul) + 1
        column = nul - data.rfind(b"\n", 0, nul)  # bytes into its line, 1-based
        raise TleError("binary file, not TLE or OMM text", path=path, line_number=line,
                       columns=(column, column), found=f"a NUL byte at byte offset {nul}",
                       expected="text (UTF-8 or ASCII)")
    if data.startswith(b"\xef\xbb\xbf"):
        data = data[3:]
    return data.decode("utf-8", errors="surrogateescape"), notes


def read_input(source) -> Input:
    """The text of ``source``: a path (``str`` or ``os.PathLike``; ``'-'`` for standard
    input), TLE or OMM text (a ``str`` for which :func:`is_text` holds), or ``bytes`` (file
    contents).  Problems of the source as a whole raise :class:`TleError` naming it."""
    if isinstance(source, (bytes, bytearray, memoryview)):
        text, notes = _decode(bytes(source), None)
        return Input(text, None, notes)
    if isinstance(source, str) and is_text(source):
        return Input(source[1:] if source.startswith("\ufeff") else source, None)
    if isinstance(source, str) and not source.strip():
        raise TleError("empty text", text_kind="source", expected="a path, or TLE or OMM text")
    if not isinstance(source, (str, os.PathLike)):
        raise TleSourceTypeError(source)
    try:
        path = os.fspath(source)
    except TypeError:
        raise TleSourceTypeError(source) from None
    if isinstance(path, bytes):
        path = os.fsdecode(path)
    if path == "-":
        data, shown = _read_stdin(), "<stdin>"
    else:
        data, shown = _read_path(path), path
    text, notes = _decode(data, shown)
    return Input(text, shown, notes)
