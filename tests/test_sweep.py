"""The sweep (tests/sweep.py, ``make sweep``): its satellites cover every orbit class of issue
22 point 1, the class of each computed here from its elements (not from its name), and its
runner fails, naming the satellite, the chapter and the claim, when a claim check fails; it
lists every failure, not only the first, and finds what the page checks forbid in outputs.
"""

from __future__ import annotations

import math
import os
from collections import Counter
from pathlib import Path

import nbformat
import pytest
from sgp4.api import Satrec

import sweep

# WGS-72, the constants of SGP4 (Vallado 2006, "Revisiting Spacetrack Report #3", App. B).
MU_KM3_S2 = 398600.8
RE_KM = 6378.135
J2 = 1.082616e-3
SUN_SYNC_DEG_DAY = 360.0 / 365.2422        # the node's turn that follows the mean Sun


def _catalogue() -> dict[int, tuple[str, str, str]]:
    lines = sweep.CATALOGUE.read_text().splitlines()
    return {int(lines[i + 1][2:7]): (lines[i].strip(), lines[i + 1], lines[i + 2])
            for i in range(len(lines) - 2)
            if lines[i + 1].startswith("1 ") and lines[i + 2].startswith("2 ")
            and not lines[i].startswith(("1 ", "2 "))}


def _sun_ra_deg(jd: float) -> float:
    """The Sun's right ascension, the low-precision formula of the Astronomical Almanac
    (Vallado 2013 Alg. 29, about 0.01 deg): enough for the node's local time to the minute."""
    d = jd - 2451545.0
    g = math.radians(357.528 + 0.9856003 * d)
    lam = math.radians(280.460 + 0.9856474 * d + 1.915 * math.sin(g) + 0.020 * math.sin(2 * g))
    eps = math.radians(23.439)
    return math.degrees(math.atan2(math.cos(eps) * math.sin(lam), math.cos(lam)))


def orbit_class(line1: str, line2: str) -> str:
    """The orbit class of issue 22 point 1 from the mean elements (sgp4's reading of the TLE):
    period, eccentricity, inclination, perigee and mean altitude, the node's J2 drift
    (Vallado 2013 Eq. 9-41) and the local time of the ascending node; "other" for an orbit
    of none of them (a 6 h MEO, say)."""
    s = Satrec.twoline2rv(line1, line2)
    n_rad_s = s.no_kozai / 60.0
    a_km = (MU_KM3_S2 / n_rad_s ** 2) ** (1 / 3)
    e, i_deg = s.ecco, math.degrees(s.inclo)
    period_h = 2 * math.pi / n_rad_s / 3600
    perigee_km, mean_alt_km = a_km * (1 - e) - RE_KM, a_km - RE_KM
    node_deg_day = math.degrees(-1.5 * n_rad_s * J2 * (RE_KM / (a_km * (1 - e * e))) ** 2
                                * math.cos(s.inclo)) * 86400
    ltan_h = (12 + (math.degrees(s.nodeo) - _sun_ra_deg(s.jdsatepoch + s.jdsatepochF)) / 15) % 24
    sso = abs(node_deg_day - SUN_SYNC_DEG_DAY) < 0.05
    if 23.0 < period_h < 25.0 and e < 0.1:
        return "equatorial GEO" if i_deg < 1.0 else "inclined GEO"
    if e > 0.6:
        return "highly eccentric"
    if i_deg > 90 and not sso:
        return "retrograde, not SSO"
    if mean_alt_km > 2000:
        return "GNSS / MEO" if 8 < period_h < 20 else "other"
    if perigee_km < 300:
        return "very low LEO"
    if i_deg < 5:
        return "equatorial LEO"
    if sso:
        dawn_dusk = min(abs(ltan_h - 6), abs(ltan_h - 18)) < 1.0
        return "dawn-dusk SSO" if dawn_dusk else "SSO like CBERS-4A"
    return "inclined LEO"


def test_the_classes_are_told_apart_from_the_elements():
    """The rule gives the known answer for satellites whose orbits are well known."""
    cat = _catalogue()
    assert orbit_class(*cat[44883][1:]) == "SSO like CBERS-4A"     # CBERS-4A, 10:30 descending
    assert orbit_class(*cat[25544][1:]) == "inclined LEO"          # the ISS, 51.6 deg
    assert orbit_class(*cat[28358][1:]) == "equatorial GEO"
    assert orbit_class(*cat[41032][1:]) == "highly eccentric"      # Molniya


def test_the_sweep_covers_every_orbit_class():
    """Every class of issue 22 point 1, each satellite's class computed from its elements,
    at least three of each where the catalogue holds three; at least 40 satellites."""
    cat = _catalogue()
    assert len(sweep.SATELLITES) >= 40
    wrong = {n: (klass, orbit_class(*cat[n][1:])) for n, (_, klass) in sweep.SATELLITES.items()
             if orbit_class(*cat[n][1:]) != klass}
    assert not wrong, f"stated class, computed class: {wrong}"
    for n, (name, _) in sweep.SATELLITES.items():
        assert name.split()[0].upper() in cat[n][0].upper() or n == 44883, (n, name, cat[n][0])
    in_sweep = Counter(klass for _, klass in sweep.SATELLITES.values())
    in_catalogue = Counter(orbit_class(*v[1:]) for v in cat.values())
    assert set(in_sweep) == set(sweep.CLASSES)
    short = {k: (in_sweep[k], in_catalogue[k]) for k in sweep.CLASSES
             if in_sweep[k] < min(3, in_catalogue[k])}
    assert not short, f"class: (in the sweep, in the catalogue) {short}"
    assert sweep.BOOKS == (28358, 41032)
    assert [sweep.SATELLITES[n][1] for n in sweep.BOOKS] == ["equatorial GEO", "highly eccentric"]


def test_the_sweep_runs_every_chapter():
    assert [p.stem for p in sweep.chapters()] == ["01-frames", "02-orbit", "03-srp-theory",
                                                   "04-simulation", "05-environment", "06-momentum"]


def _with_false_claim(tmp_path: Path) -> Path:
    """A temporary copy of chapter 01 whose last code cell is a claim that is false."""
    nb = nbformat.read(sweep.chapters()[0], as_version=4)
    last = [c for c in nb.cells if c.cell_type == "code"][-1]
    last.source = ('from cbers_srp import prose\n'
                   'prose.claim(False, "the sweep sees this claim fail", "made false by the test")')
    path = tmp_path / "01-frames-false-claim.ipynb"
    nbformat.write(nb, path)
    return path


def test_the_sweep_fails_naming_the_satellite_the_chapter_and_the_claim(tmp_path, capsys):
    """Two satellites on a chapter with one claim made false: two failures, both listed
    (the first does not stop the sweep), each naming the satellite, the chapter and the
    claim's words."""
    chapter = _with_false_claim(tmp_path)
    failures = sweep.sweep([44883, 28358], [chapter], workers=2)
    assert failures == [
        f"44883 CBERS 4A (SSO like CBERS-4A), {chapter.stem}: ClaimError: the book says 'the sweep "
        f"sees this claim fail', which is false for this TLE: made false by the test",
        f"28358 INTELSAT 10-02 (equatorial GEO), {chapter.stem}: ClaimError: the book says 'the "
        f"sweep sees this claim fail', which is false for this TLE: made false by the test",
    ], failures
    assert "2 notebooks (2 satellites x 1 chapters)" in capsys.readouterr().out


def test_the_sweep_finds_what_the_page_checks_forbid_in_outputs(tmp_path):
    """An output that shows nan, a path of this machine or a Python warning fails, each
    named; a clean notebook passes."""
    nb = nbformat.v4.new_notebook()
    nb.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3", "language": "python"}
    nb.cells = [nbformat.v4.new_code_cell(s) for s in (
        "print('the mean is', float('nan'))",
        f"print('read from {tmp_path}/elements.tle')",
        "import warnings\nwarnings.warn('the span passes 30 days')",
        "print('all is well: 42 km')",
    )]
    path = tmp_path / "outputs.ipynb"
    nbformat.write(nb, path)
    before = dict(os.environ)
    problems, _ = sweep.run_chapter(44883, path)
    assert dict(os.environ) == before          # the kernel's settings are not left behind
    assert problems[0].startswith("code cell 1 (stdout output) shows 'nan'"), problems
    assert problems[1].startswith("code cell 2 (stdout output): an absolute path"), problems
    # the warning, and the path of the kernel's cell file that warnings print with it
    assert {p.split(": ")[0] for p in problems[2:]} == {"code cell 3 (stderr output)"}, problems
    assert any("a Python warning" in p for p in problems[2:]), problems
    nb.cells = nb.cells[3:]
    nbformat.write(nb, path)
    assert sweep.run_chapter(44883, path)[0] == []


def test_a_cell_error_is_its_first_line():
    class Err(Exception):
        ename, evalue = "ClaimError", "the book says 'x', which is false\nmore"
    assert sweep._first_line(Err()) == "ClaimError: the book says 'x', which is false"


@pytest.mark.parametrize("argv", [["--sat", "99999999", "--chapter", "01-frames", "--no-books"]])
def test_an_unknown_satellite_fails_in_one_line(argv, capsys):
    assert sweep.main(argv) == 1
    err = [ln for ln in capsys.readouterr().err.splitlines() if ln.strip()]
    assert err[0] == "make sweep: 1 failure(s):"
    assert err[1].startswith("  99999999 NORAD 99999999 (?), 01-frames: ")


def test_the_sweep_sees_every_class_first():
    order = sweep.by_class()
    assert sorted(order) == sorted(sweep.SATELLITES)
    assert [sweep.SATELLITES[n][1] for n in order[:len(sweep.CLASSES)]] == list(sweep.CLASSES)


def test_a_failed_book_is_named_by_its_errors():
    output = ("reading sources...\n"
              "notebooks/02-orbit.ipynb: failed before Sphinx (CellExecutionError; ClaimError: "
              "the book says 'x', which is false for this TLE); Sphinx executes it again\n"
              "\x1b[31mClaimError\x1b[39m                 Traceback (most recent call last)\n"
              "\x1b[31mClaimError\x1b[39m: the book says 'x', which is false for this TLE\n"
              "\x1b[31mClaimError\x1b[39m: the book says 'x', which is false for this TLE\n"
              "page check: notebooks/04-simulation.html: a Python warning: ...\n"
              "make book: the build failed (jupyter-book exited with status 1).\n")
    assert sweep._book_errors(output) == [
        "notebooks/02-orbit.ipynb: failed before Sphinx (CellExecutionError; ClaimError: the book "
        "says 'x', which is false for this TLE); Sphinx executes it again",
        "ClaimError: the book says 'x', which is false for this TLE",
        "page check: notebooks/04-simulation.html: a Python warning: ...",
        "make book: the build failed (jupyter-book exited with status 1)."]
