"""Names are data (issue 23 item 1): cbers_srp.textsafe shows any text literally in MyST
Markdown (checked with MyST's own parser), in matplotlib (checked against matplotlib with
mathtext off), in a CSV cell (OWASP's formula prefixes) and on a terminal."""

from __future__ import annotations

import html

import matplotlib
import pytest

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from cbers_srp import prose  # noqa: E402
from cbers_srp.textsafe import csv_cell, mpl_text, myst_text, terminal_text  # noqa: E402

HOSTILE_NAMES = [
    "CBERS 4A<script>alert(document.domain)</script><b onmouseover=alert(2)>X</b>",
    "<img src=x onerror=alert(1)>", "**bold**", "_under_", "{raw:html}`<i>x</i>`", "$x$",
    "$$x$$", "SAT $\\frac{1}{$", "SAT $\\href{x}{y}$", "`code`", "[a](javascript:x)",
    "<https://example.com>", "1. listed", "# heading", "> quoted", "- item", "| a | b |",
    "&lt;not a tag&gt; &amp;", "back\\slash\\", "tab\there", "~~struck~~", "![i](x.png)",
    "{glue:text}`key`", "name\x1b[31mred", "line\nbreak", ":::{note}", "a\\$b$",
]


@pytest.fixture(scope="module")
def myst():
    from markdown_it.renderer import RendererHTML
    from myst_parser.config.main import MdParserConfig
    from myst_parser.parsers.mdit import create_md_parser

    # The book's MyST extensions (book/_config.yml) that read inline text.
    config = MdParserConfig(enable_extensions={"dollarmath", "amsmath", "colon_fence",
                                               "deflist", "substitution"})
    return create_md_parser(config, RendererHTML)


@pytest.mark.parametrize("name", HOSTILE_NAMES)
def test_a_name_in_myst_renders_as_exactly_its_text(myst, name):
    for before, after in (("", ""), ("Built for ", "."), ("The ", " orbit")):
        got = myst.render(before + myst_text(name) + after)
        want = f"<p>{html.escape(before + terminal_text(name) + after, quote=False)}</p>\n"
        assert got == want


def test_prose_offers_the_same_function():
    assert prose.myst_text is myst_text


@pytest.mark.parametrize("name", HOSTILE_NAMES)
def test_a_name_in_a_figure_title_is_drawn_as_written(name):
    """No mathtext error, and the title takes the room of the name drawn with mathtext off."""
    fig, (a, b) = plt.subplots(1, 2)
    try:
        a.set_title(mpl_text(name))
        b.set_title(terminal_text(name), parse_math=False)
        fig.canvas.draw()
        ra = fig.canvas.get_renderer()
        wa = a.title.get_window_extent(ra).width
        wb = b.title.get_window_extent(ra).width
        assert wa == pytest.approx(wb, abs=0.5)  # pixels
    finally:
        plt.close(fig)


@pytest.mark.parametrize("cell, want", [
    ("=HYPERLINK(\"http://x\")", "'=HYPERLINK(\"http://x\")"), ("+1", "'+1"), ("-1+2", "'-1+2"),
    ("@SUM(A1)", "'@SUM(A1)"), ("\tx", "'\tx"), ("\rx", "'\rx"), ("CBERS 4A", "CBERS 4A"),
    ("a=b", "a=b"), ("", ""), (-1.5, -1.5),
])
def test_a_csv_cell_from_input_is_never_a_formula(cell, want):
    assert csv_cell(cell) == want


@pytest.mark.parametrize("text, want", [
    ("a\x1b[2Jb", "a\\x1b[2Jb"), ("a\nb\rc", "a\\x0ab\\x0dc"), ("\x7f\x85\x9b", "\\x7f\\x85\\x9b"),
    ("abc\u202edcb", "abc\\u202edcb"), ("a\u2028b", "a\\u2028b"), ("CBERS-4A é 中", "CBERS-4A é 中"),
])
def test_terminal_text_shows_controls_as_escapes(text, want):
    assert terminal_text(text) == want
