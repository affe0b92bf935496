"""Tests of cbers_srp.coarse: the slowly varying inputs of the environment's torques on a
coarse grid, interpolated to every epoch.  The nodes and the Lagrange weights against their
definitions (exact at the nodes, exact for cubics), and the torques against the full
evaluation at every epoch: within 0.5 % of each torque's peak at the default steps, over
four days of the year from the Table 6.1 TLE's epoch that stand for it: January and August,
and the days where ``make bench`` finds the year's worst error, the aerodynamic torque's
(day 97: 0.28 % of the year's peak, against 0.11 % on the other two) and the albedo's
(day 283: 0.20 %).  Each day's error is over that day's own peak, so no smaller than its
share of the year's (``make bench``, benchmarks/results.md, measures the whole year and
lists where each torque's worst falls)."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from cbers_srp.coarse import (COARSE_MIN_EPOCHS, check_env_step, coarse_nodes,
                              interpolate_nodes, lagrange_weights)
from cbers_srp.environment import INCLUDE_ALL, dominance_table, environment_torques
from cbers_srp.geometry import compute_geometry
from cbers_srp.orbit import PropagationRangeWarning
from cbers_srp.tle import load_tle
from cbers_srp.torque_models import ALBEDO_STEP_S, DENSITY_STEP_S, FIELD_STEP_S, torque_models
from cbers_srp.torque_table import tabulate

TLE = load_tle()
SLOW = ("albedo", "aero", "magnetic")


def test_nodes_are_epochs_a_step_apart_with_the_last():
    t = np.arange(1000) * 10.0
    nodes = coarse_nodes(t, 60.0).nodes
    assert nodes[0] == 0 and nodes[-1] == 999
    assert np.all(np.diff(nodes)[:-1] == 6) and np.diff(nodes)[-1] <= 6
    # An uneven axis: the first epoch at or after each multiple of the step.
    u = np.cumsum(np.r_[0.0, np.tile([7.0, 13.0], 400)])
    nodes = coarse_nodes(u, 100.0).nodes
    grid = u[0] + 100.0 * np.arange(int((u[-1] - u[0]) // 100.0) + 1)
    assert np.array_equal(nodes, np.unique(np.r_[np.searchsorted(u, grid), u.size - 1]))
    # Breaks: each segment starts its own grid, with its first and last epoch, and a
    # stencil stays inside its segment; a segment too short for four nodes is all nodes.
    grid = coarse_nodes(t, 60.0, breaks=(500, 503))
    assert {499, 500, 502, 503} <= set(grid.nodes) and 501 in grid.nodes
    starts = grid.starts(np.arange(1000))
    seg = np.searchsorted([500, 503], np.arange(1000), side="right")
    node_seg = np.searchsorted([500, 503], grid.nodes, side="right")
    far = seg != 1
    assert np.all(node_seg[starts[far]] == seg[far]) and np.all(node_seg[starts[far] + 3] == seg[far])
    assert coarse_nodes(t, 0.0) is None                 # full evaluation
    assert coarse_nodes(t, 10.0) is None                # a node at every epoch: no gain
    assert coarse_nodes(t[:12], 60.0) is None           # three nodes: no cubic
    assert coarse_nodes(t[:7], 10.0) is None


def test_lagrange_weights_are_exact_at_nodes_and_for_cubics():
    rng = np.random.default_rng(3)
    tn = np.cumsum(rng.uniform(50.0, 70.0, 12))
    t = np.sort(rng.uniform(tn[0], tn[-1], 500))
    start = np.clip(np.searchsorted(tn, t, side="right") - 2, 0, tn.size - 4)
    w = lagrange_weights(tn, start, t)
    assert np.allclose(w.sum(axis=0), 1.0, rtol=0, atol=1e-12)
    cubic = 3.0 - 2e-2 * tn + 4e-5 * tn ** 2 - 1e-7 * tn ** 3
    exact = 3.0 - 2e-2 * t + 4e-5 * t ** 2 - 1e-7 * t ** 3
    assert np.allclose(interpolate_nodes(cubic, start, w), exact, rtol=1e-12)
    # At a node: its own value, bit for bit.
    at = np.clip(np.arange(12) - 1, 0, 8)
    wn = lagrange_weights(tn, at, tn)
    vals = rng.normal(size=(12, 3))
    assert np.array_equal(interpolate_nodes(vals, at, wn), vals)
    # In log: exp of the interpolated logarithm, positive.
    dens = np.exp(-tn / 50.0)
    got = interpolate_nodes(dens, start, w, log=True)
    assert np.all(got > 0) and np.allclose(got, np.exp(-t / 50.0), rtol=1e-12)


def test_env_step_is_checked_at_the_edge():
    assert check_env_step(None) is None and check_env_step(0) == 0.0 and check_env_step(90) == 90.0
    for bad in (-1.0, np.inf, np.nan, "60", True, [60]):
        with pytest.raises(ValueError, match="^env_step_s: "):
            check_env_step(bad)
    with pytest.raises(ValueError, match="^env_step_s: "):
        environment_torques(TLE, np.arange(10) * 10.0, env_step_s=-5)


def test_only_the_environments_slow_inputs_are_interpolated():
    slow = {m.name: m.slow_step_s for m in torque_models() if m.slow_inputs is not None}
    assert slow == {"albedo": ALBEDO_STEP_S, "aero": DENSITY_STEP_S, "magnetic": FIELD_STEP_S}
    assert all(m.slow_inputs is None for m in torque_models() if m.name not in slow)


def _errors(t, **kw):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", PropagationRangeWarning)
        full = environment_torques(TLE, t, env_step_s=0)
        fast = environment_torques(TLE, t, **kw)
    assert list(full.columns) == list(fast.columns) and full.index.equals(fast.index)
    out = {}
    for m in torque_models(environmental=True):
        cols = [m.column(f"N{a}_Nm") for a in "xyz"]
        peak = full[m.column("N_norm_Nm")].max()
        out[m.name] = float(np.abs(fast[cols].to_numpy() - full[cols].to_numpy()).max() / peak)
    return full, fast, out


@pytest.mark.parametrize("day", [0.5, 96.5, 182.5, 282.5])
def test_default_steps_stay_within_half_a_percent_of_each_peak(day):
    # One day at 10 s (16 orbits) across a UTC midnight (where NRLMSIS's density jumps): in
    # January and in August, and around the year's worst epochs of the aerodynamic (day 97)
    # and the albedo torque (day 283) in make bench.  The terminator, the eclipses, the beta
    # angle and the field's and the air's daily pattern all pass through each.
    t = day * 86400.0 + np.arange(0.0, 86400.0, 10.0)
    full, fast, err = _errors(t)
    assert err["srp"] == 0.0 and err["gravity_gradient"] == 0.0  # not interpolated
    for name in SLOW:
        assert 0.0 < err[name] < 0.005, (name, err[name])
    # The extra columns too: the parts of the albedo, the density, the field's norm.
    for c in ("albedo_reflected_N_norm_Nm", "albedo_ir_N_norm_Nm", "density_kg_m3", "B_norm_nT"):
        assert np.abs(fast[c] - full[c]).max() < 0.005 * full[c].abs().max(), c
    # At the nodes of all three grids (every 360 s here: midnight is one) the numbers are
    # the full ones.
    nodes = np.arange(0, t.size, 36)
    assert np.array_equal(fast.to_numpy()[nodes], full.to_numpy()[nodes])
    # The density's jump at midnight is the model's: kept, not smoothed over.
    rho = full["density_kg_m3"].to_numpy()
    second = np.abs(np.diff(np.log(rho), 2))
    assert second[4318] > 10 * np.median(second)  # the jump: a kink in log rho at midnight
    assert np.array_equal(fast["density_kg_m3"].to_numpy()[4319:4321], rho[4319:4321])


def test_a_coarser_step_is_less_accurate_and_the_error_is_measured():
    t = np.arange(0.0, 43200.0, 10.0)
    _, _, fine = _errors(t, env_step_s=60.0)
    _, _, coarse = _errors(t, env_step_s=600.0)
    for name in SLOW:
        assert coarse[name] > 3 * fine[name] > 0.0


def test_chunks_do_not_change_the_coarse_numbers():
    t = np.arange(0.0, 4 * 86400.0, 10.0)  # several default chunks
    whole = environment_torques(TLE, t, chunk_size=t.size)
    for chunk in (1000, 7777, 16384):
        part = environment_torques(TLE, t, chunk_size=chunk)
        assert np.array_equal(part.to_numpy(), whole.to_numpy()), chunk


def test_short_runs_are_evaluated_in_full_and_tabulate_agrees():
    t = np.arange(0.0, 6000.0, 10.0)  # one orbit: under COARSE_MIN_EPOCHS
    assert t.size < COARSE_MIN_EPOCHS
    assert np.array_equal(environment_torques(TLE, t).to_numpy(),
                          environment_torques(TLE, t, env_step_s=0).to_numpy())
    # Asked for explicitly, a short run is interpolated too, and tabulate on a geometry
    # gives what the pass gives.
    g = compute_geometry(TLE, t)
    a = tabulate(g, INCLUDE_ALL, altitude=True, env_step_s=60.0)
    b = environment_torques(TLE, t, env_step_s=60.0)
    assert np.array_equal(a.to_numpy(), b.to_numpy())
    assert not np.array_equal(a.to_numpy(), environment_torques(TLE, t).to_numpy())
    d = dominance_table(TLE, step_s=20.0)
    assert np.array_equal(d.to_numpy(), dominance_table(TLE, step_s=20.0, env_step_s=0).to_numpy())
