"""A small HTTP server on 127.0.0.1 that answers like CelesTrak's GP query, from recorded files,
and misbehaves on request.

``GpServer()`` serves ``tests/data/gp``: ``<base>/gp.php?CATNR=N&FORMAT=json`` answers
``CATNR-N.json`` (or ``No GP data found``).  The first part of the path chooses a behaviour,
so that one server plays every case:

* ``/ok/...`` normal; ``/status/503/...`` that HTTP status; ``/empty/...`` an empty 200;
  ``/html/...`` a 200 web page; ``/several/...`` a 200 holding the records of 512345 and of
  44883 (whatever is asked); ``/deep/...`` a 200 of JSON lists nested 200,000 deep;
  ``/hostile/<n>/...`` 44883's record named :data:`HOSTILE_NAMES` [n] (markup and a formula;
  an ANSI escape and a bell);
* ``/redirect/...`` a 302 to the same query on another host name (``localhost``);
  ``/loop/...`` a 302 to itself;
* ``/raw/<kind>/...`` the bytes of :data:`RAW` [kind] as the whole reply, then the connection
  closed: not HTTP, a bad status line, 101 headers, a 100 KB header, a broken chunk, a body
  shorter than its Content-Length;
* ``/reset/...`` the connection reset (RST) without an answer; ``/close/...`` closed without
  an answer; ``/silent/...`` never answered (held until the client leaves);
  ``/drip/...`` a valid answer sent one byte every 0.25 s.

``hits`` counts the requests.  No outside network: the tests point ``CBERS_SRP_GP_URL`` at
``server.url("ok")``.
"""

from __future__ import annotations

import contextlib
import http.server
import json
import socket
import ssl
import struct
import threading
import time
import urllib.parse
from collections import Counter
from pathlib import Path

DATA = Path(__file__).resolve().parent / "data" / "gp"

_OK = b"HTTP/1.1 200 OK\r\nContent-Type: application/json\r\n"
RAW = {
    "nothttp": b"SSH-2.0-OpenSSH_9.6\r\n",
    "badstatus": b"HTTP/1.1 OK fine\r\n\r\n",
    "headers": _OK + b"".join(b"X-H%d: %d\r\n" % (i, i) for i in range(101)) + b"\r\n[]",
    "bigheader": _OK + b"X-Big: " + b"a" * 100_000 + b"\r\n\r\n[]",
    "chunk": _OK + b"Transfer-Encoding: chunked\r\n\r\nzz\r\n[]\r\n0\r\n\r\n",
    "short": _OK + b"Content-Length: 1000\r\n\r\n[{\"OBJECT",
}
"""The raw replies of ``/raw/<kind>/``."""


class _Handler(http.server.BaseHTTPRequestHandler):
    def log_message(self, *args):  # quiet
        pass

    def do_GET(self):  # noqa: N802 - the http.server name
        self.server.hits[self.path] += 1
        parts = urllib.parse.urlsplit(self.path)
        mode, *rest = parts.path.strip("/").split("/")
        query = urllib.parse.parse_qs(parts.query)
        catnr = (query.get("CATNR") or [""])[0]
        if mode in _MISBEHAVIOURS:
            return _MISBEHAVIOURS[mode](self, rest)
        if mode == "status":
            return self._send(int(rest[0]), b"Service Unavailable\n", "text/plain")
        if mode == "empty":
            return self._send(200, b"", "application/json")
        if mode == "html":
            return self._send(200, b"<html><body>maintenance</body></html>\n", "text/html")
        if mode == "several":
            return self._send(200, several(), "application/json")
        if mode == "hostile":
            return self._send(200, hostile(int(rest[0])), "application/json")
        if mode == "deep":  # JSON nested deeper than Python's stack
            return self._send(200, b"[" * 200_000 + b"]" * 200_000, "application/json")
        answer = DATA / f"CATNR-{catnr}.json"
        if answer.is_file() and query.get("FORMAT") == ["json"]:
            return self._send(200, answer.read_bytes(), "application/json")
        return self._send(200, (DATA / "no-data.txt").read_bytes(), "text/plain")

    def _send(self, status, body, ctype, extra=()):
        self.send_response(status)
        self.send_header("Content-Type", ctype)
        self.send_header("Content-Length", str(len(body)))
        for name, value in extra:
            self.send_header(name, value)
        self.end_headers()
        self.wfile.write(body)

    def _redirect(self, rest):
        port = self.server.server_address[1]
        host = "localhost" if self.path.startswith("/redirect/") else "127.0.0.1"
        self._send(302, b"moved\n", "text/plain", [("Location", f"http://{host}:{port}{self.path}")])

    def _raw(self, rest):
        self.wfile.write(RAW[rest[0]])

    def _reset(self, rest):
        self.connection.setsockopt(socket.SOL_SOCKET, socket.SO_LINGER, struct.pack("ii", 1, 0))
        self.connection.close()

    def _close(self, rest):
        self.connection.shutdown(socket.SHUT_RDWR)

    def _silent(self, rest):
        self.connection.settimeout(60)
        with contextlib.suppress(OSError):
            self.connection.recv(1)  # returns when the client gives up

    def _drip(self, rest):
        body = (DATA / "CATNR-44883.json").read_bytes()
        reply = _OK + b"Content-Length: %d\r\n\r\n" % len(body) + body
        try:
            for i in range(len(reply)):
                self.wfile.write(reply[i:i + 1])
                time.sleep(0.25)
        except OSError:  # the client cut it off
            pass


_MISBEHAVIOURS = {"redirect": _Handler._redirect, "loop": _Handler._redirect,
                  "raw": _Handler._raw, "reset": _Handler._reset, "close": _Handler._close,
                  "silent": _Handler._silent, "drip": _Handler._drip}


HOSTILE_NAMES = ('=HYPERLINK("x")<script>alert(1)</script> $\\frac{1}{$',
                 "CBERS 4A\x1b[2J\x07")
"""OBJECT_NAMEs: markup, a formula and mathtext; one that clears a terminal and rings its bell."""


def hostile(n: int) -> bytes:
    """44883's answer with OBJECT_NAME :data:`HOSTILE_NAMES` [n]."""
    (record,) = json.loads((DATA / "CATNR-44883.json").read_text())
    return json.dumps([{**record, "OBJECT_NAME": HOSTILE_NAMES[n]}]).encode()


def several() -> bytes:
    """A GP answer holding two objects: 512345, then 44883."""
    records = [json.loads((DATA / f"CATNR-{n}.json").read_text())[0] for n in (512345, 44883)]
    return json.dumps(records, indent=4).encode()


class _Server(http.server.ThreadingHTTPServer):
    def handle_error(self, request, client_address):  # a reset connection is the point
        pass


class GpServer:
    """Start with ``with GpServer() as s:``; ``s.url(mode)`` is a base URL for CBERS_SRP_GP_URL.
    ``GpServer(tls=True)`` answers https with ``data/gp/loopback-tls.crt``, a self-signed
    certificate for 127.0.0.1 (trusted only where ``SSL_CERT_FILE`` names it)."""

    def __init__(self, tls: bool = False):
        self.tls = tls

    def __enter__(self):
        self.httpd = _Server(("127.0.0.1", 0), _Handler)
        if self.tls:
            ctx = ssl.SSLContext(ssl.PROTOCOL_TLS_SERVER)
            ctx.load_cert_chain(DATA / "loopback-tls.crt", DATA / "loopback-tls.key")
            self.httpd.socket = ctx.wrap_socket(self.httpd.socket, server_side=True)
        self.httpd.hits = Counter()
        self.thread = threading.Thread(target=self.httpd.serve_forever, daemon=True)
        self.thread.start()
        return self

    def __exit__(self, *exc):
        self.httpd.shutdown()
        self.httpd.server_close()
        self.thread.join(5)

    @property
    def hits(self) -> Counter:
        return self.httpd.hits

    def url(self, mode: str = "ok") -> str:
        scheme = "https" if self.tls else "http"
        return f"{scheme}://127.0.0.1:{self.httpd.server_address[1]}/{mode}/NORAD/elements/gp.php"
