"""Today's elements on request: CelesTrak's GP query, answered from a cache for 2 hours.

``fetch_gp(44883)`` asks ``https://celestrak.org/NORAD/elements/gp.php?CATNR=44883&FORMAT=json``
for the current OMM (JSON) of that satellite, with the standard library only (``http.client``).

The rules (CelesTrak's own, celestrak.org/NORAD/documentation/gp-data-formats.php: the GP data
change at most every 2 hours, and clients that ask more often get blocked):

* each answer is kept in ``$XDG_CACHE_HOME/cbers-srp/gp`` (default ``~/.cache/cbers-srp/gp``)
  and served from there for :data:`CACHE_MAX_AGE_S` (2 hours); no object is queried more
  often than that, not even after a failure: an error answer, a redirect, a reply that is
  not HTTP, a broken connection, no answer in time, no network;
* any answer other than HTTP 200, or an empty one, or one that is not OMM JSON of that object,
  stops with a :class:`FetchError` that gives the status and the URL; there is no retry loop;
* a redirect is not followed: it stops with its status and its target (an answer from
  another address is never used, nor cached under the URL asked);
* one deadline bounds a call, whatever the server does (:data:`FETCH_TIMEOUT_S`, or
  ``CBERS_SRP_FETCH_TIMEOUT_S``): the cache lock, the name lookup, the connection and the
  answer all count, and a server that sends one byte at a time is cut off at the deadline;
* the cache folder and its files must be the user's and not writable by others (others
  could plant an answer); otherwise they are not used, with one line saying what to change.
  A damaged cached answer (its content no longer matches its name) is named, and replaced
  at the next query the 2-hour rule allows;
* ``CBERS_SRP_GP_URL`` replaces the base URL :data:`DEFAULT_GP_URL` (the tests point it at a
  server of their own on 127.0.0.1); it must be an http(s) URL.

Each answer is stored under a name made from its content (``gp-44883-<sha256>.json``), which
is never rewritten while it is sound, so a book build can read the very answer it started
with (:func:`load_answer`) while another process refreshes the cache.
"""

from __future__ import annotations

import contextlib
import dataclasses
import datetime as _dt
import errno
import hashlib
import http.client
import json
import math
import os
import re
import socket
import stat
import threading
import time
import urllib.parse
from pathlib import Path

from ._validate import env_seconds, whole_text
from .atomic import replace_file

__all__ = ["DEFAULT_GP_URL", "CACHE_MAX_AGE_S", "FETCH_TIMEOUT_S", "FetchError", "Fetched",
           "fetch_gp", "gp_url", "cache_dir", "load_answer", "parse_norad", "object_json"]

DEFAULT_GP_URL = "https://celestrak.org/NORAD/elements/gp.php"
"""CelesTrak's GP query (celestrak.org/NORAD/documentation/gp-data-formats.php)."""

CACHE_MAX_AGE_S = 2 * 3600
"""How long an answer is served from the cache, and the least time between two queries of
one object: CelesTrak updates GP data at most every 2 hours and asks clients not to ask more
often."""

FETCH_TIMEOUT_S = 60.0
"""The longest one call of :func:`fetch_gp` may take, all included; the environment variable
``CBERS_SRP_FETCH_TIMEOUT_S`` replaces it."""

_MOST_TIMEOUT_S = 86400.0
_MAX_ANSWER_BYTES = 4 * 2 ** 20  # one object's OMM JSON is under 1 kB
_REDIRECTS = frozenset({301, 302, 303, 307, 308})
_ANSWER_NAME = re.compile(r"gp-(\d{1,9})-([0-9a-f]{16})\.json")
_UTC = _dt.UTC


class FetchError(OSError):
    """The GP query could not give elements; the message is one line saying why and what to do."""

    def __str__(self):
        return self.args[0] if self.args else ""


class _Unsafe(FetchError):
    """A cache folder or file that others could have written."""


@dataclasses.dataclass(frozen=True)
class Fetched:
    """One GP answer: its ``text`` (OMM JSON), the ``url`` asked, when it was ``fetched_at``
    (UTC), whether it came ``from_cache``, and the ``path`` of the cached copy."""

    text: str
    url: str
    fetched_at: _dt.datetime
    from_cache: bool
    path: Path | None

    def describe(self) -> str:
        """"CelesTrak's GP data for NORAD 44883 (URL, fetched 2026-11-14 12:00 UTC)"."""
        cached = ", from the cache" if self.from_cache else ""
        return (f"CelesTrak's GP data ({self.url}, fetched "
                f"{self.fetched_at:%Y-%m-%d %H:%M} UTC{cached})")


def _short(text, most: int = 80, tail: bool = False) -> str:
    """``text`` for a message: ASCII, control characters escaped, at most ``most``
    characters (both ends kept; only the end with ``tail``, for a path)."""
    text = str(text).encode("ascii", "backslashreplace").decode("ascii")
    text = "".join(c if c.isprintable() else repr(c)[1:-1] for c in text)
    if len(text) <= most:
        return text
    head = 0 if tail else (most - 3) // 2
    return text[:head] + "..." + text[len(text) - (most - 3 - head):]


_ROOM = 165
"""The longest message: the command line's "cbers-srp: error: fetch N: " before it stays
under 200 characters."""


def _fit(template: str, piece, tail: bool = False) -> str:
    """``template`` with its NUL replaced by ``piece`` (a URL, a path, an answer's words),
    cut to the room the rest of the message leaves (at least 45 characters, 40 of a
    path's end)."""
    most = max(40 if tail else 45, _ROOM - len(template) + 1)
    return template.replace("\0", _short(piece, most, tail), 1)


def parse_norad(value) -> int:
    """A NORAD catalogue number (1 to 999,999,999) from an int or a string of digits."""
    if isinstance(value, bool):
        raise ValueError(f"norad: expected a NORAD catalogue number, got {value!r}")
    if isinstance(value, str):
        with contextlib.suppress(ValueError):  # ASCII digits only ('١٠' is not 10 here)
            value = whole_text(value, 999_999_999)
    if not isinstance(value, int) or not 1 <= value <= 999_999_999:
        raise ValueError(f"norad: expected a NORAD catalogue number 1-999999999, got {value!r}")
    return value


def _url_problem(url: str) -> str | None:
    """What is wrong with ``url`` as the GP query's base URL, or None."""
    if not url.isascii() or any(c.isspace() or not c.isprintable() for c in url):
        return "it holds a space, a control or a non-ASCII character (percent-encode it)"
    if "#" in url:
        return "it holds a '#' (a fragment)"
    try:
        parts = urllib.parse.urlsplit(url)
        _ = parts.port
    except ValueError as exc:
        return f"not a URL ({exc})"
    if not parts.scheme or not url.lower().startswith(f"{parts.scheme}://"):
        return "no scheme (it starts http:// or https://)"
    if parts.scheme.lower() not in ("http", "https"):
        return f"the scheme {_short(parts.scheme, 20)}:// is not http or https"
    if not parts.hostname:
        return "no host name"
    return None


def gp_url(norad_id) -> str:
    """The GP query for one object: ``$CBERS_SRP_GP_URL`` (or :data:`DEFAULT_GP_URL`)
    ``?CATNR=<n>&FORMAT=json``.  A ``CBERS_SRP_GP_URL`` that is not an http(s) URL is a
    :class:`FetchError` naming it."""
    query = urllib.parse.urlencode({"CATNR": parse_norad(norad_id), "FORMAT": "json"})
    base = os.environ.get("CBERS_SRP_GP_URL", "").strip() or DEFAULT_GP_URL
    why = _url_problem(base)
    if why is not None:
        raise FetchError(f"CBERS_SRP_GP_URL '{_short(base, 50)}': {why}; give an http(s) URL "
                         f"such as {DEFAULT_GP_URL}, or unset it")
    return f"{base}{'&' if '?' in base else '?'}{query}"


def cache_dir() -> Path:
    """``$XDG_CACHE_HOME/cbers-srp/gp`` (an absolute path), or ``~/.cache/cbers-srp/gp``."""
    root = os.environ.get("XDG_CACHE_HOME", "").strip()
    if root and os.path.isabs(root):
        return Path(root) / "cbers-srp" / "gp"
    try:
        return Path.home() / ".cache" / "cbers-srp" / "gp"
    except (RuntimeError, KeyError):  # no HOME and no password entry
        raise FetchError("no home folder for the cache of GP answers: set XDG_CACHE_HOME to a "
                         "folder of yours") from None


def _now() -> _dt.datetime:
    return _dt.datetime.now(_UTC)


def _records(text: str, norad: int):
    """(all records, the records of ``norad``) of OMM JSON text; ValueError if not JSON."""
    data = json.loads(text)
    items = data if isinstance(data, list) else [data]
    mine = [i for i in items if isinstance(i, dict)
            and str(i.get("NORAD_CAT_ID")).strip() == str(norad)]
    return items, mine


def _check_answer(body: bytes, norad: int, url: str) -> str:
    """The answer's text if it is OMM JSON holding ``norad``; else FetchError."""
    text = body.decode("utf-8", errors="replace").strip()
    if not text:
        raise FetchError(_fit(f"\0: HTTP 200 with an empty answer; no elements for NORAD {norad}",
                              url))
    try:
        items, mine = _records(text, norad)
    except (ValueError, RecursionError):  # RecursionError: [[[[... nested past Python's stack
        first = _short(text.splitlines()[0], 30)
        raise FetchError(_fit(f"\0: HTTP 200 but the answer is not OMM JSON (it starts "
                              f"'{first}'); no elements for NORAD {norad}", url)) from None
    if not mine:
        ids = [_short(i.get("NORAD_CAT_ID"), 12) for i in items[:5] if isinstance(i, dict)]
        raise FetchError(_fit(f"\0: HTTP 200 but the answer holds no OMM record of NORAD "
                              f"{norad} ({len(items)} record(s), NORAD_CAT_ID {ids})", url))
    from .catalogue import read_tles

    try:
        read_tles(text)
    except ValueError as exc:
        raise FetchError(_fit(f"\0: HTTP 200 but the answer is malformed: {_short(exc, 100)}",
                              url)) from None
    return text


def object_json(text: str, norad_id) -> str:
    """The OMM JSON of the one object ``norad_id`` out of a GP answer: ``text`` itself when
    it holds that object only, else a JSON list of that object's latest record (so that a
    reader needs no choice of satellite).  ``ValueError`` when it holds no record of it."""
    from .catalogue import read_tles

    norad = parse_norad(norad_id)
    items, mine = _records(text, norad)
    if not mine:
        raise ValueError(f"the GP answer holds no OMM record of NORAD {norad}")
    if len(items) == 1:
        return text
    latest = max(mine, key=lambda rec: read_tles(json.dumps([rec]))[0].epoch)
    return json.dumps([latest], indent=4)


# --------------------------------------------------------------------------- the cache


def _check_private(path: Path, st: os.stat_result, kind: str) -> None:
    """_Unsafe unless ``path`` (a "folder" or a "file") is of that kind, the user's, and not
    writable by group or others."""
    fix = ("chmod go-w it, or set XDG_CACHE_HOME to a folder of yours" if kind == "folder"
           else "delete it")
    shown = "\0"
    right = stat.S_ISDIR(st.st_mode) if kind == "folder" else stat.S_ISREG(st.st_mode)
    if not right:
        raise _Unsafe(_fit(f"the cache {kind} {shown} is not a {kind}; not used: {fix}", path,
                           True))
    if st.st_uid != os.geteuid():
        raise _Unsafe(_fit(f"the cache {kind} {shown} belongs to uid {st.st_uid}, not to you; "
                           f"not used: {fix}", path, True))
    if st.st_mode & 0o022:
        raise _Unsafe(_fit(f"the cache {kind} {shown} can be written by others (mode "
                           f"{st.st_mode & 0o777:03o}); not used: {fix}", path, True))


def _read_private(path: Path, most: int) -> bytes:
    """The bytes of a cache file (at most ``most`` + 1), after :func:`_check_private`;
    a symbolic link is not followed.  FileNotFoundError when there is none."""
    try:
        fd = os.open(path, os.O_RDONLY | os.O_NOFOLLOW | os.O_NONBLOCK | os.O_CLOEXEC)
    except OSError as exc:
        if exc.errno == errno.ELOOP:
            raise _Unsafe(_fit("the cache file \0 is a symbolic link; not used: delete it",
                               path, True)) from None
        raise
    try:
        _check_private(path, os.fstat(fd), "file")
        chunks: list[bytes] = []
        total = 0
        while total <= most and (chunk := os.read(fd, 1 << 16)):
            chunks.append(chunk)
            total += len(chunk)
        return b"".join(chunks)
    finally:
        os.close(fd)


def _unwritable(folder: Path, exc: OSError) -> FetchError:
    return FetchError(_fit(f"cannot write the cache folder \0 ({_short(exc.strerror or exc, 40)}); "
                           "set XDG_CACHE_HOME to a folder you can write", folder, True))


class _Cache:
    """The cache files of one query: ``gp-<n>-<url hash>.meta.json`` says when it was last
    asked, what came back and where the answer is (``gp-<n>-<sha256 of the answer>.json``)."""

    def __init__(self, norad: int, url: str):
        self.dir = cache_dir()
        key = hashlib.sha256(url.encode()).hexdigest()[:16]
        self.meta_path = self.dir / f"gp-{norad}-{key}.meta.json"
        self.lock_path = self.dir / f"gp-{norad}.lock"
        self.norad, self.url = norad, url

    def open_lock(self) -> int:
        """The lock file's descriptor, once the folder is known to be the user's alone."""
        try:
            self.dir.parent.parent.mkdir(parents=True, exist_ok=True)
            for folder in (self.dir.parent, self.dir):  # ours: 0700 whatever the umask
                folder.mkdir(exist_ok=True, mode=0o700)
                _check_private(folder, os.stat(folder), "folder")
            fd = os.open(self.lock_path, os.O_RDWR | os.O_CREAT | os.O_NOFOLLOW | os.O_CLOEXEC,
                         0o600)
        except _Unsafe:
            raise
        except OSError as exc:
            if exc.errno == errno.ELOOP:
                raise _Unsafe(_fit("the cache file \0 is a symbolic link; not used: delete it",
                                   self.lock_path, True)) from None
            raise _unwritable(self.dir, exc) from None
        try:
            _check_private(self.lock_path, os.fstat(fd), "file")
        except BaseException:
            os.close(fd)
            raise
        return fd

    def meta(self) -> dict | None:
        try:
            m = json.loads(_read_private(self.meta_path, 1 << 16))
            m["at"] = _dt.datetime.fromisoformat(m["fetched_at"])
            return m if m["at"].tzinfo is not None else None
        except _Unsafe:
            raise
        except (OSError, ValueError, KeyError, TypeError):
            return None  # none yet, or damaged: the next query writes it anew

    def _sound(self, path: Path, body: bytes) -> bool:
        try:
            return _read_private(path, len(body)) == body
        except OSError:
            return False

    def record(self, status, body: bytes | None, at) -> Path | None:
        """Write what a query gave (its status and answer) and when."""
        try:
            path = None
            if body is not None:
                path = self.dir / f"gp-{self.norad}-{hashlib.sha256(body).hexdigest()[:16]}.json"
                if not self._sound(path, body):  # new, or damaged: (re)written
                    replace_file(path, body, mode=0o600)
                replace_file(path.with_suffix(".info.json"), json.dumps(
                    {"url": self.url, "fetched_at": at.isoformat()}).encode(), mode=0o600)
            meta = {"url": self.url, "fetched_at": at.isoformat(), "status": status,
                    "file": None if path is None else path.name}
            replace_file(self.meta_path, json.dumps(meta).encode(), mode=0o600)
            return path
        except OSError as exc:
            raise _unwritable(self.dir, exc) from None


def _answer_text(path: Path, url: str, norad: int | None = None) -> str:
    """The text of a cached answer, checked against its name (the sha256 of its content)
    and as OMM JSON of its object (``norad``, when given, must be that object); ValueError
    saying what is wrong."""
    m = _ANSWER_NAME.fullmatch(path.name)
    if m is None or (norad is not None and int(m.group(1)) != norad):
        raise ValueError("not a cached answer's name")
    try:
        body = _read_private(path, _MAX_ANSWER_BYTES)
    except _Unsafe:
        raise
    except OSError as exc:
        raise ValueError(f"cannot be read ({exc.strerror or exc})") from None
    if hashlib.sha256(body).hexdigest()[:16] != m.group(2):
        raise ValueError("content not matching its name")
    try:
        return _check_answer(body, int(m.group(1)), url)
    except FetchError:
        raise ValueError(f"not OMM JSON of NORAD {m.group(1)}") from None


def load_answer(path) -> Fetched:
    """A cached answer by its path (as :attr:`Fetched.path` gave it), with its URL and time;
    :class:`FetchError` naming the file when it is damaged or not the user's alone."""
    path = Path(path)
    try:
        info = json.loads(_read_private(path.with_suffix(".info.json"), 1 << 16))
        url, at = str(info["url"]), _dt.datetime.fromisoformat(info["fetched_at"])
        text = _answer_text(path, url)
    except _Unsafe:
        raise
    except (OSError, ValueError, KeyError, TypeError) as exc:
        why = exc.strerror if isinstance(exc, OSError) and exc.strerror else exc
        raise FetchError(_fit(f"the cached GP answer \0 cannot be used ({_short(why, 50)}); "
                              "fetch it again", path, True)) from None
    return Fetched(text, url, at, True, path)


def _when(t: _dt.datetime, now: _dt.datetime) -> str:
    return f"{t:%H:%M}" if t.date() == now.date() else f"{t:%Y-%m-%d %H:%M}"


def _from_cache(cache: _Cache, max_age_s: float, now) -> Fetched | None:
    m = cache.meta()
    if m is None or (now - m["at"]).total_seconds() >= max_age_s or m["at"] > now:
        return None
    again = _when(m["at"] + _dt.timedelta(seconds=max_age_s), now)
    rule = f"CelesTrak asks for {max_age_s / 3600:g} h between queries"
    if m.get("status") == 200 and m.get("file"):
        path = cache.dir / os.path.basename(str(m["file"]))  # a name, never a path elsewhere
        try:
            text = _answer_text(path, cache.url, cache.norad)
        except ValueError as exc:
            raise FetchError(_fit(f"the cached answer \0 is damaged ({_short(exc, 30)}); "
                                  f"replaced by the query after {again} UTC; meanwhile use --tle "
                                  "FILE", path, True)) from None
        return Fetched(text, cache.url, m["at"], True, path)
    status = m.get("status")
    host = _short(urllib.parse.urlsplit(cache.url).netloc, 40)
    rest = f" at {_when(m['at'], now)} UTC; {rule}: not again before {again} UTC; use --tle " \
           "FILE meanwhile"
    if isinstance(status, int):
        raise FetchError(f"{host} answered HTTP {status}{rest}")
    raise FetchError(_fit(f"{host} failed (\0){rest}", status))


# --------------------------------------------------------------------------- the query


class _TimeUp(Exception):
    pass


class _Failed(Exception):
    """A query that gave no HTTP answer: ``what`` happened, and whether the server was
    ``reached`` at all."""

    def __init__(self, what: str, reached: bool):
        super().__init__(what)
        self.what, self.reached = what, reached


class _Deadline:
    """One call's time limit.  :meth:`left` gives the seconds remaining (``_TimeUp`` when
    none); while :meth:`running`, the socket last given to :meth:`watch` is shut down when
    the time is up, which ends any read waiting on it, a server that drips one byte at a
    time included."""

    def __init__(self, seconds: float):
        self.seconds = seconds
        self.end = time.monotonic() + seconds
        self.expired = False
        self._sock: socket.socket | None = None
        self._lock = threading.Lock()

    def left(self) -> float:
        remaining = self.end - time.monotonic()
        if remaining <= 0 or self.expired:
            raise _TimeUp
        return remaining

    def watch(self, sock: socket.socket) -> None:
        with self._lock:
            self._sock = sock
            if self.expired:
                self._cut()

    def _cut(self) -> None:
        if self._sock is not None:
            with contextlib.suppress(OSError, ValueError):
                # the plain socket's shutdown: an SSLSocket's own would drop its TLS state
                # under the thread that reads it
                socket.socket.shutdown(self._sock, socket.SHUT_RDWR)

    def _expire(self) -> None:
        with self._lock:
            self.expired = True
            self._cut()

    @contextlib.contextmanager
    def running(self):
        timer = threading.Timer(max(0.0, self.end - time.monotonic()), self._expire)
        timer.daemon = True
        timer.start()
        try:
            yield self
        finally:
            timer.cancel()
            with self._lock:
                self._sock = None


def _resolve(host: str, port: int, deadline: _Deadline) -> list:
    """getaddrinfo within the deadline (it has no timeout of its own): in a thread that is
    left behind if the resolver does not answer in time."""
    box: dict = {}

    def resolve():
        try:
            box["ok"] = socket.getaddrinfo(host, port, type=socket.SOCK_STREAM)
        except Exception as exc:  # noqa: BLE001 - given to the caller below
            box["err"] = exc

    thread = threading.Thread(target=resolve, daemon=True)
    thread.start()
    thread.join(deadline.left())
    if thread.is_alive():
        raise _TimeUp
    if "err" in box:
        raise box["err"]
    return box["ok"]


def _connect(parts, deadline: _Deadline) -> socket.socket:
    port = parts.port or (443 if parts.scheme.lower() == "https" else 80)
    last: Exception = OSError("no address")
    for family, kind, proto, _, address in _resolve(parts.hostname, port, deadline):
        sock = socket.socket(family, kind, proto)
        try:
            sock.settimeout(deadline.left())
            deadline.watch(sock)
            sock.connect(address)
            return sock
        except OSError as exc:
            sock.close()
            last = exc
        except BaseException:
            sock.close()
            raise
    raise last


@dataclasses.dataclass(frozen=True)
class _Reply:
    status: int
    body: bytes | None = None
    location: str | None = None


def _exchange(sock: socket.socket, parts, deadline: _Deadline) -> _Reply:
    """One GET on a connected socket (TLS for https); redirects are not followed."""
    from . import __version__

    if parts.scheme.lower() == "https":
        import ssl

        sock = ssl.create_default_context().wrap_socket(sock, server_hostname=parts.hostname)
        deadline.watch(sock)
        conn: http.client.HTTPConnection = http.client.HTTPSConnection(
            parts.hostname, parts.port, timeout=deadline.left())
    else:
        conn = http.client.HTTPConnection(parts.hostname, parts.port, timeout=deadline.left())
    conn.sock = sock
    try:
        target = urllib.parse.urlunsplit(("", "", parts.path or "/", parts.query, ""))
        conn.request("GET", target, headers={"User-Agent": f"cbers-srp/{__version__}",
                                             "Accept": "application/json",
                                             "Connection": "close"})
        resp = conn.getresponse()
        if resp.status in _REDIRECTS:
            return _Reply(resp.status, location=resp.getheader("Location", ""))
        if resp.status != 200:
            return _Reply(resp.status)
        chunks: list[bytes] = []
        total = 0
        while total <= _MAX_ANSWER_BYTES and (chunk := resp.read(1 << 16)):
            chunks.append(chunk)
            total += len(chunk)
        length = resp.getheader("Content-Length", "").strip()
        if length.isdigit() and total < int(length):  # read(n) does not say it
            raise http.client.IncompleteRead(b"".join(chunks), int(length) - total)
        return _Reply(200, b"".join(chunks))
    finally:
        conn.close()


def _broken(exc: BaseException) -> str:
    """What went wrong with a reply, in a few words."""
    if isinstance(exc, http.client.RemoteDisconnected):
        return "the server closed the connection without an answer"
    if isinstance(exc, http.client.BadStatusLine):
        line = _short(exc.args[0] if exc.args else "", 40)
        return (f"a bad HTTP status line '{line}'" if line.startswith("HTTP/")
                else f"the reply is not HTTP (it starts '{line}')")
    if isinstance(exc, http.client.IncompleteRead):
        return f"the answer ends early ({_short(exc, 60)})"
    if isinstance(exc, ConnectionResetError):
        return "the server reset the connection"
    if exc.__class__.__module__ == "ssl":  # before ValueError: a bad certificate is both
        why = ": ".join(str(w) for w in (getattr(exc, "reason", None),
                                         getattr(exc, "verify_message", None)) if w)
        return f"TLS failed ({_short(why or exc, 60)})"
    if isinstance(exc, http.client.HTTPException | ValueError):
        return f"a broken HTTP reply ({_short(exc, 60)})"
    return f"the connection failed ({_short(getattr(exc, 'strerror', None) or exc, 60)})"


def _ask(url: str, deadline: _Deadline) -> _Reply:
    """The server's reply to one GET of ``url``; _Failed when there is no HTTP answer."""
    parts = urllib.parse.urlsplit(url)
    late = f"no complete answer within {deadline.seconds:g} s (CBERS_SRP_FETCH_TIMEOUT_S)"
    with deadline.running():
        try:
            sock = _connect(parts, deadline)
        except _TimeUp:
            raise _Failed(late, False) from None
        except (OSError, ValueError) as exc:  # UnicodeError: an IDNA label too long
            if deadline.expired:
                raise _Failed(late, False) from None
            raise _Failed(_short(getattr(exc, "strerror", None) or exc, 60), False) from None
        try:
            return _exchange(sock, parts, deadline)
        except (_TimeUp, TimeoutError):
            raise _Failed(late, True) from None
        except (http.client.HTTPException, OSError, ValueError) as exc:
            raise _Failed(late if deadline.expired else _broken(exc), True) from None
        finally:
            sock.close()


def _timeout(timeout_s) -> float:
    if timeout_s is None:
        try:
            return env_seconds("CBERS_SRP_FETCH_TIMEOUT_S", FETCH_TIMEOUT_S, _MOST_TIMEOUT_S)
        except ValueError as exc:
            raise FetchError(str(exc)) from None
    if (isinstance(timeout_s, bool) or not isinstance(timeout_s, int | float)
            or not 0 < timeout_s <= _MOST_TIMEOUT_S or math.isnan(timeout_s)):
        raise ValueError(f"timeout_s: expected seconds, a number greater than 0 and at most "
                         f"{_MOST_TIMEOUT_S:g}, got {timeout_s!r}")
    return float(timeout_s)


def _lock(fd: int, cache: _Cache, deadline: _Deadline) -> None:
    """The cache lock of this object (two runs at once ask once), waited for within the
    deadline."""
    import fcntl

    while True:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            return
        except BlockingIOError:
            pass
        try:
            left = deadline.left()
        except _TimeUp:
            raise FetchError(_fit(f"another process held the cache lock \0 for "
                                  f"{deadline.seconds:g} s (CBERS_SRP_FETCH_TIMEOUT_S); try again "
                                  "later", cache.lock_path, True)) from None
        time.sleep(min(0.02, left))


def _query(cache: _Cache, deadline: _Deadline, now, max_age_s: float) -> Fetched:
    """Ask the server once; whatever comes back is recorded (the 2-hour rule)."""
    url, norad = cache.url, cache.norad
    wait = f"not retried; next query in {max_age_s / 3600:g} h"
    try:
        reply = _ask(url, deadline)
    except _Failed as exc:
        cache.record(exc.what, None, now)
        if exc.reached:
            raise FetchError(_fit(f"\0: {exc.what}; no elements ({wait})", url)) from None
        host = _short(urllib.parse.urlsplit(url).netloc, 30)
        raise FetchError(f"cannot reach {host} ({_short(exc.what, 40)}): no network? Give "
                         f"elements with --tle FILE ({wait})") from None
    if reply.status in _REDIRECTS:
        what = f"HTTP {reply.status} redirect to '{_short(reply.location, 45)}'"
        cache.record(what, None, now)
        raise FetchError(_fit(f"\0: {what}, not followed (trust it? set CBERS_SRP_GP_URL to "
                              f"it); next query in {max_age_s / 3600:g} h", url))
    if reply.status != 200 or reply.body is None:
        cache.record(reply.status, None, now)
        raise FetchError(_fit(f"\0: HTTP {reply.status}; no elements for NORAD {norad} ({wait})",
                              url))
    if len(reply.body) > _MAX_ANSWER_BYTES:
        cache.record("an answer too large", None, now)
        raise FetchError(_fit(f"\0: HTTP 200 but the answer is larger than "
                              f"{_MAX_ANSWER_BYTES // 2 ** 20} MiB; not one object's OMM ({wait})",
                              url))
    try:
        text = _check_answer(reply.body, norad, url)
    except FetchError:
        cache.record("HTTP 200, not OMM JSON of this object", None, now)
        raise
    path = cache.record(200, text.encode("utf-8"), now)
    return Fetched(text, url, now, False, path)


def fetch_gp(norad_id, *, max_age_s: float = CACHE_MAX_AGE_S, timeout_s: float | None = None,
             now=None) -> Fetched:
    """The current OMM JSON of ``norad_id`` from CelesTrak's GP query, or from the cache when
    it was asked less than ``max_age_s`` ago.  The whole call takes at most ``timeout_s``
    (default ``$CBERS_SRP_FETCH_TIMEOUT_S`` or :data:`FETCH_TIMEOUT_S`).  Raises
    :class:`FetchError` (one line: the status and the URL, or what failed and what to do)
    and ``ValueError`` for a bad number."""
    norad = parse_norad(norad_id)
    url = gp_url(norad)
    deadline = _Deadline(_timeout(timeout_s))
    cache = _Cache(norad, url)
    fd = cache.open_lock()
    try:
        _lock(fd, cache, deadline)
        # The time once the lock is held: a call that waited while another asked must see
        # that answer as already made, not as one from its future.
        now = _now() if now is None else now
        hit = _from_cache(cache, max_age_s, now)
        if hit is not None:
            return hit
        return _query(cache, deadline, now, max_age_s)
    finally:
        os.close(fd)
