"""Tables for the book's pages: units in the headers, numbers rounded for reading.

A chapter shows a table by building a :class:`Table` with :func:`columns_table` (one row
per item, one column per quantity) or :func:`quantities_table` (one row per quantity,
its unit in the row's label).  Every numeric column has a unit, or is declared
dimensionless with ``unit=""``; every value is formatted by :mod:`cbers_srp.prose`
(significant figures, ``4.64 × 10⁻⁴``, UTC times to the second); a NaN, NaT or ``None``
raises ``ValueError`` naming its row and column unless the column says what to show
instead (``missing="outside the span"``).  Labels that read like code
(``perigee_radius_km``) are refused.

The HTML is a ``<table class="cbers-table">``: numeric cells carry ``class="num"``
(right-aligned) and dimensionless numeric columns ``data-dimensionless`` on their
header, which is what the book's page checks read.
"""

from __future__ import annotations

import html
import math
import re
from dataclasses import dataclass
from typing import Any
from collections.abc import Callable, Iterable, Sequence

import numpy as np

from . import prose

__all__ = ["Column", "Table", "columns_table", "quantities_table", "eclipses_table", "IDENTIFIER"]

# A label that reads like code: lower_case_with_underscores.
IDENTIFIER = re.compile(r"^[a-z][a-z0-9]*(_[a-z0-9]+)+$")


@dataclass(frozen=True)
class Column:
    """One column of a :func:`columns_table`.

    ``key``: the column of the data; ``label``: its header; ``unit``: shown in brackets
    after the label (``"km"`` gives ``max |Δr| [km]``), ``""`` for a dimensionless number,
    ``None`` for text; ``fmt``: significant figures (int) or a function of the value
    returning its text (e.g. ``prose.utc``, ``lambda x: prose.fixed(x, 2)``);
    ``missing``: the text for a missing value (NaN, NaT, None), which is refused without it.
    """

    key: Any
    label: str
    unit: str | None = ""
    fmt: int | Callable[[Any], str] = 3
    missing: str | None = None

    @property
    def header(self) -> str:
        return f"{self.label} [{self.unit}]" if self.unit else self.label


_NUMBER = re.compile(r"^[\u2212-]?\d[\d,]*(\.\d+)?( × 10[⁻⁰¹²³⁴⁵⁶⁷⁸⁹]+)?( .*)?$")


def _looks_numeric(text: str) -> bool:
    """A cell that starts with a number (``43.6``, ``1.89 × 10⁻⁴``, ``33.9 min``) and is
    not a date (``2021-01-31 ...``)."""
    return bool(_NUMBER.match(text)) and not re.match(r"^\d{4}-\d\d-\d\d", text)


def _is_missing(x) -> bool:
    if x is None:
        return True
    if isinstance(x, (float, np.floating)):
        return math.isnan(x)
    if isinstance(x, np.datetime64):
        return bool(np.isnat(x))
    try:
        import pandas as pd
        return x is pd.NaT or (isinstance(x, type(pd.NA)) and x is pd.NA)
    except ImportError:  # pragma: no cover
        return False


def _check_label(label, what: str) -> str:
    if not isinstance(label, str) or not label.strip():
        raise ValueError(f"{what}: expected a label for the reader, got {label!r}")
    if IDENTIFIER.match(label):
        raise ValueError(f"{what}: {label!r} reads like code; give the reader a label "
                         f"with its unit (e.g. 'perigee radius [km]')")
    prose.check_text(label, what)
    return label


def _format(value, fmt, missing, where: str) -> tuple[str, bool]:
    """(text, is_number) of one cell."""
    if _is_missing(value):
        if missing is None:
            raise ValueError(f"{where}: the value is missing ({value!r}); a page cannot "
                             f"show it: give the column a missing= text")
        return missing, False
    if callable(fmt):
        text = fmt(value)
        if not isinstance(text, str):
            raise ValueError(f"{where}: the format function returned {type(text).__name__}, "
                             f"not text")
        return prose.check_text(text, where), _looks_numeric(text)
    if isinstance(value, (bool, np.bool_)):
        return ("yes" if value else "no"), False
    if isinstance(value, (int, np.integer)):
        return prose.fixed(int(value), 0), True   # a count is shown whole
    if isinstance(value, (float, np.floating)):
        return prose.num(value, fmt), True
    if isinstance(value, str):
        return prose.check_text(value, where), False
    raise ValueError(f"{where}: cannot show a {type(value).__name__} ({value!r}); give a "
                     f"format function")


class Table:
    """A formatted table: ``header`` (list of str), ``index_label`` and ``index`` (row
    labels), ``cells`` (list of rows of str), ``numeric`` (which columns hold numbers),
    ``dimensionless`` (which numeric columns have no unit on purpose).  Shown as HTML in
    the book and JupyterLab, as aligned text elsewhere."""

    def __init__(self, header, cells, index=None, index_label="", numeric=None,
                 dimensionless=None, caption=None, units_in="columns", row_dimensionless=None):
        self.header = list(header)
        self.cells = [list(r) for r in cells]
        self.index = None if index is None else list(index)
        self.index_label = index_label or ""
        self.numeric = list(numeric) if numeric is not None else [False] * len(self.header)
        self.dimensionless = list(dimensionless) if dimensionless is not None else [False] * len(self.header)
        self.caption = caption
        if units_in not in ("columns", "rows"):
            raise ValueError(f"units_in: expected 'columns' or 'rows', got {units_in!r}")
        self.units_in = units_in
        self.row_dimensionless = (list(row_dimensionless) if row_dimensionless is not None
                                  else [False] * len(self.cells))
        for r in self.cells:
            if len(r) != len(self.header):
                raise ValueError(f"cells: a row has {len(r)} cells for {len(self.header)} columns")

    def to_frame(self):
        """The table as a pandas DataFrame of the texts shown."""
        import pandas as pd

        df = pd.DataFrame(self.cells, columns=self.header, index=self.index)
        if self.index is not None:
            df.index.name = self.index_label or None
        return df

    def _repr_html_(self) -> str:
        e = html.escape
        cls = "cbers-table" + (" units-in-rows" if self.units_in == "rows" else "")
        out = [f'<table class="{cls}">']
        if self.caption:
            out.append(f"<caption>{e(self.caption)}</caption>")
        out.append("<thead><tr>")
        if self.index is not None:
            out.append(f'<th class="row-label" scope="col">{e(self.index_label)}</th>')
        for h, num, dimless in zip(self.header, self.numeric, self.dimensionless, strict=True):
            attrs = ' class="num"' if num else ""
            attrs += " data-dimensionless" if dimless else ""
            out.append(f'<th scope="col"{attrs}>{e(h)}</th>')
        out.append("</tr></thead><tbody>")
        for i, row in enumerate(self.cells):
            out.append("<tr>")
            if self.index is not None:
                dimless = " data-dimensionless" if self.row_dimensionless[i] else ""
                out.append(f'<th class="row-label" scope="row"{dimless}>{e(self.index[i])}</th>')
            for text in row:
                out.append(f'<td class="num">{e(text)}</td>' if _looks_numeric(text)
                           else f"<td>{e(text)}</td>")
            out.append("</tr>")
        out.append("</tbody></table>")
        return "".join(out)

    def __repr__(self) -> str:
        cols = ([self.index_label] if self.index is not None else []) + self.header
        rows = [([self.index[i]] if self.index is not None else []) + r
                for i, r in enumerate(self.cells)]
        widths = [max(len(c), *(len(r[j]) for r in rows)) if rows else len(c)
                  for j, c in enumerate(cols)]
        lines = ["  ".join(c.ljust(w) for c, w in zip(cols, widths, strict=True))]
        lines += ["  ".join(t.ljust(w) for t, w in zip(r, widths, strict=True)) for r in rows]
        return "\n".join(lines)


def columns_table(data, columns: Sequence[Column], index: Iterable | None = None,
                  index_label: str = "", caption: str | None = None) -> Table:
    """A table with one row per item and one column per :class:`Column`.

    ``data``: a pandas DataFrame (its columns are looked up by ``Column.key``), a mapping
    of column key to a sequence of values, or a list of row mappings.  ``index``: the row
    labels (default: the DataFrame's index when it is not a plain range; none otherwise);
    each is formatted as text (times by ``prose.utc``).
    """
    import pandas as pd

    if isinstance(data, pd.DataFrame):
        frame = data
    elif isinstance(data, dict):
        frame = pd.DataFrame(data)
    else:
        frame = pd.DataFrame(list(data))
    if not columns:
        raise ValueError("columns: name at least one column")
    for c in columns:
        if not isinstance(c, Column):
            raise ValueError(f"columns: expected Column objects, got {c!r}")
        if c.key not in frame.columns:
            raise ValueError(f"columns: the data has no column {c.key!r}; it has {list(frame.columns)}")
        _check_label(c.header, f"column {c.key!r}")
    if index is None and not isinstance(frame.index, pd.RangeIndex):
        index = list(frame.index)
    labels = None
    if index is not None:
        labels = []
        for x in index:
            if isinstance(x, (np.datetime64, pd.Timestamp)):
                labels.append(prose.utc(x))
            elif isinstance(x, (int, np.integer)) and not isinstance(x, bool):
                labels.append(str(int(x)))
            else:
                labels.append(_check_label(str(x), "index"))
        if len(labels) != len(frame):
            raise ValueError(f"index: {len(labels)} labels for {len(frame)} rows")
    cells: list[list[str]] = []
    seen: list[bool | None] = [None] * len(columns)   # None: no value seen yet
    for i in range(len(frame)):
        row = []
        for j, c in enumerate(columns):
            value = frame[c.key].iloc[i]
            if isinstance(value, pd.Timestamp):
                value = value.to_datetime64()
            where = f"row {labels[i] if labels else i}, column {c.header!r}"
            text, is_num = _format(value, c.fmt, c.missing, where)
            if is_num and c.unit is None:
                raise ValueError(f"{where}: a number in a text column; give the column "
                                 f"its unit, or unit='' if it has none")
            row.append(text)
            seen[j] = (seen[j] or is_num) if seen[j] is not None else is_num
        cells.append(row)
    numeric = [bool(n) for n in seen]
    dimless = [n and c.unit == "" for n, c in zip(numeric, columns, strict=True)]
    return Table([c.header for c in columns], cells, index=labels, index_label=index_label,
                 numeric=numeric, dimensionless=dimless, caption=caption)


def quantities_table(rows: Sequence[tuple], value_label: str = "value",
                     index_label: str = "quantity", caption: str | None = None,
                     columns: Sequence[str] | None = None) -> Table:
    """A table with one row per quantity: ``rows`` are ``(label, value, unit, fmt)``
    tuples (``fmt`` optional, default 3 significant figures; ``unit`` ``""`` for a
    dimensionless number, ``None`` for text); the unit goes into the row's label
    (``perigee radius [km]``).  With ``columns`` (several column labels) each row's value
    is a sequence of one value per column."""
    if not rows:
        raise ValueError("rows: expected at least one quantity")
    heads = list(columns) if columns is not None else [value_label]
    for h in heads:
        _check_label(h, "columns")
    labels, cells, row_dimless = [], [], []
    numeric = [False] * len(heads)
    for k, r in enumerate(rows):
        if not isinstance(r, (tuple, list)) or len(r) not in (3, 4):
            raise ValueError(f"rows[{k}]: expected (label, value, unit[, fmt]), got {r!r}")
        label, value, unit = r[0], r[1], r[2]
        fmt = r[3] if len(r) == 4 else 3
        _check_label(label, f"rows[{k}]")
        head = f"{label} [{unit}]" if unit else label
        labels.append(head)
        values = list(value) if columns is not None else [value]
        if len(values) != len(heads):
            raise ValueError(f"rows[{k}] ({label!r}): {len(values)} values for {len(heads)} columns")
        row = []
        for j, v in enumerate(values):
            if isinstance(v, np.datetime64):
                text, is_num = prose.utc(v), False
            else:
                text, is_num = _format(v, fmt, None, f"row {label!r}")
            if is_num and unit is None:
                raise ValueError(f"row {label!r}: a number with no unit; give its unit, "
                                 f"or unit='' if it has none")
            row.append(text)
            numeric[j] = numeric[j] or is_num
        row_dimless.append(unit == "" and any(_looks_numeric(t) for t in row))
        cells.append(row)
    return Table(heads, cells, index=labels, index_label=index_label, numeric=numeric,
                 dimensionless=[False] * len(heads), caption=caption, units_in="rows",
                 row_dimensionless=row_dimless)


def eclipses_table(eclipses) -> Table:
    """The eclipses of :func:`cbers_srp.shadow.eclipse_intervals` (or ``facts.eclipses``) as
    the book shows them, narrow enough for a page: the UTC day of the penumbra entry, then
    the four contacts as times of that day to the second (``+1 d`` past its midnight),
    durations in minutes; an eclipse that never reaches the umbra shows ``no umbra``,
    numbered from 1."""
    import pandas as pd

    rows = []
    for _, e in eclipses.iterrows():
        entry = pd.Timestamp(e["penumbra_entry"])
        day = entry.normalize()

        def clock(t, day=day):
            if pd.isna(t):
                return None
            t = pd.Timestamp(t).round("s")
            extra = (t.normalize() - day).days
            return t.strftime("%H:%M:%S") + (f" (+{extra} d)" if extra else "")

        rows.append({"day": prose.date(entry), "p_in": clock(e["penumbra_entry"]),
                     "u_in": clock(e["umbra_entry"]), "u_out": clock(e["umbra_exit"]),
                     "p_out": clock(e["penumbra_exit"]), "umbra_s": e["umbra_s"],
                     "shadow_s": e["shadow_s"]})

    def minutes(s):
        return prose.fixed(s / 60.0, 2)

    return columns_table(pd.DataFrame(rows), [
        Column("day", "day", "UTC"), Column("p_in", "penumbra in", "UTC"),   # text already
        Column("u_in", "umbra in", "UTC", missing="no umbra"),
        Column("u_out", "umbra out", "UTC", missing="no umbra"),
        Column("p_out", "penumbra out", "UTC"), Column("umbra_s", "umbra", "min", minutes),
        Column("shadow_s", "in all", "min", minutes)],
        index=range(1, len(rows) + 1), index_label="eclipse")
