"""The built default book says what its numbers say (issue 22, point 3): the sentences that the
issue found false or unchecked, read from the HTML pages ``make book`` wrote, beside the numbers
those same pages show.

The chapters' own tests (tests/test_chapters_any_orbit.py, tests/test_chapters_46_words.py)
read the executed notebooks, for the default satellite and for other orbit classes; this file
reads what a reader reads: the rendered pages, code cells left out.
"""

from __future__ import annotations

import re

import pytest
from cbers_srp.constants import SOLAR_CONSTANT_REPORT_W_M2, SOLAR_CONSTANT_W_M2

from test_book_browser import current_book
from test_rerun import _prose

MINUS = "\u2212"


@pytest.fixture(scope="module")
def pages() -> dict[str, str]:
    """{page: what a reader reads of it (tests/test_rerun.py's ``_prose``: no code cells)}."""
    html = current_book()
    return {rel.split("/")[-1].removesuffix(".html"): _prose(html / rel)
            for rel in ("notebooks/02-orbit.html", "notebooks/04-simulation.html",
                        "notebooks/05-environment.html", "notebooks/06-momentum.html",
                        "book/glossary.html", "book/errata.html")}


def _number(text: str) -> float:
    """A number as a page writes it: minus sign U+2212, thousands commas, ``a × 10⁻ⁿ``."""
    sup = str.maketrans("⁰¹²³⁴⁵⁶⁷⁸⁹⁻", "0123456789-")
    text = text.replace(MINUS, "-").replace(",", "")
    m = re.fullmatch(r"\s*(-?[\d.]+)(?:\s*×\s*10([⁰¹²³⁴⁵⁶⁷⁸⁹⁻]+))?\s*", text)
    assert m, f"not a number as a page writes it: {text!r}"
    return float(m.group(1)) * (10.0 ** int(m.group(2).translate(sup)) if m.group(2) else 1.0)


NUM = r"(−?[\d.,]+(?: × 10[⁰¹²³⁴⁵⁶⁷⁸⁹⁻]+)?)"


def test_ch06_solution_3_says_smaller_or_larger_as_its_numbers_are(pages):
    t = pages["06-momentum"]
    need = _number(re.search(r"needs " + NUM + r" A m²", t).group(1))          # R / <|B|>
    m = re.search(r"its mean dipole, " + NUM + r" A m², is (smaller|larger) than R / ⟨\|B\|⟩", t)
    assert m, "Solution 3's comparison of the steady law's dipole is not on the page"
    assert m.group(2) == ("smaller" if _number(m.group(1)) < need else "larger")
    c = re.search(r"needs " + NUM + r" A m² on average, (more|less) than R / ⟨\|B\|⟩", t)
    assert c and c.group(2) == ("more" if _number(c.group(1)) > need else "less")


def test_ch04_facet_table_shows_no_noise_and_no_phase_for_a_zero(pages):
    t = pages["04-simulation"]
    row = re.search(r"facet model: mean \[N m\] " + NUM + " " + NUM + " " + NUM, t)
    amp = re.search(r"facet model: once-per-orbit amplitude \[N m\] " + NUM + " " + NUM + " " + NUM, t)
    phase = re.search(r"facet model: phase \[deg\] (\S+) (\S+) (\S+)", t)
    assert row and amp and phase
    scale = max(abs(_number(v)) for v in amp.groups())
    for v in row.groups() + amp.groups():
        x = abs(_number(v))
        assert x == 0.0 or x > 1e-9 * scale, f"{v} N m is numerical noise beside {scale:g} N m"
    for a, p in zip(amp.groups(), phase.groups(), strict=True):
        assert (p == "none") == (_number(a) == 0.0), (a, p)


def test_ch04_exercise_4_names_the_half_the_shadow_column_shows(pages):
    t = pages["04-simulation"]
    assert "sunward half" not in t
    m = re.search(r"half of a circular orbit about the ascending node.{0,120}?it is the "
                  r"(night|day|sunlit) side.{0,60}?dark from u = " + NUM + "° to " + NUM + "°", t)
    assert m, "exercise 4 does not say which side the half about the node is"
    start, end = _number(m.group(2)), _number(m.group(3))
    node_in_dark = (0.0 - start) % 360 < (end - start) % 360    # u = 0 within the dark arc
    assert (m.group(1) == "night") == node_in_dark


def test_ch04_shadow_edge_difference_is_a_share_of_the_peak_not_the_whole_torque(pages):
    t = pages["04-simulation"]
    assert "the whole torque" not in t
    assert re.search(r"differ by up to " + NUM + r" N m, [\d.]+ % of the peak", t)


def test_ch04_and_ch06_name_the_propagator_of_each_first_orbit_impulse(pages):
    assert re.search(r"two-body orbit, which gives " + NUM + " N m s with the shadow",
                     pages["04-simulation"])


def test_ch05_solution_3_names_the_satellite_whose_radius_it_uses(pages):
    assert re.search(r"For CBERS-4A at its mean radius, " + NUM + " km", pages["05-environment"])


def test_ch06_body_momentum_turns_rather_than_stays(pages):
    t = pages["06-momentum"]
    assert re.search(r"own momentum Jω.{0,160}keeps its size, " + NUM + " N m s, but turns", t)


def test_glossary_solar_constant_and_secular_momentum(pages):
    t = pages["glossary"]
    word = "lower" if SOLAR_CONSTANT_REPORT_W_M2 < SOLAR_CONSTANT_W_M2 else "higher"
    assert f"the report uses an older, {word} value" in t
    assert "breaks the symmetry" not in t


def test_no_raw_latex_in_ch02_and_no_mixed_units_on_the_errata_page(pages):
    assert "47 times" not in pages["errata"]
    assert "$I$" not in pages["02-orbit"]
