"""Sphinx extension: how the book's pages show what they show.

- The ``{report}`` role marks a value quoted from the report (Ribeiro 2021) as the
  report prints it: ``{report}`97.25 min```.  It is shown with a dotted underline and the
  tooltip "as printed in the report"; the page checks (``page_checks.py``) tell these
  apart from the book's own numbers, which all come from the computation.
- ``cbers.css``: display math scrolls sideways instead of being clipped, wide outputs
  scroll inside their cell, tables made by ``cbers_srp.tables`` are styled.
- Each page loads every script once: Sphinx 7.4 registers an inline script that an
  extension adds after the builder started twice (sphinx-togglebutton's selector,
  sphinx-thebe's settings, whose second ``const THEBE_JS_URL`` throws a SyntaxError), and
  thebe's scripts are left out altogether, since the book does not use thebe.
- No source maps are shipped: the theme's ``*.map`` files go and the
  ``sourceMappingURL`` comments that point at them are taken out.
"""

from __future__ import annotations

import re
from pathlib import Path

from docutils import nodes

STATIC = Path(__file__).resolve().parent / "static"
REPORT_TITLE = "as printed in the report (Ribeiro 2021)"


class report_value(nodes.inline):
    """A value quoted from the report."""


def _visit_html(self, node):
    self.body.append(self.starttag(node, "span", "", CLASS="report-value", title=REPORT_TITLE))


def _depart_html(self, node):
    self.body.append("</span>")


def _visit_other(self, node):
    self.visit_inline(node)


def _depart_other(self, node):
    self.depart_inline(node)


def report_role(name, rawtext, text, lineno, inliner, options=None, content=None):
    if not text.strip():
        msg = inliner.reporter.error("the {report} role needs the value the report prints",
                                     line=lineno)
        return [inliner.problematic(rawtext, rawtext, msg)], [msg]
    return [report_value(rawtext, text)], []


def _scripts_once(app, pagename, templatename, context, doctree):
    files = context.get("script_files")
    if not files:
        return
    seen, keep = set(), []
    for js in files:
        filename = str(getattr(js, "filename", js) or "")
        body = (getattr(js, "attributes", None) or {}).get("body", "")
        if "thebe" in filename.lower() or "THEBE_JS_URL" in body:
            continue                      # thebe is off: none of its scripts
        key = (filename, body)             # the same script at two priorities is still one
        if key in seen:
            continue
        seen.add(key)
        keep.append(js)
    files[:] = keep


def _no_source_maps(app, exc):
    if exc is not None or app.builder.format != "html":
        return
    static = Path(app.outdir) / "_static"
    for p in static.rglob("*.map"):
        p.unlink()
    pattern = re.compile(rb"\n?(?://[#@] sourceMappingURL=[^\n]*|/\*[#@] sourceMappingURL=[^*]*\*/)")
    for p in list(static.rglob("*.js")) + list(static.rglob("*.css")):
        data = p.read_bytes()
        if b"sourceMappingURL" in data:
            p.write_bytes(pattern.sub(b"", data))


def setup(app):
    app.add_node(report_value, html=(_visit_html, _depart_html),
                 latex=(_visit_other, _depart_other), text=(_visit_other, _depart_other),
                 man=(_visit_other, _depart_other), texinfo=(_visit_other, _depart_other))
    app.add_role("report", report_role)
    app.config.html_static_path.append(str(STATIC))
    app.add_css_file("cbers.css")
    app.connect("html-page-context", _scripts_once)
    app.connect("build-finished", _no_source_maps)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
