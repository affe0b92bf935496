"""cbers_srp.bookconfig: which TLE the book is built for, from CBERS_SRP_TLE / CBERS_SRP_SAT,
and the line each chapter opens with."""

from __future__ import annotations

from pathlib import Path

import pytest

from cbers_srp import bookconfig
from cbers_srp.textsafe import myst_text
from cbers_srp.tle import DEFAULT_TLE_PATH, REAL_TLE_PATHS, TleError

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(autouse=True)
def _clean_env(monkeypatch):
    for var in ("CBERS_SRP_TLE", "CBERS_SRP_SAT", "CBERS_SRP_FAST"):
        monkeypatch.delenv(var, raising=False)


def test_default_is_the_tle_rebuilt_from_table_6_1():
    assert bookconfig.tle_path() is None and bookconfig.is_default()
    t = bookconfig.book_tle()
    assert t.norad_id == 44883 and "TABLE 6.1" in t.name and bookconfig.is_cbers4a(t)
    line = bookconfig.built_for(t)
    assert line == f"Built for {myst_text(bookconfig.describe(t))}."
    assert "rebuilt from the report's Table 6.1" in bookconfig.describe(t)
    assert "epoch 2021-01-31 00:00:00 UTC" in bookconfig.describe(t)


def test_a_relative_path_is_taken_from_the_repository_root(monkeypatch, tmp_path):
    rel = DEFAULT_TLE_PATH.relative_to(ROOT)
    monkeypatch.setenv("CBERS_SRP_TLE", f"  {rel}  ")
    monkeypatch.chdir(tmp_path)
    assert bookconfig.tle_path() == DEFAULT_TLE_PATH and not bookconfig.is_default()


def test_another_satellite_gets_the_warning(monkeypatch):
    monkeypatch.setenv("CBERS_SRP_TLE", str(REAL_TLE_PATHS["cbers4"]))
    t = bookconfig.book_tle()
    assert t.norad_id == 40336 and not bookconfig.is_cbers4a(t)
    line = bookconfig.built_for(t)
    assert line.startswith(f"Built for {myst_text(t.name.strip())} \\(NORAD 40336\\)")
    assert "**These elements are not CBERS-4A's.**" in line
    # The file as the project names it, never the builder's disk (issue 22 point 7).
    shown = REAL_TLE_PATHS["cbers4"].relative_to(ROOT).as_posix()
    assert bookconfig.describe(t).endswith(f"from the TLE file {shown}")
    assert str(ROOT) not in line


def test_sat_picks_one_of_several(monkeypatch):
    monkeypatch.setenv("CBERS_SRP_TLE", str(REAL_TLE_PATHS["celestrak_active_20200122"]))
    with pytest.raises(TleError, match="satellites in the file"):
        bookconfig.book_tle()
    monkeypatch.setenv("CBERS_SRP_SAT", "2019-093E")
    assert bookconfig.book_tle().norad_id == 44883


def test_fast_mode_follows_its_variable(monkeypatch):
    assert not bookconfig.fast_mode()
    monkeypatch.setenv("CBERS_SRP_FAST", " ")
    assert not bookconfig.fast_mode()
    monkeypatch.setenv("CBERS_SRP_FAST", "1")
    assert bookconfig.fast_mode()


def test_a_file_outside_the_project_is_shown_by_its_name_only(monkeypatch, tmp_path):
    """Issue 22 point 7: no page names a folder of the builder's disk."""
    f = tmp_path / "deep" / "my elements.tle"
    f.parent.mkdir()
    f.write_text(REAL_TLE_PATHS["cbers4"].read_text())
    monkeypatch.setenv("CBERS_SRP_TLE", str(f))
    t = bookconfig.book_tle()
    assert bookconfig.describe(t).endswith("from the TLE file my elements.tle")
    assert str(tmp_path) not in bookconfig.built_for(t)
    assert bookconfig.shown_path(ROOT / "book" / "intro.md") == "book/intro.md"
