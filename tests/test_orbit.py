"""Tests of cbers_srp.orbit: the report's Kepler propagator (Ch. 3.5, 4, 6.1) and SGP4.

Everything is checked against something independent: the report's printed Table 6.2, the
literal Eq. 3.1-3.2 / 3.11-3.12 through ``frames.orbital_to_eci``, Vallado's Algorithm 10
(COE2RV) written out here, physical invariants, python-sgp4's scalar call, and Vallado's
published SGP4 verification vector.
"""

import datetime as dt
import math
import warnings

import numpy as np
import pytest
from sgp4.api import Satrec

from cbers_srp.constants import (EARTH_RADIUS_KM, EARTH_RADIUS_REPORT_KM, MU_EARTH_KM3_S2,
                                 MU_REPORT_KM3_S2)
from cbers_srp.frames import orbital_to_eci
from cbers_srp.kepler import mean_to_true, solve_kepler, true_to_mean
from cbers_srp.orbit import (KeplerOrbit, PropagationError, PropagationRangeWarning,
                             sgp4_propagate)
from cbers_srp.tle import REAL_TLE_PATHS, load_tle, read_tles
from decaying import decaying_tle

MM_KM = 1e-6

# The report's Table 6.1 (elements "obtidas via TLE", CelesTrak 2021-01-31).
TABLE_6_1 = dict(arg_perigee_deg=86.7186, true_anomaly_deg=273.4204, raan_deg=110.8672,
                 inclination_deg=97.9393, mean_motion_rev_day=14.81524922,
                 eccentricity=0.0001522)


@pytest.fixture(scope="module")
def tle():
    """The book's default TLE, rebuilt from Table 6.1 (the report's own TLE is lost)."""
    return load_tle()


@pytest.fixture(scope="module")
def orbit(tle):
    return KeplerOrbit.from_tle(tle)


def _table_6_1_orbit(mu=MU_EARTH_KM3_S2):
    """Table 6.1 straight into KeplerOrbit (f0 -> M0 by Eq. 4.1-4.2), no TLE text between."""
    t = TABLE_6_1
    n = t["mean_motion_rev_day"] * 2 * math.pi / 86400
    return KeplerOrbit(
        semi_major_axis_km=(mu / n**2) ** (1 / 3), eccentricity=t["eccentricity"],
        inclination_rad=math.radians(t["inclination_deg"]), raan_rad=math.radians(t["raan_deg"]),
        arg_perigee_rad=math.radians(t["arg_perigee_deg"]),
        mean_anomaly_rad=true_to_mean(math.radians(t["true_anomaly_deg"]), t["eccentricity"]),
        mean_motion_rad_s=n, epoch=np.datetime64("2021-01-31T00:00:00"), mu_km3_s2=mu)


# --------------------------------------------------------------------------- Table 6.2
# The report's Table 6.2, as printed ("Resultados obtidos através do algoritmo"):
#   Raio do perigeu 7001,586 km; Raio do apogeu 7003,718 km; Altitude do perigeu 623,586 km;
#   Altitude do apogeu 97,9393 deg (sic); Velocidade no perigeu 7,5458 km/s;
#   Velocidade no apogeu 7,5435 km/s; Periodo orbital 1h 37m 11s.

def _summary_report():
    return _table_6_1_orbit().summary(earth_radius_km=EARTH_RADIUS_REPORT_KM)


def test_table_6_2_radii():
    s = _summary_report()
    assert round(s["perigee_radius_km"], 3) == 7001.586
    assert round(s["apogee_radius_km"], 3) == 7003.718


def test_table_6_2_perigee_altitude():
    # The report subtracts a round 6378 km (altitude = 7001.586 - 6378 = 623.586).
    s = _summary_report()
    assert round(s["perigee_altitude_km"], 3) == 623.586
    # with WGS84's equatorial radius (the default) it is 137 m lower
    s84 = _table_6_1_orbit().summary()
    assert s84["earth_radius_km"] == EARTH_RADIUS_KM
    assert abs(s84["perigee_altitude_km"] - (623.586 - 0.137)) < 1e-3


def test_table_6_2_speeds():
    s = _summary_report()
    assert round(s["perigee_speed_km_s"], 4) == 7.5458
    assert round(s["apogee_speed_km_s"], 4) == 7.5435
    # vis-viva, independently: v^2 = mu (2/r - 1/a)
    a = _table_6_1_orbit().semi_major_axis_km
    for key, r in (("perigee_speed_km_s", s["perigee_radius_km"]),
                   ("apogee_speed_km_s", s["apogee_radius_km"])):
        assert abs(s[key] - math.sqrt(MU_EARTH_KM3_S2 * (2 / r - 1 / a))) < 1e-12


def test_table_6_2_period():
    s = _summary_report()
    assert abs(s["period_s"] - 86400 / 14.81524922) < 1e-9
    assert abs(s["period_s"] - 5831.83) < 0.005
    h, rem = divmod(s["period_s"], 3600)
    m, sec = divmod(rem, 60)
    # printed "1h 37m 11s": the seconds truncated (11.83 s; rounding would give 12 s)
    assert (int(h), int(m), int(sec)) == (1, 37, 11)
    assert round(sec) == 12


def test_table_6_2_from_the_rebuilt_tle(orbit):
    # The shipped TLE carries Table 6.1's n and e exactly: same table.
    s = orbit.summary(earth_radius_km=EARTH_RADIUS_REPORT_KM)
    ref = _summary_report()
    for key in ("perigee_radius_km", "apogee_radius_km", "perigee_speed_km_s", "period_s"):
        assert abs(s[key] - ref[key]) < 1e-9


def test_errata_table_6_2_apogee_altitude():
    # Table 6.2 prints the apogee altitude as "97,9393 deg": the inclination of Table 6.1
    # copied into the wrong row.  The apogee altitude is r_a - 6378 km = 625.718 km.
    printed = 97.9393
    s = _summary_report()
    assert printed == TABLE_6_1["inclination_deg"]
    assert round(s["apogee_altitude_km"], 3) == 625.718
    assert abs(s["apogee_altitude_km"] - printed) > 500


def test_errata_eq_3_3_mu_value():
    # Eq. 3.3 prints mu = 3.986e5 km^3/s^2, but Table 6.2 was computed with
    # 398600.4418 km^3/s^2: only the latter gives the printed 7001.586 km.
    printed_rp = 7001.586
    with_printed_mu = _table_6_1_orbit(MU_REPORT_KM3_S2).summary(EARTH_RADIUS_REPORT_KM)
    with_egm96_mu = _summary_report()
    assert round(with_printed_mu["perigee_radius_km"], 3) == 7001.583
    assert round(with_printed_mu["perigee_radius_km"], 3) != printed_rp
    assert round(with_egm96_mu["perigee_radius_km"], 3) == printed_rp
    # the apogee radius too (7003.715 km against the printed 7003.718 km); the speeds agree
    # to the printed 4 decimals with either value
    assert round(with_printed_mu["apogee_radius_km"], 3) == 7003.715
    assert round(with_printed_mu["perigee_speed_km_s"], 4) == 7.5458


def test_summary_vectors_match_propagated_state(orbit):
    s = orbit.summary()
    r, v = orbit.propagate(np.array([0.0, 1234.5]))
    h = np.cross(r, v)
    h_sum = np.array([s["h_eci_x_km2_s"], s["h_eci_y_km2_s"], s["h_eci_z_km2_s"]])
    np.testing.assert_allclose(h, np.tile(h_sum, (2, 1)), rtol=1e-12)
    node = np.cross([0.0, 0.0, 1.0], h_sum)
    np.testing.assert_allclose([s["node_eci_x_km2_s"], s["node_eci_y_km2_s"],
                                s["node_eci_z_km2_s"]], node, rtol=1e-12, atol=1e-9)
    # the node vector points at RAAN = 110.8672 deg
    assert abs(math.degrees(math.atan2(node[1], node[0])) - 110.8672) < 1e-9
    assert abs(s["semi_latus_rectum_km"] - s["angular_momentum_km2_s"] ** 2
               / MU_EARTH_KM3_S2) < 1e-9
    with pytest.raises(ValueError, match="earth_radius_km"):
        orbit.summary(earth_radius_km=-1)


# --------------------------------------------------------------------------- Kepler orbit
def _coe2rv(p, e, i, raan, argp, nu, mu=MU_EARTH_KM3_S2):
    """Vallado 2013, Algorithm 10 (COE2RV), written out: perifocal state, then
    ROT3(-Omega) ROT1(-i) ROT3(-omega)."""
    r_pqw = np.array([p * math.cos(nu) / (1 + e * math.cos(nu)),
                      p * math.sin(nu) / (1 + e * math.cos(nu)), 0.0])
    v_pqw = np.array([-math.sqrt(mu / p) * math.sin(nu),
                      math.sqrt(mu / p) * (e + math.cos(nu)), 0.0])

    def rot1(x):
        c, s = math.cos(x), math.sin(x)
        return np.array([[1, 0, 0], [0, c, s], [0, -s, c]])

    def rot3(x):
        c, s = math.cos(x), math.sin(x)
        return np.array([[c, s, 0], [-s, c, 0], [0, 0, 1]])

    m = rot3(-raan) @ rot1(-i) @ rot3(-argp)
    return m @ r_pqw, m @ v_pqw


@pytest.mark.parametrize("e", [0.0001522, 0.0, 0.05, 0.3, 0.7])
def test_propagate_matches_coe2rv_and_literal_report_equations(orbit, e):
    o = KeplerOrbit(semi_major_axis_km=orbit.semi_major_axis_km * (1 + 3 * e), eccentricity=e,
                    inclination_rad=orbit.inclination_rad, raan_rad=orbit.raan_rad,
                    arg_perigee_rad=orbit.arg_perigee_rad,
                    mean_anomaly_rad=orbit.mean_anomaly_rad,
                    mean_motion_rad_s=math.sqrt(MU_EARTH_KM3_S2
                                                / (orbit.semi_major_axis_km * (1 + 3 * e)) ** 3),
                    epoch=orbit.epoch)
    t = np.array([0.0, 77.7, 1500.0, 4321.0, 86400.0, 20 * 86400.0])
    r, v = o.propagate(t)
    p = o.semi_latus_rectum_km
    for k, tk in enumerate(t):
        f = mean_to_true(o.mean_anomaly_rad + o.mean_motion_rad_s * tk, e)
        r_ref, v_ref = _coe2rv(p, e, o.inclination_rad, o.raan_rad, o.arg_perigee_rad, f)
        assert np.abs(r[k] - r_ref).max() < MM_KM
        assert np.abs(v[k] - v_ref).max() < 1e-9
        # the report's own route: Eq. 3.1-3.2 in the orbital frame, Eq. 3.11-3.12 to ECI
        tm = orbital_to_eci(o.raan_rad, o.inclination_rad, o.arg_perigee_rad + f)
        r_orb = np.array([p / (1 + e * math.cos(f)), 0.0, 0.0])
        v_orb = math.sqrt(MU_EARTH_KM3_S2 / p) * np.array([e * math.sin(f),
                                                           1 + e * math.cos(f), 0.0])
        assert np.abs(r[k] - tm.T @ r_orb).max() < MM_KM
        assert np.abs(v[k] - tm.T @ v_orb).max() < 1e-9


def test_kepler_orbit_at_epoch_is_table_6_1(orbit):
    # |r| at epoch = p / (1 + e cos f0) with Table 6.1's f0; u0 = omega + f0 (Sec. 3.6.2)
    an = orbit.anomalies(0.0)
    f0 = an["f_rad"][0]
    assert abs(math.degrees(f0) - 273.4204) < 1e-4  # M0 was rounded to 1e-4 deg in the TLE
    r, _ = orbit.propagate(0.0)
    p = orbit.semi_latus_rectum_km
    assert abs(np.linalg.norm(r) - p / (1 + orbit.eccentricity * math.cos(f0))) < MM_KM
    assert abs(an["u_rad"][0] - (orbit.arg_perigee_rad + f0)) < 1e-15


def test_energy_and_angular_momentum_conserved_over_100_orbits(orbit):
    t = np.linspace(0.0, 100 * orbit.period_s, 200_001)
    r, v = orbit.propagate(t)
    rn = np.linalg.norm(r, axis=1)
    energy = 0.5 * np.einsum("ij,ij->i", v, v) - MU_EARTH_KM3_S2 / rn
    assert np.abs(energy / (-MU_EARTH_KM3_S2 / (2 * orbit.semi_major_axis_km)) - 1).max() < 1e-9
    h = np.cross(r, v)
    h0 = math.sqrt(MU_EARTH_KM3_S2 * orbit.semi_latus_rectum_km)
    assert (np.linalg.norm(h - h[0], axis=1) / h0).max() < 1e-9
    assert abs(np.linalg.norm(h[0]) / h0 - 1) < 1e-12


def test_state_returns_after_one_period(orbit):
    for t0 in (0.0, 1000.0, 50 * orbit.period_s):
        r, v = orbit.propagate(np.array([t0, t0 + orbit.period_s]))
        assert np.linalg.norm(r[1] - r[0]) < MM_KM
        assert np.linalg.norm(v[1] - v[0]) < 1e-9


def test_kepler_orbit_moves_prograde(orbit):
    # Eq. 4.3 as corrected: M = M0 + n (t - t0).  The report's M0 - n dt would run the
    # satellite backwards, against its own velocity vector.
    an = orbit.anomalies(np.array([0.0, 10.0]))
    assert abs(an["M_rad"][1] - an["M_rad"][0] - orbit.mean_motion_rad_s * 10) < 1e-12
    r, v = orbit.propagate(np.array([0.0, 1.0]))
    acc = -MU_EARTH_KM3_S2 * r[0] / np.linalg.norm(r[0]) ** 3
    # 1 s of flight by Taylor's series: the jerk term is ~ 1e-6 km
    assert np.linalg.norm(r[1] - (r[0] + v[0] * 1.0 + 0.5 * acc)) < 1e-5


def test_anomalies_against_solve_kepler(orbit):
    t = np.linspace(0, 3 * 86400, 5001)
    an = orbit.anomalies(t)
    m = orbit.mean_anomaly_rad + orbit.mean_motion_rad_s * t
    np.testing.assert_allclose(an["M_rad"], m, rtol=0, atol=1e-12)
    big_e = solve_kepler(m, orbit.eccentricity)
    assert np.abs(an["E_rad"] - big_e).max() < 1e-12
    assert np.abs(an["E_rad"] - orbit.eccentricity * np.sin(an["E_rad"]) - m).max() < 1e-12
    # f - M stays small and u is continuous (revolutions kept)
    assert np.abs(an["f_rad"] - m).max() < 2.1 * orbit.eccentricity
    assert (np.diff(an["u_rad"]) > 0).all()


@pytest.mark.parametrize("e", [0.0, 1e-6, 0.0039, 0.0041, 0.1, 0.35, 0.9])
def test_fast_kepler_solution_for_any_eccentricity(orbit, e):
    o = KeplerOrbit(semi_major_axis_km=8000.0, eccentricity=e, inclination_rad=1.0,
                    raan_rad=0.3, arg_perigee_rad=2.0, mean_anomaly_rad=-1.0,
                    mean_motion_rad_s=math.sqrt(MU_EARTH_KM3_S2 / 8000.0**3), epoch=orbit.epoch)
    t = np.linspace(0, 20 * o.period_s, 20001)
    an = o.anomalies(t)
    residual = an["E_rad"] - e * np.sin(an["E_rad"]) - an["M_rad"]
    assert np.abs(residual).max() < 1e-12
    r, v = o.propagate(t)
    rn = np.linalg.norm(r, axis=1)
    # r = a (1 - e cos E), the cos E that propagate used agrees with E's
    assert np.abs(rn - 8000.0 * (1 - e * np.cos(an["E_rad"]))).max() < MM_KM
    energy = 0.5 * np.einsum("ij,ij->i", v, v) - MU_EARTH_KM3_S2 / rn
    assert np.abs(energy * 2 * 8000.0 / MU_EARTH_KM3_S2 + 1).max() < 1e-12


def test_propagate_scalar_array_and_datetime(orbit):
    t = np.array([0.0, 5.0, 600.0, 86400.0])
    r, v = orbit.propagate(t)
    assert r.shape == v.shape == (4, 3)
    r1, v1 = orbit.propagate(600.0)
    assert r1.shape == (1, 3)
    np.testing.assert_array_equal(r1[0], r[2])
    np.testing.assert_array_equal(v1[0], v[2])
    r2, _ = orbit.propagate([0, 5, 600, 86400])  # ints are seconds too
    np.testing.assert_array_equal(r2, r)
    t64 = orbit.epoch + (t * 1e9).astype("int64").astype("timedelta64[ns]")
    r3, v3 = orbit.propagate(t64)
    np.testing.assert_array_equal(r3, r)
    np.testing.assert_array_equal(v3, v)
    r4, _ = orbit.propagate(dt.datetime(2021, 1, 31, 0, 10, tzinfo=dt.UTC))
    np.testing.assert_array_equal(r4[0], r[2])
    r0, v0 = orbit.propagate(np.array([]))
    assert r0.shape == v0.shape == (0, 3)


@pytest.mark.parametrize("propagate", ["kepler", "sgp4"])
def test_bad_times_rejected(orbit, tle, propagate):
    def run(t):
        return orbit.propagate(t) if propagate == "kepler" else sgp4_propagate(tle, t)

    with pytest.raises(ValueError, match=r"t: element 1 is nan"):
        run(np.array([0.0, np.nan, 2.0]))
    with pytest.raises(ValueError, match=r"t: element 0 is inf"):
        run(np.array([np.inf]))
    with pytest.raises(ValueError, match=r"sorted.*element 2"):
        run(np.array([0.0, 10.0, 5.0]))
    with pytest.raises(ValueError, match=r"sorted"):
        run(orbit.epoch + np.array([10, 0]).astype("timedelta64[s]"))
    with pytest.raises(ValueError, match=r"1-D"):
        run(np.zeros((2, 2)))
    with pytest.raises(ValueError, match=r"t: "):
        run(["not a time"])
    with pytest.raises(ValueError, match=r"NaT"):
        run(np.array(["2021-01-31", "NaT"], dtype="datetime64[s]"))


@pytest.mark.parametrize("propagate", ["kepler", "sgp4"])
def test_warning_beyond_30_days(orbit, tle, propagate):
    def run(t):
        return orbit.propagate(t) if propagate == "kepler" else sgp4_propagate(tle, t)

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        run(np.array([0.0, 30 * 86400.0]))
        run(np.array([-30 * 86400.0, 0.0]))
    with pytest.warns(PropagationRangeWarning, match=r"31\.5 days from the TLE epoch"):
        run(np.array([0.0, 31.5 * 86400.0]))
    with pytest.warns(PropagationRangeWarning, match=r"40\.0 days"):
        run(orbit.epoch - np.timedelta64(40, "D"))


# --------------------------------------------------------------------------- SGP4
def test_sgp4_matches_python_sgp4_scalar_call(tle):
    sat = Satrec.twoline2rv(tle.line1, tle.line2)
    t = np.array([0.0, 1.0, 60.0, 5831.83, 86400.0, 10 * 86400.0 + 0.125])
    r, v = sgp4_propagate(tle, t)
    for k, tk in enumerate(t):
        e, rr, vv = sat.sgp4(sat.jdsatepoch, sat.jdsatepochF + tk / 86400.0)
        assert e == 0
        np.testing.assert_array_equal(r[k], rr)
        np.testing.assert_array_equal(v[k], vv)
    r1, v1 = sgp4_propagate(tle, 60.0)
    assert r1.shape == (1, 3)
    np.testing.assert_array_equal(r1[0], r[2])
    # datetimes go through the split Julian date: the same to ~1 microsecond of time
    t64 = tle.epoch_datetime64 + (t * 1e9).astype("int64").astype("timedelta64[ns]")
    r2, v2 = sgp4_propagate(tle, t64)
    assert np.abs(r2 - r).max() < 1e-5  # 1 cm
    assert np.abs(v2 - v).max() < 1e-8


def test_sgp4_vallado_verification_vector():
    # Vallado, Crawford, Hujsak & Kelso (2006), "Revisiting Spacetrack Report #3", AIAA
    # 2006-6753, verification file SGP4-VER.TLE / tcppver.out, satellite 00005 at t = 0:
    #   r = 7022.46529266 -1400.08296755 0.03995155 km,
    #   v = 1.893841015 6.405893759 4.534807250 km/s
    tle5 = read_tles(
        "1 00005U 58002B   00179.78495062  .00000023  00000-0  28098-4 0  4753\n"
        "2 00005  34.2682 348.7242 1859667 331.7664  19.3264 10.82419157413667\n")[0]
    r, v = sgp4_propagate(tle5, 0.0)
    np.testing.assert_allclose(r[0], [7022.46529266, -1400.08296755, 0.03995155], rtol=0,
                               atol=1e-8)
    np.testing.assert_allclose(v[0], [1.893841015, 6.405893759, 4.534807250], rtol=0,
                               atol=1e-9)


def test_sgp4_error_names_time_and_reason():
    bad = decaying_tle()
    t = np.arange(0.0, 2 * 86400.0, 600.0)
    with pytest.raises(PropagationError) as info:
        sgp4_propagate(bad, t)
    err = info.value
    assert isinstance(err, ValueError)
    msg = str(err)
    assert "DECAYING TEST" in msg and "error 1" in msg
    assert "mean eccentricity is outside the range 0.0 to 1.0" in msg
    assert err.index >= 1 and err.code == 1
    assert f"t[{err.index}]" in msg and "2021-01-31T" in msg
    assert err.seconds_since_epoch == t[err.index]
    # the times before the first failure do propagate
    r, _ = sgp4_propagate(bad, t[:err.index])
    assert np.isfinite(r).all()


def _rsw(d, r, v):
    """Components of d along radial, along-track and cross-track (Vallado 2013 Sec. 3.3.3)."""
    rh = r / np.linalg.norm(r)
    wh = np.cross(r, v)
    wh /= np.linalg.norm(wh)
    return d @ rh, d @ np.cross(wh, rh), d @ wh


def _kepler_vs_sgp4_cases():
    return [("rebuilt Table 6.1", load_tle())] + [
        (f"CBERS-4A {t.epoch:%Y-%m-%d}", t) for t in read_tles(REAL_TLE_PATHS["cbers4a"])]


@pytest.mark.parametrize("label,tle_", _kepler_vs_sgp4_cases())
def test_kepler_vs_sgp4_at_epoch(label, tle_):
    """Kepler (TLE elements taken as osculating) vs SGP4 at the TLE epoch.

    Measured (this test, every CBERS-4A TLE and the rebuilt one): |dr| = 15.13 km, of which
    radial +3.04 km, along-track -14.82 km, cross-track < 2 m; |dv| = 8.0 m/s.  The TLE
    elements are SGP4 *mean* elements, so at t = 0 SGP4 is not at the Kepler position:
    * along-track: SGP4 adds J3's long-period term to the eccentricity vector, a_yNL =
      -(J3/J2) sin i / (2 a (1 - e^2)) ~ 1.06e-3 (Hoots & Roehrich 1980, Sec. 6), ten times
      the TLE's e = 1.5e-4 (CBERS-4A is a frozen orbit: its mean e is small, the J3-forced
      part is not in the TLE's e).  With the perigee of the forced part at 90 deg and the
      satellite at the node (u ~ 0 for all these epochs) the equation of centre moves it by
      -2 a a_yNL ~ -14.8 km;
    * radial: SGP4's J2 terms in r, +1.5 k2 (1 - 3 cos^2 i) r / p^2 ~ +4.5 km and the
      short-period k2 (1 - cos^2 i) cos 2u / (2 p) ~ +1.5 km, less the 3.0 km by which SGP4's
      semi-major axis (Brouwer mean motion "un-Kozai'd" from the TLE's, WGS72 mu =
      398600.8) is below the Kepler a = (mu / n^2)^(1/3) = 7002.65 km.
    """
    orbit = KeplerOrbit.from_tle(tle_)
    r_s, v_s = sgp4_propagate(tle_, 0.0)
    r_k, v_k = orbit.propagate(0.0)
    d = (r_s - r_k)[0]
    radial, along, cross = _rsw(d, r_s[0], v_s[0])
    assert 14.5 < np.linalg.norm(d) < 15.8, label
    assert 2.5 < radial < 3.5 and -15.5 < along < -14.2 and abs(cross) < 0.05, label
    assert 0.006 < np.linalg.norm(v_s - v_k) < 0.010, label
    # the along-track part is the J3 long-period eccentricity, computed independently
    sat = Satrec.twoline2rv(tle_.line1, tle_.line2)
    a_er = sat.a  # SGP4's mean semi-major axis, earth radii
    a_ynl = -0.5 * sat.j3oj2 * math.sin(sat.inclo) / (a_er * (1 - sat.ecco**2))
    u = orbit.anomalies(0.0)["u_rad"][0]
    assert abs(along - (-2 * orbit.semi_major_axis_km * a_ynl * math.cos(u))) < 1.0, label
    # and SGP4's semi-major axis is below Kepler's by ~3 km
    assert 2.5 < orbit.semi_major_axis_km - a_er * sat.radiusearthkm < 3.5


def test_kepler_and_sgp4_stay_together_for_a_day(orbit, tle):
    # Over a day the two drift apart by J2's secular terms (node regression ~ +0.986 deg/day
    # for a sun-synchronous orbit, apsidal and mean-anomaly rates): measured 422 km after
    # one day for the rebuilt Table 6.1 TLE, growing about linearly.
    t = np.linspace(0, 86400.0, 1441)
    r_s, _ = sgp4_propagate(tle, t)
    r_k, _ = orbit.propagate(t)
    d = np.linalg.norm(r_s - r_k, axis=1)
    assert d[0] < 16 and 350 < d.max() < 500


def test_kepler_propagate_in_chunks_equals_pieces_bit_for_bit(tle):
    # propagate() works through the time axis in chunks of orbit._CHUNK epochs; every step
    # is element-wise, so the pieces must agree with the whole, bit for bit.
    from cbers_srp import orbit as orbit_module

    kep = KeplerOrbit.from_tle(tle)
    t = np.arange(0.0, 3.5 * orbit_module._CHUNK) * 3.0
    r, v = kep.propagate(t)
    for i0, i1 in ((0, 1), (5, 777), (orbit_module._CHUNK - 3, orbit_module._CHUNK + 5),
                   (t.size - 10, t.size)):
        rp, vp = kep.propagate(t[i0:i1])
        np.testing.assert_array_equal(rp, r[i0:i1])
        np.testing.assert_array_equal(vp, v[i0:i1])


def test_torque_history_sgp4_error_index_counts_from_the_whole_span():
    # torque_history propagates chunk by chunk; the error still names the index in the
    # caller's time axis, as sgp4_propagate over the whole axis does.
    from cbers_srp.srp import torque_history

    bad = decaying_tle()
    t = np.arange(0.0, 2 * 86400.0, 60.0)
    with pytest.raises(PropagationError) as whole:
        sgp4_propagate(bad, t)
    with pytest.raises(PropagationError) as chunked:
        torque_history(bad, t, chunk_size=5)
    assert chunked.value.index == whole.value.index > 5
    assert f"t[{whole.value.index}]" in str(chunked.value)


def test_utc_of_seconds_is_the_epoch_plus_the_rounded_nanoseconds():
    """Against Python's integers: epoch + round-half-even(s * 1e9) ns, for an array (the
    integer path) and for each element alone (the scalar path), ties included."""
    from cbers_srp.orbit import utc_of_seconds

    epoch = np.datetime64("2021-01-31T00:00:00.123456789", "ns")
    rng = np.random.default_rng(16)
    s = np.concatenate([rng.uniform(-3e9, 3e9, 2000), rng.uniform(-1.0, 1.0, 2000),
                        np.array([0.0, -0.0, 0.5e-9, 1.5e-9, 2.5e-9, -0.5e-9, 86400.0])])
    e_ns = int(epoch.astype(np.int64))
    expected = np.array([e_ns + round(float(x) * 1e9) for x in s], dtype=np.int64)
    got = utc_of_seconds(epoch, s)
    assert got.dtype == np.dtype("datetime64[ns]") and got.shape == s.shape
    assert np.array_equal(got.view(np.int64), expected)
    one = [utc_of_seconds(epoch, float(x)) for x in s[::97]]
    assert all(isinstance(t, np.datetime64) for t in one)
    assert [int(t.astype(np.int64)) for t in one] == expected[::97].tolist()
