"""Text from the elements (names, designators, file names) shown as text, whatever it holds.

A satellite's name is data: ``CBERS 4A<script>...</script>``, ``**bold**``, ``{raw:html}`x```,
``SAT $\\frac{1}{$``, ``=HYPERLINK(...)`` or an ANSI escape are all names someone can put in an
OMM's ``OBJECT_NAME`` or a TLE's name line (issue 23).  Each medium a name reaches has its own
markup, so each has its own escape, applied where the name enters it:

- :func:`terminal_text`: control characters (C0, DEL, C1, line and paragraph separators,
  bidirectional overrides) shown as ``\\x1b``-style escapes, so a message stays one line and
  a name cannot move the cursor, recolour the terminal or reorder what follows;
- :func:`myst_text`: MyST Markdown inline text (the book's pages): every ASCII punctuation
  character backslash-escaped (CommonMark 6.1: any ASCII punctuation may be), so no
  emphasis, link, role, math, HTML or block markup is parsed from it;
- :func:`mpl_text`: a matplotlib text (titles, labels, legends): controls as above, ``$``
  escaped as ``\\$``,
  so no mathtext is parsed from it (matplotlib's ``Text._preprocess_math`` shows ``\\$`` as
  ``$`` in plain text);
- :func:`csv_cell`: a CSV text cell: a leading ``=``, ``+``, ``-``, ``@``, tab or carriage
  return prefixed with a single quote, as OWASP's "CSV Injection" page advises, so that a
  spreadsheet does not read the cell as a formula.

The PDF is printed from the HTML book by Chromium (``book/pdf.py``), not typeset with LaTeX,
so the HTML escaping of :func:`myst_text` covers it too.
"""

from __future__ import annotations

import re
import string

__all__ = ["terminal_text", "myst_text", "mpl_text", "csv_cell", "CSV_FORMULA_PREFIXES"]

# C0 controls, DEL, C1 controls, U+2028/2029 (line breaks to some terminals and to
# JavaScript), and the bidirectional controls of "Trojan Source" (CVE-2021-42574).
_CONTROL = re.compile("[\x00-\x1f\x7f-\x9f\u2028\u2029\u061c\u200e\u200f"
                      "\u202a-\u202e\u2066-\u2069]")
_PUNCTUATION = re.compile("([" + re.escape(string.punctuation) + "])")

CSV_FORMULA_PREFIXES = ("=", "+", "-", "@", "\t", "\r")
"""The first characters that make a spreadsheet read a cell as a formula (OWASP, "CSV
Injection")."""


def _escaped(m: re.Match) -> str:
    c = ord(m.group(0))
    return f"\\x{c:02x}" if c < 0x100 else f"\\u{c:04x}"


def terminal_text(text) -> str:
    """``text`` (any object: ``str()`` of it) with every control character shown as an
    escape (``\\x1b``, ``\\n``'s ``\\x0a``, ``\\u202e``), printable text unchanged."""
    return _CONTROL.sub(_escaped, str(text))


def myst_text(text) -> str:
    """``text`` as MyST Markdown inline text that renders as exactly ``text``: controls
    shown as by :func:`terminal_text` (a newline would end the paragraph), then every ASCII
    punctuation character backslash-escaped (``<`` reads ``\\<``, so the page holds
    ``&lt;``; ``*``, ``_``, `````, ``{``, ``$``, ``[``, ``&``, ``#``, ``|`` likewise)."""
    return _PUNCTUATION.sub(r"\\\1", terminal_text(text))


def mpl_text(text) -> str:
    """``text`` for a matplotlib title, label or legend entry, shown as written: every
    ``$`` escaped, so matplotlib parses no mathtext from it (``SAT $\\frac{1}{$`` neither
    raises nor renders as math) and a name with ``$`` keeps its dollars; controls shown as
    by :func:`terminal_text` (no font has a glyph for them)."""
    return terminal_text(text).replace("$", "\\$")


def csv_cell(text):
    """A CSV text cell from input, neutralised as OWASP advises: a cell starting with ``=``,
    ``+``, ``-``, ``@``, a tab or a carriage return gets a leading ``'``.  Anything that is
    not a string (a number) is returned as it is."""
    if isinstance(text, str) and text.startswith(CSV_FORMULA_PREFIXES):
        return "'" + text
    return text
