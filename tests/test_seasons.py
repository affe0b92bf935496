"""The seasons: beta angle, eclipses per orbit, per-orbit and daily statistics."""

import numpy as np
import pandas as pd
import pytest

from cbers_srp import seasons
from cbers_srp.constants import EARTH_RADIUS_KM
from cbers_srp.tle import load_tle


def test_beta_angle_simple_geometries():
    r = np.array([[7000.0, 0.0, 0.0]])
    v = np.array([[0.0, 7.5, 0.0]])           # h along +z
    for sun, beta_deg in (([0.0, 0.0, 1.5e8], 90.0), ([1.5e8, 0.0, 0.0], 0.0),
                          ([0.0, 1.0e8, -1.0e8], -45.0)):
        got = np.degrees(seasons.beta_angle_rad(r, v, np.array([sun])))[0]
        assert got == pytest.approx(beta_deg, abs=1e-12)


def test_beta_angle_rejects_bad_input():
    with pytest.raises(ValueError, match="r_km"):
        seasons.beta_angle_rad(np.array([[np.nan, 0, 0]]), np.array([[0, 1.0, 0]]), np.array([[1.0, 0, 0]]))
    with pytest.raises(ValueError, match="v_km_s"):
        seasons.beta_angle_rad(np.ones((1, 3)), np.ones((1, 2)), np.ones((1, 3)))


def test_eclipse_free_beta_closed_form():
    # sin(beta*) = R / r: at r = 2 R the orbit leaves the cylinder at beta = 30 deg.
    assert np.degrees(seasons.eclipse_free_beta_rad(2 * EARTH_RADIUS_KM)) == pytest.approx(30.0, abs=1e-12)
    with pytest.raises(ValueError, match="radius_km"):
        seasons.eclipse_free_beta_rad(6000.0)


def test_orbit_numbers_count_node_crossings():
    u = np.mod(np.arange(0.0, 3 * 360.0, 7.0) + 100.0, 360.0)
    k = seasons.orbit_numbers(u)
    assert k[0] == 0 and k[-1] == 3
    assert np.all(np.diff(k) >= 0)


def _synthetic_history(n_orbits=4, step_s=10.0, period_s=6000.0, torque=(1e-4, 0.0, 0.0)):
    t_s = np.arange(0.0, n_orbits * period_s, step_s)
    u = np.mod(360.0 * t_s / period_s + 180.0, 360.0)
    t0 = np.datetime64("2021-01-31T00:00", "ns")
    idx = pd.DatetimeIndex(t0 + (t_s * 1e9).astype("timedelta64[ns]"), name="time_utc")
    cols = {"t_s": t_s, "arg_latitude_deg": u, "shadow": np.ones_like(t_s)}
    for pre in ("N", "fk_N"):
        for a, val in zip("xyz", torque, strict=True):
            cols[f"{pre}{a}_Nm"] = np.full_like(t_s, val)
        cols[f"{pre}_norm_Nm"] = np.full_like(t_s, np.linalg.norm(torque))
    return pd.DataFrame(cols, index=idx)


def test_per_orbit_constant_torque_impulse_is_torque_times_period():
    h = _synthetic_history()
    out = seasons.per_orbit(h)
    assert len(out) == 3                      # the partial orbits at both ends are left out
    np.testing.assert_allclose(out["duration_s"], 6000.0)
    np.testing.assert_allclose(out["impulse_Nms"], 1e-4 * 6000.0, rtol=1e-12)
    np.testing.assert_allclose(out["abs_impulse_Nms"], 1e-4 * 6000.0, rtol=1e-12)


def test_per_orbit_rejects_spans_without_a_whole_orbit():
    with pytest.raises(ValueError, match="complete orbit"):
        seasons.per_orbit(_synthetic_history(n_orbits=1))


@pytest.fixture(scope="module")
def month():
    return seasons.year_history(load_tle(), days=20, step_s=30.0)


def test_umbra_per_orbit_matches_the_cylinder_closed_form(month):
    # Circular orbit in a cylindrical shadow: the umbra lasts
    # (P / pi) acos( sqrt(1 - (R/r)^2) / cos(beta) )  (Vallado 2013 Sec. 5.3; Curtis Ex. 2.?)
    # The conical umbra is slightly shorter and the orbit not quite circular: 30 s.
    orb = month["orbits"]
    beta = month["beta"].reindex(orb["start"], method="nearest").to_numpy()
    tle = load_tle()
    r = tle.semi_major_axis_km
    closed = tle.period_s / np.pi * np.arccos(
        np.sqrt(1.0 - (EARTH_RADIUS_KM / r) ** 2) / np.cos(np.radians(beta)))
    whole = np.isfinite(orb["umbra_s"].to_numpy())
    assert whole[:-1].all()                   # only the last eclipse may be cut by the span's end
    np.testing.assert_allclose(orb["umbra_s"].to_numpy()[whole], closed[whole], atol=30.0)


def test_year_history_parts_agree(month):
    h, orb = month["history"], month["orbits"]
    # The sunlit share per orbit equals 1 - shadow time / period to within one step per edge.
    whole = orb.dropna(subset=["shadow_s"])
    np.testing.assert_allclose(whole["sunlit_share"], 1.0 - whole["shadow_s"] / whole["duration_s"],
                               atol=2 * 30.0 / 5800)
    assert month["max_days_from_epoch"] == pytest.approx(20.0, abs=1e-6)
    d = month["daily"]
    assert (d["max_N_Nm"] >= d["mean_N_Nm"]).all()
    # 20 days from a midnight epoch: 20 whole days; the 21st holds one sample and is left out.
    assert len(d) == 20 and h.index[0] == load_tle().epoch_datetime64
    assert d.index[-1] == np.datetime64("2021-02-19")


def _frame(start, hours, step_min=10):
    t = np.datetime64(start, "ns") + np.arange(0, hours * 60 + 1, step_min).astype("timedelta64[m]")
    return pd.DataFrame({"x": np.arange(t.size, dtype=float)}, index=pd.DatetimeIndex(t, name="time_utc"))


def test_whole_days_drops_partial_first_and_last_days():
    # 06:00 on day 1 to 06:00 on day 4: days 2 and 3 are whole, days 1 and 4 are not.
    days = seasons.whole_days(_frame("2021-01-01T06:00", 72)).index.normalize().unique()
    assert list(days.strftime("%Y-%m-%d")) == ["2021-01-02", "2021-01-03"]
    # midnight to midnight + 10 min step: three whole days, the fourth has one sample.
    days = seasons.whole_days(_frame("2021-01-01T00:00", 72)).index.normalize().unique()
    assert list(days.strftime("%Y-%m-%d")) == ["2021-01-01", "2021-01-02", "2021-01-03"]
    # ending one step before midnight still covers the last day
    days = seasons.whole_days(_frame("2021-01-01T00:00", 72 - 1 / 6)).index.normalize().unique()
    assert len(days) == 3


def test_daily_statistics_stand_on_whole_days_only():
    f = _frame("2021-01-01T12:00", 48)
    f["N_norm_Nm"] = f["fk_N_norm_Nm"] = f["shadow"] = 1.0
    d = seasons.daily(f)
    assert list(d.index.strftime("%Y-%m-%d")) == ["2021-01-02"]
