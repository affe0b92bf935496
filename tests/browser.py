"""A small Chrome DevTools Protocol client for the book's browser test.

It starts Debian's headless Chromium with the network shut (every connection that
is not on this machine goes to a dead proxy, and no host name resolves), talks to
it over one websocket (``websocket-client``), and records every request each page
makes, including those of its workers.  Every wait has a timeout, and
:meth:`Chromium.close` (called by the context manager, in a ``finally``) kills the
whole process group of the browser it started.
"""

from __future__ import annotations

import contextlib
import base64
import itertools
import json
import os
import shutil
import signal
import subprocess
import tempfile
import time
from collections import deque
from pathlib import Path
from urllib.parse import urlsplit

import websocket

CHROMIUM_CANDIDATES = ("chromium", "chromium-browser", "google-chrome")

# As root Chromium needs --no-sandbox; the --disable-* flags stop its own background
# traffic (updates, sync, field trials), which this machine's closed network refuses.
# The proxy and resolver rules make sure that nothing a page asks for can leave the
# machine: <-loopback> sends even loopback through the dead proxy at port 9.
BASE_FLAGS = (
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--no-default-browser-check",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--disable-extensions",
    "--disable-default-apps",
    "--disable-dev-shm-usage",
    "--metrics-recording-only",
    "--mute-audio",
    "--hide-scrollbars",
    "--proxy-server=127.0.0.1:9",
    "--proxy-bypass-list=<-loopback>",
    "--host-resolver-rules=MAP * ~NOTFOUND, EXCLUDE 127.0.0.1",
    "--window-size=1280,900",
    "--remote-debugging-port=0",
    "about:blank",
)

LOOPBACK_HOSTS = {"localhost", "127.0.0.1", "::1", "[::1]"}

# A page is ready when MathJax (if the page has math or loads MathJax) has typeset it and
# every image has loaded: ``await cbersReady(deadline)`` in a script gives ``{problems,
# nmath, nimages}``, each problem what a reader would see (an equation not typeset, a TeX
# error, an undefined macro shown in red, an image not shown).  The browser test and
# ``make pdf`` (book/pdf.py, which prints only a ready page) both start with it.
READY_FUNCTION_JS = r"""
async function cbersReady(deadline) {
  const sleep = ms => new Promise(r => setTimeout(r, ms));
  const out = {problems: [], nmath: 0, nimages: 0};
  const maths = () => document.querySelectorAll('.math');
  const mjScript = document.querySelector('script[src*="mathjax"]');
  if (maths().length || mjScript) {
    while (!(window.MathJax && MathJax.startup && MathJax.startup.promise)) {
      if (Date.now() > deadline) {
        out.problems.push(mjScript ? 'MathJax did not start (is ' + mjScript.src + ' there?)'
                                   : 'the page has math but does not load MathJax');
        break;
      }
      await sleep(25);
    }
    if (window.MathJax && MathJax.startup && MathJax.startup.promise) {
      const timedOut = await Promise.race([
        MathJax.startup.promise.then(() => false,
                                     e => { out.problems.push('MathJax failed: ' + e); return false; }),
        sleep(Math.max(0, deadline - Date.now())).then(() => true)]);
      if (timedOut) out.problems.push('MathJax did not finish typesetting in time');
    }
  }
  const els = [...maths()];
  out.nmath = els.length;
  for (const el of els) {
    if (!el.querySelector('mjx-container'))
      out.problems.push('equation not typeset: ' + el.textContent.trim().slice(0, 120));
  }
  for (const err of document.querySelectorAll('mjx-merror'))
    out.problems.push('MathJax error: '
                      + (err.getAttribute('data-mjx-error') || err.textContent).slice(0, 200));
  // MathJax's noundefined package shows an unknown macro as red text, not as an error.
  for (const el of document.querySelectorAll('mjx-container mjx-mtext[style*="color: red"]')) {
    const math = [...(MathJax.startup.document.math || [])]
      .find(m => m.typesetRoot && m.typesetRoot.contains(el));
    out.problems.push('undefined TeX macro shown in red: '
                      + (math ? math.math : el.textContent).slice(0, 120));
  }
  for (const img of document.images) if (img.loading === 'lazy') img.loading = 'eager';
  while ([...document.images].some(i => !i.complete) && Date.now() < deadline) await sleep(25);
  out.nimages = document.images.length;
  for (const img of document.images) {
    if (!(img.complete && img.naturalWidth > 0))
      out.problems.push('image not shown: ' + (img.getAttribute('src') || img.outerHTML).slice(0, 200)
                        + (img.complete ? '' : ' (still loading)'));
  }
  return out;
}
"""


class BrowserError(RuntimeError):
    """Chromium could not be started, did not answer in time, or a page failed to load."""


def find_chromium() -> str | None:
    """The Chromium executable: $CHROMIUM if set, else the first of CHROMIUM_CANDIDATES on PATH."""
    env = os.environ.get("CHROMIUM")
    if env:
        return env if Path(env).exists() else shutil.which(env)
    for name in CHROMIUM_CANDIDATES:
        found = shutil.which(name)
        if found:
            return found
    return None


def is_remote(url: str) -> bool:
    """True for a URL that would leave the machine: http(s)/ws(s) to a host not on loopback."""
    parts = urlsplit(url)
    if parts.scheme not in ("http", "https", "ws", "wss"):
        return False  # file:, data:, blob:, about:, chrome: stay on the machine
    host = (parts.hostname or "").lower()
    return not (host in LOOPBACK_HOSTS or host.startswith("127."))


class Chromium:
    """One headless Chromium with one page, driven through the DevTools Protocol.

    ``requests`` lists every request sent since the last :meth:`open` (dicts with
    ``url``, ``type`` and ``session``), ``failed`` the ones that failed
    (``url``, ``error``), ``exceptions`` uncaught JavaScript errors.
    """

    def __init__(self, executable: str, *, start_timeout: float = 30.0,
                 command_timeout: float = 20.0):
        self.executable = executable
        self.command_timeout = command_timeout
        self._ids = itertools.count(1)
        self._responses: dict[int, dict] = {}
        self._events: deque[dict] = deque()
        self._request_urls: dict[str, str] = {}
        self.requests: list[dict] = []
        self.failed: list[dict] = []
        self.exceptions: list[str] = []
        self.proc: subprocess.Popen | None = None
        self.ws: websocket.WebSocket | None = None
        self.session: str | None = None
        self.profile = tempfile.mkdtemp(prefix="cbers-srp-chromium-")
        self._log_path = Path(self.profile) / "chromium-stderr.log"
        try:
            self._start(start_timeout)
        except BaseException:
            self.close()
            raise

    # -- process and connection -------------------------------------------------

    def _start(self, timeout: float) -> None:
        cmd = [self.executable, f"--user-data-dir={self.profile}", *BASE_FLAGS]
        with open(self._log_path, "wb") as log:
            self.proc = subprocess.Popen(cmd, stdin=subprocess.DEVNULL, stdout=log,
                                         stderr=subprocess.STDOUT, start_new_session=True)
        port_file = Path(self.profile) / "DevToolsActivePort"
        deadline = time.monotonic() + timeout
        while True:
            if self.proc.poll() is not None:
                raise BrowserError(f"Chromium exited with code {self.proc.returncode} at start:"
                                   f"\n{self.log_tail()}")
            if port_file.is_file():
                lines = port_file.read_text().split()
                if len(lines) >= 2:
                    port, path = lines[0], lines[1]
                    break
            if time.monotonic() > deadline:
                raise BrowserError(f"Chromium did not write {port_file} within {timeout:.0f} s:"
                                   f"\n{self.log_tail()}")
            time.sleep(0.05)
        # No proxy for the DevTools socket itself (it is on loopback).
        self.ws = websocket.create_connection(f"ws://127.0.0.1:{port}{path}", timeout=timeout,
                                              suppress_origin=True, http_no_proxy=["127.0.0.1"])
        target = self.call("Target.createTarget", {"url": "about:blank"})["targetId"]
        self.session = self.call("Target.attachToTarget",
                                 {"targetId": target, "flatten": True})["sessionId"]
        for method in ("Page.enable", "Network.enable", "Runtime.enable"):
            self.call(method, session=self.session)
        self.call("Network.setCacheDisabled", {"cacheDisabled": True}, session=self.session)
        self.call("Emulation.setDeviceMetricsOverride",
                  {"width": 1280, "height": 900, "deviceScaleFactor": 1, "mobile": False},
                  session=self.session)
        # Workers and out-of-process frames are targets of their own: attach to them
        # too, so that their requests are recorded as well.
        self.call("Target.setAutoAttach", {"autoAttach": True, "waitForDebuggerOnStart": False,
                                           "flatten": True}, session=self.session)

    def log_tail(self, n: int = 20) -> str:
        try:
            lines = self._log_path.read_text(errors="replace").splitlines()
        except OSError:
            return "(no Chromium log)"
        return "\n".join(lines[-n:]) or "(Chromium printed nothing)"

    def close(self) -> None:
        if self.ws is not None:
            with contextlib.suppress(Exception):
                self.ws.close()
            self.ws = None
        if self.proc is not None and self.proc.poll() is None:
            # Chromium's helpers share the process group made for it by start_new_session.
            for sig in (signal.SIGTERM, signal.SIGKILL):
                try:
                    os.killpg(self.proc.pid, sig)
                except ProcessLookupError:
                    break
                try:
                    self.proc.wait(timeout=5)
                    break
                except subprocess.TimeoutExpired:
                    continue
        if self.proc is not None:
            with contextlib.suppress(ProcessLookupError, PermissionError):
                os.killpg(self.proc.pid, signal.SIGKILL)  # helpers left behind, if any
        shutil.rmtree(self.profile, ignore_errors=True)

    def __enter__(self) -> Chromium:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    # -- protocol -----------------------------------------------------------------

    def _send(self, method: str, params: dict | None, session: str | None) -> int:
        msg_id = next(self._ids)
        msg = {"id": msg_id, "method": method, "params": params or {}}
        if session:
            msg["sessionId"] = session
        self.ws.send(json.dumps(msg))
        return msg_id

    def _receive(self, deadline: float, what: str) -> None:
        remaining = deadline - time.monotonic()
        if remaining <= 0:
            raise BrowserError(f"timed out waiting for {what}")
        if self.proc is not None and self.proc.poll() is not None:
            raise BrowserError(f"Chromium died (code {self.proc.returncode}) while waiting for "
                               f"{what}:\n{self.log_tail()}")
        self.ws.settimeout(min(remaining, 1.0))
        try:
            raw = self.ws.recv()
        except websocket.WebSocketTimeoutException:
            return
        except (websocket.WebSocketConnectionClosedException, OSError) as exc:
            raise BrowserError(f"lost the DevTools connection while waiting for {what}: {exc}"
                               f"\n{self.log_tail()}") from exc
        msg = json.loads(raw)
        if "id" in msg:
            self._responses[msg["id"]] = msg
        else:
            self._record(msg)
            self._events.append(msg)

    def _record(self, msg: dict) -> None:
        method, params = msg.get("method"), msg.get("params", {})
        if method == "Network.requestWillBeSent":
            url = params["request"]["url"]
            self._request_urls[params["requestId"]] = url
            self.requests.append({"url": url, "type": params.get("type", ""),
                                  "session": msg.get("sessionId")})
        elif method == "Network.loadingFailed":
            url = self._request_urls.get(params["requestId"], "?")
            self.failed.append({"url": url, "error": params.get("errorText", ""),
                                "blocked": params.get("blockedReason", ""),
                                "type": params.get("type", "")})
        elif method == "Runtime.exceptionThrown":
            details = params.get("exceptionDetails", {})
            text = (details.get("exception", {}).get("description")
                    or details.get("text", "uncaught exception"))
            self.exceptions.append(f"{text} ({details.get('url', '')}:{details.get('lineNumber', '')})")
        elif method == "Target.attachedToTarget":
            child = params["sessionId"]
            # Fire and forget: the answers are never waited for.
            for m in ("Network.enable", "Runtime.runIfWaitingForDebugger"):
                with contextlib.suppress(Exception):
                    self._send(m, None, child)

    def call(self, method: str, params: dict | None = None, *, session: str | None = None,
             timeout: float | None = None) -> dict:
        """Send one command and return its result; BrowserError on a protocol error or timeout."""
        msg_id = self._send(method, params, session)
        deadline = time.monotonic() + (timeout or self.command_timeout)
        while msg_id not in self._responses:
            self._receive(deadline, f"the answer to {method}")
        msg = self._responses.pop(msg_id)
        if "error" in msg:
            raise BrowserError(f"{method} failed: {msg['error']}")
        return msg.get("result", {})

    def wait_event(self, method: str, timeout: float) -> dict:
        """The next event named ``method`` on the page (buffered ones first)."""
        deadline = time.monotonic() + timeout
        while True:
            while self._events:
                ev = self._events.popleft()
                if ev.get("method") == method and ev.get("sessionId") == self.session:
                    return ev.get("params", {})
            self._receive(deadline, f"the event {method}")

    # -- pages -----------------------------------------------------------------

    def open(self, url: str, timeout: float = 20.0) -> None:
        """Load ``url`` and wait for its load event (and that of a meta-refresh target)."""
        self.requests, self.failed, self.exceptions = [], [], []
        self._events.clear()
        result = self.call("Page.navigate", {"url": url}, session=self.session, timeout=timeout)
        if result.get("errorText"):
            raise BrowserError(f"could not open {url}: {result['errorText']}")
        deadline = time.monotonic() + timeout
        self.wait_event("Page.loadEventFired", timeout)
        # The book's index.html is only a <meta http-equiv="Refresh"> to the root page:
        # wait until the page it leads to has loaded in turn.
        probe = ('document.readyState === "complete" && '
                 '!document.querySelector(\'meta[http-equiv="Refresh" i]\')')
        while True:
            try:
                if self.evaluate(probe, timeout=max(0.5, deadline - time.monotonic())):
                    return
            except BrowserError:
                pass  # the old document went away between two probes
            if time.monotonic() > deadline:
                raise BrowserError(f"{url} did not finish loading within {timeout:.0f} s "
                                   f"(now at {self.evaluate('location.href')})")
            time.sleep(0.05)

    def evaluate(self, expression: str, timeout: float = 20.0):
        """Evaluate JavaScript in the page (awaiting a promise) and return its value."""
        result = self.call("Runtime.evaluate",
                           {"expression": expression, "returnByValue": True,
                            "awaitPromise": True, "userGesture": False},
                           session=self.session, timeout=timeout)
        if "exceptionDetails" in result:
            details = result["exceptionDetails"]
            text = details.get("exception", {}).get("description") or details.get("text")
            raise BrowserError(f"JavaScript failed in the page: {text}")
        return result.get("result", {}).get("value")

    def screenshot(self, path: Path, timeout: float = 20.0) -> Path:
        """Save a PNG of what the window shows (1280 x 900 CSS px) to ``path``."""
        data = self.call("Page.captureScreenshot",
                         {"format": "png", "captureBeyondViewport": False},
                         session=self.session, timeout=timeout)["data"]
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_bytes(base64.b64decode(data))
        return path

    def click(self, x: float, y: float, timeout: float = 20.0) -> None:
        """A left click at (x, y) CSS px of the window, as a reader's mouse gives it."""
        for kind in ("mouseMoved", "mousePressed", "mouseReleased"):
            params = {"type": kind, "x": x, "y": y, "button": "left" if kind != "mouseMoved" else "none",
                      "clickCount": 1 if kind != "mouseMoved" else 0}
            self.call("Input.dispatchMouseEvent", params, session=self.session, timeout=timeout)
