"""The chapters' worked solutions are right: each answer a solution glues is compared with
an independent closed form (or a second method), in physical units.

Each chapter runs once per session (tests/notebook_run.py, fast mode, the book's default
TLE: the report's CBERS-4A); the answers are the raw numbers the solution cells glue with
myst-nb (``glue(name, value, display=False)``), not the rounded text on the page.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

import notebook_run
from cbers_srp import bookconfig
from cbers_srp.orbit import KeplerOrbit

ROOT = Path(__file__).resolve().parents[1]

# Constants pasted from their sources, not imported from the package.
MU_KM3_S2 = 398600.4418            # EGM96 / WGS84 (Vallado 2013, Table D-1)
R_EARTH_KM = 6378.137              # WGS84 equatorial radius
J2 = 1.08262668e-3                 # EGM96 (Vallado 2013, Table D-1)
OMEGA_EARTH_RAD_S = 7.292115e-5    # IERS conventional (Vallado 2013, Eq. 3-?); WGS84 7.292115e-5
C_M_S = 299792458.0                # exact (SI)
S0_W_M2 = 1361.0                   # Kopp & Lean 2011; IAU 2015 Resolution B3 nominal
R_SUN_KM = 695700.0                # IAU 2015 Resolution B3 nominal solar radius
SUN_SYNC_DEG_DAY = 360.0 / 365.2421897   # the mean Sun's rate, one tropical year


@pytest.fixture(scope="module")
def tle():
    return bookconfig.book_tle()


def _answers(name: str) -> dict:
    return notebook_run.glued(notebook_run.executed(ROOT / "notebooks" / f"{name}.ipynb"))


@pytest.fixture(scope="module")
def ch01():
    return _answers("01-frames")


# --- chapter 01: frames -------------------------------------------------------------------

def test_ch01_spin_axis_along_the_orbit_normal(ch01, tle):
    """alpha, delta of the orbit normal: the right ascension and declination of r x v of the
    two-body state at the epoch, within 1e-6 deg; the spin axis built from them on h_hat."""
    r, v = KeplerOrbit.from_tle(tle).propagate(np.array([0.0]))
    h = np.cross(r[0], v[0])
    alpha = math.degrees(math.atan2(h[1], h[0])) % 360.0
    delta = math.degrees(math.asin(h[2] / np.linalg.norm(h)))
    assert abs((ch01["ex1_1_alpha_deg"] - alpha + 180.0) % 360.0 - 180.0) < 1e-6
    assert abs(ch01["ex1_1_delta_deg"] - delta) < 1e-6
    assert ch01["ex1_1_angle_deg"] < 1e-6


def test_ch01_principal_frame_fixed_in_the_orbital_frame(ch01):
    assert ch01["ex1_2_max_deviation"] < 1e-12


def test_ch01_euler_angle_of_the_orbital_matrix(ch01, tle):
    """cos(phi/2) = cos(I/2) cos((Omega + u)/2), u at the epoch from the elements."""
    orbit = KeplerOrbit.from_tle(tle)
    u0 = float(orbit.anomalies(np.array([0.0]))["u_rad"][0])
    want = 2.0 * math.degrees(math.acos(abs(math.cos(orbit.inclination_rad / 2)
                                            * math.cos((orbit.raan_rad + u0) / 2))))
    assert abs(ch01["ex1_3_phi_deg"] - want) < 1e-6


def test_ch01_nadir_rate_on_an_eccentric_orbit(ch01, tle):
    """Mean rate = n = sqrt(mu / a^3) (1e-9 deg/s); max / min = ((1 + e) / (1 - e))^2 (1e-6)."""
    e = ch01["ex1_4_eccentricity"]
    n_deg_s = math.degrees(math.sqrt(MU_KM3_S2 / tle.semi_major_axis_km ** 3))
    assert abs(ch01["ex1_4_mean_deg_s"] - n_deg_s) < 1e-9
    assert abs(ch01["ex1_4_max_over_min"] - ((1 + e) / (1 - e)) ** 2) < 1e-6


# --- chapter 02: the orbit ----------------------------------------------------------------

@pytest.fixture(scope="module")
def ch02():
    return _answers("02-orbit")


def _sgp4_node_rate_deg_day(line1: str, line2: str, days: float = 10.0) -> float:
    """The node's secular rate from SGP4 itself (python-sgp4, not the package): the right
    ascension of r x v every minute over ``days``, fitted with a straight line (the
    short-period terms average out)."""
    from sgp4.api import Satrec

    sat = Satrec.twoline2rv(line1, line2)
    t_min = np.arange(0.0, days * 1440.0, 1.0)
    jd, fr = sat.jdsatepoch + np.floor(t_min / 1440.0), sat.jdsatepochF + (t_min % 1440.0) / 1440.0
    err, r, v = sat.sgp4_array(jd, fr)
    assert not err.any()
    h = np.cross(r, v)
    node = np.unwrap(np.arctan2(h[:, 0], -h[:, 1]))
    return float(np.degrees(np.polyfit(t_min / 1440.0, node, 1)[0]))


def _j2_rate_deg_day(a_km: float, e: float, inc_deg: float) -> float:
    n = math.sqrt(MU_KM3_S2 / a_km ** 3)
    p = a_km * (1.0 - e * e)
    return math.degrees(-1.5 * n * J2 * (R_EARTH_KM / p) ** 2 * math.cos(math.radians(inc_deg))) * 86400.0


def test_ch02_kepler_solution_solves_keplers_equation(ch02):
    e, big_e, m = ch02["ex2_1_e"], ch02["ex2_1_E_rad"], ch02["ex2_1_M_rad"]
    resid = (big_e - e * math.sin(big_e) - m + math.pi) % (2 * math.pi) - math.pi
    assert abs(resid) < 1e-12
    assert ch02["ex2_1_steps_mean"] >= ch02["ex2_1_steps_mikkola"] >= 1


def test_ch02_westward_shift_of_the_ground_track(ch02, tle):
    """(omega_E - Omega_dot) T with T the TLE's period and the J2 node rate: the nodal and
    anomalistic periods differ by seconds, a few hundredths of a degree of longitude."""
    period_s = 86400.0 / tle.mean_motion_rev_day
    node = _j2_rate_deg_day(tle.semi_major_axis_km, tle.eccentricity, tle.inclination_deg)
    want = math.degrees(OMEGA_EARTH_RAD_S * period_s) - node * period_s / 86400.0
    assert abs(ch02["ex2_2_shift_deg"] - want) < 0.05
    assert abs(ch02["ex2_2_shift_deg"] - ch02["ex2_2_measured_deg"]) < 0.05


def test_ch02_j2_node_rate_against_sgp4(ch02, tle):
    assert abs(ch02["ex2_3_rate_deg_day"]
               - _j2_rate_deg_day(tle.semi_major_axis_km, tle.eccentricity, tle.inclination_deg)) < 1e-6
    assert abs(ch02["ex2_3_rate_deg_day"] - _sgp4_node_rate_deg_day(tle.line1, tle.line2)) < 0.01


def test_ch02_sun_synchronous_inclination(ch02, tle):
    """cos I = rate of the mean Sun / (-3/2 n J2 (R/p)^2), within 0.01 deg; and SGP4 flown at
    that inclination turns its node with the mean Sun within 0.01 deg/day."""
    from cbers_srp.tle_format import format_tle

    inc = ch02["ex2_4_inclination_deg"]
    n = math.sqrt(MU_KM3_S2 / tle.semi_major_axis_km ** 3)
    p = tle.semi_major_axis_km * (1.0 - tle.eccentricity ** 2)
    rate0 = math.degrees(1.5 * n * J2 * (R_EARTH_KM / p) ** 2) * 86400.0
    assert abs(inc - math.degrees(math.acos(-SUN_SYNC_DEG_DAY / rate0))) < 0.01
    text = format_tle("", tle.norad_id, "", tle.epoch_datetime64, inc, tle.raan_deg, tle.eccentricity,
                      tle.arg_perigee_deg, tle.mean_anomaly_deg, tle.mean_motion_rev_day)
    line1, line2 = text.splitlines()[:2]
    assert abs(_sgp4_node_rate_deg_day(line1, line2) - SUN_SYNC_DEG_DAY) < 0.01


# --- chapter 03: SRP theory ---------------------------------------------------------------

@pytest.fixture(scope="module")
def ch03():
    return _answers("03-srp-theory")


def _cells_optics():
    from cbers_srp import spacecraft

    facets = spacecraft.cbers4a().table().set_index("facet")
    return float(facets.loc["array front", "specular"]), float(facets.loc["array front", "diffuse"])


def test_ch03_plate_at_an_angle(ch03):
    """F = -P A cos(t) [(1 - Cs) s + 2 (Cs cos(t) + Cd / 3) n] written out here."""
    cs, cd = _cells_optics()
    t = math.radians(ch03["ex3_1_incidence_deg"])
    s, n = np.array([math.sin(t), 0.0, math.cos(t)]), np.array([0.0, 0.0, 1.0])
    f = -math.cos(t) * ((1 - cs) * s + 2 * (cs * math.cos(t) + cd / 3) * n)
    f0 = -((1 - cs) + 2 * (cs + cd / 3))
    assert abs(ch03["ex3_1_force_ratio"] - np.linalg.norm(f) / abs(f0)) < 1e-9
    assert abs(ch03["ex3_1_from_s_deg"] - math.degrees(math.acos(-f @ s / np.linalg.norm(f)))) < 1e-6


def test_ch03_pressure_hardly_changes_with_altitude(ch03):
    """P ~ 1/d^2, so the relative change is 2 (h_geo - h) / d to first order (1 %)."""
    dh = ch03["ex3_2_geo_altitude_km"] - ch03["ex3_2_altitude_km"]
    want = 2.0 * dh / (ch03["ex3_2_sun_distance_km"] - R_EARTH_KM)
    assert abs(ch03["ex3_2_pressure_rel"] / want - 1.0) < 0.01


def test_ch03_perfect_mirror_feels_2PA(ch03):
    p_1au = S0_W_M2 / C_M_S
    assert abs(ch03["ex3_3_mirror_N"] - 2 * p_1au * ch03["ex3_3_area_m2"]) < 1e-12
    assert abs(ch03["ex3_3_mirror_report_N"] - 4 * p_1au * ch03["ex3_3_area_m2"]) < 1e-12


def test_ch03_penumbra_of_a_circular_orbit_in_the_sun_plane(ch03):
    """2 a / n, a = asin(R_sun / d) (IAU 2015 solar radius), within 0.02 s (the solution samples
    a thousandth of a second; the package's 696000 km radius moves the answer by 4 ms)."""
    n = math.sqrt(MU_KM3_S2 / ch03["ex3_4_radius_km"] ** 3)
    want = 2 * math.asin(R_SUN_KM / ch03["ex3_4_sun_distance_km"]) / n
    assert abs(ch03["ex3_4_penumbra_s"] - want) < 0.02


# --- chapter 04: the simulation -----------------------------------------------------------

@pytest.fixture(scope="module")
def ch04():
    return _answers("04-simulation")


def _sun_unit_low_precision(jd: float) -> np.ndarray:
    """The Sun's direction, mean equator and equinox of date, from the Astronomical Almanac's
    low-precision formulae (about 0.01 deg; Vallado 2013 Algorithm 29 uses the same)."""
    n = jd - 2451545.0
    g = math.radians(357.528 + 0.9856003 * n)
    lam = math.radians(280.460 + 0.9856474 * n + 1.915 * math.sin(g) + 0.020 * math.sin(2 * g))
    eps = math.radians(23.439 - 4e-7 * n)
    return np.array([math.cos(lam), math.cos(eps) * math.sin(lam), math.sin(eps) * math.sin(lam)])


def test_ch04_eclipse_free_beta(ch04):
    want = math.degrees(math.asin(R_EARTH_KM / ch04["ex4_1_radius_km"]))
    assert abs(ch04["ex4_1_beta_star_deg"] - want) < 1e-6


def test_ch04_amplitude_grows_linearly_with_the_yoke(ch04):
    """N = r_cp x F with F fixed: equal steps of yoke give equal steps of amplitude (1e-3)."""
    y, a = np.array(ch04["ex4_2_yokes_m"]), np.array(ch04["ex4_2_amplitude_ratios"])
    steps = np.diff(a) / np.diff(y)
    assert steps.min() > 0 and abs(steps[1] / steps[0] - 1.0) < 1e-3


def test_ch04_eclipse_duration_from_the_beta_angle(ch04, tle):
    """beta from python-sgp4's orbit normal and a low-precision Sun (0.02 deg); the closed form
    T/pi acos(sqrt(1 - (R/r)^2) / cos beta) against the solution's formula (0.5 s) and against
    its SGP4 eclipses in the cylindrical shadow (2 s: the orbit's eccentricity and the turning
    plane)."""
    from sgp4.api import Satrec

    sat = Satrec.twoline2rv(tle.line1, tle.line2)
    err, r, v = sat.sgp4(sat.jdsatepoch, sat.jdsatepochF)
    assert err == 0
    h = np.cross(r, v)
    s = _sun_unit_low_precision(sat.jdsatepoch + sat.jdsatepochF)
    beta = math.asin(float(h @ s) / np.linalg.norm(h))
    assert abs(ch04["ex4_3_beta_deg"] - math.degrees(beta)) < 0.02
    period_s = 86400.0 / tle.mean_motion_rev_day
    want = period_s / math.pi * math.acos(math.sqrt(1 - (R_EARTH_KM / tle.semi_major_axis_km) ** 2)
                                          / math.cos(beta))
    assert abs(ch04["ex4_3_formula_s"] - want) < 0.5
    assert abs(ch04["ex4_3_sgp4_s"] - want) < 2.0


def test_ch04_fuming_kuga_half_orbit_impulse(ch04):
    """(2 c1 + pi c0 - pi/2 c2) / n with report Eq. 5.12's printed coefficients, 1e-6 N m s
    (a millionth of the answer; the solution uses the trapezoid rule)."""
    c1, c0, c2 = 4.64e-4, 3.71e-7, 3.84e-6                      # report Eq. 5.12, N m
    n = 2 * math.pi / ch04["ex4_4_period_s"]
    want = (2 * c1 + math.pi * c0 - math.pi / 2 * c2) / n
    assert abs(ch04["ex4_4_impulse_Nms"] - want) < 1e-6


# --- chapter 05: the environment ----------------------------------------------------------

@pytest.fixture(scope="module")
def ch05():
    return _answers("05-environment")


def test_ch05_magnetic_torque_is_linear_in_the_dipole(ch05):
    assert abs(ch05["ex5_1_ratio"] - 2.0) < 1e-9


def test_ch05_drag_grows_with_solar_activity(ch05):
    """The thermosphere expands with solar ultraviolet: at a fixed orbit the density, and
    the drag torque against the unchanged SRP torque, rise with F10.7 (NRLMSIS)."""
    f107, ratio = np.array(ch05["ex5_2_f107_sfu"]), np.array(ch05["ex5_2_aero_over_srp"])
    assert (np.diff(f107) > 0).all() and (np.diff(ratio) > 0).all()


def test_ch05_gravity_gradient_of_a_pitched_satellite(ch05):
    """(3 mu / r^3) (I_z - I_x) sin(phi) cos(phi) about y_b, nothing about x_b and z_b."""
    ix, _, iz = ch05["ex5_3_inertia_diag_kg_m2"]
    assert ch05["ex5_3_inertia_offdiag_kg_m2"] < 1e-9
    phi = math.radians(ch05["ex5_3_pitch_deg"])
    want = 3 * MU_KM3_S2 / ch05["ex5_3_radius_km"] ** 3 * (iz - ix) * math.sin(phi) * math.cos(phi)
    nx, ny, nz = ch05["ex5_3_torque_Nm"]
    assert abs(abs(ny) - abs(want)) < 1e-12 * abs(want)
    assert abs(nx) < 1e-15 and abs(nz) < 1e-15


def test_ch05_magnetic_torque_falls_as_a_dipole(ch05, tle):
    """(a / (a + lift))^3 within 1 %: the dipole term of IGRF dominates in low orbit."""
    a = tle.semi_major_axis_km
    assert abs(ch05["ex5_4_torque_ratio"] / (a / (a + ch05["ex5_4_lift_km"])) ** 3 - 1.0) < 0.01
