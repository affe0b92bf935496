"""Tests of cbers_srp.momentum: the inertial angular impulse, the wheel momentum, the secular
and cyclic parts, peaks and capacities, against closed forms, a second method (RK4 on the
wheel equation) and physical invariants.  Tolerances in N m s."""

import math

import numpy as np
import pandas as pd
import pytest

from cbers_srp import momentum as mo
from cbers_srp.attitude import nadir_frame
from cbers_srp.constants import MU_EARTH_KM3_S2
from cbers_srp.orbit import KeplerOrbit, sgp4_propagate
from cbers_srp.srp import FK_AMPLITUDE_NM, fuming_kuga_torque_Nm, torque_history
from cbers_srp.tle import load_tle

# Eq. 5.12-5.14 as printed (report ch. 5, Fuming & Kuga 1999), N m, pasted here so that the
# closed forms below are checked against the printed formula, not against the module's copy.
A_FK, C0 = 4.64e-4, 3.71e-7            # Nx: A cos u + c0 - a_x |cos u| cos u
A_X = 3.84e-6
B_Y, D_Y = 6.83e-6, 1.94e-6            # Ny: b_y sin u + d_y |sin u| sin u
A_Z = 4.13e-6                          # Nz: -A sin u + a_z |sin u| sin u


def circular_orbit(n_orbits=1, steps_per_orbit=600, a_km=7000.0, inc=1.7, raan=0.3, u0=0.0):
    """A circular two-body orbit written out (independent of the package's propagators):
    r = a (cos u P + sin u Q), v = n a (-sin u P + cos u Q), u = u0 + n t; returns
    (t_s, u, r, v, P, Q, W, period)."""
    n = math.sqrt(MU_EARTH_KM3_S2 / a_km ** 3)
    period = 2 * math.pi / n
    t = np.linspace(0.0, n_orbits * period, n_orbits * steps_per_orbit + 1)
    u = u0 + n * t
    p = np.array([math.cos(raan), math.sin(raan), 0.0])
    w = np.array([math.sin(raan) * math.sin(inc), -math.cos(raan) * math.sin(inc), math.cos(inc)])
    q = np.cross(w, p)
    c, s = np.cos(u)[:, None], np.sin(u)[:, None]
    r = a_km * (c * p + s * q)
    v = n * a_km * (-s * p + c * q)
    return t, u, r, v, p, q, w, period


# --- [1]: a constant inertial torque ------------------------------------------------------

def test_constant_inertial_torque_gives_linear_impulse():
    tle = load_tle()
    t = np.arange(0.0, 3 * 5832.0, 7.3)
    r, v = sgp4_propagate(tle, tle.epoch_datetime64 + (t * 1e9).astype("timedelta64[ns]"))
    a = nadir_frame(r, v)
    c = np.array([1.0e-4, -2.0e-4, 3.0e-4])           # N m, inertial, fixed
    n_b = np.einsum("nij,j->ni", a, c)                 # the same torque in the turning body
    h_i = mo.angular_impulse_inertial_Nms(t, n_b, a)
    assert np.abs(h_i - c * t[:, None]).max() < 1e-12  # N m s
    h_w = mo.wheel_momentum_body_Nms(t, n_b, a)
    assert np.abs(h_w - np.einsum("nij,j->ni", a, c) * t[:, None]).max() < 1e-12
    assert np.abs(np.linalg.norm(h_w, axis=1) - np.linalg.norm(c) * t).max() < 1e-12


def test_wheels_hold_plus_the_impulse_on_a_body_held_still():
    # Newton: the total momentum grows by N t; the body, held still, keeps none of it, so
    # the wheels hold +N t (not -N t, the sign of issue 13's dh/dt = -N - omega x h).
    t = np.linspace(0.0, 100.0, 11)
    n = np.array([2e-4, 0.0, -1e-4])
    h = mo.wheel_momentum_body_Nms(t, np.tile(n, (t.size, 1)), np.eye(3))
    assert np.abs(h - n * t[:, None]).max() < 1e-15
    h0 = np.array([1.0, 2.0, 3.0])
    h = mo.wheel_momentum_body_Nms(t, np.tile(n, (t.size, 1)), np.eye(3), h0_body_Nms=h0)
    assert np.abs(h - (h0 + n * t[:, None])).max() < 1e-14


def test_stored_momentum_keeps_its_inertial_direction_on_a_turning_body():
    # No torque, a body turning about z from a start angle of 40 deg (A(t0) is not
    # symmetric): the wheels start with h0 in body axes, and the total momentum A^T h stays
    # A(t0)^T h0 in inertial axes (no torque, no change), so h(t0) = h0 and |h| = |h0|.
    t = np.linspace(0.0, 600.0, 61)
    ang = np.radians(40.0) + 1e-3 * t
    c, s = np.cos(ang), np.sin(ang)
    a = np.zeros((t.size, 3, 3))
    a[:, 0, 0], a[:, 0, 1], a[:, 1, 0], a[:, 1, 1], a[:, 2, 2] = c, s, -s, c, 1.0
    h0 = np.array([1.0, 2.0, 3.0])
    h = mo.wheel_momentum_body_Nms(t, np.zeros((t.size, 3)), a, h0_body_Nms=h0)
    assert np.abs(h[0] - h0).max() < 1e-15                                    # N m s
    inertial = np.einsum("nji,nj->ni", a, h)                                  # A^T h
    assert np.abs(inertial - a[0].T @ h0).max() < 1e-14
    assert np.abs(np.linalg.norm(h, axis=1) - np.linalg.norm(h0)).max() < 1e-14


# --- [3] against a second method: RK4 on dh/dt = N - omega x h ------------------------------

def _rk4_wheel(t, n_b, omega):
    """RK4 on dh/dt = N_b - omega x h, h(0) = 0, with N_b and omega sampled on the grid t:
    one RK4 step spans two grid steps, its midpoint stages at the middle sample."""
    def f(k, h):
        return n_b[k] - np.cross(omega[k], h)

    h = np.zeros(3)
    out = [h]
    for k in range(0, t.size - 2, 2):
        dt = t[k + 2] - t[k]
        k1 = f(k, h)
        k2 = f(k + 1, h + 0.5 * dt * k1)
        k3 = f(k + 1, h + 0.5 * dt * k2)
        k4 = f(k + 2, h + dt * k3)
        h = h + dt / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
        out.append(h)
    return np.array(out)


@pytest.mark.parametrize("shadow, tol_Nms", [(None, 1e-8), ("conical", 3e-5)])
def test_wheel_momentum_matches_rk4_integration_of_the_wheel_equation(shadow, tol_Nms):
    # The facet model on the report's Kepler orbit, one orbit at 2 s.  Without shadow the
    # torque is smooth and the two methods agree to 1e-9 N m s.  With the conical shadow the
    # torque has kinks at the penumbra's ends (~8 s apart at 630 km): there both methods
    # (the trapezoid at 2 s, RK4's Simpson-like weights at 4 s) are first order in the step;
    # they differ by 1.1e-5 N m s at 2 s, 3.8e-6 at 1 s, 1.1e-6 at 0.5 s.
    tle = load_tle()
    kep = KeplerOrbit.from_tle(tle)
    t = np.arange(0.0, kep.period_s, 2.0)
    hist = torque_history(tle, t, propagator="kepler", shadow=shadow)
    n_b = hist[["Nx_Nm", "Ny_Nm", "Nz_Nm"]].to_numpy()
    r, v = kep.propagate(t)
    a = nadir_frame(r, v)
    omega = mo.orbital_rate_body_rad_s(r, v)
    h_rk4 = _rk4_wheel(t, n_b, omega)
    h = mo.wheel_momentum_body_Nms(t, n_b, a)[::2][: len(h_rk4)]
    assert np.linalg.norm(h_rk4[-1]) > 1.0                 # N m s: a real build-up
    assert np.abs(h - h_rk4).max() < tol_Nms
    # nadir pointing: the wheels' |h| (RK4, body axes) is the inertial |H| (trapezoid)
    h_i = mo.angular_impulse_inertial_Nms(t, n_b, a)[::2][: len(h_rk4)]
    assert np.abs(np.linalg.norm(h_rk4, axis=1) - np.linalg.norm(h_i, axis=1)).max() < tol_Nms


def test_orbital_rate_is_the_nadir_frames_rate():
    # On an eccentric two-body orbit the nadir frame turns about -y_b at |r x v| / r^2;
    # compare with the rate read from the frames themselves, [omega x] = -dA/dt A^T
    # (central differences, error O(h^2 n^3) ~ 1e-12 rad/s at h = 0.5 s).
    kep = KeplerOrbit(semi_major_axis_km=8000.0, eccentricity=0.1, inclination_rad=1.0,
                      raan_rad=0.4, arg_perigee_rad=0.7, mean_anomaly_rad=0.2,
                      mean_motion_rad_s=math.sqrt(MU_EARTH_KM3_S2 / 8000.0 ** 3),
                      epoch=np.datetime64("2021-01-31T00:00"))
    t = np.arange(0.0, 6000.0, 0.5)
    r, v = kep.propagate(t)
    a = nadir_frame(r, v)
    w = mo.orbital_rate_body_rad_s(r, v)
    hn = np.linalg.norm(np.cross(r, v), axis=1) / np.einsum("ni,ni->n", r, r)
    assert np.abs(w[:, 0]).max() < 1e-18 and np.abs(w[:, 2]).max() < 1e-18
    assert np.abs(w[:, 1] + hn).max() < 1e-18
    adot = (a[2:] - a[:-2]) / (t[2:] - t[:-2])[:, None, None]
    wx = -np.einsum("nij,nkj->nik", adot, a[1:-1])
    w_fd = np.stack([wx[:, 2, 1], wx[:, 0, 2], wx[:, 1, 0]], axis=1)
    assert np.abs(w_fd - w[1:-1]).max() < 1e-10           # rad/s
    # the same with the frame given explicitly
    assert np.array_equal(mo.orbital_rate_body_rad_s(r, v, a), w)


# --- Fuming-Kuga: the exact per-orbit impulse of Eq. 5.12-5.14 --------------------------------

def _fk_impulse_closed_form(u, period):
    """H(u) - H(0) of Eq. 5.12-5.14 on a circular orbit, inertial (P, Q, W) components,
    N m s.  Integrals from 0 to u (derived on paper; x = u - k pi in each half-turn):

        int |cos|^3 = (4/3) k + [sin x - sin^3 x / 3]            (x <= pi/2)
                                 [4/3 - (sin x - sin^3 x / 3)]    (x > pi/2),
        int |sin|^3 = (4/3) k + 2/3 - cos x + cos^3 x / 3,
        int |cos| cos sin = (1 - |cos u|^3) / 3,  int |sin| sin cos = |sin u|^3 / 3,
        int |sin| sin = x/2 - sin 2x / 4 (x <= pi), pi/2 - ((x - pi)/2 - sin 2x / 4) (x > pi),
                        x = u mod 2 pi;

    dt = T du / (2 pi).  The Q, P, W integrands are in the docstring of
    ``momentum.fuming_kuga_orbit_impulse_Nms``."""
    k = np.floor(u / np.pi)
    x = u - k * np.pi
    g = np.sin(x) - np.sin(x) ** 3 / 3
    gc = 4 / 3 * k + np.where(x <= np.pi / 2, g, 4 / 3 - g)
    gs = 4 / 3 * k + 2 / 3 - np.cos(x) + np.cos(x) ** 3 / 3
    y = np.mod(u, 2 * np.pi)
    s = np.where(y <= np.pi, y / 2 - np.sin(2 * y) / 4,
                 np.pi / 2 - ((y - np.pi) / 2 - np.sin(2 * y) / 4))
    h_q = A_FK * u + C0 * np.sin(u) - A_X * gc - A_Z * gs
    h_p = (-C0 * (1 - np.cos(u)) + A_X * (1 - np.abs(np.cos(u)) ** 3) / 3
           - A_Z * np.abs(np.sin(u)) ** 3 / 3)
    h_w = -B_Y * (1 - np.cos(u)) - D_Y * s
    return period / (2 * np.pi) * np.stack([h_p, h_q, h_w], axis=1)


def test_fuming_kuga_orbit_impulse_exact_value():
    # |dH| = T [A - 4 (a_x + a_z) / (3 pi)] (module docstring), with the printed numbers.
    period = 5831.8289970690075        # s, the report's orbit (KeplerOrbit.from_tle(load_tle()))
    exact = period * (A_FK - 4 * (A_X + A_Z) / (3 * math.pi))
    assert exact == pytest.approx(2.686242, abs=1e-6)
    assert mo.fuming_kuga_orbit_impulse_Nms(period) == pytest.approx(exact, abs=1e-12)
    # to first order, A T: the small terms take 0.73 % off
    assert abs(exact - FK_AMPLITUDE_NM * period) / (FK_AMPLITUDE_NM * period) == pytest.approx(
        4 * (A_X + A_Z) / (3 * math.pi * A_FK), abs=1e-12)


@pytest.mark.parametrize("u0", [0.0, 1.234])
def test_fuming_kuga_impulse_follows_the_closed_form_along_the_orbit(u0):
    t, u, r, v, p, q, w, period = circular_orbit(n_orbits=2, steps_per_orbit=1200, u0=u0)
    a = nadir_frame(r, v)
    h_i = mo.angular_impulse_inertial_Nms(t, fuming_kuga_torque_Nm(u), a)
    h_pqw = np.stack([h_i @ p, h_i @ q, h_i @ w], axis=1)
    expected = _fk_impulse_closed_form(u, period) - _fk_impulse_closed_form(np.array([u0]), period)
    assert np.abs(h_pqw - expected).max() < 2e-7                     # N m s, at a 5.9 s step
    # one whole orbit: |dH| = the exact value, along Q
    sc = mo.secular_cyclic(t, fuming_kuga_torque_Nm(u), a, mo.period_boundaries_s(t, period))
    exact = mo.fuming_kuga_orbit_impulse_Nms(period)
    assert sc.per_orbit_Nms.shape == (2, 3)
    assert np.abs(sc.per_orbit_Nms - exact * q).max() < 2e-7          # N m s
    assert np.abs(sc.rate_Nm * period - exact * q).max() < 2e-7


def test_trapezoid_error_is_second_order():
    # The FK impulse over two orbits against the closed form at steps h and h/2: the error
    # falls by 4 (trapezoid rule, O(h^2)).
    errs = []
    for steps in (150, 300):
        t, u, r, v, p, q, w, period = circular_orbit(n_orbits=2, steps_per_orbit=steps, u0=0.3)
        h_i = mo.angular_impulse_inertial_Nms(t, fuming_kuga_torque_Nm(u), nadir_frame(r, v))
        exact = (_fk_impulse_closed_form(u, period)
                 - _fk_impulse_closed_form(np.array([0.3]), period))
        errs.append(np.abs(np.stack([h_i @ p, h_i @ q, h_i @ w], axis=1) - exact).max())
    assert errs[0] < 5e-6                                             # N m s at a 39 s step
    assert 3.5 < errs[0] / errs[1] < 4.5


def test_errata_book_ch04_body_axis_integral_is_not_the_impulse():
    # Chapter 04 integrated the body-axis components as if the body did not turn: over one
    # orbit of the report's Kepler orbit Fuming-Kuga's body-axis integral is ~0 while its
    # inertial impulse is the closed form's 2.69 N m s.
    tle = load_tle()
    kep = KeplerOrbit.from_tle(tle)
    t = np.append(np.arange(0.0, kep.period_s, 10.0), kep.period_s)
    r, v = kep.propagate(t)
    u = kep.anomalies(t)["u_rad"]
    n_b = fuming_kuga_torque_Nm(u)
    body = np.linalg.norm(mo.body_axis_integral_Nms(t, n_b)[-1])
    assert body == pytest.approx(np.linalg.norm(np.trapezoid(n_b, t, axis=0)), abs=1e-15)
    inertial = np.linalg.norm(mo.angular_impulse_inertial_Nms(t, n_b, nadir_frame(r, v))[-1])
    assert body < 0.01                                                  # N m s
    # e = 1.5e-4: the circular closed form holds to O(e) of the small terms
    assert inertial == pytest.approx(mo.fuming_kuga_orbit_impulse_Nms(kep.period_s), abs=1e-4)


# --- a torque fixed in body axes -------------------------------------------------------------

def test_body_fixed_torque_builds_up_along_the_orbit_normal_and_stays_bounded_in_plane():
    t, u, r, v, p, q, w, period = circular_orbit(n_orbits=3, steps_per_orbit=3600, u0=0.0)
    a = nadir_frame(r, v)
    n1, n2, n3 = 3e-5, -2e-5, 5e-5                     # N m, body axes, constant
    n_b = np.tile([n1, n2, n3], (t.size, 1))
    h_i = mo.angular_impulse_inertial_Nms(t, n_b, a)
    # inertial: n1 x_b + n2 y_b + n3 z_b = n1 (-sin u P + cos u Q) - n2 W - n3 (cos u P + sin u Q)
    k = period / (2 * math.pi)
    c, s = np.cos(u)[:, None], np.sin(u)[:, None]
    in_plane = k * (n1 * ((c - 1) * p + s * q) - n3 * (s * p + (1 - c) * q))
    expected = in_plane - n2 * t[:, None] * w
    assert np.abs(h_i - expected).max() < 1e-7                      # N m s
    # linear along the normal, bounded in the plane (|in-plane| <= 2 k sqrt(n1^2 + n3^2))
    plane = h_i - np.outer(h_i @ w, w)
    assert np.linalg.norm(plane, axis=1).max() <= 2 * k * math.hypot(n1, n3) + 1e-7
    sc = mo.secular_cyclic(t, n_b, a, mo.period_boundaries_s(t, period))
    assert np.abs(sc.rate_Nm - (-n2) * w).max() < 1e-10            # N m
    # body axes: the wheels' y component grows as n2 t, x and z stay bounded
    h_w = mo.wheel_momentum_body_Nms(t, n_b, a)
    assert np.abs(h_w[:, 1] - n2 * t).max() < 1e-7
    assert np.abs(h_w[:, [0, 2]]).max() <= 2 * k * math.hypot(n1, n3) + 1e-7


# --- the split ---------------------------------------------------------------------------------

def test_secular_cyclic_recovers_a_known_split():
    # Inertial torque R + C1 cos(n t + phi) + C2 sin(2 n t), fixed attitude: H = R t plus a
    # periodic part; the cyclic part is that periodic part minus its orbit mean.  The step
    # (7 s) does not divide the period (6000 s): the last boundary is reached past the end.
    period, n = 6000.0, 2 * math.pi / 6000.0
    t = np.arange(0.0, 2 * period, 7.0)                 # ends 2 s short of two orbits
    rr = np.array([1e-4, -3e-5, 2e-5])
    c1, c2, phi = np.array([5e-4, 1e-4, 0.0]), np.array([0.0, 2e-4, -1e-4]), 0.7
    n_i = rr + c1 * np.cos(n * t + phi)[:, None] + c2 * np.sin(2 * n * t)[:, None]
    b = mo.period_boundaries_s(t, period)
    assert b.tolist() == [0.0, period, 2 * period]
    sc = mo.secular_cyclic(t, n_i, np.eye(3), b)
    assert np.abs(sc.rate_Nm - rr).max() < 1e-11                  # N m
    assert np.abs(sc.per_orbit_Nms - rr * period).max() < 1e-7     # N m s
    periodic = (c1 * np.sin(n * t + phi)[:, None] / n - c2 * np.cos(2 * n * t)[:, None] / (2 * n))
    # the cumulative trapezoid's error is (h^2 / 12) |f'(t) - f'(0)| <= 8e-6 N m s here
    assert np.abs(sc.cyclic_Nms - periodic).max() < 4e-6           # N m s
    assert np.abs(sc.secular_Nms + sc.cyclic_Nms
                  - mo.angular_impulse_inertial_Nms(t, n_i, np.eye(3))).max() < 1e-15


def test_node_crossings_are_where_u_wraps():
    t = np.arange(0.0, 20000.0, 13.0)
    n, u0 = 2 * math.pi / 5900.0, 4.0
    expected = (2 * math.pi * np.arange(1, 5) - u0) / n      # u = u0 + n t through 2 pi k
    got = mo.node_crossings_s(t, np.mod(u0 + n * t, 2 * math.pi))
    assert got == pytest.approx(expected, abs=1e-6)           # s
    # atan2's (-pi, pi] branch: the node is still where u passes 0 upward
    got = mo.node_crossings_s(t, np.arctan2(np.sin(u0 + n * t), np.cos(u0 + n * t)))
    assert got == pytest.approx(expected, abs=1e-6)


def test_period_boundaries_for_a_cli_one_orbit_run():
    # The CLI cuts one orbit into floor(P / step) + 1 epochs: the last falls short of P.
    period = 5831.83
    t = np.arange(0, int(period // 10.0) + 1) * 10.0
    assert mo.period_boundaries_s(t, period).tolist() == [0.0, period]
    with pytest.raises(ValueError, match="no whole orbit"):
        mo.period_boundaries_s(t[:-5], period)


# --- peaks and capacity ---------------------------------------------------------------------------

def test_peaks_and_time_to_capacity_on_a_linear_build_up():
    t = np.arange(0.0, 3 * 86400.0 + 1, 60.0)
    rate = np.array([3e-4, 0.0, -4e-4])                  # |rate| = 5e-4 N m
    h = rate * t[:, None]
    assert mo.peak_norm_Nms(t, h, 86400.0) == pytest.approx(5e-4 * 86400.0, abs=1e-9)
    assert mo.peak_norm_Nms(t, h) == pytest.approx(5e-4 * t[-1], abs=1e-9)
    assert mo.time_to_capacity_s(t, h, 25.0) == pytest.approx(25.0 / 5e-4, abs=1e-6)
    assert mo.time_to_capacity_s(t, h, 1e6) is None
    assert mo.time_to_capacity_secular_s(25.0, rate) == pytest.approx(5e4, abs=1e-9)
    assert mo.time_to_capacity_secular_s(25.0, rate, 5.0) == pytest.approx(4e4, abs=1e-9)
    assert mo.time_to_capacity_secular_s(25.0, 0.0) == math.inf
    assert mo.time_to_capacity_secular_s(25.0, rate, 30.0) == 0.0
    with pytest.raises(ValueError, match="within_s"):
        mo.peak_norm_Nms(t, h, 10 * 86400.0)


def test_secular_estimate_brackets_the_direct_time_to_capacity():
    # h = R t + cyclic: the direct crossing can only come at or after (C - cyclic peak)/|R|.
    t = np.arange(0.0, 40000.0, 5.0)
    n = 2 * math.pi / 6000.0
    n_i = np.array([4e-4, 0.0, 0.0]) + np.array([0.0, 3e-4, 0.0]) * np.cos(n * t)[:, None]
    b = mo.period_boundaries_s(t, 6000.0)
    sc = mo.secular_cyclic(t, n_i, np.eye(3), b)
    h = mo.angular_impulse_inertial_Nms(t, n_i, np.eye(3))
    cyc = np.linalg.norm(sc.cyclic_Nms, axis=1).max()
    direct = mo.time_to_capacity_s(t, h, 10.0)
    secular = mo.time_to_capacity_secular_s(10.0, sc.rate_Nm, cyc)
    assert direct is not None
    assert secular <= direct <= (10.0 + cyc) / np.linalg.norm(sc.rate_Nm)


# --- tables -------------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def report_orbit():
    tle = load_tle()
    kep = KeplerOrbit.from_tle(tle)
    t = np.arange(0, int(kep.period_s // 10.0) + 1) * 10.0   # the CLI's one-orbit grid
    hist = torque_history(tle, t, propagator="kepler", shadow="conical")
    r, v = kep.propagate(t)
    return tle, kep, t, hist, nadir_frame(r, v)


def test_torques_from_table_reads_the_prefixes(report_orbit):
    _, _, t, hist, _ = report_orbit
    got = mo.torques_from_table(hist, ("", "fk_"))
    assert list(got) == ["", "fk_"]
    assert np.array_equal(got["fk_"], hist[["fk_Nx_Nm", "fk_Ny_Nm", "fk_Nz_Nm"]].to_numpy())
    named = mo.torques_from_table(hist, {"srp": "", "fk": "fk_"})
    assert list(named) == ["srp", "fk"] and np.array_equal(named["srp"], got[""])
    with pytest.raises(ValueError, match=r"albedo_Nx_Nm.*prefixes \['', 'fk_'\]"):
        mo.torques_from_table(hist, ("albedo_",))
    with pytest.raises(ValueError, match="prefixes"):
        mo.torques_from_table(hist, "fk_")


def test_momentum_table_columns_and_values(report_orbit):
    _, _, t, hist, a = report_orbit
    torques = mo.torques_from_table(hist, ("", "fk_"))
    table = mo.momentum_table(t, torques, a, index=hist.index)
    assert tuple(table.columns) == mo.momentum_columns(("", "fk_"))
    assert table.columns[:9].tolist() == ["t_s", "Hx_Nms", "Hy_Nms", "Hz_Nms", "H_norm_Nms",
                                          "hw_x_Nms", "hw_y_Nms", "hw_z_Nms", "hw_norm_Nms"]
    assert table.index.equals(hist.index)
    h_i = mo.angular_impulse_inertial_Nms(t, torques["fk_"], a)
    assert np.array_equal(table[["fk_Hx_Nms", "fk_Hy_Nms", "fk_Hz_Nms"]].to_numpy(), h_i)
    assert np.abs(table["fk_hw_norm_Nms"] - table["fk_H_norm_Nms"]).max() < 1e-12


def test_momentum_budget_for_the_report_orbit(report_orbit):
    tle, kep, t, hist, a = report_orbit
    torques = mo.torques_from_table(hist, {"facets": "", "fk": "fk_"})
    b = mo.period_boundaries_s(t, kep.period_s)
    budget = mo.momentum_budget(t, torques, a, b)
    assert budget.index.tolist() == ["facets", "fk"]
    fk = budget.loc["fk"]
    assert fk["orbits"] == 1
    exact = mo.fuming_kuga_orbit_impulse_Nms(kep.period_s)
    assert fk["impulse_per_orbit_Nms"] == pytest.approx(exact, abs=1e-4)
    assert fk["secular_rate_Nm"] * kep.period_s == pytest.approx(fk["impulse_per_orbit_Nms"],
                                                                 abs=1e-12)
    assert math.isnan(fk["peak_day_Nms"])                  # one orbit holds no day
    assert fk["peak_orbit_Nms"] == pytest.approx(fk["peak_span_Nms"], abs=1e-12)
    assert math.isnan(fk["time_to_capacity_s"])            # 25 N m s is not reached in an orbit
    assert fk["time_to_capacity_secular_s"] == pytest.approx(
        (25.0 - fk["cyclic_peak_Nms"]) / fk["secular_rate_Nm"], rel=1e-12)
    assert budget["capacity_Nms"].eq(mo.WHEEL_CAPACITY_NMS).all()
    per = mo.per_orbit_impulse(t, torques, a, b)
    assert per["fk"].iloc[0] == pytest.approx(fk["impulse_per_orbit_Nms"], abs=1e-12)


def test_results_do_not_depend_on_the_time_step():
    # The facet model with the conical shadow, one orbit of the report's Kepler orbit, at
    # 10 s and 5 s: the per-orbit impulse within 5e-4 N m s (0.05 %), the cyclic peak too.
    # The trapezoid is O(h^2) on the smooth stretches (~1e-5 relative at 10 s); the rest is
    # the penumbra, ~8 s long at 630 km, which a 10 s step resolves poorly.
    tle = load_tle()
    kep = KeplerOrbit.from_tle(tle)
    out = []
    for step in (10.0, 5.0):
        t = np.arange(0, int(kep.period_s // step) + 1) * step
        hist = torque_history(tle, t, propagator="kepler", shadow="conical")
        r, v = kep.propagate(t)
        tq = mo.torques_from_table(hist, {"facets": "", "fk": "fk_"})
        b = mo.period_boundaries_s(t, kep.period_s)
        out.append(mo.momentum_budget(t, tq, nadir_frame(r, v), b))
    for col in ("impulse_per_orbit_Nms", "cyclic_peak_Nms"):
        assert abs(out[0].loc["facets", col] - out[1].loc["facets", col]) < 5e-4
        assert abs(out[0].loc["fk", col] - out[1].loc["fk", col]) < 1e-5


# --- bad input ------------------------------------------------------------------------------------

def test_bad_input_is_refused_at_the_edge():
    t = np.arange(5.0)
    n = np.zeros((5, 3))
    with pytest.raises(ValueError, match="t_s: times must increase strictly"):
        mo.angular_impulse_inertial_Nms(np.array([0.0, 1.0, 1.0, 2.0, 3.0]), n, np.eye(3))
    with pytest.raises(ValueError, match="t_s: an integral needs at least 2"):
        mo.angular_impulse_inertial_Nms([0.0], np.zeros((1, 3)), np.eye(3))
    with pytest.raises(ValueError, match=r"torque_body_Nm: expected shape \(5, 3\)"):
        mo.angular_impulse_inertial_Nms(t, np.zeros((4, 3)), np.eye(3))
    with pytest.raises(ValueError, match="torque_body_Nm: contains NaN"):
        mo.angular_impulse_inertial_Nms(t, np.full((5, 3), np.nan), np.eye(3))
    with pytest.raises(ValueError, match="body_frame: not a rotation at epoch 0"):
        mo.angular_impulse_inertial_Nms(t, n, 2 * np.eye(3))
    with pytest.raises(ValueError, match="body_frame: a reflection"):
        mo.angular_impulse_inertial_Nms(t, n, np.diag([1.0, 1.0, -1.0]))
    with pytest.raises(ValueError, match=r"body_frame: expected shape \(5, 3, 3\)"):
        mo.angular_impulse_inertial_Nms(t, n, np.tile(np.eye(3), (4, 1, 1)))
    with pytest.raises(ValueError, match="h0_body_Nms"):
        mo.wheel_momentum_body_Nms(t, n, np.eye(3), h0_body_Nms=(1.0, 2.0))
    with pytest.raises(ValueError, match="boundaries_s: must lie in the span"):
        mo.secular_cyclic(t, n, np.eye(3), [0.0, 10.0])
    with pytest.raises(ValueError, match="period_s: must be > 0"):
        mo.period_boundaries_s(t, -1.0)
    with pytest.raises(ValueError, match="capacity_Nms: must be > 0"):
        mo.time_to_capacity_s(t, n, 0.0)
    with pytest.raises(ValueError, match="u_rad: the argument of latitude must increase"):
        mo.node_crossings_s(t, -t)
    with pytest.raises(ValueError, match="keys: no torque 'x'"):
        mo.sum_torques({"a": n}, ["x"])
    assert np.array_equal(mo.sum_torques({"a": n + 1, "b": n + 2}), n + 3)
    assert isinstance(mo.momentum_table(t, {"": n}, np.eye(3)), pd.DataFrame)
