"""What the torque does to the wheels: the angular impulse in inertial axes, the momentum
the reaction wheels absorb in body axes, its secular and cyclic parts, its peaks and the
time to fill a wheel (issue 13).

Frames and units.  ``body_frame`` is the rotation inertial -> body, ``(N, 3, 3)``, its rows
x_b, y_b, z_b in inertial components, so ``v_body = A @ v_inertial``
(:func:`cbers_srp.attitude.nadir_frame`; the inertial frame is TEME for SGP4, the elements'
frame for Kepler).  Torques N m, angular momentum and impulse N m s, times s, rates rad/s.
Vectors ``(N, 3)``, time on the leading axis; ``t_s`` strictly increasing.

The physics (Markley & Crassidis 2014 ch. 3, Euler's equation with momentum wheels, and
ch. 7, momentum management; Wertz 1978 ch. 16, attitude dynamics, and ch. 18, momentum and
reaction wheels; Sidi 1997 ch. 7; Wertz & Larson 1999, SMAD, Sec. 11.1).  The spacecraft's
total angular momentum L (body plus wheels) changes by the external torque alone, in
inertial axes: ``dL/dt = A^T N``.  So the angular impulse delivered from the first epoch is

    H(t) = int_0^t A(tau)^T N_b(tau) dtau            (inertial axes)     [1]

whatever the attitude does.  A reaction-wheel attitude control holds the body on its
attitude: the body's own momentum ``J omega`` does not change (omega is along the pitch
axis y_b, a principal axis whose I_yy does not change as the array turns, as for
:func:`cbers_srp.torques.cbers4a_inertia_kg_m2`; on an eccentric orbit |omega| varies and
the pitch wheel also trades ~2 e n I_yy with the body, 4e-4 N m s for the report's orbit,
left out here), so everything the torque delivers goes into the wheels.  Their momentum,
in body axes, obeys Euler's equation of the whole, ``dL/dt + omega x L = N_b`` in body
axes with L = J omega + h (Markley & Crassidis 2014 ch. 3):

    dh/dt = N_b - omega x h                          (body axes)         [2]

with omega the body's angular velocity in body axes (for the nadir frame, the orbital
rate about -y_b: :func:`orbital_rate_body_rad_s`).  Since ``dA/dt = -[omega x] A``
(the kinematics of a rotation matrix, Markley & Crassidis 2014 ch. 2),
``d(A^T h)/dt = A^T N_b``, so the exact solution of [2] given the attitude is

    h(t) = A(t) [A(0)^T h(0) + H(t)]                                     [3]

and |h| = |H| for h(0) = 0: the wheels hold the inertial impulse, seen from the turning
body.  :func:`wheel_momentum_body_Nms` computes [3] (no ODE, no step-size limit from
omega); ``tests/test_momentum.py`` checks it against an RK4 integration of [2].

Sign.  Issue 13 and API item 4 write ``dh/dt = -N - omega x h``, ``h = -A H``: the same
magnitude with the opposite sign.  Newton decides: a body held still while a constant
torque N acts ends with wheels holding +N t (the total momentum grew by N t, the body's did
not), which is [2] and [3] (``test_wheels_hold_plus_the_impulse_on_a_body_held_still``).

The body-axis integral ``int N_b dt`` is *not* an angular impulse when the body turns: on a
nadir-pointing satellite the body axes turn once per orbit, and a torque that is nearly
constant in inertial axes (Fuming-Kuga's) integrates to almost nothing in body axes while
its inertial impulse grows by ~A T per orbit (:func:`fuming_kuga_orbit_impulse_Nms`).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import NamedTuple

import numpy as np
import pandas as pd

from ._validate import (epoch_vectors, finite_array, finite_float, increasing_times,
                        rotation_frames, shown, vectors3)
from .constants import DAY_S, TWO_PI

__all__ = [
    "inertial_torque_Nm",
    "angular_impulse_inertial_Nms",
    "wheel_momentum_body_Nms",
    "rotate_to_body",
    "orbital_rate_body_rad_s",
    "period_boundaries_s",
    "node_crossings_s",
    "SecularCyclic",
    "secular_cyclic",
    "peak_norm_Nms",
    "time_to_capacity_s",
    "time_to_capacity_secular_s",
    "torques_from_table",
    "sum_torques",
    "momentum_columns",
    "momentum_table",
    "per_orbit_impulse",
    "momentum_budget",
    "fuming_kuga_orbit_impulse_Nms",
    "body_axis_integral_Nms",
    "WHEEL_CAPACITY_NMS",
    "WHEEL_CAPACITY_SOURCE",
    "cumulative_trapezoid",
    "body_to_inertial",
    "inertial_to_body",
    "vector_norms",
]

WHEEL_CAPACITY_NMS = 25.0
WHEEL_CAPACITY_SOURCE = (
    "An assumption, typical for a 2-ton LEO satellite, not CBERS-4A's data: 25 N m s per "
    "wheel. Honeywell's Constellation series wheels come in 12, 25 and 50 N m s (HR12), "
    "25, 50 and 75 N m s (HR14) and 50, 75 and 100 N m s (HR16), as tabulated from "
    "Honeywell's 'Constellation Series Reaction Wheels' sheet in Basilisk's "
    "src/utilities/simIncludeRW.py (AVSLab/basilisk); SMAD (Wertz & Larson 1999, "
    "Sec. 11.1) sizes wheels of this class in the same way."
)
"""The wheel capacity the budget compares with, N m s (an assumption, with its source in
``WHEEL_CAPACITY_SOURCE``).  The envelope is a sphere: the wheels are full when |h| reaches
it."""

# Eq. 5.12 and 5.14 (Fuming & Kuga 1999, the report's chapter 5): the leading amplitude and
# the |cos u| cos u (x) and |sin u| sin u (z) coefficients, N m.
_FK_A_NM = 4.64e-4
_FK_ABS_COS_X_NM = 3.84e-6
_FK_ABS_SIN_Z_NM = 4.13e-6

# --- input checks -------------------------------------------------------------------------

def _positive(x, name: str, unit: str) -> float:
    v = finite_float(x, name)
    if v <= 0.0:
        raise ValueError(f"{name}: must be > 0 {unit}, got {shown(x)}")
    return v


# --- [1] and [3]: the inertial impulse and the wheel momentum -----------------------------

def cumulative_trapezoid(t: np.ndarray, f: np.ndarray) -> np.ndarray:
    """int_{t0}^{t_k} f dt at every epoch (trapezoid rule), the shape of ``f``, zero at t0.

    A building block, unchecked: ``t`` (N,) s from :func:`cbers_srp._validate.increasing_times`,
    ``f`` (N, k) with time on the leading axis."""
    out = np.empty_like(f)
    out[0] = 0.0
    np.cumsum(0.5 * (f[1:] + f[:-1]) * np.diff(t)[:, None], axis=0, out=out[1:])
    return out


def body_to_inertial(a: np.ndarray, x: np.ndarray) -> np.ndarray:
    """``A^T x`` at every epoch: body-axes vectors ``x`` (N, 3) in inertial axes, for checked
    rotations ``a`` (N, 3, 3) (:func:`cbers_srp._validate.rotation_frames`); unchecked."""
    return np.einsum("nji,nj->ni", a, x)


def inertial_to_body(a: np.ndarray, x: np.ndarray) -> np.ndarray:
    """``A x`` at every epoch: inertial vectors ``x`` (N, 3) in body axes, for checked
    rotations ``a`` (N, 3, 3); unchecked (:func:`rotate_to_body` is the checked one)."""
    return np.einsum("nij,nj->ni", a, x)


def inertial_torque_Nm(torque_body_Nm, body_frame) -> np.ndarray:
    """The torque in inertial axes, ``A^T N_b``, N m, ``(N, 3)`` (Markley & Crassidis 2014
    Eq. 2.11 with the transpose: A is orthogonal).  ``torque_body_Nm`` (N, 3) body axes;
    ``body_frame`` (N, 3, 3) or (3, 3), inertial -> body."""
    n_b = vectors3(torque_body_Nm, "torque_body_Nm", "N m")
    if n_b.ndim != 2:
        raise ValueError(f"torque_body_Nm: expected shape (N, 3), got {n_b.shape}")
    return body_to_inertial(rotation_frames(body_frame, n_b.shape[0]), n_b)


def rotate_to_body(x_inertial, body_frame) -> np.ndarray:
    """Inertial vectors ``(N, 3)`` in body axes, ``A @ x`` at each epoch (e.g. the secular
    and cyclic parts of :func:`secular_cyclic` as the wheels see them)."""
    x = vectors3(x_inertial, "x_inertial")
    if x.ndim != 2:
        raise ValueError(f"x_inertial: expected shape (N, 3), got {x.shape}")
    return inertial_to_body(rotation_frames(body_frame, x.shape[0]), x)


def _impulse(t_s, torque_body_Nm, body_frame):
    """Checked inputs and [1]: ``(t, A, N_inertial, H)``."""
    t = increasing_times(t_s)
    n_b = epoch_vectors(torque_body_Nm, "torque_body_Nm", t.size, "N m")
    a = rotation_frames(body_frame, t.size)
    n_i = body_to_inertial(a, n_b)
    return t, a, n_i, cumulative_trapezoid(t, n_i)


def angular_impulse_inertial_Nms(t_s, torque_body_Nm, body_frame) -> np.ndarray:
    """The angular impulse of a body torque from the first epoch, inertial axes, N m s,
    ``(N, 3)``: ``H(t_k) = int_{t_0}^{t_k} A(tau)^T N_b(tau) dtau`` (module docstring [1];
    Markley & Crassidis 2014 ch. 3; Wertz 1978 ch. 16), zero at ``t_s[0]``.

    ``t_s`` (N,) s, strictly increasing (steps may vary); ``torque_body_Nm`` (N, 3), body
    axes; ``body_frame`` (N, 3, 3) inertial -> body (or (3, 3) for a fixed attitude).

    Method: the trapezoid rule on the inertial torque ``A^T N_b`` at the samples.  Its
    error is of second order in the step: ``|error| <= (t - t_0) h^2 max|f''| / 12`` for a
    smooth integrand f (h the largest step).  For a torque fixed in body axes on a
    nadir-pointing orbit f'' ~ n^2 |N|, so the relative error per orbit is
    ``(n h)^2 / 12``: 1e-5 at a 10 s step in LEO (n = 1.1e-3 rad/s).  Where the integrand
    has a kink (the penumbra of the conical shadow, ~8 s at 630 km) the error there is of
    order ``h^2`` times the jump in slope; ``tests/test_momentum.py`` measures both.
    """
    return _impulse(t_s, torque_body_Nm, body_frame)[3]


def wheel_momentum_body_Nms(t_s, torque_body_Nm, body_frame, h0_body_Nms=(0.0, 0.0, 0.0)):
    """The momentum the reaction wheels hold, body axes, N m s, ``(N, 3)``, for a body that
    keeps the attitude ``body_frame`` while the torque ``torque_body_Nm`` acts.

    ``h(t) = A(t) [A(t_0)^T h_0 + H(t)]`` (module docstring [3]), the exact solution of
    ``dh/dt = N_b - omega x h`` (Euler's equation of body plus wheels with the body's own
    momentum held, Markley & Crassidis 2014 ch. 3 and 7; Sidi 1997 ch. 7), with H the
    inertial impulse of :func:`angular_impulse_inertial_Nms` (same arguments, same
    trapezoid error).  ``h0_body_Nms``: the wheels' momentum at ``t_s[0]``, body axes, (3,).
    With h_0 = 0, |h| = |H| at every epoch.  The sign is that of Newton's law: the wheels
    take up the impulse the torque delivers (the module docstring says why issue 13's
    ``-N`` is the other sign).
    """
    t, a, _, h_i = _impulse(t_s, torque_body_Nm, body_frame)
    h0 = vectors3(h0_body_Nms, "h0_body_Nms", "N m s")
    if h0.shape != (3,):
        raise ValueError(f"h0_body_Nms: expected one vector (3,), got shape {h0.shape}")
    h_i += a[0].T @ h0
    return inertial_to_body(a, h_i)


def orbital_rate_body_rad_s(r_km, v_km_s, body_frame=None) -> np.ndarray:
    """The angular velocity of the orbital (nadir) frame, body axes, rad/s, ``(..., 3)``:
    ``omega = A (r x v) / |r|^2``.

    r x v / |r|^2 is the rate at which r_hat turns, about the orbit normal (Markley &
    Crassidis 2014 Sec. 2.6.4, the LVLH frame): exact for a
    two-body orbit, whose plane is fixed; for SGP4 it leaves out the turning of the orbit
    plane (J2's node drift, ~2e-7 rad/s against n ~ 1e-3 rad/s).  ``body_frame``:
    inertial -> body rotations ``(..., 3, 3)``; None for the nadir frame of ``r_km``,
    ``v_km_s`` (:func:`cbers_srp.attitude.nadir_frame`), where omega = (0, -|r x v| /
    |r|^2, 0): about -y_b, once per orbit.
    """
    from ._validate import broadcast_vectors
    from .attitude import nadir_frame

    r, v = broadcast_vectors(vectors3(r_km, "r_km", "km"), "r_km",
                             vectors3(v_km_s, "v_km_s", "km/s"), "v_km_s")
    a = nadir_frame(r, v) if body_frame is None else finite_array(
        body_frame, "body_frame", expected="rotation matrices of shape (..., 3, 3)")
    if a.ndim < 2 or a.shape[-2:] != (3, 3):
        raise ValueError(f"body_frame: expected shape (..., 3, 3), got {a.shape}")
    try:
        np.broadcast_shapes(a.shape[:-1], r.shape)
    except ValueError as exc:
        raise ValueError(f"body_frame {a.shape} and r_km {r.shape} do not broadcast") from exc
    w = np.cross(r, v) / np.einsum("...i,...i->...", r, r)[..., None]
    return np.einsum("...ij,...j->...i", a, w)


# --- orbits: where each one starts ----------------------------------------------------------

def period_boundaries_s(t_s, period_s, slack_s=None) -> np.ndarray:
    """Orbit boundaries by the period from the first epoch: ``t_0 + k P``, k = 0 .. K with
    the last at most ``slack_s`` after ``t_s[-1]`` (default: one last step, which
    :func:`secular_cyclic` can reach by Hermite extrapolation).  A span of one period at a
    step that does not divide it (the CLI's one-orbit run: ``floor(P / step) + 1`` epochs)
    still gives its orbit.  ``ValueError`` when the span holds no whole orbit."""
    t = increasing_times(t_s)
    p = _positive(period_s, "period_s", "s")
    slack = float(t[-1] - t[-2]) if slack_s is None else finite_float(slack_s, "slack_s")
    if slack < 0.0:
        raise ValueError(f"slack_s: must be >= 0 s, got {shown(slack_s)}")
    k = int(math.floor((t[-1] + slack - t[0]) / p + 1e-12))
    if k < 1:
        raise ValueError(f"t_s: the span, {t[-1] - t[0]:.6g} s, holds no whole orbit of "
                         f"period_s = {p:.6g} s")
    return t[0] + p * np.arange(k + 1)


def node_crossings_s(t_s, u_rad) -> np.ndarray:
    """The times of the ascending-node passes (argument of latitude u through 0 mod 2 pi)
    inside the span, s, interpolated linearly in u between samples; node to node they
    bound the whole orbits of a perturbed orbit (SGP4: the nodal period, not the Kepler
    period of the mean motion).  ``u_rad`` (N,) rad, any branch, sampled finely enough that
    it advances by less than pi per step (it is unwrapped)."""
    t = increasing_times(t_s)
    u = finite_array(u_rad, "u_rad", expected="angles in rad")
    if u.shape != t.shape:
        raise ValueError(f"u_rad: expected shape {t.shape} like t_s, got {u.shape}")
    uw = np.unwrap(u)
    du = np.diff(uw)
    if np.any(du <= 0.0):
        raise ValueError("u_rad: the argument of latitude must increase from epoch to epoch "
                         "(sample it finer than half an orbit)")
    turn = np.floor(uw / TWO_PI)
    i = np.flatnonzero(turn[1:] > turn[:-1])
    u_node = TWO_PI * turn[i + 1]
    return t[i] + (u_node - uw[i]) / du[i] * (t[i + 1] - t[i])


# --- the secular and cyclic parts --------------------------------------------------------------

class SecularCyclic(NamedTuple):
    """The split of an inertial angular impulse H(t) (:func:`secular_cyclic`); all inertial
    axes.  ``boundaries_s`` (K+1,): orbit boundaries; ``at_boundaries_Nms`` (K+1, 3): H there;
    ``per_orbit_Nms`` (K, 3): the impulse of each whole orbit; ``rate_Nm`` (3,): the mean
    secular rate over the K orbits, N m (= N m s per s); ``secular_Nms`` and ``cyclic_Nms``
    (N, 3): H = secular + cyclic at every epoch."""

    boundaries_s: np.ndarray
    at_boundaries_Nms: np.ndarray
    per_orbit_Nms: np.ndarray
    rate_Nm: np.ndarray
    secular_Nms: np.ndarray
    cyclic_Nms: np.ndarray


def _boundaries(b, t: np.ndarray) -> np.ndarray:
    b = finite_array(b, "boundaries_s", expected="times in s")
    if b.ndim != 1 or b.size < 2:
        raise ValueError(f"boundaries_s: expected at least 2 orbit boundaries (one whole "
                         f"orbit), got shape {b.shape}")
    if np.any(np.diff(b) <= 0.0):
        raise ValueError("boundaries_s: must increase strictly")
    reach = t[-1] + (t[-1] - t[-2]) * (1.0 + 1e-9)
    if b[0] < t[0] or b[-1] > reach:
        raise ValueError(f"boundaries_s: must lie in the span [{t[0]!r}, {t[-1]!r}] s (the "
                         f"last may be up to one step beyond it); got [{b[0]!r}, {b[-1]!r}]")
    return b


def _hermite(t: np.ndarray, h: np.ndarray, dh: np.ndarray, tq: np.ndarray) -> np.ndarray:
    """H at the times ``tq`` by cubic Hermite interpolation on the samples of H and of its
    derivative (the inertial torque): error O(step^4), below the trapezoid's own; the last
    interval's cubic carries it up to one step past the end."""
    k = np.clip(np.searchsorted(t, tq, side="right") - 1, 0, t.size - 2)
    step = t[k + 1] - t[k]
    s = ((tq - t[k]) / step)[:, None]
    s2, s3 = s * s, s * s * s
    return ((2 * s3 - 3 * s2 + 1) * h[k] + (s3 - 2 * s2 + s) * step[:, None] * dh[k]
            + (-2 * s3 + 3 * s2) * h[k + 1] + (s3 - s2) * step[:, None] * dh[k + 1])


def _split(t, n_i, h_i, b) -> SecularCyclic:
    hb = _hermite(t, h_i, n_i, b)
    per_orbit = np.diff(hb, axis=0)
    rate = (hb[-1] - hb[0]) / (b[-1] - b[0])
    # Piecewise linear through H at the boundaries, each orbit at its own rate; outside
    # [b_0, b_K] the first and last orbits' lines go on.
    k = np.clip(np.searchsorted(b, t, side="right") - 1, 0, b.size - 2)
    slope = per_orbit / np.diff(b)[:, None]
    secular = hb[k] + (t - b[k])[:, None] * slope[k]
    cyclic = h_i - secular
    # Shift so that the cyclic part averages to zero over the whole orbits (time-weighted).
    # The boundaries themselves, where H - secular = 0, close the interval exactly.
    inside = (t > b[0]) & (t < b[-1])
    ti = np.concatenate([[b[0]], t[inside], [b[-1]]])
    ci = np.concatenate([np.zeros((1, 3)), cyclic[inside], np.zeros((1, 3))])
    mean = cumulative_trapezoid(ti, ci)[-1] / (b[-1] - b[0])
    secular += mean
    cyclic -= mean
    return SecularCyclic(b, hb, per_orbit, rate, secular, cyclic)


def secular_cyclic(t_s, torque_body_Nm, body_frame, boundaries_s) -> SecularCyclic:
    """Split the inertial angular impulse of a torque into its secular part, the per-orbit
    build-up, and its cyclic part, the oscillation about it (SMAD, Wertz & Larson 1999
    Sec. 11.1: secular torques fill the wheels and must be dumped; cyclic ones are stored
    and given back each orbit).

    ``t_s``, ``torque_body_Nm``, ``body_frame`` as for :func:`angular_impulse_inertial_Nms`;
    ``boundaries_s`` (K+1,) the orbit boundaries (:func:`period_boundaries_s`, or
    :func:`node_crossings_s` for node-to-node orbits), inside the span (the last up to one
    step past it).

    * H at each boundary, by cubic Hermite interpolation on H and its derivative
      ``A^T N_b``; the impulse of orbit k is ``H(b_{k+1}) - H(b_k)``.  Over exactly one
      period every harmonic of the orbital rate integrates to zero, so this difference is
      the secular build-up whatever the phase of the start (a least-squares slope over one
      orbit is not: it picks up the cyclic part).
    * ``rate_Nm`` = (H(b_K) - H(b_0)) / (b_K - b_0), the mean build-up rate.
    * The secular part: the line through H(b_k) and H(b_{k+1}) in each orbit (so the rate
      may change from orbit to orbit, as it does over the seasons), shifted by a constant so
      that the cyclic part H - secular averages to zero over the whole orbits.

    The wheels' momentum in body axes splits the same way: ``rotate_to_body`` of each part
    (with h_0 = 0); |cyclic| is what the wheels must hold when the secular part is dumped
    as it comes.
    """
    t, _, n_i, h_i = _impulse(t_s, torque_body_Nm, body_frame)
    return _split(t, n_i, h_i, _boundaries(boundaries_s, t))


# --- peaks and the time to fill the wheels -------------------------------------------------------

def vector_norms(x: np.ndarray) -> np.ndarray:
    """``|x|`` of each vector of ``x`` (N, 3), ``(N,)``; unchecked."""
    return np.sqrt(np.einsum("ni,ni->n", x, x))


def peak_norm_Nms(t_s, momentum_Nms, within_s=None) -> float:
    """The largest |x| over the epochs with ``t - t_s[0] <= within_s`` (all of them for
    None), N m s: e.g. the peak wheel momentum over the first orbit, the first day or the
    whole span of a :func:`wheel_momentum_body_Nms` series.  ``ValueError`` when the span is
    shorter than ``within_s`` (by more than one step): that peak is not in the data."""
    t = increasing_times(t_s)
    x = epoch_vectors(momentum_Nms, "momentum_Nms", t.size, "N m s")
    if within_s is None:
        return float(vector_norms(x).max())
    w = _positive(within_s, "within_s", "s")
    if t[-1] - t[0] + (t[-1] - t[-2]) < w * (1.0 - 1e-12):
        raise ValueError(f"within_s: {w:.6g} s is longer than the span, "
                         f"{t[-1] - t[0]:.6g} s")
    keep = t - t[0] <= w * (1.0 + 1e-12)
    return float(vector_norms(x[keep]).max())


def time_to_capacity_s(t_s, momentum_Nms, capacity_Nms=WHEEL_CAPACITY_NMS):
    """The time after ``t_s[0]`` at which |x| first reaches ``capacity_Nms``, s, read from
    the series (linear interpolation of |x| between the two samples around the crossing),
    or None when it is not reached within the span.  ``x``: the wheel momentum
    (:func:`wheel_momentum_body_Nms`, same |x| as the inertial impulse for h_0 = 0)."""
    t = increasing_times(t_s)
    x = epoch_vectors(momentum_Nms, "momentum_Nms", t.size, "N m s")
    c = _positive(capacity_Nms, "capacity_Nms", "N m s")
    m = vector_norms(x)
    over = np.flatnonzero(m >= c)
    if over.size == 0:
        return None
    k = int(over[0])
    if k == 0:
        return 0.0
    frac = (c - m[k - 1]) / (m[k] - m[k - 1])
    return float(t[k - 1] + frac * (t[k] - t[k - 1]) - t[0])


def time_to_capacity_secular_s(capacity_Nms, rate_Nm, cyclic_peak_Nms=0.0) -> float:
    """The time for the secular build-up to fill the wheels, s:
    ``(capacity - cyclic peak) / |rate|``.

    With h = secular + cyclic and |secular| growing as |rate| t, |h| <= |rate| t + cyclic
    peak, so the wheels cannot be full before this time, and with the cyclic part at its
    peak along the secular direction they are full at it (the spherical envelope |h| <=
    capacity).  ``rate_Nm``: (3,) the secular rate (:class:`SecularCyclic`'s ``rate_Nm``) or
    its norm; ``cyclic_peak_Nms`` >= 0.  Returns inf for a zero rate, and 0 when the cyclic
    part alone reaches the capacity."""
    c = _positive(capacity_Nms, "capacity_Nms", "N m s")
    r = finite_array(rate_Nm, "rate_Nm", expected="a rate in N m (a 3-vector or its norm)")
    if r.shape not in ((), (3,)):
        raise ValueError(f"rate_Nm: expected a 3-vector or a number, got shape {r.shape}")
    rate = float(np.sqrt(np.sum(r * r)))
    cyc = finite_float(cyclic_peak_Nms, "cyclic_peak_Nms")
    if cyc < 0.0:
        raise ValueError(f"cyclic_peak_Nms: must be >= 0 N m s, got {shown(cyclic_peak_Nms)}")
    if cyc >= c:
        return 0.0
    return math.inf if rate == 0.0 else (c - cyc) / rate


# --- tables: reading torques, writing momentum ---------------------------------------------------

def torques_from_table(table, prefixes) -> dict:
    """Body torques ``(N, 3)`` from the columns ``{prefix}Nx_Nm, {prefix}Ny_Nm,
    {prefix}Nz_Nm`` of a torque table (:func:`cbers_srp.srp.torque_history`,
    :func:`cbers_srp.environment.environment_torques`, or any registry's table with the
    same column names).

    ``prefixes``: a sequence of column prefixes (``("", "fk_")``; the dict is keyed by the
    prefix) or a mapping ``{name: prefix}`` (``{"srp": "", "fk": "fk_"}``; keyed by name),
    as the torque registry names them (srp "", fk "fk_", albedo "albedo_",
    gravity_gradient "gg_", aero "aero_", magnetic "mag_").  ``ValueError`` naming the
    missing columns and the prefixes the table has."""
    if isinstance(prefixes, str):
        raise ValueError(f"prefixes: expected a sequence or mapping of column prefixes, got "
                         f"the string {prefixes!r} (write ({prefixes!r},))")
    if isinstance(prefixes, Mapping):
        items = list(prefixes.items())
    elif isinstance(prefixes, Sequence):
        items = [(p, p) for p in prefixes]
    else:
        raise ValueError(f"prefixes: expected a sequence or mapping of column prefixes, got "
                         f"{type(prefixes).__name__}")
    if not items:
        raise ValueError("prefixes: name at least one torque")
    columns = list(getattr(table, "columns", []))
    have = sorted({c[:-len("Nx_Nm")] for c in columns if str(c).endswith("Nx_Nm")})
    out = {}
    for key, prefix in items:
        if not isinstance(prefix, str):
            raise ValueError(f"prefixes: a prefix must be a string, got {prefix!r}")
        cols = [f"{prefix}N{a}_Nm" for a in "xyz"]
        missing = [c for c in cols if c not in columns]
        if missing:
            raise ValueError(f"table: no column {missing[0]!r} for the prefix {prefix!r}; "
                             f"the table has torques with the prefixes {have}")
        out[key] = finite_array(np.column_stack([np.asarray(table[c], dtype=float)
                                                 for c in cols]), f"table[{cols[0]!r}..]")
    return out


def sum_torques(torques: Mapping, keys=None) -> np.ndarray:
    """The sum of the torques ``torques[k]`` (each (N, 3), N m) for ``k`` in ``keys``
    (default: all).  Name the physically distinct torques: the facet SRP ("") and
    Fuming-Kuga ("fk_") are two models of one torque, not two torques."""
    keys = list(torques) if keys is None else list(keys)
    if not keys:
        raise ValueError("keys: name at least one torque to sum")
    missing = [k for k in keys if k not in torques]
    if missing:
        raise ValueError(f"keys: no torque {missing[0]!r}; have {list(torques)}")
    first = vectors3(torques[keys[0]], f"torques[{keys[0]!r}]", "N m")
    total = np.array(first, dtype=float)
    for k in keys[1:]:
        x = vectors3(torques[k], f"torques[{k!r}]", "N m")
        if x.shape != total.shape:
            raise ValueError(f"torques[{k!r}]: shape {x.shape}, expected {total.shape}")
        total += x
    return total


def momentum_columns(prefixes) -> tuple:
    """The columns of :func:`momentum_table` for the column prefixes ``prefixes``, in order:
    ``t_s``, then for each prefix ``{p}Hx_Nms, {p}Hy_Nms, {p}Hz_Nms, {p}H_norm_Nms`` (the
    inertial angular impulse) and ``{p}hw_x_Nms, {p}hw_y_Nms, {p}hw_z_Nms, {p}hw_norm_Nms``
    (the wheel momentum, body axes)."""
    cols = ["t_s"]
    for p in prefixes:
        cols += [f"{p}H{a}_Nms" for a in "xyz"] + [f"{p}H_norm_Nms"]
        cols += [f"{p}hw_{a}_Nms" for a in "xyz"] + [f"{p}hw_norm_Nms"]
    return tuple(cols)


def momentum_table(t_s, torques: Mapping, body_frame, index=None) -> pd.DataFrame:
    """The angular impulse (inertial axes) and the wheel momentum (body axes, h_0 = 0) of
    each torque, per epoch, as a DataFrame with the columns of :func:`momentum_columns`
    (the CLI's ``momentum.csv``).  ``torques``: ``{column prefix: (N, 3) body torque}``
    (:func:`torques_from_table` with a sequence of prefixes, plus e.g. ``"total_"`` from
    :func:`sum_torques`); ``index``: the table's index (e.g. the torque table's UTC
    ``DatetimeIndex``), default a RangeIndex."""
    t = increasing_times(t_s)
    a = rotation_frames(body_frame, t.size)
    if not torques:
        raise ValueError("torques: give at least one torque")
    block = np.empty((t.size, 1 + 8 * len(torques)))
    block[:, 0] = t
    for j, (p, tq) in enumerate(torques.items()):
        if not isinstance(p, str):
            raise ValueError(f"torques: keys are column prefixes (strings), got {p!r}")
        n_i = body_to_inertial(a, epoch_vectors(tq, f"torques[{p!r}]", t.size, "N m"))
        h_i = cumulative_trapezoid(t, n_i)
        h_b = inertial_to_body(a, h_i)
        c = 1 + 8 * j
        block[:, c:c + 3] = h_i
        block[:, c + 3] = vector_norms(h_i)
        block[:, c + 4:c + 7] = h_b
        block[:, c + 7] = vector_norms(h_b)
    if index is not None and len(index) != t.size:
        raise ValueError(f"index: {len(index)} labels for {t.size} epochs")
    return pd.DataFrame(block, index=index, columns=list(momentum_columns(torques)), copy=False)


def per_orbit_impulse(t_s, torques: Mapping, body_frame, boundaries_s) -> pd.DataFrame:
    """The inertial angular impulse of each whole orbit, |H(b_{k+1}) - H(b_k)|, N m s, one
    row per orbit (``start_s``, ``duration_s``, then one column per torque, named by its
    key): the secular build-up orbit by orbit (:func:`secular_cyclic`), e.g. over the year
    of the seasons chapter."""
    t = increasing_times(t_s)
    a = rotation_frames(body_frame, t.size)
    b = _boundaries(boundaries_s, t)
    cols = {"start_s": b[:-1], "duration_s": np.diff(b)}
    for key, tq in torques.items():
        n_i = body_to_inertial(a, epoch_vectors(tq, f"torques[{key!r}]", t.size, "N m"))
        hb = _hermite(t, cumulative_trapezoid(t, n_i), n_i, b)
        cols[key] = vector_norms(np.diff(hb, axis=0))
    out = pd.DataFrame(cols)
    out.index.name = "orbit"
    return out


def momentum_budget(t_s, torques: Mapping, body_frame, boundaries_s,
                    capacity_Nms=WHEEL_CAPACITY_NMS, windows_s=None) -> pd.DataFrame:
    """The momentum budget of each torque, one row per key of ``torques`` (``{label: (N, 3)
    body torque}``), for a body keeping ``body_frame`` with wheels empty at ``t_s[0]``.

    Columns (N m s unless named otherwise):

    * ``orbits``: whole orbits between ``boundaries_s``;
    * ``impulse_per_orbit_Nms``, ``impulse_per_orbit_max_Nms``: the mean and largest
      |impulse| of one whole orbit (:func:`secular_cyclic`);
    * ``secular_rate_Nm``: |mean rate| over the whole orbits, N m, and
      ``build_up_per_day_Nms``, the same per day;
    * ``cyclic_peak_Nms``: the largest |cyclic part| over the whole orbits (the samples
      between the first and the last boundary; beyond them the secular line is only
      extrapolated, and H minus it grows with the distance);
    * ``peak_<window>_Nms`` for each window of ``windows_s`` (``{name: seconds}``, default
      ``{"orbit": the mean orbit duration, "day": 86400}``) and ``peak_span_Nms``: the
      largest |h| from the start over that window (:func:`peak_norm_Nms`); NaN where the
      span is shorter than the window;
    * ``time_to_capacity_s``: when |h| first reaches ``capacity_Nms`` within the span
      (NaN: not within it), and ``time_to_capacity_secular_s``, from the secular rate and
      the cyclic peak (:func:`time_to_capacity_secular_s`);
    * ``capacity_Nms``: the capacity compared with (``WHEEL_CAPACITY_NMS`` by default, an
      assumption: ``WHEEL_CAPACITY_SOURCE``).
    """
    t = increasing_times(t_s)
    a = rotation_frames(body_frame, t.size)
    b = _boundaries(boundaries_s, t)
    cap = _positive(capacity_Nms, "capacity_Nms", "N m s")
    if windows_s is None:
        windows_s = {"orbit": float(np.mean(np.diff(b))), "day": DAY_S}
    windows = {str(k): _positive(v, f"windows_s[{k!r}]", "s") for k, v in windows_s.items()}
    span = t[-1] - t[0] + (t[-1] - t[-2])
    inside = (t >= b[0]) & (t <= b[-1])
    if not inside.any():
        inside = np.abs(t - b[0]) == np.abs(t - b[0]).min()
    rows = {}
    for key, tq in torques.items():
        n_i = body_to_inertial(a, epoch_vectors(tq, f"torques[{key!r}]", t.size, "N m"))
        h_i = cumulative_trapezoid(t, n_i)
        sc = _split(t, n_i, h_i, b)
        per = vector_norms(sc.per_orbit_Nms)
        rate = float(np.sqrt(sc.rate_Nm @ sc.rate_Nm))
        m = vector_norms(h_i)  # |h| = |H| with h_0 = 0
        # Inside the whole orbits only: outside them the secular line is extrapolated.
        cyc = float(vector_norms(sc.cyclic_Nms[inside]).max())
        row = {"orbits": per.size, "impulse_per_orbit_Nms": float(per.mean()),
               "impulse_per_orbit_max_Nms": float(per.max()), "secular_rate_Nm": rate,
               "build_up_per_day_Nms": rate * DAY_S, "cyclic_peak_Nms": cyc}
        for name, w in windows.items():
            row[f"peak_{name}_Nms"] = (float(m[t - t[0] <= w * (1.0 + 1e-12)].max())
                                       if span >= w * (1.0 - 1e-12) else math.nan)
        row["peak_span_Nms"] = float(m.max())
        hit = time_to_capacity_s(t, h_i, cap)
        row["time_to_capacity_s"] = math.nan if hit is None else hit
        row["time_to_capacity_secular_s"] = time_to_capacity_secular_s(cap, rate, cyc)
        row["capacity_Nms"] = cap
        rows[key] = row
    out = pd.DataFrame.from_dict(rows, orient="index")
    out.index.name = "torque"
    return out


# --- a closed form -----------------------------------------------------------------------------

def fuming_kuga_orbit_impulse_Nms(period_s) -> float:
    """The inertial angular impulse per orbit of the Fuming-Kuga torque (report Eq.
    5.12-5.14) on a circular orbit, nadir pointing, N m s:

        |dH| = T [A - 4 (a_x + a_z) / (3 pi)],   A = 4.64e-4, a_x = 3.84e-6, a_z = 4.13e-6 N m,

    along Q = h_hat x n_hat, the in-plane direction 90 deg ahead of the ascending node.

    Derivation.  With P the node direction, Q = W x P and W the orbit normal, the body axes
    of :mod:`cbers_srp.attitude` at argument of latitude u are x_b = -sin u P + cos u Q,
    y_b = -W, z_b = -cos u P - sin u Q.  The inertial torque N_x x_b + N_y y_b + N_z z_b
    has the components

        Q: A + c0 cos u - a_x |cos u| cos^2 u - a_z |sin u| sin^2 u
        P: -c0 sin u + a_x |cos u| cos u sin u - a_z |sin u| sin u cos u
        W: -b_y sin u - d_y |sin u| sin u

    (c0 = 3.71e-7, b_y = 6.83e-6, d_y = 1.94e-6 N m): the leading terms A cos u x_b -
    A sin u z_b = A Q exactly, for any orbit.  Over u in [0, 2 pi], with dt = T du / (2 pi)
    on a circular orbit: int |cos|^3 = int |sin|^3 = 4 int_0^{pi/2} cos^3 = 8/3; the P and W
    terms are odd about u = 0 or u = pi and vanish, and so do the c0 terms.  So
    dH = (T / 2 pi) [2 pi A - (8/3)(a_x + a_z)] Q.  The small terms lower |dH| by
    4 (a_x + a_z) / (3 pi A) = 0.73 % from A T: 2.6862 N m s for T = 5831.8 s, against
    A T = 2.7060 N m s.
    """
    p = _positive(period_s, "period_s", "s")
    return p * (_FK_A_NM - 4.0 * (_FK_ABS_COS_X_NM + _FK_ABS_SIN_Z_NM) / (3.0 * math.pi))


def body_axis_integral_Nms(t_s, torque_body_Nm) -> np.ndarray:
    """``int_{t_0}^{t_k} N_b dt`` component by component in body axes, N m s, ``(N, 3)``
    (trapezoid rule): what the book's chapter 04 called the angular impulse before issue 13.

    Kept to show that error: it is an angular impulse only if the body axes do not turn.
    On a nadir-pointing satellite they turn once per orbit, and for Fuming-Kuga's torque
    (nearly constant in inertial axes) this integral is ~0 over an orbit while the
    impulse, :func:`angular_impulse_inertial_Nms`, is ~A T
    (``tests/test_momentum.py::test_errata_book_ch04_body_axis_integral_is_not_the_impulse``).
    """
    t = increasing_times(t_s)
    return cumulative_trapezoid(t, epoch_vectors(torque_body_Nm, "torque_body_Nm", t.size, "N m"))
