"""cbers_srp.orbit_facts and prose.noise_free: the facts chapters 04-06 choose their words
from, each against an independent number (a synthetic case whose answer is known, a closed
form, the formula evaluated directly)."""

import math

import numpy as np
import pandas as pd
import pytest

from cbers_srp import momentum, orbit_facts, prose, seasons
from cbers_srp.srp import fuming_kuga_norm_Nm


def test_noise_free_zeroes_only_what_is_below_the_noise():
    x = np.array([-8.2e-24, 3.16e-4, 2.9e-9, 0.0])
    got = prose.noise_free(x, 3.16e-4)
    assert got.tolist() == [0.0, 3.16e-4, 2.9e-9, 0.0]
    assert prose.noise_free(3.88e-23, 1e-5) == 0.0
    assert prose.noise_free(-2e-5, 1e-5, rel=0.5) == -2e-5
    for bad in ({"scale": 0.0}, {"scale": -1.0}, {"scale": 1.0, "rel": 1.5}):
        with pytest.raises(ValueError):
            prose.noise_free(1.0, **bad)
    with pytest.raises(ValueError, match="x"):
        prose.noise_free("0.1", 1.0)


def _orbits(n, period_s=6000.0):
    t0 = np.datetime64("2020-01-01T00:00:00", "ns")
    starts = t0 + (np.arange(n) * period_s * 1e9).astype("timedelta64[ns]")
    return pd.DataFrame({"start": starts, "duration_s": np.full(n, period_s)})


T0 = np.datetime64("2020-01-01T00:00:00", "ns")


def _eclipses(entries_s, length_s):
    entry = T0 + (np.asarray(entries_s) * 1e9).astype("timedelta64[ns]")
    exit_ = entry + np.timedelta64(int(length_s * 1e9), "ns")
    n = len(entries_s)
    return pd.DataFrame({"penumbra_entry": entry, "penumbra_exit": exit_,
                         "umbra_s": np.full(n, length_s - 20.0), "shadow_s": np.full(n, length_s)})


def test_eclipse_per_orbit_gives_each_orbit_its_own_eclipse():
    # Eclipses of 2000 s, one per revolution, whose entries jitter by 15 s about the nodes of
    # node-to-node orbits of 6000 s. Binned by the orbit they begin in, one orbit gets two
    # (4000 s, a spike) and the next none (a drop); each eclipse is one orbit's.
    orbits = _orbits(40)
    k = np.arange(41)
    ecl = _eclipses(6000.0 * k + 15.0 * (-1.0) ** k, 2000.0)
    starts = orbits["start"].to_numpy()
    binned = np.bincount(np.searchsorted(starts, ecl["penumbra_entry"].to_numpy(), side="right") - 1,
                         minlength=40)
    assert binned.max() == 2 and binned.min() == 0                 # the artefact exists
    rows = orbit_facts.eclipse_per_orbit(ecl, orbits)
    assert (rows["shadow_s"] == 2000.0).all()                      # no spike, no drop
    assert len(rows) == 40


def test_eclipse_runs_name_free_spells_when_eclipses_are_the_rule():
    orbits = _orbits(30)
    lit_gap = [k for k in range(30) if not 10 <= k < 14]           # four orbits without eclipse
    rows = orbit_facts.eclipse_per_orbit(_eclipses(6000.0 * np.array(lit_gap) + 100.0, 2000.0), orbits)
    runs = orbit_facts.eclipse_runs(rows)
    assert (runs["n_eclipsed"], runs["n_orbits"]) == (26, 30)
    assert runs["words_for"] == "free"
    assert [n for _, _, n in runs["free"]] == [4]
    assert [n for _, _, n in runs["seasons"]] == [10, 16]
    few = orbit_facts.eclipse_per_orbit(_eclipses(6000.0 * np.arange(3) + 100.0, 2000.0), orbits)
    assert orbit_facts.eclipse_runs(few)["words_for"] == "seasons"
    none = orbit_facts.eclipse_per_orbit(_eclipses([], 2000.0), orbits)
    assert orbit_facts.eclipse_runs(none)["n_eclipsed"] == 0 and len(none) == 30


def test_half_orbit_shadow_finds_the_dark_arc():
    u = np.arange(0.0, 360.0, 0.1)
    dark = (u >= 312.8) | (u <= 79.1)                              # chapter 04's CBERS-4A orbit
    got = orbit_facts.half_orbit_shadow(u, np.where(dark, 0.0, 1.0))
    assert got["node_half_share"] == 1.0
    assert got["dark_from_deg"] == pytest.approx(312.8, abs=0.15)
    assert got["dark_to_deg"] == pytest.approx(79.1, abs=0.15)
    other = orbit_facts.half_orbit_shadow(u, np.where((u > 150.0) & (u < 200.0), 0.3, 1.0))
    assert other["node_half_share"] == 0.0
    assert other["dark_share"] == pytest.approx(50.0 / 360.0, abs=1e-3)
    assert math.isnan(orbit_facts.half_orbit_shadow(u, np.ones_like(u))["node_half_share"])


def test_norm_ripple_repeats_once_per_turn():
    # Eq. 5.12-5.14's norm evaluated directly: not the same a quarter or half turn on, the
    # same at -u; two maxima either side of u = 0 higher than the two either side of 180 deg.
    p = orbit_facts.norm_ripple_pattern()
    u = np.radians(np.arange(0.0, 360.0, 0.25))
    n = fuming_kuga_norm_Nm(u)
    for shift in (90.0, 180.0):
        assert np.abs(fuming_kuga_norm_Nm(u + np.radians(shift)) - n).max() > 1e-3 * p["ripple_Nm"]
    assert np.abs(fuming_kuga_norm_Nm(-u) - n).max() < 1e-12
    assert p["period_deg"] == 360.0 and p["mirror_about_node"]
    assert p["maxima_deg"].size == 4 and p["spacing_deg"].sum() == pytest.approx(360.0)
    near_node = np.cos(np.radians(p["maxima_deg"])) > 0
    assert p["maxima_Nm"][near_node].min() > p["maxima_Nm"][~near_node].max()
    words = orbit_facts.norm_ripple_words(p)
    assert "once per turn of u, not every quarter turn" in words
    assert "symmetric about the node line" in words


def test_plane_turn_is_the_cone_of_the_normal():
    polar = orbit_facts.plane_turn(90.0, 1.0)
    assert polar["normal_deg_day"] == pytest.approx(1.0, rel=1e-4) and not polar["near_equatorial"]
    iss = orbit_facts.plane_turn(51.6, -5.0)
    assert iss["normal_deg_day"] == pytest.approx(5.0 * math.sin(math.radians(51.6)), rel=1e-3)
    geo = orbit_facts.plane_turn(0.06, -0.013)
    assert geo["near_equatorial"] and geo["normal_deg_day"] < 1e-4
    assert orbit_facts.plane_turn(179.5, 0.1)["near_equatorial"]


def test_comparison_rows_give_no_phase_for_a_zero_amplitude():
    cmp = pd.DataFrame({
        "facet_mean_Nm": [1.5e-8, -8.2e-24, 2.9e-9], "facet_amplitude_Nm": [3.16e-4, 3.9e-23, 3.15e-4],
        "facet_phase_deg": [15.5, 73.6, 15.5], "fk_mean_Nm": [3.7e-7, 3.3e-12, 7.0e-12],
        "fk_amplitude_Nm": [4.61e-4, 8.5e-6, 4.60e-4], "fk_phase_deg": [1.6e-7, -4.5e-5, 1.8e-6],
        "amplitude_ratio": [0.686, 4.6e-18, 0.685]}, index=list("xyz"))
    got = orbit_facts.comparison_rows(cmp)
    assert got.loc["y", "facet_mean_Nm"] == 0.0 and got.loc["y", "facet_amplitude_Nm"] == 0.0
    assert math.isnan(got.loc["y", "facet_phase_deg"]) and got.loc["x", "facet_phase_deg"] == 15.5
    assert got.loc["y", "amplitude_ratio"] == 0.0
    assert got.loc["x", "amplitude_ratio"] == pytest.approx(3.16e-4 / 4.61e-4)
    assert got.loc["x", "fk_mean_Nm"] == 3.7e-7 and got.loc["z", "fk_mean_Nm"] == 0.0
    assert (got["fk_phase_deg"] == 0.0).all()


def test_cyclic_peak_is_taken_inside_the_whole_orbits():
    # A torque of constant size turning in inertial axes at twice the orbital rate would be
    # all cyclic; a constant one, all secular. With a constant inertial torque plus a turning
    # one, H - secular inside the whole orbits is the turning torque's integral, bounded by
    # N / (2 w); a span that runs on past the last boundary must not add the extrapolation.
    period = 6000.0
    t = np.arange(0.0, 2.6 * period, 10.0)
    w = 2 * 2 * np.pi / period
    n_turn = 1e-5
    tq = np.column_stack([np.full(t.size, 2e-5), n_turn * np.cos(w * t), n_turn * np.sin(w * t)])
    frames = np.broadcast_to(np.eye(3), (t.size, 3, 3))
    b = np.array([0.0, period, 2 * period])
    budget = momentum.momentum_budget(t, {"k": tq}, frames, b)
    sc = momentum.secular_cyclic(t, tq, frames, b)
    inside = (t >= b[0]) & (t <= b[-1])
    assert budget.loc["k", "cyclic_peak_Nms"] == pytest.approx(
        np.linalg.norm(sc.cyclic_Nms[inside], axis=1).max(), rel=1e-12)
    assert budget.loc["k", "cyclic_peak_Nms"] <= 2 * n_turn / w * 1.01


def test_orbits_of_a_near_equatorial_orbit_are_counted_on_the_fitted_u():
    # u that runs backwards now and then (the wandering node of i = 0.06 deg) still gives
    # equal orbits from the epoch's u.
    t = np.arange(0.0, 3.2 * 86164.0, 600.0)
    rng = np.random.default_rng(1)
    u_true = np.mod(10.0 + 360.0 * t / 86164.0, 360.0)
    u_seen = np.mod(u_true + rng.normal(0.0, 3.0, t.size), 360.0)
    hist = pd.DataFrame({"t_s": t, "arg_latitude_deg": u_seen})
    assert np.any(np.diff(np.unwrap(np.radians(u_seen))) < 0)
    got = seasons.orbit_u_deg(hist)
    assert np.abs((got - u_true + 180.0) % 360.0 - 180.0).max() < 1.0
    assert np.all(np.diff(np.unwrap(np.radians(got))) > 0)
    smooth = pd.DataFrame({"t_s": t, "arg_latitude_deg": u_true})
    assert np.array_equal(seasons.orbit_u_deg(smooth), u_true)
