"""cbers_srp.bookconfig: which TLE the book is built for, from CBERS_SRP_TLE / CBERS_SRP_SAT,
and the line each chapter opens with."""

from __future__ import annotations

from pathlib import Path

import pytest

from cbers_srp import bookconfig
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
    assert "rebuilt from the report's Table 6.1" in line and "not CBERS-4A's" not in line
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
    assert line.startswith(f"Built for {t.name.strip()} (NORAD 40336)")
    assert "**These elements are not CBERS-4A's.**" in line
    # the file by its name: a page names no folder of the builder's disk (issue 22 point 7)
    assert f"the TLE file {REAL_TLE_PATHS['cbers4'].name}." in line
    assert str(REAL_TLE_PATHS["cbers4"].parent) not in line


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
