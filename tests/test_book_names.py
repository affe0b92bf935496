"""A satellite's name is data in the book too (issue 23 item 1): one fast build for an OMM
whose OBJECT_NAME holds HTML, Markdown, a MyST role, mathtext and a link, as ``make book
TLE=...`` runs it, into a temporary folder.  Every chapter and the introduction show the name
as text; no script, event handler, bold or italic comes from it; the page check added for it
passes on this book and fails on a page with a script injected.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from html.parser import HTMLParser
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "book" / "_ext"))
import page_checks  # noqa: E402

NAME = ("CBERS 4A<script>alert(document.domain)</script><b onmouseover=alert(2)>X</b> "
        "<img src=x onerror=alert(1)> **bold** {raw:html}`<i>r</i>` SAT $\\frac{1}{$ "
        "[a](javascript:alert(3)) =1+2")
PAGES = ["book/intro.html"] + [f"notebooks/{p}.html" for p in (
    "01-frames", "02-orbit", "03-srp-theory", "04-simulation", "05-environment", "06-momentum")]


class _Page(HTMLParser):
    """A page's text (entities undone) and its start tags with their attributes."""

    def __init__(self, html: str):
        super().__init__(convert_charrefs=True)
        self.text: list[str] = []
        self.tags: list[tuple[str, dict]] = []
        self.feed(html)

    def handle_starttag(self, tag, attrs):
        self.tags.append((tag, dict(attrs)))

    def handle_data(self, data):
        self.text.append(data)


@pytest.fixture(scope="module")
def hostile_book(tmp_path_factory):
    out = tmp_path_factory.mktemp("hostile_book")
    omm = json.loads((ROOT / "tests" / "data" / "omm" / "norad512345.json").read_text())
    omm[0]["OBJECT_NAME"] = NAME
    src = out / "hostile.json"
    src.write_text(json.dumps(omm), encoding="utf-8")
    env = dict(os.environ, CBERS_SRP_TLE=str(src), CBERS_SRP_SAT="", CBERS_SRP_NORAD="",
               CBERS_SRP_FAST="1", CBERS_SRP_BOOK_OUT=str(out / "book"), MPLBACKEND="Agg")
    env.pop("CBERS_SRP_GP_ANSWER", None)
    env.pop("CBERS_SRP_FORCE", None)
    proc = subprocess.run([sys.executable, str(ROOT / "book" / "build.py")], cwd=ROOT, env=env,
                          capture_output=True, text=True, timeout=1800)
    assert proc.returncode == 0, proc.stdout[-4000:] + proc.stderr[-4000:]
    return out, out / "book" / "_build" / "html"


def test_every_chapter_shows_the_name_as_text_and_runs_nothing_of_it(hostile_book):
    out, html = hostile_book
    for rel in PAGES:
        raw = (html / rel).read_text(encoding="utf-8")
        page = _Page(raw)
        text = " ".join("".join(page.text).split())
        assert f"Built for {NAME} (NORAD 512345)" in text, rel
        assert "from the OMM (JSON) file hostile.json" in text, rel  # no folder of the disk
        assert str(out) not in raw, rel
        for tag, attrs in page.tags:
            assert not any(k.startswith("on") for k in attrs) or tag == "button", (rel, tag, attrs)
            assert not (tag == "img" and attrs.get("src") == "x"), rel
            assert not (tag == "a" and "javascript" in (attrs.get("href") or "")), rel
        for injected in ("<strong>bold</strong>", "<i>r</i>", "<b onmouseover", "<script>alert"):
            assert injected not in raw, (rel, injected)
    assert page_checks.book_script_problems(html) == []


def test_the_page_check_fails_on_a_script_the_book_did_not_write(hostile_book, tmp_path):
    _, html = hostile_book
    copy = tmp_path / "html"
    shutil.copytree(html, copy)
    page = copy / "notebooks" / "04-simulation.html"
    raw = page.read_text(encoding="utf-8")
    marker = "Built for "
    page.write_text(raw.replace(marker, "<script>alert(1)</script><b onmouseover=alert(2)>X</b>"
                                + marker, 1), encoding="utf-8")
    problems = page_checks.check_book(copy)
    assert any("a <script> the book did not write: 'alert(1)'" in p for p in problems), problems
    assert any("<b onmouseover='alert(2)'>" in p for p in problems), problems
    assert all(p.startswith("notebooks/04-simulation.html") for p in problems
               if "did not write" in p)
