"""cbers_srp.tables: the book's tables carry units in their headers and readable values,
and refuse what a page must not show."""

import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from bs4 import BeautifulSoup

from cbers_srp import prose, tables
from cbers_srp.tables import Column

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "book" / "_ext"))
import page_checks  # noqa: E402


def _page_problems(table):
    """What the book's page check says of the table's HTML, as if it were a cell output."""
    html = f'<article class="bd-article"><div class="cell_output">{table._repr_html_()}</div></article>'
    soup = BeautifulSoup(html, "html.parser")
    return page_checks._check_table(soup.find("table"), "t", True)


def test_columns_table_units_rounding_and_times():
    df = pd.DataFrame({"dr": [43.6281, 305.16, 2896.35], "dn": [1.89e-4, 3.15e-4, 3.1503e-4],
                       "n": [2, 47, 13640]}, index=[1, 10, 100])
    t = tables.columns_table(df, [Column("dr", "max |Δr|", "km"), Column("dn", "max |ΔN|", "N m"),
                                  Column("n", "samples", "")], index_label="orbits")
    assert t.header == ["max |Δr| [km]", "max |ΔN| [N m]", "samples"]
    assert t.cells[0] == ["43.6", "1.89 × 10⁻⁴", "2"]
    assert t.cells[2] == ["2900", "3.15 × 10⁻⁴", "13,640"]
    assert t.index == ["1", "10", "100"]
    assert t.dimensionless == [False, False, True]
    assert _page_problems(t) == []
    assert t.to_frame().loc["10", "max |Δr| [km]"] == "305"


def test_times_are_shown_to_the_second():
    ecl = pd.DataFrame({"entry": [np.datetime64("2021-01-31T01:24:20.828347485")],
                        "exit": [np.datetime64("NaT")]})
    t = tables.columns_table(ecl, [Column("entry", "entry", "UTC", prose.utc),
                                   Column("exit", "exit", "UTC", prose.utc, missing="after the span")])
    assert t.cells == [["2021-01-31 01:24:21 UTC", "after the span"]]
    assert _page_problems(t) == []


def test_missing_values_are_refused_unless_the_column_says_what_to_show():
    df = pd.DataFrame({"x": [1.0, np.nan]})
    with pytest.raises(ValueError, match="row 1.*missing"):
        tables.columns_table(df, [Column("x", "x", "km")])
    with pytest.raises(ValueError, match="missing"):
        tables.columns_table(pd.DataFrame({"t": [np.datetime64("NaT")]}),
                             [Column("t", "t", "UTC", prose.utc)])


def test_labels_that_read_like_code_are_refused():
    with pytest.raises(ValueError, match="reads like code"):
        tables.quantities_table([("perigee_radius_km", 7001.6, "km")])
    with pytest.raises(ValueError, match="reads like code"):
        tables.columns_table({"a": [1.0]}, [Column("a", "a", "km")], index=["max_dr_km"])


def test_a_number_needs_a_unit_or_a_declared_none():
    with pytest.raises(ValueError, match="unit"):
        tables.columns_table({"a": [1.0]}, [Column("a", "value", None)])
    with pytest.raises(ValueError, match="unit"):
        tables.quantities_table([("perigee radius", 7001.6, None)])


def test_quantities_table_puts_units_in_the_row_labels():
    t = tables.quantities_table([("perigee radius", 7001.586023, "km", 7), ("eccentricity", 1.522e-4, "", 4),
                                 ("epoch", np.datetime64("2021-01-31T00:00:00.4"), None),
                                 ("name", "CBERS 4A", None)])
    assert t.index == ["perigee radius [km]", "eccentricity", "epoch", "name"]
    assert [r[0] for r in t.cells] == ["7001.586", "1.522 × 10⁻⁴", "2021-01-31 00:00:00 UTC", "CBERS 4A"]
    assert t.row_dimensionless == [False, True, False, False]
    assert "units-in-rows" in t._repr_html_()
    assert _page_problems(t) == []


def test_page_check_catches_what_the_helpers_prevent():
    # A hand-made table that breaks every rule the helpers enforce: the page check names each.
    html = ('<article><div class="cell_output"><table class="cbers-table"><thead><tr>'
            '<th class="row-label"></th><th>value</th></tr></thead><tbody>'
            '<tr><th class="row-label">perigee_radius_km</th><td>7001.586023</td></tr>'
            '<tr><th class="row-label">x [m]</th><td>-0.0</td></tr>'
            '<tr><th class="row-label">t [UTC]</th><td>2021-01-31 01:24:20.828347485</td></tr>'
            '<tr><th class="row-label">y [m]</th><td>nan</td></tr></tbody></table></div></article>')
    table = BeautifulSoup(html, "html.parser").find("table")
    problems = " | ".join(page_checks._check_table(table, "t", True))
    for what in ("reads like code", "six or more decimals", "'-0.0'", "fractions of a second",
                 "'nan'", "holds numbers but its header has no unit"):
        assert what in problems, (what, problems)
    plain = '<article><div class="cell_output"><table><tr><td>1.5</td></tr></table></div></article>'
    assert "not made by cbers_srp.tables" in page_checks._check_table(
        BeautifulSoup(plain, "html.parser").find("table"), "t", True)[0]
