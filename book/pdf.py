"""Build the printed edition: the whole book as one PDF, offline.

``make pdf [TLE=path] [SAT=name|NORAD]`` calls this.  Three steps:

1. The HTML book is brought up to date for these inputs, exactly as ``make book`` does it
   (``book/build.py``: the TLE checked first, every page built again when an input
   changed, the page checks): the printed edition is of a book that passed them.  If the
   PDF in place was printed from a book with the same inputs, nothing more is done (the
   digest of the inputs is written beside the PDF; ``CBERS_SRP_FORCE=1`` builds both again).
2. Jupyter Book's single-page HTML builder (``--builder singlehtml``) writes every chapter,
   the errata page and the bibliography into one page, ``_build/singlehtml/``, executing
   the notebooks as ``make book`` does (the same command, config and kernel environment,
   warnings are errors), and the page is copied to ``_build/singlehtml/print.html``.
   The interactive figures show their still pictures there (plotly.js is not loaded).
3. Debian's headless Chromium (the one the browser test drives, ``tests/browser.py``)
   opens that page from ``file://`` with the network shut, waits until MathJax has
   typeset every equation and every image has loaded, refuses to go on if one has not,
   and prints it with the DevTools command ``Page.printToPDF`` (A4, page numbers in the
   footer) to ``_build/pdf/cbers-srp.pdf``.

Nothing is downloaded: MathJax and the theme come from the build, the fonts from Debian
(``fonts-dejavu-core``).  ``CBERS_SRP_BOOK_OUT`` moves ``_build`` as for ``make book``.
The PDF is written under a temporary name and renamed when complete; a new HTML book
(``make book`` with other inputs) replaces ``_build`` whole, so no PDF of other inputs
outlives it.  Like ``make book``, ``make pdf`` holds the build folder's lock (a second build
at once refuses with one line naming the holder's pid), builds the single page in a staging
folder of its own, and ends every process it started on SIGINT, SIGTERM or SIGHUP.
"""

from __future__ import annotations

import base64
import json
import os
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "book"))
import build  # noqa: E402  (book/build.py: the HTML book, its inputs and the jupyter-book call)

PDF_NAME = "cbers-srp.pdf"
PRINT_PAGE = "print.html"
PRINT_TIMEOUT_S = 600.0
READY_TIMEOUT_S = 120.0

FOOTER = ('<div style="width:100%; font-size:8px; color:#555; text-align:center;">'
          '<span class="title"></span> &middot; <span class="pageNumber"></span> / '
          '<span class="totalPages"></span></div>')


def out_dir() -> Path:
    return build.output_folder()


def pdf_path() -> Path:
    """Where ``make pdf`` writes the PDF."""
    return out_dir() / "_build" / "pdf" / PDF_NAME


def build_single_page(built_for: str) -> Path:
    """Run Jupyter Book's singlehtml builder in a staging folder of its own
    (``build.new_staging``), then put its ``singlehtml`` in ``_build``; the page to print,
    or SystemExit on failure (``_build`` is then as it was)."""
    print(f"Building the printed edition for {built_for}", flush=True)
    stage = build.new_staging(out_dir())
    try:
        code = build.jupyter_book(stage, builder="singlehtml")
        if code != 0:
            raise SystemExit(code)
        import yaml

        root = yaml.safe_load((ROOT / "book" / "_toc.yml").read_text())["root"]
        single = stage / "_build" / "singlehtml"
        written = single / f"{root}.html"
        if not written.is_file():
            print(f"make pdf: the singlehtml build wrote no {written.relative_to(stage)}",
                  file=sys.stderr)
            raise SystemExit(1)
        # Sphinx writes the root page in its own folder (book/) but with links relative to
        # the build's top (_static/, _images/): it is read from there.
        (single / PRINT_PAGE).write_bytes(written.read_bytes())
        build.put_in_place(single, out_dir() / "_build" / "singlehtml")
    finally:
        build.drop_staging(stage)
    return print_page()


def print_page() -> Path:
    """The single page that is printed (``_build/singlehtml/print.html``)."""
    return out_dir() / "_build" / "singlehtml" / PRINT_PAGE


def print_to_pdf(page: Path, pdf: Path) -> dict:
    """Print ``page`` to ``pdf`` with headless Chromium once MathJax and the images are ready;
    returns what was waited for (``nmath``, ``nimages``).  RuntimeError if anything is not."""
    sys.path.insert(0, str(ROOT / "tests"))
    from browser import READY_FUNCTION_JS, Chromium, find_chromium, is_remote

    # Ready (browser.READY_FUNCTION_JS: every equation typeset, every image loaded), then
    # the fonts.
    ready_js = READY_FUNCTION_JS + """
(async () => {
  const out = await cbersReady(Date.now() + %(timeout_ms)d);
  await document.fonts.ready;
  return out;
})()
"""

    exe = find_chromium()
    if exe is None:
        raise RuntimeError("Chromium is not installed: make pdf prints with Debian's "
                           "headless Chromium (apt-get install chromium; .ci/run does this)")
    with Chromium(exe, command_timeout=60.0) as browser:
        browser.open(page.as_uri(), timeout=READY_TIMEOUT_S)
        ready = browser.evaluate(ready_js % {"timeout_ms": int(READY_TIMEOUT_S * 1000)},
                                 timeout=READY_TIMEOUT_S + 30)
        remote = [r["url"] for r in browser.requests if is_remote(r["url"])]
        problems = ready["problems"] + [f"asks the network for {u}" for u in remote]
        if problems:
            raise RuntimeError("the page is not ready to print:\n  - " + "\n  - ".join(problems[:40]))
        result = browser.call("Page.printToPDF", {
            "paperWidth": 8.27, "paperHeight": 11.69,          # A4, inches
            "marginTop": 0.6, "marginBottom": 0.7, "marginLeft": 0.6, "marginRight": 0.6,
            "printBackground": True, "displayHeaderFooter": True,
            "headerTemplate": "<span></span>", "footerTemplate": FOOTER,
            "transferMode": "ReturnAsStream"}, session=browser.session, timeout=PRINT_TIMEOUT_S)
        chunks = []
        while True:
            part = browser.call("IO.read", {"handle": result["stream"], "size": 1 << 20},
                                session=browser.session, timeout=60.0)
            chunks.append(base64.b64decode(part["data"]) if part.get("base64Encoded")
                          else part["data"].encode("latin-1"))
            if part.get("eof"):
                break
        browser.call("IO.close", {"handle": result["stream"]}, session=browser.session)
    data = b"".join(chunks)
    if not data.startswith(b"%PDF"):
        raise RuntimeError("Chromium's printToPDF did not return a PDF")
    pdf.parent.mkdir(parents=True, exist_ok=True)
    tmp = pdf.with_name(f".{pdf.name}.{os.getpid()}.tmp")
    tmp.write_bytes(data)
    os.replace(tmp, pdf)
    return ready


def main() -> int:
    out = out_dir()
    try:
        with build.stopped_by_signals("make pdf"), build.build_lock(out, "make pdf"):
            return make_pdf(out)
    except build.BuildBusy as exc:
        print(exc, file=sys.stderr)
        return build.EXIT_BUSY


def make_pdf(out: Path) -> int:
    """The PDF of the book for the current inputs; the caller holds the folder's lock."""
    code = build.build_book(out)    # the HTML book for these inputs, current and checked
    if code != 0:
        print("\nmake pdf: no printed edition without a book that builds (above).", file=sys.stderr)
        return code
    book = build.read_stamp(out / "_build" / "html") or {}
    printed = build.read_stamp(pdf_path().parent)
    if printed and printed.get("digest") == book.get("digest") and pdf_path().is_file() \
            and print_page().is_file() and not build.forced():
        print(f"The printed edition {pdf_path()} is current: printed from the book for "
              f"{book.get('built_for')} (CBERS_SRP_FORCE=1 builds both again).")
        return 0
    for stale in (pdf_path(), pdf_path().parent / build.STAMP):   # printed from other inputs
        stale.unlink(missing_ok=True)
    t0 = time.monotonic()
    page = build_single_page(book.get("built_for", "these inputs"))
    t1 = time.monotonic()
    try:
        ready = print_to_pdf(page, pdf_path())
    except RuntimeError as exc:
        print(f"\nmake pdf: {exc}", file=sys.stderr)
        return 1
    stamp = {"digest": book.get("digest"), "built_for": book.get("built_for")}
    (pdf_path().parent / build.STAMP).write_text(json.dumps(stamp, indent=1, sort_keys=True))
    t2 = time.monotonic()
    size_mb = pdf_path().stat().st_size / 1e6
    print(f"\nThe printed edition: {pdf_path()} ({size_mb:.1f} MB; {ready['nmath']} equations, "
          f"{ready['nimages']} images). singlehtml build {t1 - t0:.0f} s, printing {t2 - t1:.0f} s.")
    return 0


if __name__ == "__main__":
    sys.exit(main())
