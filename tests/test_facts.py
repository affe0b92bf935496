"""cbers_srp.facts: the facts the chapters' sentences state, checked against independent
numbers (a second method, a closed form, the geometry the fact describes)."""

import dataclasses
import math

import numpy as np
import pandas as pd
import pytest

from cbers_srp import facts
from cbers_srp.constants import DAY_S, EARTH_RADIUS_KM, EARTH_ROTATION_RAD_S
from cbers_srp.groundtrack import subsatellite_points
from cbers_srp.orbit import KeplerOrbit, sgp4_propagate
from cbers_srp.shadow import shadow_fraction
from cbers_srp.sun import sun_position_km
from cbers_srp.tle import REAL_TLE_PATHS, load_tle

CATALOGUE = REAL_TLE_PATHS["celestrak_active_20200122"]
# Months and a year from one TLE are what these facts are about.
pytestmark = pytest.mark.filterwarnings("ignore::cbers_srp.orbit.PropagationRangeWarning")


@pytest.fixture(scope="module")
def cbers():
    return load_tle()


def test_node_of_a_two_body_orbit_is_its_raan(cbers):
    orbit = KeplerOrbit.from_tle(cbers)
    r, v = orbit.propagate(np.linspace(0.0, 3 * cbers.period_s, 200))
    raan = facts.node_right_ascension_deg(r, v)
    assert np.abs(raan - cbers.raan_deg).max() < 1e-9


def test_node_of_an_equatorial_orbit_is_refused():
    with pytest.raises(ValueError, match="equatorial"):
        facts.node_right_ascension_deg([[7000.0, 0, 0]], [[0, 7.5, 0]])


def test_sgp4_node_rate_agrees_with_the_j2_formula(cbers):
    # Two methods: SGP4's own secular rate and Vallado's Eq. 9-41 with EGM96's J2.
    sgp4 = facts.node_rate_deg_day(cbers)
    j2 = facts.j2_node_rate_deg_day(cbers.semi_major_axis_km, cbers.eccentricity, cbers.inclination_deg)
    assert sgp4 == pytest.approx(j2, rel=0.01)
    # and with the node SGP4 actually moves over a week (secular rate, short periods averaged)
    t = np.arange(0.0, 7 * DAY_S, 60.0)
    r, v = sgp4_propagate(cbers, t)
    raan = np.degrees(np.unwrap(np.radians(facts.node_right_ascension_deg(r, v))))
    slope = np.polyfit(t / DAY_S, raan, 1)[0]
    assert slope == pytest.approx(sgp4, abs=0.01)


def test_sun_synchronous_rate_and_orbits():
    assert pytest.approx(0.98565, abs=1e-5) == facts.SUN_SYNCHRONOUS_DEG_DAY
    # A circular orbit at 800 km is sun-synchronous at 98.6 deg (Vallado 2013, Fig. 11-7)
    rate = facts.j2_node_rate_deg_day(EARTH_RADIUS_KM + 800.0, 0.0, 98.6)
    assert rate == pytest.approx(facts.SUN_SYNCHRONOUS_DEG_DAY, rel=0.005)
    assert facts.sun_synchronous(load_tle())
    for name in ("NAVSTAR 43 (USA 132)", "TDRS 3", "LAGEOS 1"):
        assert not facts.sun_synchronous(load_tle(CATALOGUE, name)), name


def test_equator_crossings_of_a_synthetic_track():
    t = np.arange(0.0, 5000.0, 7.0)
    lat = 50.0 * np.sin(2 * np.pi * t / 1000.0)
    lon = ((-30.0 * t / 1000.0 + 180.0) % 360.0) - 180.0      # 30 deg west per cycle, wrapping
    tc, lc = facts.ascending_crossings(t, lat, lon)
    np.testing.assert_allclose(np.diff(tc), 1000.0, atol=1e-3)      # linear interpolation of a sine
    assert facts.westward_spacing_deg(lc) == pytest.approx(30.0, abs=1e-4)
    with pytest.raises(ValueError):
        facts.westward_spacing_deg(lc[:1])


def test_ground_track_spacing_is_earths_turn_less_the_nodes(cbers):
    t = np.arange(0.0, 15 * cbers.period_s, 20.0)
    r, _ = sgp4_propagate(cbers, t)
    lat, lon = subsatellite_points(r, cbers.epoch_datetime64 + (t * 1e9).astype("timedelta64[ns]"))
    tc, lc = facts.ascending_crossings(t, lat, lon)
    nodal = np.mean(np.diff(tc))
    expected = np.degrees(EARTH_ROTATION_RAD_S * nodal) - facts.node_rate_deg_day(cbers) * nodal / DAY_S
    assert facts.westward_spacing_deg(lc) == pytest.approx(expected, abs=0.01)


def test_newton_steps():
    M = np.radians(235.4)
    assert facts.newton_steps(M, 0.0, "mikkola") == 0            # exact at e = 0
    assert facts.newton_steps(M, 0.99, "mean") > facts.newton_steps(M, 0.99, "mikkola")
    assert facts.newton_steps(M, 0.4, "mikkola") <= 3            # Vallado Example 2-1: a few steps


def test_rtn_components_and_osculating_eccentricity():
    r0 = np.array([[7000.0, 0.0, 0.0]])
    v0 = np.array([[0.0, 7.5, 0.0]])
    np.testing.assert_allclose(facts.rtn_components(r0, v0, r0 + [[1.0, 2.0, 3.0]]), [[1.0, 2.0, 3.0]])
    orbit = KeplerOrbit.from_tle(load_tle())
    r, v = orbit.propagate(np.linspace(0.0, orbit.period_s, 50))
    np.testing.assert_allclose(facts.osculating_eccentricity(r, v), orbit.eccentricity, atol=1e-12)


def test_propagation_limit_stops_a_day_before_sgp4_reports_decay(cbers):
    assert facts.propagation_limit(cbers, 30.0) == {"days": 30.0, "failure": None}
    diwata = load_tle(CATALOGUE, "DIWATA-1")
    lim = facts.propagation_limit(diwata, 365.0)
    fail = lim["failure"]
    assert fail is not None and fail["code"] == 6 and "decayed" in fail["reason"]
    assert lim["days"] == pytest.approx(fail["days"] - 1.0)
    assert 200 < fail["days"] < 300
    # every time up to the usable span propagates
    sgp4_propagate(diwata, np.arange(0.0, lim["days"] * DAY_S, 60.0))


def test_eclipse_summary_against_the_closed_form_cylinder(cbers):
    s = facts.eclipse_summary(cbers, 3, 10.0)
    assert s["n"] == 2
    assert s["umbra_share"] == pytest.approx(s["umbra_s"] / cbers.period_s)
    # Cylindrical shadow of a circular orbit of radius r at beta (Vallado 2013, Sec. 5.3):
    # the umbra arc is 2 acos(sqrt(1 - (R/r)^2) / cos(beta)).
    from cbers_srp.seasons import beta_angle_rad
    epoch_ns = int(cbers.epoch_datetime64.astype("datetime64[ns]").astype(np.int64))
    t = cbers.epoch_datetime64 + np.array([int(s["table"]["penumbra_entry"].iloc[0].value) - epoch_ns],
                                          "timedelta64[ns]")
    r, v = sgp4_propagate(cbers, t)
    beta = beta_angle_rad(r, v, sun_position_km(t))[0]
    rn = np.linalg.norm(r[0])
    arc = 2 * math.acos(math.sqrt(1 - (EARTH_RADIUS_KM / rn) ** 2) / math.cos(beta))
    assert s["umbra_s"] == pytest.approx(arc / (2 * math.pi) * cbers.period_s, rel=0.02)
    assert 0 < s["penumbra_s"] < 20.0                    # seconds at LEO


def test_no_eclipse_means_zeros_not_nans():
    gps = load_tle(CATALOGUE, "NAVSTAR 43 (USA 132)")
    s = facts.eclipse_summary(gps, 3, 60.0)
    assert s["n"] == 0 and s["umbra_s"] == 0.0 and s["shadow_share"] == 0.0


def test_first_eclipse_is_where_the_sun_starts_to_go():
    gps = load_tle(CATALOGUE, "NAVSTAR 43 (USA 132)")
    assert facts.first_eclipse(gps, 30.0) is None          # none in its first month
    first = facts.first_eclipse(gps, 120.0)
    entry = np.datetime64(first["penumbra_entry"], "ns")
    t = entry + np.array([-5, 5], "timedelta64[s]")
    nu = shadow_fraction(sgp4_propagate(gps, t)[0], sun_position_km(t))
    assert nu[0] == 1.0 and nu[1] < 1.0
    gap = facts.shadow_gap_deg(sgp4_propagate(gps, t)[0], sun_position_km(t))
    assert gap[0] > 0 > gap[1]


def test_fuming_kuga_norm_has_four_maxima_a_quarter_turn_apart():
    u = facts.fuming_kuga_norm_maxima_deg()
    assert u.size == 4
    np.testing.assert_allclose(np.diff(u), 90.0, atol=5.0)
    np.testing.assert_allclose(u % 90.0, 45.0, atol=5.0)


def test_local_maxima():
    y = np.array([0, 2, 1, 3, 3, 0, 1.0])
    assert list(facts.local_maxima(y)) == [1, 3]
    assert list(facts.local_maxima(np.array([3, 1, 2, 1.0]), periodic=True)) == [0, 2]


def test_kepler_against_sgp4_table_and_arrays(cbers):
    k = facts.kepler_against_sgp4(cbers, 10)
    t = k["table"]
    assert list(t.index) == [1, 10]
    assert (np.diff(t["max_dr_km"].to_numpy()) > 0).all()
    r_k, _ = KeplerOrbit.from_tle(cbers).propagate(np.array([0.0]))
    r_s, _ = sgp4_propagate(cbers, np.array([0.0]))
    assert k["dr_km"][0] == pytest.approx(np.linalg.norm(r_k - r_s), abs=1e-9)
    assert (t["max_dN_sunlit_Nm"] <= t["max_dN_Nm"]).all()
    assert k["step_s"] == 10.0
    with pytest.raises(ValueError, match="n_orbits"):
        facts.kepler_against_sgp4(cbers, 0)


def test_table_6_2_check_finds_only_the_apogee_altitude():
    check = facts.table_6_2_check()
    assert list(check.index[~check["agrees"]]) == ["apogee_altitude_km"]
    from cbers_srp.constants import MU_REPORT_KM3_S2
    assert not facts.table_6_2_check(MU_REPORT_KM3_S2).loc["perigee_radius_km", "agrees"]


def test_eclipse_seasons_groups_consecutive_eclipsed_orbits():
    start = pd.date_range("2021-01-01", periods=10, freq="D")
    shadow = [0, 30, 31, 0, 32, 0, 0, 0, 40, 41.0]
    runs = facts.eclipse_seasons(pd.DataFrame({"start": start, "shadow_s": shadow}))
    assert [(str(a)[:10], str(b)[:10], n) for a, b, n in runs] == \
        [("2021-01-02", "2021-01-05", 3), ("2021-01-09", "2021-01-10", 2)]
    assert facts.eclipse_seasons(pd.DataFrame({"start": start, "shadow_s": [0.0] * 10})) == []


def test_whole_orbit_step():
    assert facts.whole_orbit_step_s(5832.0) == 10.0
    assert facts.whole_orbit_step_s(86164.0) == pytest.approx(86164.0 / 600)


def test_lever_arms_close_the_loop_with_the_fuming_kuga_amplitude(cbers):
    from cbers_srp.srp import FK_AMPLITUDE_NM
    a = facts.lever_arms(cbers)
    assert a["implied_m"] * a["array_force_N"] == pytest.approx(FK_AMPLITUDE_NM, rel=1e-12)
    assert 0.0 <= abs(a["beta_deg"]) <= 90.0 and a["model_m"] == pytest.approx(4.5, abs=0.1)


def test_dominance_words():
    table = pd.DataFrame({"aero_dominates": [False, True, True],
                          "density_mean_kg_m3": [1e-14, 1e-13, 8.6e-13]}, index=["low", "mean", "high"])
    w = facts.dominance_words(table)
    assert w["verdict"] == "at mean and high activity, not at low"
    assert w["density_change"] == ("by a factor of 86 between low and high solar activity "
                                   "(more than an order of magnitude)")
    table["aero_dominates"] = True
    assert facts.dominance_words(table)["verdict"] == "at every solar activity"


def test_deep_space_node_rate_includes_the_sun_and_moon():
    # SDP4's nodedot holds only the oblateness part; the fitted rate follows the node SGP4
    # actually moves over a hundred days (the osculating node, a second, longer fit).
    geo = load_tle(CATALOGUE, "TDRS 3")
    rate = facts.node_rate_deg_day(geo)
    t = np.arange(0.0, 100 * DAY_S, 6 * 3600.0)
    r, v = sgp4_propagate(geo, t)
    node_deg = np.degrees(np.unwrap(np.radians(facts.node_right_ascension_deg(r, v))))
    slope = np.polyfit(t / DAY_S, node_deg, 1)[0]
    assert rate == pytest.approx(slope, abs=0.002)
    assert abs(rate - np.degrees(geo.satrec().nodedot) * 1440.0) > 0.002   # nodedot alone is off


# One satellite of each orbit class (the shipped catalogue of 2020-01-22) and what it is:
# (equatorial, geosynchronous, sun-synchronous).  Independent of the package: the
# inclinations and mean motions read off the TLEs by eye, the node rates from the J2 formula
# with the numbers pasted in the test above.
ORBIT_CLASSES = {
    "28358": (True, True, False),     # INTELSAT 10-02, GEO, i 0.02 deg, 1.0027 rev/day
    "19548": (False, True, False),    # TDRS 3, inclined GEO, i 14.2 deg
    "42921": (True, False, False),    # ORS-5, equatorial LEO, i 0.05 deg
    "31135": (False, False, False),   # AGILE, i 2.5 deg: above the 1 deg of "equatorial"
    "25544": (False, False, False),   # ISS, 51.6 deg, node -5.0 deg/day
    "8820": (False, False, False),    # LAGEOS 1, retrograde 109.8 deg, node +0.34 deg/day
    "27640": (False, False, True),    # CORIOLIS, dawn-dusk SSO, 98.7 deg
    "44883": (False, False, True),    # CBERS 4A
    "41032": (False, False, False),   # COSMOS 2510, Molniya, e 0.70
}


@pytest.mark.parametrize("norad", sorted(ORBIT_CLASSES))
def test_orbit_kind_over_the_orbit_classes(norad):
    tle = load_tle(CATALOGUE, norad)
    eq, geo, sso = ORBIT_CLASSES[norad]
    kind = facts.orbit_kind(tle)
    assert (kind["equatorial"], kind["geosynchronous"], kind["sun_synchronous"]) == (eq, geo, sso)
    assert facts.equatorial(tle) == eq and facts.geosynchronous(tle) == geo
    assert kind["geostationary"] == (eq and geo)
    assert kind["eccentric"] == (norad == "41032")
    words = facts.node_words(kind)
    if eq:
        assert words.startswith("by no rate that has a meaning")
    elif sso:
        assert "the orbit is sun-synchronous" in words and "eastward" in words
    elif abs(kind["node_rate_deg_day"]) >= 0.01:
        assert "not sun-synchronous" in words
        assert ("westward" in words) == (kind["node_rate_deg_day"] < 0)


def test_the_thresholds_of_the_orbit_classes():
    # The tolerance is stated: 1 % of the mean Sun's 0.9856 deg/day
    assert pytest.approx(0.0099, abs=1e-4) == facts.SUN_SYNCHRONOUS_REL_TOL * facts.SUN_SYNCHRONOUS_DEG_DAY
    assert pytest.approx(1.00273791, abs=1e-7) == facts.SIDEREAL_REV_DAY   # Vallado 2013, Eq. 3-40
    geo = load_tle(CATALOGUE, "28358")
    for inc, eq in ((0.99, True), (1.01, False), (179.5, True), (178.0, False), (90.0, False)):
        assert facts.equatorial(dataclasses.replace(geo, inclination_deg=inc)) == eq, inc
    for n, g in ((1.0027, True), (0.995, True), (0.99, False), (2.0056, False)):
        assert facts.geosynchronous(dataclasses.replace(geo, mean_motion_rev_day=n)) == g, n


def test_crossing_spacing_of_a_12_hour_orbit_is_not_averaged_across_the_wrap():
    """A Molniya track steps 180 deg a crossing: steps of +179.99 and -179.99 deg (the same
    step either side of the wrap) must not average to a meaningless number, as the mean of
    westward_spacing_deg does (-23.6 deg for COSMOS 2510)."""
    nodal = 43080.0
    tc = np.arange(10) * nodal
    node = -0.12 * nodal / DAY_S
    step = np.degrees(EARTH_ROTATION_RAD_S * nodal) - node          # 180.0x deg
    lon = ((-step * np.arange(10) + 180.0) % 360.0) - 180.0
    s = facts.crossing_spacing(tc, lon, -0.12)
    assert s["holds"] and abs(s["residual_deg"]) < 1e-9
    assert s["measured_deg"] == pytest.approx(step - 360.0, abs=1e-9)     # 180.0x west is 179.9x east
    assert s["repeat_orbits"] == 2          # two orbits bring the track back (a 2:1 resonance)
    # the same rule on CBERS-4A's real track (the test above): one step, no repeat within 4
    lon2 = ((-24.38 * np.arange(10) + 180.0) % 360.0) - 180.0
    s2 = facts.crossing_spacing(np.arange(10) * 5835.6, lon2, 0.9856)
    assert s2["measured_deg"] == pytest.approx(24.38, abs=1e-9) and s2["repeat_orbits"] is None
    assert s2["holds"] == (abs(s2["formula_deg"] - 24.38) < 0.05 + 0.01 * 24.38)
    # a node that does not move as the rate says: the rule is reported not to hold
    assert not facts.crossing_spacing(np.arange(10) * 5835.6, lon2, 30.0)["holds"]
    with pytest.raises(ValueError, match="three crossings"):
        facts.crossing_spacing(tc[:2], lon[:2], 0.0)


def test_eclipses_over_a_year_warn_nothing():
    """Chapter 03 searched a year for the first eclipse and printed SGP4's range warning,
    with the builder's path, into the page: the caller says the span in words instead."""
    import warnings

    from cbers_srp.orbit import PropagationRangeWarning

    tle = load_tle()
    with warnings.catch_warnings(record=True) as seen:
        warnings.simplefilter("always")
        facts.eclipses(tle, np.array([0.0, 200.0 * DAY_S, 365.0 * DAY_S]))
    assert not [w for w in seen if issubclass(w.category, PropagationRangeWarning)]
