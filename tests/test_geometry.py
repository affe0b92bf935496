"""cbers_srp.geometry: the one geometry pass.  Its numbers against the plain composition of
the public functions (1e-15 relative), chunk independence, and a count of SGP4 calls: every
run (torque history, every environmental torque, the year of the seasons, the CLI)
propagates each epoch once."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from cbers_srp import cli, environment, seasons, srp
from cbers_srp import tle as tle_module
from cbers_srp.attitude import array_angle_rad, nadir_frame, sun_in_body
from cbers_srp.geometry import Geometry, GeometryRun, compute_geometry
from cbers_srp.orbit import KeplerOrbit, PropagationError, PropagationRangeWarning, sgp4_propagate
from cbers_srp.shadow import shadow_fraction
from cbers_srp.sun import sun_position_km
from cbers_srp.tle import load_tle
from decaying import decaying_tle

TLE = load_tle()
T = np.arange(0.0, 2 * 5832.0, 7.0)  # two orbits, eclipses and penumbrae included


def _close(a, b, rel=1e-15):
    """|a - b| <= rel x the largest |b| of the array (the scale of the quantity)."""
    a, b = np.asarray(a), np.asarray(b)
    scale = np.max(np.abs(b))
    assert np.max(np.abs(a - b)) <= rel * scale, (np.max(np.abs(a - b)), scale)


@pytest.mark.parametrize("propagator", ["sgp4", "kepler"])
@pytest.mark.parametrize("shadow", ["conical", "cylindrical"])
def test_geometry_equals_the_plain_composition_of_the_public_functions(propagator, shadow):
    g = compute_geometry(TLE, T, propagator=propagator, shadow=shadow)
    if propagator == "sgp4":
        r, v = sgp4_propagate(TLE, T)
    else:
        orbit = KeplerOrbit.from_tle(TLE)
        r, v = orbit.propagate(T)
        an = orbit.anomalies(T)
        np.testing.assert_array_equal(g.f_rad, an["f_rad"])
        np.testing.assert_array_equal(g.u_rad, an["u_rad"])
    np.testing.assert_array_equal(g.r_km, r)
    np.testing.assert_array_equal(g.v_km_s, v)
    t_utc = TLE.epoch_datetime64 + (T * 1e9).astype("timedelta64[ns]")
    np.testing.assert_array_equal(g.t_utc, t_utc)
    r_sun = sun_position_km(t_utc)
    np.testing.assert_array_equal(g.r_sun_km, r_sun)
    d = r_sun - r
    dist = np.linalg.norm(d, axis=1)
    _close(g.sun_distance_km, dist)
    _close(g.sun_dir, d / dist[:, None])
    np.testing.assert_allclose(g.shadow, shadow_fraction(r, r_sun, shadow), rtol=0, atol=1e-15)
    assert 0.0 in g.shadow and 1.0 in g.shadow
    assert ((g.shadow > 0) & (g.shadow < 1)).any() == (shadow == "conical")  # penumbra
    frame = nadir_frame(r, v)
    _close(g.body_frame, frame)
    s_body = sun_in_body(frame, d / dist[:, None])
    _close(g.sun_body, s_body)
    alpha = array_angle_rad(s_body)
    _close(g.array_angle_rad, alpha)
    _close(g.array_cos, np.cos(alpha), 2e-15)
    _close(g.array_sin, np.sin(alpha), 2e-15)
    _close(g.cos_u, np.cos(g.u_rad), 2e-15)
    _close(g.sin_u, np.sin(g.u_rad), 2e-15)
    assert g.propagator == propagator and g.shadow_model == shadow and len(g) == T.size


def test_sgp4_anomalies_are_those_of_the_osculating_elements():
    # u: the angle from the ascending node (z x h) to r in the orbit plane, by arccos.
    g = compute_geometry(TLE, T[:500])
    r, v = g.r_km, g.v_km_s
    h = np.cross(r, v)
    node = np.cross([0.0, 0.0, 1.0], h)
    cos_u = np.einsum("ij,ij->i", r, node) / np.linalg.norm(r, axis=1) / np.linalg.norm(node, axis=1)
    u = np.arccos(np.clip(cos_u, -1, 1))
    u = np.where(r[:, 2] >= 0, u, 2 * np.pi - u)
    np.testing.assert_allclose(np.mod(g.u_rad, 2 * np.pi), u, rtol=0, atol=1e-7)
    # f: from the eccentricity vector e = ((v^2 - mu/r) r - (r.v) v) / mu (Vallado 2013 Eq. 2-78).
    mu = 398600.8
    rn = np.linalg.norm(r, axis=1)
    e_vec = ((np.einsum("ij,ij->i", v, v) - mu / rn)[:, None] * r
             - np.einsum("ij,ij->i", r, v)[:, None] * v) / mu
    cos_f = np.einsum("ij,ij->i", e_vec, r) / np.linalg.norm(e_vec, axis=1) / rn
    f = np.arccos(np.clip(cos_f, -1, 1))
    f = np.where(np.einsum("ij,ij->i", r, v) >= 0, f, 2 * np.pi - f)
    np.testing.assert_allclose(np.mod(g.f_rad, 2 * np.pi), f, rtol=0, atol=1e-6)


def test_chunks_do_not_change_a_bit_and_whole_equals_chunks():
    whole = compute_geometry(TLE, T, chunk_size=T.size)
    for chunk in (1, 97, 4096):
        part = compute_geometry(TLE, T[:400] if chunk == 1 else T, chunk_size=chunk)
        for name in ("r_km", "sun_body", "shadow", "body_frame", "array_angle_rad", "f_rad", "u_rad",
                     "cos_u", "sun_distance_km"):
            np.testing.assert_array_equal(getattr(part, name), getattr(whole, name)[:len(part)], name)
    run = GeometryRun(TLE, T, chunk_size=1000)
    for sl, g in run.chunks():
        assert isinstance(g, Geometry) and len(g) == sl.stop - sl.start
        np.testing.assert_array_equal(g.sun_body, whole.sun_body[sl])


def test_utc_converted_chunk_by_chunk_is_the_whole_axis_to_the_nanosecond():
    """Seconds are turned into UTC per chunk (GeometryRun.utc) and written chunk by chunk
    into the table's index: the same nanoseconds as one conversion of the whole axis
    (orbit.time_axis), ties of the rounding included; the Sun's grid from the axis's ends
    is the grid from all of it."""
    from cbers_srp.orbit import time_axis
    from cbers_srp.sun import SunGrid
    from cbers_srp.torque_table import run_torques

    t = np.concatenate([T, T[-1] + np.array([0.5e-9, 1.5e-9, 2.5e-9, 0.1234567891])])
    whole = time_axis(t, TLE.epoch_datetime64).t_utc
    run = GeometryRun(TLE, t, chunk_size=999)
    np.testing.assert_array_equal(np.concatenate([g.t_utc for _, g in run.chunks()]), whole)
    np.testing.assert_array_equal(run.utc(np.array([3, 1500, t.size - 1])), whole[[3, 1500, -1]])
    np.testing.assert_array_equal(run.t_utc, whole)
    table = run_torques(TLE, t, ("srp",), chunk_size=999).table
    np.testing.assert_array_equal(table.index.to_numpy(), whole)
    full, ends = SunGrid.covering(whole), SunGrid.covering(whole[[0, -1]], n_times=whole.size)
    assert full.k0 == ends.k0
    np.testing.assert_array_equal(full.xp, ends.xp)
    np.testing.assert_array_equal(full.fp, ends.fp)


def test_orbital_rate_and_without_shadow():
    g = compute_geometry(TLE, T[:50])
    w = g.orbital_rate_body_rad_s()
    # A near-circular orbit turns at the mean motion: 2 pi / period, about -y_b.
    assert np.allclose(w[:, 1], -2 * np.pi / TLE.period_s, rtol=3e-3)
    assert np.all(w[:, [0, 2]] == 0.0)
    lit = g.without_shadow()
    assert np.all(lit.shadow == 1.0) and lit.shadow_model is None
    np.testing.assert_array_equal(lit.sun_body, g.sun_body)


@pytest.mark.parametrize("run", [compute_geometry, srp.torque_history,
                                 environment.environment_torques])
def test_every_entry_refuses_bad_input_the_same_way(run):
    # The checks live in GeometryRun only: each entry point gives the same messages.
    for kw, match in (({"propagator": "numerical"}, "^propagator"), ({"shadow": "umbra"}, "^shadow"),
                      ({"chunk_size": 0}, "^chunk_size"), ({"spacecraft": "CBERS-4A"}, "^spacecraft")):
        with pytest.raises(ValueError, match=match):
            run(TLE, T, **kw)
    with pytest.raises(ValueError, match="^t: times must be sorted"):
        run(TLE, T[::-1])
    with pytest.raises(ValueError, match="^tle: expected"):
        run(42, T)
    assert len(run(TLE.to_text(), np.array([], dtype=float))) == 0


# --- one SGP4 call per epoch ----------------------------------------------------------------

class _CountingSatrec:
    """A Satrec stand-in that counts the epochs given to sgp4_array."""

    def __init__(self, sat, counter):
        self._sat, self._counter = sat, counter

    def __getattr__(self, name):
        return getattr(self._sat, name)

    def sgp4_array(self, jd, fr):
        self._counter.append(np.size(jd))
        return self._sat.sgp4_array(jd, fr)


@pytest.fixture
def sgp4_epochs(monkeypatch):
    """The list of the epoch counts of every Satrec.sgp4_array call made (through
    elements.satrec(), the one way the package gets its SGP4 satellite)."""
    calls: list[int] = []
    real = tle_module.Tle.satrec

    def satrec(self):
        return _CountingSatrec(real(self), calls)

    monkeypatch.setattr(tle_module.Tle, "satrec", satrec)
    return calls


def test_each_run_propagates_each_epoch_once(sgp4_epochs, tmp_path, capsys):
    t = np.arange(0.0, 3000.0, 10.0)
    srp.torque_history(TLE, t, chunk_size=64)
    assert sum(sgp4_epochs) == t.size
    sgp4_epochs.clear()
    environment.environment_torques(TLE, t[:40])  # every environmental torque
    assert sum(sgp4_epochs) == 40
    sgp4_epochs.clear()
    environment.dominance_table(TLE, step_s=600.0)  # one geometry for four tables
    assert sum(sgp4_epochs) == int(np.floor(TLE.period_s / 600.0 + 0.5)) + 1
    sgp4_epochs.clear()
    year = seasons.year_history(TLE, days=1.0, step_s=120.0)
    assert sum(sgp4_epochs) == len(year["history"]) == 721
    sgp4_epochs.clear()
    assert cli.main(["simulate", "--no-figures", "--step", "30", "--out", str(tmp_path / "o")]) == 0
    capsys.readouterr()
    assert sum(sgp4_epochs) == int(np.floor(TLE.period_s / 30.0)) + 1


def test_sgp4_error_counts_the_whole_run_in_any_chunk_size(sgp4_epochs):
    bad = decaying_tle()
    t = np.arange(0.0, 86400.0, 60.0)
    with pytest.raises(PropagationError) as whole:
        sgp4_propagate(bad, t)
    assert whole.value.index > 5
    count = f"{np.count_nonzero(t >= whole.value.seconds_since_epoch)} of {t.size} times fail"
    for chunk in (5, 64, 100_000):
        sgp4_epochs.clear()
        with pytest.raises(PropagationError) as chunked:
            srp.torque_history(bad, t, chunk_size=chunk)
        assert chunked.value.index == whole.value.index
        assert str(chunked.value) == str(whole.value) and count in str(whole.value)
        assert sum(sgp4_epochs) == t.size  # the count propagates the rest once, no more


def test_cli_reports_the_whole_runs_first_failure_and_count(tmp_path, capsys):
    # Issue 14: the CLI said "t[0] ... 27 of 27 times fail" (one slice) where the library
    # said "t[216], 311 of 527".
    bad = decaying_tle()
    path = tmp_path / "decaying.tle"
    path.write_text(bad.to_text())
    t = np.arange(2881) * 30.0
    with pytest.raises(PropagationError) as lib:
        sgp4_propagate(bad, t)
    for chunk in ("7", "16384"):
        rc = cli.main(["simulate", "--tle", str(path), "--days", "1", "--step", "30",
                       "--chunk-size", chunk, "--no-figures", "--out", str(tmp_path / chunk)])
        err = capsys.readouterr().err
        assert rc == 2
        assert err == f"cbers-srp: error: {lib.value}\n"
        assert f"t[{lib.value.index}]" in err and " of 2881 times fail" in err


def test_year_history_with_both_propagators_takes_everything_from_one_geometry():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", PropagationRangeWarning)
        kep = seasons.year_history(TLE.to_text(), days=2.0, step_s=60.0, propagator="kepler")
        sg = seasons.year_history(TLE, days=2.0, step_s=60.0, propagator="sgp4")
    # Kepler's beta and eclipses are those of Kepler's positions, not SGP4's.
    orbit = KeplerOrbit.from_tle(TLE)
    t_h = kep["beta"].index.to_numpy()
    r, v = orbit.propagate(t_h)
    beta = np.degrees(seasons.beta_angle_rad(r, v, sun_position_km(t_h)))
    np.testing.assert_allclose(kep["beta"].to_numpy(), beta, rtol=0, atol=1e-12)
    r_s, v_s = sgp4_propagate(TLE, t_h)
    beta_s = np.degrees(seasons.beta_angle_rad(r_s, v_s, sun_position_km(t_h)))
    np.testing.assert_allclose(sg["beta"].to_numpy(), beta_s, rtol=0, atol=1e-12)
    # A two-body orbit keeps its plane while the Sun moves about 1 deg/day: Kepler's beta
    # drifts; SGP4's J2 node rate turns the sun-synchronous plane with the Sun: its beta
    # barely moves.
    assert 1.5 < np.ptp(kep["beta"]) < 2.5 and np.ptp(sg["beta"]) < 0.3
    # The eclipses are the shadow of the same positions as the torque's shadow column.
    for run in (kep, sg):
        shadow_s = run["eclipses"]["shadow_s"].dropna().to_numpy()
        lit_share = run["history"]["shadow"].to_numpy()
        assert shadow_s.size >= 25
        assert abs(shadow_s.sum() / (lit_share < 1).sum() - 60.0) < 2.0  # 60 s per dark sample
    assert not np.array_equal(kep["eclipses"]["penumbra_entry"].to_numpy(),
                              sg["eclipses"]["penumbra_entry"].to_numpy())
