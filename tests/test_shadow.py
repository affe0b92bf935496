"""cbers_srp.shadow: analytic geometries, closed-form eclipse durations, CBERS-4A."""


import numpy as np
import pandas as pd
import pytest

from cbers_srp.constants import AU_KM, EARTH_RADIUS_KM, MU_EARTH_KM3_S2, SUN_RADIUS_KM
from cbers_srp.tle import REAL_TLE_PATHS
from cbers_srp.shadow import _visible_fraction, eclipse_intervals, shadow_fraction

R = EARTH_RADIUS_KM
SUN = np.array([AU_KM, 0.0, 0.0])
TLE_FILE = REAL_TLE_PATHS["cbers4a"]  # the copy the package ships (verbatim from CelesTrak)


@pytest.mark.parametrize("model", ["conical", "cylindrical"])
def test_behind_earth_on_the_sun_line_is_dark_and_sunward_is_lit(model):
    r = np.array([[-7000.0, 0, 0], [7000.0, 0, 0], [0, 7000.0, 0], [-7000.0, 0, 6500.0]])
    assert shadow_fraction(r, SUN, model).tolist() == [0.0, 1.0, 1.0, 1.0]


def test_equal_discs_half_overlapping_hand_computed():
    # Two discs of radius a, centres a apart: the lens area is
    # 2 a^2 acos(1/2) - (a/2) sqrt(3) a = a^2 (2 pi / 3 - sqrt(3) / 2), so the visible
    # fraction is 1 - (2/3 - sqrt(3) / (2 pi)) = 1/3 + sqrt(3) / (2 pi) = 0.609001...
    nu = _visible_fraction(1e-3, 1e-3, 1e-3)
    assert abs(nu - (1.0 / 3.0 + np.sqrt(3.0) / (2.0 * np.pi))) < 1e-12
    # Sun centre on Earth's limb with a << b: the limb curves away from the Sun's centre, so a
    # little less than half is hidden.
    assert 0.5 < _visible_fraction(4.6e-3, 1.19, 1.19) < 0.501
    # Annular (Earth's disc inside the Sun's): 1 - b^2/a^2.
    assert abs(_visible_fraction(2e-3, 1e-3, 5e-4) - 0.75) < 1e-12


def test_penumbra_point_against_direct_integration_over_the_suns_disc():
    # A satellite at 630 km altitude placed in the penumbra; the visible fraction counted on a
    # fine grid over the Sun's disc (flat, as in Montenbruck & Gill Eq. 3.87) must match.
    r_orb = R + 630.0
    a = np.arcsin(SUN_RADIUS_KM / AU_KM)
    b = np.arcsin(R / r_orb)
    # Angle of the satellite from the Sun line, in plane: c = pi - theta (to first order),
    # contacts at c = b + a and c = b - a; this puts the Sun's centre 0.3 a inside the limb.
    theta = np.pi - b + 0.3 * a
    r = r_orb * np.array([np.cos(theta), np.sin(theta), 0.0])
    nu = shadow_fraction(r, SUN)
    d = SUN - r
    c = np.arccos(np.dot(-r, d) / (np.linalg.norm(r) * np.linalg.norm(d)))
    aa = np.arcsin(SUN_RADIUS_KM / np.linalg.norm(d))
    n = 2001
    x, y = np.meshgrid(np.linspace(-aa, aa, n), np.linspace(-aa, aa, n))
    in_sun = x * x + y * y <= aa * aa
    hidden = (x - c) ** 2 + y ** 2 <= b * b
    direct = 1.0 - (in_sun & hidden).sum() / in_sun.sum()
    assert 0.05 < nu < 0.95
    assert abs(nu - direct) < 2e-3


def test_penumbra_falls_monotonically_into_the_umbra():
    r_orb = R + 630.0
    theta = np.linspace(np.pi / 2, np.pi, 200001)  # from the terminator to the anti-Sun point
    r = r_orb * np.stack([np.cos(theta), np.sin(theta), np.zeros_like(theta)], axis=-1)
    nu = shadow_fraction(r, SUN)
    assert nu[0] == 1.0 and nu[-1] == 0.0
    assert (np.diff(nu) <= 0).all()
    pen = (nu > 0) & (nu < 1)
    assert 10 < pen.sum() < 2000  # a narrow band, not a step
    # The cylinder's edge lies inside the conical penumbra.
    edge = np.flatnonzero(shadow_fraction(r, SUN, "cylindrical") == 0)[0]
    assert 0 < nu[edge] < 1


def test_broadcasting_scalar_and_array_same_numbers():
    r = np.array([[-7000.0, 10.0, 6378.0], [-7000.0, 50.0, 6395.0], [3000.0, 6000.0, 0.0]])
    many = shadow_fraction(r, np.broadcast_to(SUN, r.shape))
    assert np.array_equal(many, shadow_fraction(r, SUN))
    for i in range(3):
        assert shadow_fraction(r[i], SUN) == many[i]
    assert shadow_fraction(r[None, :, :], SUN).shape == (1, 3)


@pytest.mark.parametrize("kwargs, word", [
    (dict(model="cone"), "model"),
    (dict(r_sat_km=[[np.nan, 0, 7000.0]]), "r_sat_km"),
    (dict(r_sun_km=[np.inf, 0, 0]), "r_sun_km"),
    (dict(r_sat_km=[7000.0, 0]), "r_sat_km"),
    (dict(r_sat_km=[100.0, 0, 0]), "inside the Earth"),
    (dict(r_sun_km=[1.0, 0, 0]), "r_sun_km"),
])
def test_bad_input_raises(kwargs, word):
    args = dict(r_sat_km=[[7000.0, 0, 0]], r_sun_km=SUN, model="conical")
    args.update(kwargs)
    with pytest.raises(ValueError, match=word):
        shadow_fraction(**args)


def _circular_orbit(beta_rad, alt_km, t_s):
    """Circular orbit whose plane makes angle beta with the Sun line (Sun along +x):
    u = 0 at the point closest to the anti-Sun direction.  Returns r (km), period (s)."""
    r = R + alt_km
    n = np.sqrt(MU_EARTH_KM3_S2 / r**3)
    u = n * t_s
    # In-plane unit vectors: p toward the anti-Sun side (tilted by beta), q perpendicular.
    p = np.array([-np.cos(beta_rad), 0.0, np.sin(beta_rad)])
    q = np.array([0.0, 1.0, 0.0])
    pos = r * (np.cos(u)[:, None] * p + np.sin(u)[:, None] * q)
    return pos, 2 * np.pi / n


def _cylinder_duration_s(beta_rad, r_km, period_s):
    # Derivation: with the orbit as above, r.s_hat = -r cos(beta) cos(u) and the distance from
    # the Sun line is rho^2 = r^2 (1 - cos^2 beta cos^2 u).  The cylinder holds the satellite
    # while cos(u) > 0 and rho < R, i.e. cos u > sqrt(1 - (R/r)^2) / cos(beta): an arc of
    # 2 acos(sqrt(1 - (R/r)^2) / cos beta), so T = (P / pi) acos(sqrt(1 - (R/r)^2) / cos beta)
    # (derived here from the cylinder of Vallado 2013, Algorithm 34; at beta = 0 it is
    # (P / pi) asin(R / r)).
    return period_s / np.pi * np.arccos(np.sqrt(1 - (R / r_km) ** 2) / np.cos(beta_rad))


def _grid(step_s, span_s, offset_s=-1500.0):
    ts = offset_s + np.arange(0.0, span_s, step_s)
    t = np.datetime64("2021-03-20T00:00", "ns") + np.round(ts * 1e9).astype("timedelta64[ns]")
    return ts, t


@pytest.mark.parametrize("beta_deg", [0.0, 30.0, 60.0])
def test_cylinder_eclipse_duration_against_closed_form(beta_deg):
    beta = np.radians(beta_deg)
    ts, t = _grid(10.0, 12000.0)
    r, period = _circular_orbit(beta, 630.0, ts)
    f = shadow_fraction(r, SUN, "cylindrical")
    df = eclipse_intervals(t, f, r, SUN, model="cylindrical")
    full = df.dropna()
    assert len(full) >= 1
    expected = _cylinder_duration_s(beta, R + 630.0, period)
    assert np.abs(full["umbra_s"] - expected).max() < 0.01  # s
    assert (full["umbra_s"] == full["shadow_s"]).all()
    if beta_deg == 0.0:
        assert abs(expected - period / np.pi * np.arcsin(R / (R + 630.0))) < 1e-9


def test_conical_umbra_shorter_and_penumbra_about_nine_seconds_at_630_km():
    ts, t = _grid(10.0, 12000.0)
    r, period = _circular_orbit(0.0, 630.0, ts)
    f = shadow_fraction(r, SUN)
    df = eclipse_intervals(t, f, r, SUN).dropna()
    cyl = _cylinder_duration_s(0.0, R + 630.0, period)
    pen_each = (df["shadow_s"] - df["umbra_s"]) / 2
    assert (df["umbra_s"] < cyl).all() and (df["shadow_s"] > cyl).all()
    # At beta = 0, c changes at the orbital rate n, so each penumbra lasts 2a/n = 8.8 s.
    a = np.arcsin(SUN_RADIUS_KM / AU_KM)
    assert np.abs(pen_each - 2 * a / (2 * np.pi / period)).max() < 0.2
    assert ((pen_each > 8) & (pen_each < 10)).all()


def test_crossings_on_a_10s_grid_match_a_brute_force_001s_grid():
    beta = np.radians(20.0)
    ts, t = _grid(10.0, 7000.0, offset_s=-1234.5)
    r, _ = _circular_orbit(beta, 630.0, ts)
    df = eclipse_intervals(t, shadow_fraction(r, SUN), r, SUN)
    row = df.dropna().iloc[0]
    for col, state in [("penumbra_entry", lambda f: f < 1), ("umbra_entry", lambda f: f <= 0),
                       ("umbra_exit", lambda f: f > 0), ("penumbra_exit", lambda f: f >= 1)]:
        centre = (row[col] - np.datetime64("2021-03-20T00:00", "ns")) / np.timedelta64(1, "s")
        fine = centre - 5.0 + np.arange(0.0, 10.0, 0.01)
        rf, _ = _circular_orbit(beta, 630.0, fine)
        first = fine[np.flatnonzero(state(shadow_fraction(rf, SUN)))[0]]
        # The brute force's first sample past the contact lies within 0.01 s after it.
        assert -0.1 < first - centre < 0.1, col
        assert -0.005 <= first - centre <= 0.015, col


def test_fraction_only_and_boundaries_give_nat():
    beta = np.radians(20.0)
    ts, t = _grid(10.0, 12000.0, offset_s=-600.0)  # starts inside an eclipse
    r, _ = _circular_orbit(beta, 630.0, ts)
    f = shadow_fraction(r, SUN)
    assert f[0] == 0.0
    df = eclipse_intervals(t, f)
    assert pd.isna(df["penumbra_entry"].iloc[0]) and pd.isna(df["umbra_entry"].iloc[0])
    assert np.isnan(df["umbra_s"].iloc[0]) and np.isnan(df["shadow_s"].iloc[0])
    if f[-1] < 1:
        assert pd.isna(df["penumbra_exit"].iloc[-1])
    refined = eclipse_intervals(t, f, r, SUN)
    both = pd.concat([df["umbra_s"], refined["umbra_s"]], axis=1).dropna()
    assert len(both) and (np.abs(both.iloc[:, 0] - both.iloc[:, 1]) <= 10.0).all()
    assert list(df.columns) == ["penumbra_entry", "umbra_entry", "umbra_exit",
                                "penumbra_exit", "umbra_s", "shadow_s"]
    # No eclipse at all: an empty table with the same columns.
    lit = eclipse_intervals(t[:3], np.ones(3))
    assert lit.empty and list(lit.columns) == list(df.columns)


def test_eclipse_intervals_bad_input():
    t = np.datetime64("2021-01-01", "ns") + np.arange(5) * np.timedelta64(10, "s")
    with pytest.raises(ValueError, match="fraction"):
        eclipse_intervals(t, np.ones(4))
    with pytest.raises(ValueError, match="fraction"):
        eclipse_intervals(t, np.full(5, 1.5))
    with pytest.raises(ValueError, match="increasing"):
        eclipse_intervals(t[::-1], np.ones(5))
    with pytest.raises(ValueError, match="model"):
        eclipse_intervals(t, np.ones(5), model="x")
    with pytest.raises(ValueError, match="both"):
        eclipse_intervals(t, np.ones(5), r_sat_km=np.ones((5, 3)) * 7000)


def test_cbers4a_eclipses_late_january_2020():
    # The real TLE of 2020-01-22 (first set in the file), SGP4 directly, one day at 10 s.
    from sgp4.api import Satrec

    from cbers_srp.sun import sun_position_km

    lines = [ln for ln in TLE_FILE.read_text().splitlines() if ln.startswith(("1 ", "2 "))]
    sat = Satrec.twoline2rv(lines[0], lines[1])
    t = np.datetime64("2020-01-22T13:00", "ns") + np.arange(0, 86400, 10) * np.timedelta64(1, "s")
    day = (t - np.datetime64("2020-01-22T00:00", "ns")).astype(np.int64) * 1e-9 / 86400.0
    err, r, v = sat.sgp4_array(np.full(t.size, 2458870.5), day)
    assert (err == 0).all()
    s = sun_position_km(t)
    df = eclipse_intervals(t, shadow_fraction(r, s), r, s).dropna()
    assert len(df) >= 14  # 14.8 revolutions a day, one eclipse each
    assert ((df["umbra_s"] > 33 * 60) & (df["umbra_s"] < 35 * 60)).all()

    # Closed-form cylinder at this beta angle and the mean radius.
    h = np.cross(r, v)
    beta = np.arcsin(np.sum(h * s, axis=1) / np.linalg.norm(h, axis=1) / np.linalg.norm(s, axis=1))
    rm = np.linalg.norm(r, axis=1).mean()
    period = 2 * np.pi * np.sqrt(rm**3 / MU_EARTH_KM3_S2)
    expected = _cylinder_duration_s(beta.mean(), rm, period)
    cyl = eclipse_intervals(t, shadow_fraction(r, s, "cylindrical"), r, s, "cylindrical").dropna()
    # SGP4's J2 and the 1e-4 eccentricity move the radius by a few km along the arc and the
    # Sun moves 1.4 deg during an eclipse: 3 s (0.15 %) covers that.
    assert np.abs(cyl["umbra_s"] - expected).max() < 3.0
    assert 20 < np.degrees(beta.mean()) < 30
    # Conical: umbra a little shorter, whole shadow a little longer than the cylinder.
    assert (df["umbra_s"].to_numpy() < cyl["umbra_s"].to_numpy()).all()
    assert (df["shadow_s"].to_numpy() > cyl["umbra_s"].to_numpy()).all()


def test_errata_report_leaves_out_a_third_of_each_orbit_in_shadow():
    # The report (Sec. 5.3 and Sec. 2) computes the SRP torque all round the orbit, leaving
    # the shadow out.  For CBERS-4A in late January 2020 the umbra alone is about 34 % of
    # each revolution: there the true SRP torque is zero, not the report's value.
    from sgp4.api import Satrec

    from cbers_srp.sun import sun_position_km

    lines = [ln for ln in TLE_FILE.read_text().splitlines() if ln.startswith(("1 ", "2 "))]
    sat = Satrec.twoline2rv(lines[0], lines[1])
    t = np.datetime64("2020-01-23T00:00", "ns") + np.arange(0, 86400, 10) * np.timedelta64(1, "s")
    day = (t - np.datetime64("2020-01-23T00:00", "ns")).astype(np.int64) * 1e-9 / 86400.0
    _, r, _ = sat.sgp4_array(np.full(t.size, 2458871.5), day)
    f = shadow_fraction(r, sun_position_km(t))
    dark = np.mean(f == 0.0)
    assert 0.32 < dark < 0.36
    assert np.mean((f > 0) & (f < 1)) < 0.005  # penumbra: ~10 s each side


def test_fraction_stays_in_zero_one_at_a_contact():
    """INTELSAT 901's state at 2020-02-22 (SGP4, TEME km) sits on the penumbra's edge: the
    cone test put it inside, the disc-overlap area came out a hair negative, and the
    fraction 1 + 2.6e-10, which eclipse_intervals refuses."""
    r = np.array([[-38056.19233678, 18684.3877796, 1082.85360493]])
    s = np.array([[1.32286849e+08, -6.08300408e+07, -2.63736692e+07]])
    f = shadow_fraction(r, s, "conical")
    assert 0.0 <= f[0] <= 1.0 and f[0] > 1.0 - 1e-6
    # and the overlap formula itself, a hair outside the contact c = a + b
    a, b = 0.00465, 0.1509
    assert _visible_fraction(a, b, (a + b) * (1 - 1e-15)) <= 1.0
