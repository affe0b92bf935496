"""Chapters 04-06 choose their words from computed facts (issue 22): each sentence the issue
found false, for the default book and for satellites of other orbit classes, read from the
executed notebook (fast mode) and checked against a number computed here."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest
from notebook_run import executed, glued

from cbers_srp import orbit_facts, srp
from cbers_srp.constants import SOLAR_CONSTANT_REPORT_W_M2, SOLAR_CONSTANT_W_M2
from cbers_srp.tle import load_tle

ROOT = Path(__file__).resolve().parents[1]
NB = ROOT / "notebooks"
CATALOGUE = ROOT / "src" / "cbers_srp" / "data" / "tle" / "celestrak_active_20200122.tle"
NUMBER = re.compile(r"([0-9.]+)(?: × 10([⁻⁰¹²³⁴⁵⁶⁷⁸⁹]+))?")
SUPER = str.maketrans("⁻⁰¹²³⁴⁵⁶⁷⁸⁹", "-0123456789")


def number(text: str) -> float:
    m = NUMBER.search(str(text).replace("−", "-"))
    assert m, text
    return float(m.group(1)) * (10.0 ** int(m.group(2).translate(SUPER)) if m.group(2) else 1.0)


def markdown_outputs(nb) -> str:
    return "\n".join(o["data"]["text/markdown"] for c in nb.cells for o in c.get("outputs", [])
                     if "text/markdown" in o.get("data", {}))


def html_outputs(nb) -> str:
    return "\n".join(o["data"]["text/html"] for c in nb.cells for o in c.get("outputs", [])
                     if "text/html" in o.get("data", {}))


def for_satellite(monkeypatch, norad: int, chapter: str):
    """``chapter`` executed for one satellite of the shipped catalogue (fast mode)."""
    monkeypatch.setenv("CBERS_SRP_TLE", str(CATALOGUE))
    monkeypatch.setenv("CBERS_SRP_SAT", str(norad))
    return executed.__wrapped__(NB / f"{chapter}.ipynb")


@pytest.fixture(scope="module")
def ch04():
    nb = executed(NB / "04-simulation.ipynb")
    return nb, glued(nb)


@pytest.fixture(scope="module")
def ch06():
    return glued(executed(NB / "06-momentum.ipynb"))


# --------------------------------------------------------------------------- the default book

def test_ch04_ripple_is_said_as_the_figure_shows_it(ch04):
    nb, g = ch04
    assert g["ripple_shape"] == orbit_facts.norm_ripple_words()
    assert "once per turn of u" in g["ripple_shape"] and "maxima_step" not in g


def test_ch04_facet_table_shows_no_noise_and_no_phase_of_a_zero(ch04):
    nb, _ = ch04
    table = next(h for h in html_outputs(nb).split("</table>") if "facet model: phase" in h)
    phase_row = table.split("facet model: phase")[1].split("</tr>")[0]
    assert re.findall(r"<td[^>]*>([^<]*)</td>", phase_row)[1] == "none"      # y: no phase
    powers = [int(p.translate(SUPER)) for p in re.findall(r"10([⁻⁰¹²³⁴⁵⁶⁷⁸⁹]+)", table)]
    assert min(powers) >= -12, powers                 # no 1e-23 N m, no ratio of 4.6e-18


def test_ch04_exercise_4_names_the_half_the_shadow_column_shows(ch04):
    _, g = ch04
    tle = load_tle()
    run = srp.torque_history(tle, np.arange(0.0, tle.period_s, 10.0), propagator="sgp4", shadow="conical")
    dark_u = np.radians(run["arg_latitude_deg"].to_numpy()[run["shadow"].to_numpy() < 1.0])
    assert dark_u.size and np.all(np.cos(dark_u) >= 0.0)       # the eclipse: all in -90..90 deg
    assert "night side" in g["ex4_4_half"] and "sunward" not in g["ex4_4_half"]
    assert g["ex4_4_node_half_dark_share"] == 1.0


def test_ch04_shadow_edge_is_the_whole_torque_only_where_it_is(ch04):
    nb, _ = ch04
    text = next(t for t in markdown_outputs(nb).split("\n") if "Over one orbit the two positions" in t)
    edge = re.search(r"differ by up to ([^,]+), (the whole torque|([0-9.]+) % of the peak)", text)
    assert edge, text
    peak = number(text.split("against a peak of ")[1])
    ratio = number(edge.group(1)) / peak
    if edge.group(3):
        assert abs(ratio - float(edge.group(3)) / 100) < 0.05 and ratio < 0.95
    else:
        assert ratio > 0.9


def test_ch04_and_ch06_say_which_propagator_gives_the_first_orbit(ch04, ch06):
    _, g4 = ch04
    assert g4["first_sgp4_shadow"] == ch06["first_sgp4_shadow"]
    assert g4["first_kepler_shadow"] == ch06["impulse_shadow"]     # ch06's table: the two-body orbit
    assert "over SGP4's first orbit" in ch06["shadow_words"]
    assert ch06["impulse_shadow"] in ch06["shadow_words"]          # the two-body orbit's, beside it


def test_ch06_cyclic_peak_without_shadow_is_inside_the_whole_orbits(ch06):
    fk, lit, shadow = (number(x) for x in re.findall(
        r"([0-9.]+(?: × 10[⁻⁰¹²³⁴⁵⁶⁷⁸⁹]+)?) N m s", ch06["cyclic_words"].split("stays within")[1])[:3])
    assert lit < 5e-4, ch06["cyclic_words"]           # 2.0e-4, not the extrapolated 1.27e-3
    assert lit < fk < shadow


def test_ch06_solution_3_compares_the_dipoles_the_right_way(ch06):
    steady, plain = number(ch06["ex3_steady_mean"]), number(ch06["ex3_dipole"])
    words = ch06["ex3_words"]
    assert ("is smaller than" in words) == (steady <= plain)
    assert "8.31 A m²" in words and "more than R / ⟨|B|⟩" in words   # the compensated law's


def test_ch06_solution_4_and_5_read_the_field_geometry(ch06):
    assert "near-polar" in ch06["ex4_field_words"]          # CBERS-4A: i = 97.9 deg
    share = number(ch06["steady_share"]) / 100
    assert number(ch06["ex4_field_words"].split("= ")[1]) == pytest.approx(1 - share, abs=0.006)
    assert "large enough" not in ch06["ex5_dump_words"]
    assert "not by the dipole's size" in ch06["ex5_dump_words"]


def test_ch06_body_momentum_turns_with_the_node(ch06):
    # J_y n |w(end) - w(start)| over a day of a sun-synchronous node (0.986 deg/day at
    # i = 97.9 deg) against ~14 orbits of 1.2 N m s: about 0.1 %.
    assert "turns with the orbit plane" in ch06["body_momentum_words"]
    assert 0.0005 < number(ch06["body_momentum_share"]) / 100 < 0.003


def test_ch05_names_the_tles_and_the_body():
    g = glued(executed(NB / "05-environment.ipynb"))
    assert "rebuilt from the report's Table 6.1" in g["dominance_tles"]
    assert g["ex5_3_where"].startswith("CBERS-4A at its mean radius")


def test_glossary_says_what_the_chapters_compute():
    text = (ROOT / "book" / "glossary.md").read_text(encoding="utf-8")
    solar = text.split("\nsolar constant\n")[1].split("\n\n")[0]
    assert SOLAR_CONSTANT_REPORT_W_M2 < SOLAR_CONSTANT_W_M2 and "lower value" in solar
    secular = text.split("\nsecular momentum\n")[1].split("\n\n")[0]
    assert "breaks the symmetry" not in secular and "does not create the build-up" in secular


def test_the_errata_page_compares_like_with_like():
    page = (ROOT / "book" / "errata.md").read_text(encoding="utf-8")
    assert "eq62_ratio" not in page and "eq62_sum" in page
    assert "fk_ripple_shape=orbit_facts.norm_ripple_words()" in page and "fk_max_step" not in page


# --------------------------------------------------------------------------- other orbit classes

def test_geostationary_chapter_04_runs_and_names_no_node_turn(monkeypatch):
    for norad in (28358, 36516):                 # SES-1: u runs backwards, the orbits still count
        text = markdown_outputs(for_satellite(monkeypatch, norad, "04-simulation"))
        assert "the plane is the equator's" in text and "node rate turns" not in text
        assert "node to node" not in text


def test_iss_chapters_05_and_06_say_true_things(monkeypatch):
    g6 = glued(for_satellite(monkeypatch, 25544, "06-momentum"))
    assert "near-polar" not in g6["ex4_field_words"] and "inclination 51.6°" in g6["ex4_field_words"]
    g5 = glued(for_satellite(monkeypatch, 25544, "05-environment"))
    assert "ISS" in g5["ex5_3_where"] and "CBERS-4A's inertia" in g5["ex5_3_where"]
    assert "not the elements of ISS" in g5["dominance_tles"]


def test_dawn_dusk_orbit_counts_its_eclipse_seasons(monkeypatch):
    text = markdown_outputs(for_satellite(monkeypatch, 27640, "04-simulation"))
    seasons = next(t for t in text.split("\n") if t.startswith("Over the span the beta angle"))
    assert any(w in seasons for w in ("eclipse season", "eclipsed every orbit"))
    assert "eclipse-free spell" not in seasons


def test_ch04_lever_arm_and_circular_words_follow_the_numbers(ch04):
    _, g = ch04
    longer = number(g["arm_fk"]) > number(g["arm_model"])
    assert ("a longer lever arm" in g["arm_needs"]) == longer == (g["arm_implied"] == "a longer lever arm")
    assert load_tle().eccentricity < 0.01 and "not quite circular" in g["ex4_3_why"]


def test_ch05_solution_4_compares_with_the_dipole_law():
    g = glued(executed(NB / "05-environment.ipynb"))
    off = abs(number(g["ex5_4_igrf"]) / number(g["ex5_4_dipole"]) - 1.0)
    assert (g["ex5_4_compare"] == "close to the dipole's law") == (off < 0.02)
