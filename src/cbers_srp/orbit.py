"""The orbit: two-body Kepler propagation (report chapters 3.5, 4 and 6.1) and SGP4.

:class:`KeplerOrbit` is the report's propagator: the TLE's elements held fixed, the mean
anomaly advancing uniformly, Kepler's equation solved by Newton-Raphson (Sec. 4.1), and the
position and velocity of Eq. 3.1-3.2 turned to the inertial frame by Eq. 3.11-3.12.  Two
corrections to the report, with the tests that show them (see the errata page, ``book/errata.md``):

* Eq. 4.3 prints ``M = M0 - n dt``; the mean anomaly grows, ``M = M0 + n (t - t0)``
  (Vallado 2013, Eq. 2-4/2-5; ``tests/test_kepler.py::test_errata_eq_4_3_mean_anomaly_sign``
  and ``tests/test_orbit.py::test_kepler_orbit_moves_prograde``).
* Eq. 3.3 prints mu = 3.986e5 km^3/s^2, but Table 6.2 was computed with 398600.4418
  (``test_errata_eq_3_3_mu_value``); Table 6.2's "apogee altitude" is a copy of the
  inclination (``test_errata_table_6_2_apogee_altitude``).

Choice of n and a: the mean motion is the TLE's (converted to rad/s) and the semi-major axis
follows from it by Kepler's third law, ``a = (mu / n^2)^(1/3)`` (the report's Eq. 6.1, with
mu = ``MU_EARTH_KM3_S2``).  So the two-body period is exactly the TLE's 1/n.  The TLE's
elements are SGP4 mean elements (Kozai mean motion, TEME of epoch), not osculating ones: the
Kepler orbit is a different orbit from the one SGP4 flies, by a few km (measured in
``tests/test_orbit.py::test_kepler_vs_sgp4_at_epoch``).  Its "ECI" frame is the frame of the
TLE's elements, TEME of epoch, so that its positions compare with ``sgp4_propagate``'s.

:func:`sgp4_propagate` runs ``sgp4.api.Satrec.sgp4_array`` (Vallado et al. 2006, "Revisiting
Spacetrack Report #3", WGS72 constants), TEME, with SGP4 errors as :class:`PropagationError`.

Times ``t`` are seconds since the TLE epoch (integer or float, any shape up to 1-D) or UTC
``numpy.datetime64`` values.  Both propagators reject non-finite, boolean or decreasing times
and times beyond the +-292 years of datetime64[ns] (``ValueError``) and warn
(:class:`PropagationRangeWarning`) beyond 30 days from the epoch,
where a single TLE no longer describes the orbit (issue 6).
"""

from __future__ import annotations

import math
import mmap as _mmap
import warnings
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np
import pandas as pd

from ._validate import shown
from .constants import DAY_S, EARTH_RADIUS_KM, MU_EARTH_KM3_S2
from .kepler import eccentric_to_true, solve_kepler
from .timeutil import as_datetime64_utc, float64_seconds, julian_date_utc
from .tle import _as_tle

__all__ = [
    "KeplerOrbit",
    "PropagationError",
    "PropagationRangeWarning",
    "Sgp4Propagator",
    "TimeAxis",
    "sgp4_propagate",
    "check_above_earth",
    "seconds_since_epoch",
    "time_axis",
    "utc_of_seconds",
    "fresh_empty",
    "MAX_SPAN_DAYS",
]

# A TLE's accuracy degrades by ~1-3 km/day for a LEO satellite (Vallado 2013, Sec. 9.8.4;
# Vallado et al. 2006): beyond a month the propagation says little about the real orbit.
MAX_SPAN_DAYS = 30.0

_TWO_PI = 2.0 * math.pi


def fresh_empty(shape) -> np.ndarray:
    """``np.empty(shape)`` for a large output written once, chunk by chunk (the table of
    ``srp.torque_history``, the states of :meth:`KeplerOrbit.propagate`), on ordinary
    (4 KiB) pages under Linux.

    numpy asks Linux for transparent huge pages on every large array; where the kernel must
    compact memory to find them (``defrag = madvise``, a machine shared with other work)
    the first touch of a year's torque table (480 MB) cost 0.6-0.9 s of system time per
    call against 0.19 s on ordinary pages (measured for issue 5, ``make bench``).  An array
    written once gains little from huge pages.  Where the advice cannot be given, the array
    is used as it is.
    """
    block = np.empty(shape)
    if block.nbytes >= 1 << 22 and _madvise is not None:
        try:
            page = _mmap.PAGESIZE
            start = block.ctypes.data
            a0 = -(-start // page) * page
            a1 = (start + block.nbytes) // page * page
            _madvise(a0, a1 - a0, _mmap.MADV_NOHUGEPAGE)
        except Exception:  # pragma: no cover - advice only
            pass
    return block


def _libc_madvise():
    try:
        import ctypes
        import sys

        if not sys.platform.startswith("linux") or not hasattr(_mmap, "MADV_NOHUGEPAGE"):
            return None
        fn = ctypes.CDLL(None, use_errno=True).madvise
        fn.argtypes = [ctypes.c_void_p, ctypes.c_size_t, ctypes.c_int]
        fn.restype = ctypes.c_int
        return fn
    except Exception:  # pragma: no cover - advice only
        return None


_madvise = _libc_madvise()


class PropagationError(ValueError):
    """SGP4 could not propagate the TLE to a requested time (decay, eccentricity out of range,
    negative mean motion after drag...).  The message gives the first bad time, its distance
    from the epoch, SGP4's error code and SGP4's reason (``sgp4.api.SGP4_ERRORS``).
    Attributes ``index``, ``time`` (datetime64 UTC), ``seconds_since_epoch``, ``code``
    (None for a non-finite state that SGP4 returned without a code), ``reason``."""

    def __init__(self, message, *, index, time, seconds_since_epoch, code, reason):
        super().__init__(message)
        self.index = index
        self.time = time
        self.seconds_since_epoch = seconds_since_epoch
        self.code = code
        self.reason = reason

    def __reduce__(self):
        return (_rebuild_propagation_error,
                (self.args[0], self.index, self.time, self.seconds_since_epoch, self.code,
                 self.reason))


def _rebuild_propagation_error(message, index, time, seconds, code, reason):
    return PropagationError(message, index=index, time=time, seconds_since_epoch=seconds,
                            code=code, reason=reason)


class PropagationRangeWarning(UserWarning):
    """Times far (more than ``MAX_SPAN_DAYS``) from the TLE epoch."""


def _epoch64(epoch) -> np.datetime64:
    return as_datetime64_utc(epoch, "epoch")[0]


# int64 nanoseconds: datetime64[ns] holds -(2**63 - 1) .. 2**63 - 1 ns from 1970 (-2**63 is
# NaT), 1677-09-21 to 2262-04-11 (numpy's datetime documentation).
_NS_MAX = 2 ** 63 - 1

# The numpy kinds read as seconds since the epoch (integers, floats; not booleans).
_SECONDS_KINDS = "iuf"


def _out_of_range(i: int, what: str, epoch64) -> ValueError:
    return ValueError(f"t: element {i} is {what} from the TLE epoch {epoch64}: beyond the "
                      "+-292 years (1678-2262) that datetime64[ns] times can hold")


def seconds_since_epoch(t, epoch64: np.datetime64) -> np.ndarray:
    """``t`` as float64 seconds since ``epoch64`` (1-D), checked: finite, non-decreasing,
    within the span of datetime64[ns], warned beyond ``MAX_SPAN_DAYS``.  ``t`` is seconds
    (integer or float numbers) or UTC datetimes."""
    arr = np.asarray(t)
    if arr.ndim > 1:
        raise ValueError(f"t: expected a scalar or a 1-D array of times, got shape {arr.shape}")
    # The offsets from the epoch (ns) that both fit an int64 and land on a datetime64[ns]
    # time: beyond them seconds -> datetime64 (and datetime64 - epoch) would wrap (issue 6).
    s: np.ndarray
    e = int(epoch64.astype("datetime64[ns]").view(np.int64))
    lo_ns, hi_ns = max(-_NS_MAX, -_NS_MAX - e), min(_NS_MAX, _NS_MAX - e)
    if arr.dtype.kind in _SECONDS_KINDS:
        s = float64_seconds(np.atleast_1d(arr), "t")  # float32: a warning of its rounding
        if not np.isfinite(s).all():
            i = int(np.flatnonzero(~np.isfinite(s))[0])
            raise ValueError(f"t: element {i} is {float(s[i])!r}; times must be finite seconds")
    elif arr.dtype.kind == "b":
        raise ValueError("t: booleans are not times (expected seconds since the TLE epoch "
                         "or UTC datetime64 values)")
    elif arr.dtype.kind == "c":
        raise ValueError("t: complex numbers are not times")
    else:
        t64 = as_datetime64_utc(t, "t").ravel()
        ns = t64.view(np.int64)
        if ns.size and (ns.min() < e + lo_ns or ns.max() > e + hi_ns):
            i = int(np.flatnonzero((ns < e + lo_ns) | (ns > e + hi_ns))[0])
            raise _out_of_range(i, np.datetime_as_string(t64[i], unit="D"), epoch64)
        s = (ns - e) * 1e-9
    if s.size > 1:
        down = s[1:] < s[:-1]
        if down.any():
            i = int(np.flatnonzero(down)[0])
            raise ValueError(f"t: times must be sorted (non-decreasing); element {i + 1} "
                             f"({float(s[i + 1])!r} s) comes before element {i} ({float(s[i])!r} s)")
    if s.size:
        # Sorted: the extremes are at the ends.  A margin of 1 s keeps round(s * 1e9) off
        # the int64 limits.
        lo_s, hi_s = lo_ns * 1e-9 + 1.0, hi_ns * 1e-9 - 1.0
        if s[0] < lo_s or s[-1] > hi_s:
            i = 0 if s[0] < lo_s else int(np.searchsorted(s, hi_s, side="right"))
            raise _out_of_range(i, f"{float(s[i]):g} s", epoch64)
        far = max(abs(s[0]), abs(s[-1])) / DAY_S
        if far > MAX_SPAN_DAYS:
            warnings.warn(
                f"t: reaches {far:.1f} days from the TLE epoch {epoch64} (more than "
                f"{MAX_SPAN_DAYS:g} days): a single TLE describes the orbit poorly that far",
                PropagationRangeWarning, stacklevel=3)
    return s


class TimeAxis(NamedTuple):
    """A checked time axis (:func:`time_axis`): ``t_s`` float64 seconds since the epoch,
    ``t_utc`` the same instants as UTC ``datetime64[ns]``, both 1-D (``t_utc`` None when
    seconds were given and not converted, ``time_axis(..., utc=False)``); ``seconds_given``
    True when the caller gave seconds (then SGP4 adds them to its own epoch)."""

    t_s: np.ndarray
    t_utc: np.ndarray | None
    seconds_given: bool


def utc_of_seconds(epoch64, seconds):
    """The UTC ``datetime64[ns]`` of ``seconds`` (float, scalar or array) since ``epoch64``:
    ``epoch64 + round(seconds * 1e9)`` ns.  The one conversion of a time axis given in
    seconds (:func:`time_axis`, the SGP4 error's time, the command line's span check), so
    that they agree to the nanosecond; ``seconds`` already checked (:func:`seconds_since_epoch`)."""
    # In place and in integers: the same nanoseconds as datetime64 + timedelta64 (an integer
    # sum; NaT cannot arise from checked seconds), in half the time of a year's axis.
    x = np.array(seconds, dtype=np.float64)       # a copy, 0-d for a scalar: worked in place
    x *= 1e9
    np.rint(x, out=x)                   # np.round to 0 decimals is rint: halves to even
    ns = x.astype(np.int64)
    ns += np.datetime64(epoch64, "ns").astype(np.int64)
    return ns.view("datetime64[ns]")[()]   # [()]: a scalar for a scalar, else the array


def time_axis(t, epoch64, utc: bool = True) -> TimeAxis:
    """The one check of a time argument ``t`` against an element set's ``epoch64``: seconds
    since the epoch (integers or floats, scalar or 1-D) or UTC datetimes; finite, sorted,
    within datetime64[ns], warned beyond ``MAX_SPAN_DAYS`` (:func:`seconds_since_epoch`).
    Seconds are rounded to the nanosecond for ``t_utc`` (:func:`utc_of_seconds`, element by
    element); ``utc=False`` leaves that conversion to the caller (``t_utc`` None) when
    seconds are given, e.g. to convert them chunk by chunk (:mod:`cbers_srp.geometry`)."""
    epoch64 = _epoch64(epoch64)
    seconds_given = np.asarray(t).dtype.kind in _SECONDS_KINDS
    t_s = seconds_since_epoch(t, epoch64)
    t_utc: np.ndarray | None
    if not seconds_given:
        t_utc = as_datetime64_utc(t, "t").ravel()
    else:
        t_utc = utc_of_seconds(epoch64, t_s) if utc else None
    return TimeAxis(t_s, t_utc, seconds_given)


def _newton_steps(e: float) -> int | None:
    """Newton steps from E0 = M that reach |E - E*| < 1e-15 rad for every M, or None.

    For f(E) = E - e sin E - M, f' >= 1 - e and |f''| <= e everywhere, so each step obeys
    |err'| <= e / (2 (1 - e)) err^2 (Newton's error bound), from |err0| = e |sin E*| <= e.
    The last step must also be below 1e-5 rad, so that updating cos E and sin E by its
    second-order series (error < step^3 / 6 ~ 2e-16) replaces a last trig evaluation.
    """
    c = e / (2.0 * (1.0 - e))
    err, prev = e, math.inf
    for k in range(0, 7):
        if err < 1e-15 and (prev + err) < 1e-5:
            return k
        prev, err = err, c * err * err
    return None


# Below this eccentricity every Newton step is under e / (1 - e) < 4e-3 rad, so cos E and
# sin E can follow E by the angle-addition series (error < d^6/720 < 6e-18) instead of new
# trig calls: one cos/sin pair per epoch instead of one per step.  CBERS-4A: e = 1.5e-4.
_SERIES_E_MAX = 4e-3

# Epochs per chunk of KeplerOrbit.propagate: temporaries of 128 kB stay in cache.
_CHUNK = 1 << 14


def _rotate_back(c, s, d, work):
    """In place: (c, s) = (cos E, sin E) -> (cos(E - d), sin(E - d)) for small |d|.

    cos(E - d) = c cos d + s sin d, sin(E - d) = s cos d - c sin d, with cos d and sin d
    by their Taylor series to d^4 and d^5 (error <= d^6 / 720).
    """
    d2 = d * d
    # cos d = 1 + (d^2/12 - 1) d^2 / 2 = 1 - d^2/2 + d^4/24
    np.multiply(d2, 1.0 / 12.0, out=work)
    work -= 1.0
    work *= d2
    work *= 0.5
    work += 1.0
    # sin d = d (1 + (d^2/20 - 1) d^2 / 6) = d - d^3/6 + d^5/120
    sin_d = d2 * (1.0 / 20.0)
    sin_d -= 1.0
    sin_d *= d2
    sin_d *= 1.0 / 6.0
    sin_d += 1.0
    sin_d *= d
    c_old = c.copy()
    c *= work
    c += s * sin_d
    s *= work
    s -= c_old * sin_d


@dataclass(frozen=True)
class KeplerOrbit:
    """A two-body orbit from fixed classical elements (report Sec. 3.5, 4.1, 6.1).

    Elements (radians, km, seconds) at ``epoch`` (``numpy.datetime64[ns]``, UTC):
    ``semi_major_axis_km``, ``eccentricity``, ``inclination_rad``, ``raan_rad``,
    ``arg_perigee_rad``, ``mean_anomaly_rad`` (M0), ``mean_motion_rad_s`` (n), and the
    gravitational parameter ``mu_km3_s2``.  :meth:`from_tle` builds it the report's way.
    The inertial frame is that of the elements (TEME of epoch when they come from a TLE).
    """

    semi_major_axis_km: float
    eccentricity: float
    inclination_rad: float
    raan_rad: float
    arg_perigee_rad: float
    mean_anomaly_rad: float
    mean_motion_rad_s: float
    epoch: np.datetime64
    mu_km3_s2: float = MU_EARTH_KM3_S2
    # Derived in __post_init__: the perifocal unit vectors P, Q, the orbit normal W, and the
    # fixed Newton step count.
    _p: tuple = field(init=False, repr=False, compare=False)
    _q: tuple = field(init=False, repr=False, compare=False)
    _w: tuple = field(init=False, repr=False, compare=False)
    _steps: int | None = field(init=False, repr=False, compare=False)

    def __post_init__(self):
        for name in ("semi_major_axis_km", "eccentricity", "inclination_rad", "raan_rad",
                     "arg_perigee_rad", "mean_anomaly_rad", "mean_motion_rad_s", "mu_km3_s2"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, float, np.floating, np.integer)) \
                    or not math.isfinite(v):
                raise ValueError(f"{name}: expected a finite real number, got {shown(v)}")
            object.__setattr__(self, name, float(v))
        if not 0.0 <= self.eccentricity < 1.0:
            raise ValueError(f"eccentricity: an elliptic orbit needs 0 <= e < 1, got "
                             f"{self.eccentricity!r}")
        for name in ("semi_major_axis_km", "mean_motion_rad_s", "mu_km3_s2"):
            if getattr(self, name) <= 0.0:
                raise ValueError(f"{name}: must be > 0, got {getattr(self, name)!r}")
        if not 0.0 <= self.inclination_rad <= math.pi:
            raise ValueError(f"inclination_rad: expected [0, pi], got {self.inclination_rad!r}")
        object.__setattr__(self, "epoch", _epoch64(self.epoch))
        # Perifocal unit vectors P (to perigee) and Q (90 deg ahead) in the inertial frame:
        # the first two rows of Eq. 3.10's T_Orbital/ECI at u = omega, i.e. f = 0 (the first
        # two columns of ROT3(-Omega) ROT1(-i) ROT3(-omega), Vallado 2013 Algorithm 10), and
        # W, the orbit normal (its third row).
        cO, sO = math.cos(self.raan_rad), math.sin(self.raan_rad)
        ci, si = math.cos(self.inclination_rad), math.sin(self.inclination_rad)
        cw, sw = math.cos(self.arg_perigee_rad), math.sin(self.arg_perigee_rad)
        p_vec = (cO * cw - sO * sw * ci, sO * cw + cO * sw * ci, sw * si)
        q_vec = (-cO * sw - sO * cw * ci, -sO * sw + cO * cw * ci, cw * si)
        object.__setattr__(self, "_p", p_vec)
        object.__setattr__(self, "_q", q_vec)
        object.__setattr__(self, "_w", (sO * si, -cO * si, ci))
        object.__setattr__(self, "_steps", _newton_steps(self.eccentricity))

    # ------------------------------------------------------------------ construction
    @classmethod
    def from_tle(cls, tle, mu_km3_s2: float = MU_EARTH_KM3_S2) -> KeplerOrbit:
        """The report's Kepler orbit of a TLE (``cbers_srp.tle.Tle``): its i, RAAN, e, omega,
        M0 and n (rev/day -> rad/s), with a = (mu / n^2)^(1/3) (Eq. 6.1), at the TLE's epoch.
        Table 6.1 lists f0 rather than M0; the rebuilt TLE carries M0 = Eq. 4.1-4.2 of f0.
        ``tle`` may also be the text of one TLE set; anything else is a ``ValueError``."""
        tle = _as_tle(tle)
        n = tle.mean_motion_rev_day * _TWO_PI / DAY_S
        return cls(
            semi_major_axis_km=(mu_km3_s2 / (n * n)) ** (1.0 / 3.0),
            eccentricity=tle.eccentricity,
            inclination_rad=math.radians(tle.inclination_deg),
            raan_rad=math.radians(tle.raan_deg),
            arg_perigee_rad=math.radians(tle.arg_perigee_deg),
            mean_anomaly_rad=math.radians(tle.mean_anomaly_deg),
            mean_motion_rad_s=n,
            epoch=tle.epoch,
            mu_km3_s2=mu_km3_s2,
        )

    # ------------------------------------------------------------------ derived scalars
    @property
    def semi_latus_rectum_km(self) -> float:
        """p = a (1 - e^2), km (Vallado 2013 Eq. 1-10)."""
        return self.semi_major_axis_km * (1.0 - self.eccentricity ** 2)

    @property
    def period_s(self) -> float:
        """T = 2 pi / n, s (= 2 pi sqrt(a^3 / mu) by Eq. 6.1 / Eq. 4.4)."""
        return _TWO_PI / self.mean_motion_rad_s

    @property
    def perigee_radius_km(self) -> float:
        """r_p = a (1 - e), km from Earth's centre (the conic r = p / (1 + e cos f) at f = 0,
        with p = a (1 - e^2))."""
        return self.semi_major_axis_km * (1.0 - self.eccentricity)

    # ------------------------------------------------------------------ propagation
    def seconds_since_epoch(self, t) -> np.ndarray:
        """``t`` (seconds since epoch or UTC datetime64) as checked float seconds, 1-D."""
        return seconds_since_epoch(t, self.epoch)

    def _eccentric(self, s: np.ndarray):
        """M, E, cos E, sin E at seconds ``s``: M = M0 + n (t - t0) (Eq. 4.3 corrected), then
        Kepler's equation (Eq. 4.2) by a fixed number of Newton-Raphson steps (Sec. 4.1)."""
        e = self.eccentricity
        m = s * self.mean_motion_rad_s
        m += self.mean_anomaly_rad
        k = self._steps
        if k is None:  # e too large for the fixed count: the general solver
            big_e = np.asarray(solve_kepler(m, e), dtype=np.float64)
            return m, big_e, np.cos(big_e), np.sin(big_e)
        if k == 0:  # e == 0
            return m, m.copy(), np.cos(m), np.sin(m)
        big_e = m.copy()
        step = np.empty_like(m)
        den = np.empty_like(m)
        c, sn = np.cos(m), np.sin(m)
        for i in range(k):
            if i and e > _SERIES_E_MAX:
                c, sn = np.cos(big_e), np.sin(big_e)
            # step = (E - e sin E - M) / (1 - e cos E), built in place
            np.multiply(sn, -e, out=step)
            step += big_e
            step -= m
            np.multiply(c, -e, out=den)
            den += 1.0
            step /= den
            big_e -= step
            if e <= _SERIES_E_MAX or i == k - 1:
                _rotate_back(c, sn, step, den)
        return m, big_e, c, sn

    def propagate(self, t):
        """Position and velocity at times ``t``: ``(r_eci_km, v_eci_km_s)``, each (N, 3).

        ``t``: seconds since the epoch (scalar or 1-D) or UTC ``numpy.datetime64``; N = 1 for a
        scalar.  Frame: the elements' inertial frame (TEME of epoch for a TLE).

        The report's Eq. 3.11-3.12, r_eci = T^T (r, 0, 0), v_eci = sqrt(mu/p) T^T (e sin f,
        1 + e cos f, 0) with T = T_Orbital/ECI(Omega, I, u = omega + f) (Eq. 3.1-3.2, 3.10),
        evaluated without forming T: its first two rows are cos u P' + sin u Q' and
        -sin u P' + cos u Q' (P', Q' the node-line axes), which regroup into the perifocal
        form r = a (cos E - e) P + a sqrt(1 - e^2) sin E Q, v = sqrt(mu a) / r (-sin E P +
        sqrt(1 - e^2) cos E Q) (Montenbruck & Gill 2000, Sec. 2.2.3; Curtis 2014 Algorithm 4.5);
        identical in exact arithmetic, and checked against the literal Eq. 3.11-3.12 and
        Vallado's (2013) Algorithm 10 (COE2RV) in the tests.
        E from M = M0 + n (t - t0) (Eq. 4.3 with the sign corrected) and Eq. 4.2.
        """
        s = seconds_since_epoch(t, self.epoch)
        n = s.size
        r = fresh_empty((n, 3))
        v = fresh_empty((n, 3))
        # In chunks: the temporaries stay in cache and are reused instead of being fresh
        # pages of the size of the whole span; every operation is element-wise, so the
        # numbers do not depend on the chunk.
        for i0 in range(0, n, _CHUNK):
            i1 = min(i0 + _CHUNK, n)
            self._state_into(s[i0:i1], r[i0:i1], v[i0:i1])
        return r, v

    def state_and_anomalies(self, t):
        """:meth:`propagate` and the true anomaly and argument of latitude of :meth:`anomalies`
        from one solution of Kepler's equation per epoch: ``(r_eci_km, v_eci_km_s, f_rad,
        u_rad)``, the same numbers, bit for bit, as the two calls."""
        s = seconds_since_epoch(t, self.epoch)
        r = np.empty((s.size, 3))
        v = np.empty((s.size, 3))
        f = np.empty(s.size)
        for i0 in range(0, s.size, _CHUNK):
            i1 = min(i0 + _CHUNK, s.size)
            _, big_e, c, sn = self._eccentric(s[i0:i1])
            f[i0:i1] = eccentric_to_true(big_e, self.eccentricity)
            self._state_into(s[i0:i1], r[i0:i1], v[i0:i1], (c, sn))
        return r, v, f, f + self.arg_perigee_rad

    def _state_into(self, s, r, v, trig=None):
        """Position and velocity at seconds ``s`` written into ``r`` and ``v`` (n, 3);
        ``trig``: (cos E, sin E) at ``s`` when at hand (overwritten)."""
        cos_e, sin_e = self._eccentric(s)[2:] if trig is None else trig
        a, e = self.semi_major_axis_km, self.eccentricity
        b = a * math.sqrt((1.0 - e) * (1.0 + e))
        p0, p1, p2 = self._p
        q0, q1, q2 = self._q
        # perifocal coordinates, in place over the cos E / sin E buffers
        x = cos_e - e
        x *= a
        y = sin_e * b
        for j, (pj, qj) in enumerate(((p0, q0), (p1, q1), (p2, q2))):
            col = r[:, j]
            np.multiply(x, pj, out=col)
            col += y * qj
        # sqrt(mu a) / r with r = a (1 - e cos E)
        k = cos_e * (-e)
        k += 1.0
        k *= a
        np.divide(math.sqrt(self.mu_km3_s2 * a), k, out=k)
        np.multiply(sin_e, k, out=sin_e)  # sin E * k
        sin_e *= -1.0
        np.multiply(cos_e, k, out=cos_e)
        cos_e *= b / a  # sqrt(1 - e^2) cos E * k
        for j, (pj, qj) in enumerate(((p0, q0), (p1, q1), (p2, q2))):
            col = v[:, j]
            np.multiply(sin_e, pj, out=col)
            col += cos_e * qj

    def anomalies(self, t) -> dict:
        """The anomalies at times ``t`` (as in :meth:`propagate`), rad, each (N,):
        ``M_rad`` (mean, M0 + n (t - t0), Eq. 4.3 corrected), ``E_rad`` (eccentric, Eq. 4.2),
        ``f_rad`` (true, Eq. 4.1) and ``u_rad`` (argument of latitude u = omega + f, Sec. 3.6),
        all continuous in time (revolutions kept, not reduced to [0, 2 pi))."""
        s = seconds_since_epoch(t, self.epoch)
        m, big_e, _, _ = self._eccentric(s)
        f = np.asarray(eccentric_to_true(big_e, self.eccentricity), dtype=np.float64)
        return {"M_rad": m, "E_rad": big_e, "f_rad": f, "u_rad": f + self.arg_perigee_rad}

    # ------------------------------------------------------------------ Table 6.2
    def summary(self, earth_radius_km: float = EARTH_RADIUS_KM) -> pd.Series:
        """The report's Table 6.2 quantities (Sec. 6.1, first step), as a ``pandas.Series``.

        ``perigee_radius_km`` a (1 - e), ``apogee_radius_km`` a (1 + e), altitudes = radius -
        ``earth_radius_km`` (default WGS84's equatorial 6378.137 km; the report used 6378 km,
        ``constants.EARTH_RADIUS_REPORT_KM``: pass it to reproduce Table 6.2), speeds h / r
        (vis-viva), ``period_s`` 2 pi / n, ``semi_latus_rectum_km`` a (1 - e^2), the specific
        angular momentum h = sqrt(mu p) and its vector ``h_eci_{x,y,z}_km2_s`` = h (sin Omega
        sin i, -cos Omega sin i, cos i) (the third row of Eq. 3.10; = r x v), and the node
        vector ``node_eci_{x,y,z}_km2_s`` = K x h (Curtis 2014 Eq. 4.8), pointing to the
        ascending node.  Also ``earth_radius_km``, ``semi_major_axis_km``, ``eccentricity``.
        """
        if isinstance(earth_radius_km, bool) or not isinstance(
                earth_radius_km, (int, float, np.floating, np.integer)) \
                or not math.isfinite(earth_radius_km) or earth_radius_km <= 0:
            raise ValueError(f"earth_radius_km: expected a positive number, got {shown(earth_radius_km)}")
        a, e, mu = self.semi_major_axis_km, self.eccentricity, self.mu_km3_s2
        p = self.semi_latus_rectum_km
        rp, ra = a * (1.0 - e), a * (1.0 + e)
        h = math.sqrt(mu * p)
        hx, hy, hz = (h * w for w in self._w)
        return pd.Series({
            "perigee_radius_km": rp,
            "apogee_radius_km": ra,
            "perigee_altitude_km": rp - earth_radius_km,
            "apogee_altitude_km": ra - earth_radius_km,
            "perigee_speed_km_s": h / rp,
            "apogee_speed_km_s": h / ra,
            "period_s": self.period_s,
            "semi_latus_rectum_km": p,
            "angular_momentum_km2_s": h,
            "h_eci_x_km2_s": hx,
            "h_eci_y_km2_s": hy,
            "h_eci_z_km2_s": hz,
            "node_eci_x_km2_s": -hy,
            "node_eci_y_km2_s": hx,
            "node_eci_z_km2_s": 0.0,
            "earth_radius_km": float(earth_radius_km),
            "semi_major_axis_km": a,
            "eccentricity": e,
        })


class Sgp4Propagator:
    """SGP4 for one element set: ``elements.satrec()`` (WGS72, Vallado et al. 2006) and the
    calls that the time axes of :func:`sgp4_propagate` and :mod:`cbers_srp.geometry` share.

    :meth:`state` runs ``Satrec.sgp4_array`` once over checked seconds since the epoch (or
    the UTC datetimes of the same instants) and returns ``(error codes, r, v)`` as SGP4 gives
    them; :meth:`error` turns failures into the :class:`PropagationError` that names the
    first failing time of the caller's whole time axis and how many of its times fail.
    One epoch gives the same bits whichever call, and whichever chunk, it comes in.
    """

    def __init__(self, elements):
        self.elements = _as_tle(elements)
        self.satrec = self.elements.satrec()
        self.epoch64 = _epoch64(self.elements.epoch)

    def __reduce__(self):
        # A Satrec does not pickle: rebuilt from the same elements, the same numbers.
        return (Sgp4Propagator, (self.elements,))

    def state(self, s, t_utc=None):
        """``(err, r_teme_km, v_teme_km_s)`` at seconds ``s`` since the epoch (1-D, checked by
        :func:`seconds_since_epoch`): seconds are added to the Satrec's own two-part epoch;
        ``t_utc`` (the same instants as UTC datetime64) goes through
        ``timeutil.julian_date_utc``'s (whole, fraction) split instead.  Either keeps the time
        to microseconds.  ``err`` is SGP4's code per epoch (0: no error)."""
        sat = self.satrec
        if t_utc is None:
            jd = np.full(s.shape, sat.jdsatepoch)
            fr = sat.jdsatepochF + s / DAY_S
        else:
            jd, fr = julian_date_utc(t_utc)
        return sat.sgp4_array(jd, fr)

    def error(self, s, bad, code, *, offset: int = 0, failures: int | None = None,
              total: int | None = None) -> PropagationError:
        """The :class:`PropagationError` for the failing indices ``bad`` of seconds ``s``
        (``code``: SGP4's code at ``bad[0]``, None for a non-finite state without one).
        ``offset``: the index of ``s[0]`` in the caller's whole time axis; ``failures`` and
        ``total``: how many of the whole axis's times fail, and its length (default: those
        of ``s``)."""
        from sgp4.api import SGP4_ERRORS

        reason = ("SGP4 returned a non-finite position or velocity without an error code"
                  if code is None else SGP4_ERRORS.get(code, "unknown SGP4 error"))
        i = int(bad[0])
        when = utc_of_seconds(self.epoch64, s[i])
        what = f"error {code}, {reason}" if code is not None else reason
        nbad = int(np.size(bad)) if failures is None else int(failures)
        ntot = int(np.size(s)) if total is None else int(total)
        tle = self.elements
        return PropagationError(
            f"SGP4 failed for {tle.name or 'NORAD ' + str(tle.norad_id)} at t[{i + offset}] = "
            f"{np.datetime_as_string(when, unit='ms')} UTC ({s[i]:.3f} s from the epoch; "
            f"{nbad} of {ntot} times fail): {what}",
            index=i + offset, time=when, seconds_since_epoch=float(s[i]), code=code,
            reason=reason)


def first_failure(err, r, v):
    """``(bad indices, code)`` of one :meth:`Sgp4Propagator.state` call, or ``(None, None)``:
    the epochs with an SGP4 error code and, where SGP4 gave none, those with a non-finite
    state (SGP4 can return NaN with code 0, e.g. a time so far out that its secular terms
    overflow); ``code`` is the first bad epoch's, None for a non-finite state."""
    bad = np.flatnonzero(err)
    if bad.size:
        return bad, int(err[bad[0]])
    # One reduction per array: a NaN or an infinity anywhere makes the sum non-finite.
    if np.isfinite(r.sum()) and np.isfinite(v.sum()):
        return None, None
    bad = np.flatnonzero(~(np.isfinite(r).all(axis=1) & np.isfinite(v).all(axis=1)))
    return (bad, None) if bad.size else (None, None)


def check_above_earth(tle, what: str = "tle: the Kepler orbit") -> KeplerOrbit:
    """The Kepler orbit of ``tle`` (:meth:`KeplerOrbit.from_tle`), or a ``ValueError``
    ``"{what} (NAME) passes inside the Earth: its perigee is ... km below the surface"``
    when its perigee ``a (1 - e)`` is at or below Earth's equatorial radius.  A valid TLE
    can hold such an orbit; checked at the edge, it is one line, where the shadow, albedo
    and drag models would each refuse a position inside the Earth from deep inside a run."""
    tle = _as_tle(tle)
    orbit = KeplerOrbit.from_tle(tle)
    below_km = EARTH_RADIUS_KM - orbit.perigee_radius_km
    if below_km >= 0.0:
        label = tle.name.strip() or f"NORAD {tle.norad_id}"
        raise ValueError(f"{what} ({label}) passes inside the Earth: its perigee is "
                         f"{below_km:.1f} km below the surface (a(1 - e) < "
                         f"{EARTH_RADIUS_KM:.1f} km)")
    return orbit


def sgp4_propagate(tle, t):
    """SGP4 position and velocity ``(r_teme_km, v_teme_km_s)``, each (N, 3), TEME.

    ``tle``: a ``cbers_srp.tle.Tle`` (any element set, TLE or OMM) or the text of one TLE set
    (its SGP4 satellite is ``tle.satrec()``: ``Satrec.sgp4init`` from its fields, WGS72
    constants as in Spacetrack Report #3); ``t``: seconds since the TLE epoch (scalar or
    1-D) or UTC ``numpy.datetime64`` values (:func:`time_axis`).
    Vectorised through ``Satrec.sgp4_array`` (Vallado et al. 2006) by
    :class:`Sgp4Propagator`: seconds are added to the Satrec's own two-part epoch,
    datetimes go through ``timeutil.julian_date_utc``'s (whole, fraction) split: either
    keeps the time to microseconds.

    Raises ``ValueError`` for a ``tle`` that is not one, for non-finite, boolean or
    decreasing times and for times beyond datetime64[ns] (+-292 years),
    :class:`PropagationError` naming the first time SGP4 fails and why (an SGP4 error code,
    or a non-finite state without one); warns beyond ``MAX_SPAN_DAYS`` from the epoch.
    """
    prop = Sgp4Propagator(tle)
    axis = time_axis(t, prop.epoch64)
    err, r, v = prop.state(axis.t_s, None if axis.seconds_given else axis.t_utc)
    bad, code = first_failure(err, r, v)
    if bad is not None:
        raise prop.error(axis.t_s, bad, code)
    return r, v
