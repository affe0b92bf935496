"""Chapters 01-03 say true things about the orbit at hand (issue 22, points 1-3 and 6).

The default book's chapters (executed once per session by tests/notebook_run.py, the same
runs tests/test_exercises.py reads) and, for three orbits whose words differ, the same
chapters executed for a satellite of the shipped catalogue: a geostationary orbit
(INTELSAT 10-02), the ISS (inclined, not sun-synchronous) and an equatorial LEO (ORS-5,
i = 0.05 deg).  Each check reads what the page shows: a glued text or a cell's output.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest

import notebook_run
from cbers_srp.tle import REAL_TLE_PATHS

ROOT = Path(__file__).resolve().parents[1]
CHAPTERS = ("01-frames", "02-orbit", "03-srp-theory")
CATALOGUE = Path(REAL_TLE_PATHS["celestrak_active_20200122"])
# A signed number as prose.num writes it (U+2212 for the minus sign).
NUMBER = re.compile(r"([\u2212-]?)\d[\d,]*(?:\.\d+)?°")


def _default(chapter: str):
    return notebook_run.executed(ROOT / "notebooks" / f"{chapter}.ipynb")


def _for(chapter: str, norad: str):
    return notebook_run.executed_for(ROOT / "notebooks" / f"{chapter}.ipynb", CATALOGUE, norad)


def _outputs(nb) -> list[str]:
    """The text of every output a reader sees: streams, Markdown, tables, plain text."""
    out = []
    for cell in nb.cells:
        for o in cell.get("outputs", []):
            if "text" in o:
                out.append(str(o["text"]))
            for mime in ("text/markdown", "text/html", "text/plain"):
                if mime in o.get("data", {}):
                    out.append(str(o["data"][mime]))
    return out


def _text_of(nb, start: str) -> str:
    """The one Markdown output that starts with ``start``."""
    hits = [t for t in _outputs(nb) if t.startswith(start)]
    assert len(hits) == 1, (start, hits)
    return hits[0]


def _page_faults(nb) -> list[str]:
    """What no page may carry: a stream to stderr (a Python warning), LaTeX that a glue
    shows raw (a ``$`` in glued text), or a path of the builder's disk (outside the
    "Built for" line, whose path is stream 1's to shorten)."""
    faults = []
    for cell in nb.cells:
        for o in cell.get("outputs", []):
            if o.get("name") == "stderr":
                faults.append(f"stderr: {o['text'][:200]}")
    for key, text in notebook_run.glued(nb).items():
        if isinstance(text, str) and "$" in text:
            faults.append(f"glue {key} shows raw LaTeX: {text}")
    for text in _outputs(nb):
        if str(ROOT) in text and not text.startswith("Built for"):
            faults.append(f"a path of the builder's disk: {text[:200]}")
    return faults


@pytest.mark.parametrize("chapter", CHAPTERS)
def test_default_chapters_carry_no_warning_raw_latex_or_path(chapter):
    assert _page_faults(_default(chapter)) == []


def test_default_solutions_keep_signs_and_render_their_words():
    g = notebook_run.glued(_default("02-orbit"))
    # Solution 3: the J2 formula and SGP4's rate, both with their signs (CBERS-4A: eastward)
    signs = NUMBER.findall(g["ex2_3_compare"])
    assert len(signs) == 2 and signs[0] == signs[1], g["ex2_3_compare"]
    assert "agree" in g["ex2_3_compare"]
    # Solution 4: words, not LaTeX; the default orbit is sun-synchronous
    assert "an inclination of" in g["ex2_4_answer"] and "is sun-synchronous" in g["ex2_4_answer"]
    assert "is sun-synchronous" in g["node_words"]
    # Table 4.1 gives a local time for the sun-synchronous default orbit
    table = next(t for t in _outputs(_default("02-orbit")) if "local time of the descending node" in t)
    assert "none:" not in table and "sun-synchronous" not in table


def test_default_noise_is_shown_as_zero_not_as_digits():
    """Chapter 01's Solutions 1 and 2: an angle of 1e-14 deg and a change of 1e-16 in a
    rotation matrix are rounding; the page says zero."""
    g = notebook_run.glued(_default("01-frames"))
    assert g["ex1_1_along"].startswith("lies along ĥ") and "zero" in g["ex1_1_along"]
    assert g["ex1_2_change"].startswith("does not change")
    assert g["ex1_1_angle_deg"] < 1e-9 and g["ex1_2_max_deviation"] < 1e-12


# The three orbits, and words each chapter must choose for it (and must not).
ORBITS = {
    "28358": {  # INTELSAT 10-02, geostationary
        "node_words": ("no rate that has a meaning", "sun-synchronous"),
        "track": ("A geostationary orbit turns with Earth: the ground track stays near one longitude",
                  "fan out"),
        "table": ("an equatorial orbit has no node",),
    },
    "25544": {  # ISS, 51.6 deg, node westward 5 deg a day
        "node_words": ("westward; the mean Sun", "no rate"),
        "track": ("Each orbit crosses the equator", "geostationary"),
        "table": ("not sun-synchronous, it drifts",),
    },
    "42921": {  # ORS-5, i = 0.05 deg
        "node_words": ("no rate that has a meaning", "westward"),
        "track": ("The track runs along the equator", "geostationary"),
        "table": ("an equatorial orbit has no node",),
    },
}


@pytest.mark.parametrize("norad", sorted(ORBITS))
def test_chapters_choose_words_that_fit_the_orbit(norad):
    want = ORBITS[norad]
    books = {ch: _for(ch, norad) for ch in CHAPTERS}       # each runs with no cell error
    for ch, nb in books.items():
        assert _page_faults(nb) == [], (norad, ch)
    nb = books["02-orbit"]
    g = notebook_run.glued(nb)
    yes, no = want["node_words"]
    assert yes in g["node_words"] and no not in g["node_words"], g["node_words"]
    track = [t for t in _outputs(nb) if t.startswith(("A geostationary", "The track", "Each orbit"))]
    assert len(track) == 1 and track[0].startswith(want["track"][0]), track
    assert want["track"][1] not in track[0]
    table = next(t for t in _outputs(nb) if "local time of the descending node" in t)
    assert want["table"][0] in table, table
    compare = g["ex2_3_compare"]
    if norad == "25544":    # Solution 3 keeps SGP4's sign: both rates westward, negative
        assert NUMBER.findall(compare) == ["\u2212", "\u2212"], compare
        assert "not sun-synchronous" in g["ex2_4_answer"] and "$" not in g["ex2_4_answer"]
    else:                   # an equatorial orbit's node has no rate to compare
        assert "no meaning" in compare and "no meaning" in g["ex2_2_answer"]
