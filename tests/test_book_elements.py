"""The book rebuilds for elements from anywhere: an OMM with a 6-digit catalogue number, and
today's elements fetched by NORAD number (from the tests' own server); and every chapter offers
its notebook, chapter 04 its torque history, for download.

Each build runs every notebook in the fast mode, in a temporary output folder, as
``make book TLE=...`` and ``make book NORAD=...`` do.
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest

from cbers_srp.tle import read_tles

from gp_server import GpServer

ROOT = Path(__file__).resolve().parents[1]
OMM_6 = ROOT / "tests" / "data" / "omm" / "norad512345.json"
PAGES = ("01-frames", "02-orbit", "03-srp-theory", "04-simulation", "05-environment", "06-momentum")


def _build(out: Path, **env):
    e = dict(os.environ, CBERS_SRP_TLE="", CBERS_SRP_SAT="", CBERS_SRP_NORAD="",
             CBERS_SRP_FAST="1", CBERS_SRP_BOOK_OUT=str(out), MPLBACKEND="Agg")
    e.pop("CBERS_SRP_GP_ANSWER", None)
    e.update(env)
    return subprocess.run([sys.executable, str(ROOT / "book" / "build.py")], cwd=ROOT, env=e,
                          capture_output=True, text=True, timeout=1800)


def _text(html: Path) -> str:
    return re.sub(r"\s+", " ", re.sub(r"<[^>]+>", " ", html.read_text(encoding="utf-8")))


@pytest.fixture(scope="module")
def omm_book(tmp_path_factory):
    out = tmp_path_factory.mktemp("omm_book")
    proc = _build(out, CBERS_SRP_TLE=str(OMM_6))
    assert proc.returncode == 0, proc.stdout[-4000:] + proc.stderr[-4000:]
    return out / "_build" / "html"


def test_the_book_builds_for_an_omm_with_a_six_digit_number(omm_book):
    front = _text(omm_book / "book" / "intro.html")
    assert "NORAD 512345" in front and "the OMM (JSON) file" in front and OMM_6.name in front
    for page in PAGES:
        text = _text(omm_book / "notebooks" / f"{page}.html")
        assert "NORAD 512345" in text and "OMM (JSON)" in text, page
    assert "These elements are not CBERS-4A" in _text(omm_book / "notebooks" / "04-simulation.html")


def test_every_chapter_offers_its_notebook_and_chapter_04_its_torque_history(omm_book):
    for page in PAGES:
        html = (omm_book / "notebooks" / f"{page}.html").read_text(encoding="utf-8")
        link = f"../_sources/notebooks/{page}.ipynb"
        assert f'href="{link}"' in html, page           # the download button's .ipynb
        assert (omm_book / "notebooks" / link).resolve().is_file(), page
    html = (omm_book / "notebooks" / "04-simulation.html").read_text(encoding="utf-8")
    (href,) = set(re.findall(r'href="(\.\./_downloads/[0-9a-f]+/torque_history\.csv)"', html))
    csv = (omm_book / "notebooks" / href).resolve()
    df = pd.read_csv(csv, engine="python")
    assert list(df.columns[:3]) == ["time_utc", "t_s", "true_anomaly_deg"]
    (es,) = read_tles(OMM_6)
    # One orbit at 10 s steps, from this satellite's epoch.
    assert len(df) == int(es.period_s // 10) + 1
    assert df["time_utc"].iloc[0] == f"{es.epoch:%Y-%m-%dT%H:%M:%S.%f}Z"  # to the microsecond


def test_the_book_builds_for_todays_elements_by_norad_number(tmp_path):
    with GpServer() as server:
        proc = _build(tmp_path, CBERS_SRP_NORAD="44883", CBERS_SRP_GP_URL=server.url("ok"),
                      XDG_CACHE_HOME=str(tmp_path / "cache"))
        assert proc.returncode == 0, proc.stdout[-4000:] + proc.stderr[-4000:]
        # One query for the whole build: the notebooks read the answer the build started with.
        assert sum(server.hits.values()) == 1
    html = tmp_path / "_build" / "html"
    front = _text(html / "book" / "intro.html")
    assert "GP data (http://127.0.0.1:" in front and "NORAD 44883" in front  # (’ by smartquotes)
    assert "epoch 2026-02-11 22:43:31 UTC" in front  # the recorded answer's set
    for page in PAGES:
        assert "GP data (http://127.0.0.1:" in _text(html / "notebooks" / f"{page}.html"), page


def test_a_norad_build_without_network_stops_early_with_one_message(tmp_path):
    proc = _build(tmp_path, CBERS_SRP_NORAD="44883", XDG_CACHE_HOME=str(tmp_path / "cache"),
                  CBERS_SRP_GP_URL="http://127.0.0.1:9/gp.php")
    assert proc.returncode == 2
    last = (proc.stdout + proc.stderr).strip().splitlines()[-1]
    assert "no network?" in last and "--tle FILE" in last
    assert "Traceback" not in proc.stdout + proc.stderr
    assert not (tmp_path / "_build").exists()
