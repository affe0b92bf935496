"""Chapter 06, the momentum budget: the package pieces it stands on (cbers_srp.budget), the
numbers its built page glues, and its exercises' solutions, each against something
independent: a second method, a closed form pasted here, or issue 13's published values."""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pytest

from notebook_run import book_glue

from cbers_srp import budget, dumping
from cbers_srp import momentum as mo
from cbers_srp.tle import load_tle
from cbers_srp.torque_table import run_torques

ROOT = Path(__file__).resolve().parents[1]

# Eq. 5.12-5.14 as printed (report ch. 5, Fuming & Kuga 1999), N m.
A_FK, A_X, A_Z = 4.64e-4, 3.84e-6, 4.13e-6

_SUPERSCRIPT = str.maketrans("⁻⁰¹²³⁴⁵⁶⁷⁸⁹", "-0123456789")


def number(text: str) -> float:
    """The first number of a glued text: '2.69 N m s', '2.05 × 10⁻⁴ N m', '27,000 A m²',
    '50.0 %' (a share: 0.5)."""
    m = re.search(r"([\u2212-]?\d[\d,]*(?:\.\d+)?)(?: × 10([⁻⁰¹²³⁴⁵⁶⁷⁸⁹]+))?( ?%)?", text)
    assert m, f"no number in {text!r}"
    x = float(m.group(1).replace(",", "").replace("\u2212", "-"))
    if m.group(2):
        x *= 10.0 ** int(m.group(2).translate(_SUPERSCRIPT))
    return x / 100.0 if m.group(3) else x


def sig2(x: float) -> float:
    return float(f"{x:.2g}")


# --------------------------------------------------------------------------- cbers_srp.budget

def test_the_shadowed_facet_torque_is_the_lit_one_times_the_visible_fraction():
    # budget_run takes the shadow out of the torque and multiplies it back in: the same
    # numbers as a run with the conical shadow in the torque, to 1e-18 N m.
    tle = load_tle()
    t = np.arange(0.0, tle.period_s, 10.0)
    run = budget.budget_run(tle, t, propagator="kepler")
    direct, _ = run_torques(tle, t, ("srp",), propagator="kepler", shadow="conical")
    n = direct[["Nx_Nm", "Ny_Nm", "Nz_Nm"]].to_numpy()
    assert 0.3 < (run.shadow < 1.0).mean() < 0.4                 # the orbit has its eclipse
    assert np.abs(run.torques["facets_shadow"] - n).max() < 1e-18


def test_the_issue_13_impulses_for_the_default_tle():
    # Issue 13: default TLE, one orbit, Kepler: 2.69, 1.84 and 1.19 N m s.
    tle = load_tle()
    run = budget.budget_run(tle, np.arange(0.0, tle.period_s, 10.0), propagator="kepler")
    per = run.budget()["impulse_per_orbit_Nms"]
    assert per["fk"] == pytest.approx(2.69, abs=0.005)
    assert per["facets_lit"] == pytest.approx(1.84, abs=0.005)
    assert per["facets_shadow"] == pytest.approx(1.19, abs=0.005)


def test_sampled_orbits_agree_with_a_continuous_run():
    # A second method: the impulse over the same nodal period, read from a continuous SGP4 run
    # at 10 s (trapezoid, Hermite at the ends), against each sampled orbit's own grid of 600
    # steps, within 2e-3 N m s; and the nodal period against the continuous run's nodes.
    tle = load_tle()
    days = 2.0
    sampled = budget.sampled_orbits(tle, days, every_s=tle.period_s * 3.0)
    t = np.arange(0.0, days * 86400.0, 10.0)
    run = budget.budget_run(tle, t, propagator="sgp4")
    assert sampled.start_s.size >= 9
    assert sampled.start_s[-1] + sampled.period_s <= days * 86400.0
    for k, start in enumerate(sampled.start_s):
        b = np.array([start, start + sampled.period_s])
        per = mo.per_orbit_impulse(run.t_s, run.torques, run.body_frame, b)
        for key in budget.BUDGET_TORQUES:
            assert np.linalg.norm(sampled.impulse_Nms[key][k]) == pytest.approx(
                per[key].iloc[0], abs=2e-3), (k, key)
    assert sampled.period_s == pytest.approx(np.diff(run.boundaries_s).mean(), abs=0.05)
    assert sampled.start_s[0] == pytest.approx(run.boundaries_s[0], abs=0.05)  # the first node


def test_build_up_sums_the_sampled_orbits():
    tle = load_tle()
    s = budget.sampled_orbits(tle, 3.0)
    gap = np.diff(s.start_s) / s.period_s
    up = s.build_up_Nms("fk")
    assert np.array_equal(up[0], np.zeros(3))
    assert np.abs(up[-1] - (s.impulse_Nms["fk"][:-1] * gap[:, None]).sum(axis=0)).max() < 1e-12


def test_budget_refuses_bad_spans():
    tle = load_tle()
    with pytest.raises(ValueError, match="days"):
        budget.sampled_orbits(tle, 0.01)
    with pytest.raises(ValueError, match="samples"):
        budget.sampled_orbits(tle, 2.0, samples=3)
    with pytest.raises(ValueError, match="no whole orbit"):
        budget.budget_run(tle, np.arange(0.0, 1000.0, 10.0))


# --------------------------------------------------------------------------- the built chapter

@pytest.fixture(scope="module")
def glued():
    """{key: text} that chapter 06 of the default book glued."""
    from test_book_browser import current_book

    html = current_book()
    page = html.parent / "jupyter_execute" / "notebooks" / "06-momentum.ipynb"
    return {k: v.strip("'\"") for k, v in book_glue(page).items()}


def test_chapter_06_states_the_issue_13_impulses(glued):
    # Issue 13's "done when": 2.69, 1.84, 1.19 N m s, to 2 significant digits.
    for key, value in (("impulse_fk", 2.69), ("impulse_lit", 1.84), ("impulse_shadow", 1.19)):
        assert sig2(number(glued[key])) == sig2(value), (key, glued[key])
        assert glued[key] == f"{value:.2f} N m s"


def test_exercise_1_closed_form(glued):
    period = load_tle().period_s
    exact = period * (A_FK - 4.0 * (A_X + A_Z) / (3.0 * math.pi))      # pasted formula
    assert number(glued["ex1_closed"]) == pytest.approx(exact, abs=1e-3)
    assert number(glued["ex1_numeric"]) == pytest.approx(exact, abs=1e-3)


def test_exercise_2_body_fixed_torques(glued):
    # N y_b builds up N t; N x_b stays within 2 N T / 2 pi (a circular orbit: e = 1.5e-4).
    period = load_tle().period_s
    n = number(glued["ex2_torque"])
    t_end = np.arange(0.0, 2 * period, 10.0)[-1]
    assert number(glued["ex2_y"]) == pytest.approx(n * t_end, rel=1e-3)
    bound = 2 * n * period / (2 * math.pi)
    assert number(glued["ex2_x_bound"]) == pytest.approx(bound, rel=1e-3)
    assert number(glued["ex2_x_peak"]) == pytest.approx(bound, rel=2e-3)
    assert number(glued["ex2_x_peak"]) <= bound * (1 + 1e-3)


def test_exercise_3_dipole_is_rate_over_field(glued):
    rate = number(glued["ex3_rate"])                          # N m
    field = number(glued["ex3_field"]) * 1e-6                 # µT -> T
    assert number(glued["ex3_dipole"]) == pytest.approx(rate / field, rel=0.01)


def test_exercise_4_steady_law_shares(glued):
    # A field turning uniformly in a plane: <1 - (b . r)^2> = 1/2 for R in the plane, 1 across.
    assert number(glued["ex4_in_plane"]) == pytest.approx(0.5, abs=1e-3)
    assert number(glued["ex4_across"]) == pytest.approx(1.0, abs=1e-3)


def test_exercise_4_closed_form_in_the_package():
    # The same closed form straight from cbers_srp.dumping, at a step that does not divide
    # the turn: 1/2 and 1 to 1e-4.
    t = np.linspace(0.0, 5000.0, 1777)
    ang = 2 * np.pi * t / 5000.0
    field = 3e4 * np.column_stack([np.cos(ang), np.sin(ang), np.zeros_like(ang)])
    share = dumping.dumping_budget(t, field, np.eye(3), np.array([1e-4, 0.0, 0.0])).share_unlimited
    assert share == pytest.approx(0.5, abs=1e-4)
    share = dumping.dumping_budget(t, field, np.eye(3), np.array([0.0, 0.0, 1e-4])).share_unlimited
    assert share == pytest.approx(1.0, abs=1e-4)
