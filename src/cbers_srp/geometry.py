"""The geometry of a run, computed once per epoch: what every torque shares.

For each epoch of a time axis: the satellite's position and velocity (SGP4, TEME, or the
report's Kepler orbit), the Sun's position (:mod:`cbers_srp.sun`, same frame) and its
direction and distance from the satellite, the fraction of the Sun's disc seen
(:mod:`cbers_srp.shadow`), the nadir-pointing body axes (:mod:`cbers_srp.attitude`), the
Sun in body axes, the solar array's tracking angle, and the true anomaly f and argument of
latitude u.  :func:`compute_geometry` returns all of it as one :class:`Geometry`;
:class:`GeometryRun` gives it chunk by chunk, so that a long run (a year at 10 s) stays
in memory as a few chunk-sized temporaries while the torque table
(:mod:`cbers_srp.torque_table`) is written in place.  Every torque
(:mod:`cbers_srp.torque_models`) takes its geometry from here; nothing propagates twice.

Why component form.  Inside a chunk the vectors are worked on as three contiguous 1-D
arrays (x, y, z), and the chunk's ``(N, 3)`` fields are transposed views of ``(3, N)``
storage: the passes then stream through memory instead of striding over ``(N, 3)``
rows, which is what keeps a year of torque history within 2x SGP4 alone (``make bench``).
The numbers are those of the plain composition of the public functions
(:func:`cbers_srp.orbit.sgp4_propagate`, :func:`cbers_srp.sun.sun_position_km`,
:func:`cbers_srp.shadow.shadow_fraction`, :func:`cbers_srp.attitude.nadir_frame`,
:func:`cbers_srp.attitude.sun_in_body`, :func:`cbers_srp.attitude.array_angle_rad`) to
1e-15 relative (``tests/test_geometry.py``); every step is element-wise, so the chunk size
does not change a bit.

Anomalies.  Kepler: f and u of the two-body elements (``KeplerOrbit.anomalies``, continuous
in time).  SGP4: from the osculating state, ``u = atan2(r . (h x n), |h| r . n)`` with
h = r x v and the node n = z x h (Vallado 2013 Eq. 2-89), and
``f = atan2(|h| (r . v) / |r|, |h|^2 / |r| - mu)`` (e sin f and e cos f times mu;
Vallado 2013 Eq. 2-86/2-87), mu = WGS72's, both in (-pi, pi].  For a near-circular orbit
(CBERS-4A: mean e = 1.5e-4, osculating e ~ 1e-3 from J2's short-period terms) f is
ill-defined: the perigee it is counted from wanders, so f jumps where u does not.  It is
what the report plots (Figs 6.11-6.13); u is the well-defined angle.
"""

from __future__ import annotations

import functools

from collections.abc import Iterator
from dataclasses import dataclass, replace

import numpy as np

from ._timing import Laps
from ._validate import shown, vectors3
from .attitude import array_angle_components, nadir_axes_components
from .constants import MU_WGS72_KM3_S2
from .orbit import (PropagationError, Sgp4Propagator, check_above_earth, first_failure, time_axis,
                    utc_of_seconds)
from .shadow import fraction_from_terms
from .spacecraft import Spacecraft, cbers4a
from .sun import SunGrid, sun_position_km
from .tle import _as_tle

__all__ = [
    "Geometry",
    "GeometryRun",
    "compute_geometry",
    "DEFAULT_CHUNK_SIZE",
    "PROPAGATORS",
    "SHADOW_MODELS",
    "GEOMETRY_STAGES",
    "field_layout",
    "join_geometries",
]

DEFAULT_CHUNK_SIZE = 1 << 14  # epochs per chunk: temporaries of 128 kB each stay in cache (fastest measured)

PROPAGATORS = ("sgp4", "kepler")
SHADOW_MODELS = ("conical", "cylindrical", None)
GEOMETRY_STAGES = ("setup", "sgp4", "sun", "shadow", "attitude")
"""The stages a ``profile`` dict receives (``sgp4`` is the propagation, Kepler too)."""


@dataclass(frozen=True, eq=False)
class Geometry:
    """The per-epoch geometry of a run (or of a chunk of one), time on the leading axis.

    * ``t_utc`` (N,) datetime64[ns] UTC; ``t_s`` (N,) s since the element set's epoch;
    * ``r_km``, ``v_km_s`` (N, 3): position and velocity, inertial (TEME for SGP4, the
      elements' frame, TEME of epoch, for Kepler);
    * ``r_sun_km`` (N, 3): the Sun, geocentric, same frame; ``sun_dir`` (N, 3): the unit
      vector satellite -> Sun; ``sun_distance_km`` (N,): satellite -> Sun;
    * ``shadow`` (N,): the fraction of the Sun's disc seen (1 without a shadow model);
    * ``body_frame`` (N, 3, 3): rows x_b, y_b, z_b in inertial components
      (v_body = A @ v_inertial; :func:`cbers_srp.attitude.nadir_frame`);
    * ``sun_body`` (N, 3): ``sun_dir`` in body axes;
    * ``array_angle_rad`` (N,): the array's tracking angle (:func:`cbers_srp.attitude.array_angle_rad`)
      with ``array_cos``, ``array_sin`` its cosine and sine;
    * ``f_rad``, ``u_rad`` (N,): true anomaly and argument of latitude (module docstring),
      with ``cos_u``, ``sin_u``;
    * ``r_norm_km``, ``h_norm_km2_s`` (N,): |r| and |r x v|;
    * ``propagator`` ("sgp4" or "kepler"), ``shadow_model`` ("conical", "cylindrical" or
      None), ``elements`` (the element set), ``spacecraft`` (whose array axis set the angle).

    ``(N, 3)`` fields may be transposed views of ``(3, N)`` arrays (``body_frame`` of
    ``(3, 3, N)``): each component is contiguous.  Treat every array as read-only.
    """

    t_utc: np.ndarray
    t_s: np.ndarray
    r_km: np.ndarray
    v_km_s: np.ndarray
    r_sun_km: np.ndarray
    sun_dir: np.ndarray
    sun_distance_km: np.ndarray
    shadow: np.ndarray
    body_frame: np.ndarray
    sun_body: np.ndarray
    array_angle_rad: np.ndarray
    f_rad: np.ndarray
    u_rad: np.ndarray
    propagator: str
    shadow_model: str | None
    elements: object
    spacecraft: Spacecraft
    array_cos: np.ndarray
    array_sin: np.ndarray
    cos_u: np.ndarray
    sin_u: np.ndarray
    r_norm_km: np.ndarray
    h_norm_km2_s: np.ndarray

    def __len__(self) -> int:
        return int(self.t_s.size)

    def without_shadow(self) -> Geometry:
        """The same geometry with the Sun's whole disc seen at every epoch (fraction 1,
        ``shadow_model`` None): what a torque sees with the shadow left out while the run
        keeps the shadow model's fraction for its eclipses."""
        return replace(self, shadow=np.ones(len(self)), shadow_model=None)

    def take(self, idx) -> Geometry:
        """The geometry of the epochs ``idx`` of this one (indices or a boolean mask): every
        array taken along time, the rest kept."""
        return replace(self, **{k: getattr(self, k)[idx] for k in _ARRAY_FIELDS})

    def orbital_rate_body_rad_s(self) -> np.ndarray:
        """The angular velocity of the nadir frame against inertial space, body axes,
        rad/s, (N, 3): h / |r|^2 about the orbit normal, i.e. ``(0, -|r x v| / |r|^2, 0)``
        (y_b = -h_hat; exact for the frame defined by r and h when h keeps its direction)."""
        out = np.zeros((len(self), 3))
        out[:, 1] = -self.h_norm_km2_s / (self.r_norm_km * self.r_norm_km)
        return out


def _check_chunk_size(chunk_size) -> int:
    if isinstance(chunk_size, bool) or not isinstance(chunk_size, (int, np.integer)) or chunk_size < 1:
        raise ValueError(f"chunk_size: expected a positive integer, got {shown(chunk_size)}")
    return int(chunk_size)


@functools.cache
def _default_spacecraft() -> Spacecraft:
    # Built once: a Spacecraft is frozen, its arrays read-only, so one instance serves every
    # run (building it took about 0.8 ms of each run's serial set-up).
    return cbers4a()


def _check_spacecraft(spacecraft) -> Spacecraft:
    if spacecraft is None:
        return _default_spacecraft()
    if not isinstance(spacecraft, Spacecraft):
        raise ValueError(f"spacecraft: expected a cbers_srp.spacecraft.Spacecraft, got "
                         f"{type(spacecraft).__name__}")
    return spacecraft


class GeometryRun:
    """One run's inputs, checked once, and its geometry chunk by chunk.

    ``GeometryRun(elements, t, propagator="sgp4", shadow="conical", spacecraft=None,
    chunk_size=DEFAULT_CHUNK_SIZE)``: ``elements`` a :class:`cbers_srp.tle.Tle` or the text of
    one set; ``t`` seconds since its epoch or UTC datetimes (1-D, sorted;
    :func:`cbers_srp.orbit.time_axis`); ``propagator`` ``"sgp4"`` (``elements.satrec()``) or
    ``"kepler"`` (``KeplerOrbit.from_tle``); ``shadow`` ``"conical"``, ``"cylindrical"`` or
    None; ``spacecraft`` default :func:`cbers_srp.spacecraft.cbers4a` (its array axis sets the
    tracking angle).  Attributes ``t_s``, ``t_utc``, ``seconds_given``, ``elements``,
    ``propagator``, ``shadow_model``, ``spacecraft``, ``chunk_size``; ``len(run)`` epochs.

    :meth:`chunk` ``(i0, i1)`` computes epochs ``i0:i1``; :meth:`chunks` yields
    ``(slice, Geometry)`` over the whole axis in order.  An SGP4 failure raises
    :class:`cbers_srp.orbit.PropagationError` naming the run's first failing index and how
    many of the run's times fail (the epochs after the failing chunk are propagated once, to
    count them), whatever the chunk size.
    """

    def __init__(self, elements, t, *, propagator="sgp4", shadow="conical", spacecraft=None,
                 chunk_size=DEFAULT_CHUNK_SIZE):
        self.elements = _as_tle(elements)
        if propagator not in PROPAGATORS:
            raise ValueError(f"propagator: expected one of {PROPAGATORS}, got {propagator!r}")
        if shadow not in SHADOW_MODELS:
            raise ValueError(f"shadow: expected one of {SHADOW_MODELS}, got {shadow!r}")
        self.propagator, self.shadow_model = propagator, shadow
        self.spacecraft = _check_spacecraft(spacecraft)
        self.chunk_size = _check_chunk_size(chunk_size)
        # Seconds are turned into UTC chunk by chunk (the same nanoseconds, element by
        # element): a whole-span pass over cold memory was most of a short run's set-up.
        self.t_s, self._t_utc, self.seconds_given = time_axis(t, self.elements.epoch_datetime64,
                                                              utc=False)
        self._epoch64 = np.datetime64(self.elements.epoch_datetime64, "ns")
        self._sgp4 = Sgp4Propagator(self.elements) if propagator == "sgp4" else None
        # A two-body orbit through the Earth is refused here, naming the elements, not by
        # the shadow model at its first epoch inside (SGP4 stops such an orbit itself).
        self._kepler = check_above_earth(self.elements) if propagator == "kepler" else None

    @functools.cached_property
    def _sun(self) -> SunGrid | None:
        """The Sun on its fixed 10 min grid, once for the span when the times are dense (the
        same grid points, so the same bits, as sun_position_km per chunk); built at its first
        use, so that a run given the Sun's positions (:meth:`from_states`) never builds it."""
        return SunGrid.covering(self.utc([0, -1]), n_times=self.t_s.size) if self.t_s.size else None

    def __len__(self) -> int:
        return int(self.t_s.size)

    @property
    def t_utc(self) -> np.ndarray:
        """The UTC ``datetime64[ns]`` of every epoch (converted from the seconds on first use
        when seconds were given)."""
        if self._t_utc is None:
            self._t_utc = utc_of_seconds(self._epoch64, self.t_s)
        return self._t_utc

    def utc(self, sel) -> np.ndarray:
        """The UTC times of the epochs ``sel`` (a slice or indices): ``t_utc[sel]``, the
        same nanoseconds, converted from those seconds alone when the whole axis is not."""
        if self._t_utc is not None:
            return self._t_utc[sel]
        return np.atleast_1d(utc_of_seconds(self._epoch64, self.t_s[sel]))

    def chunks(self, laps: Laps | None = None, out=None) -> Iterator[tuple[slice, Geometry]]:
        """``(slice, Geometry)`` for each chunk of ``chunk_size`` epochs, in order
        (``out(slice)``: the ``out`` of :meth:`chunk` for each chunk, or None)."""
        for i0 in range(0, len(self), self.chunk_size):
            i1 = min(i0 + self.chunk_size, len(self))
            sl = slice(i0, i1)
            yield sl, self.chunk(i0, i1, laps, None if out is None else out(sl))

    def chunk(self, i0: int, i1: int, laps: Laps | None = None, out=None) -> Geometry:
        """The geometry of epochs ``i0:i1`` (``laps``: a :class:`cbers_srp._timing.Laps`
        that times the stages of ``GEOMETRY_STAGES``; ``out``: a dict of arrays for the
        chunk to be written into, ``"shadow"`` (n,) and ``"sun_body"`` (3, n), e.g. the
        columns of the torque table, so that they are not copied there afterwards)."""
        return self._geometry(slice(i0, i1), i0, laps, out or {})

    def from_states(self, r_km, v_km_s, r_sun_km=None) -> Geometry:
        """The geometry of every epoch from SGP4 states propagated elsewhere (TEME, ``(N,
        3)`` km and km/s, e.g. by ``sgp4.api.SatrecArray`` for many satellites at once,
        :mod:`cbers_srp.screen`): the same numbers as :meth:`chunk` over the whole axis for
        the same states.  ``r_sun_km``: the Sun at the run's UTC times, ``(N, 3)`` km TEME,
        as :func:`cbers_srp.sun.sun_position_km` gives it (default computed here), e.g. once
        for many satellites on one grid.  A non-finite state raises
        :class:`cbers_srp.orbit.PropagationError` as :meth:`chunk` does.  SGP4 runs only
        (the Kepler propagator has its own anomalies)."""
        if self._sgp4 is None:
            raise ValueError("from_states: the run's propagator is 'kepler'; states come from SGP4")
        n = len(self)
        r, v = vectors3(r_km, "r_km", "km"), vectors3(v_km_s, "v_km_s", "km/s")
        if r.shape != (n, 3) or v.shape != (n, 3):
            raise ValueError(f"r_km, v_km_s: expected shape ({n}, 3), got {r.shape}, {v.shape}")
        s, tu = self.t_s, self.utc(slice(0, n))
        if r_sun_km is not None:
            r_sun = vectors3(r_sun_km, "r_sun_km", "km")
            if r_sun.shape != (n, 3):
                raise ValueError(f"r_sun_km: expected shape ({n}, 3), got {r_sun.shape}")
        else:
            r_sun = sun_position_km(tu) if self._sun is None else self._sun.position_km(tu)
        return self._derived(0, s, tu, r, v, r_sun, None, None, Laps(None), {})

    def at(self, idx, laps: Laps | None = None) -> Geometry:
        """The geometry of the epochs ``idx`` (increasing indices into the time axis, not
        necessarily contiguous; the same numbers as :meth:`chunk` gives for them).  An SGP4
        failure among them raises the error of the contiguous span ``idx[0]:idx[-1] + 1``:
        the first failing epoch of that span and the whole run's count, as :meth:`chunk`."""
        idx = np.asarray(idx, dtype=np.int64)
        try:
            return self._geometry(idx, None, laps, {})
        except PropagationError:
            self.chunk(int(idx[0]), int(idx[-1]) + 1)
            raise

    def _geometry(self, sel, i0, laps, out) -> Geometry:
        laps = laps or Laps(None)
        s, tu = self.t_s[sel], self.utc(sel)
        if self._kepler is not None:
            r, v, f, u = self._kepler.state_and_anomalies(s)
        else:
            r, v = self._sgp4_state(s, tu, i0)
            f = u = None
        laps("sgp4")
        r_sun = sun_position_km(tu) if self._sun is None else self._sun.position_km(tu)
        laps("sun")
        return self._derived(i0, s, tu, r, v, r_sun, f, u, laps, out)

    def _sgp4_state(self, s, tu, i0):
        err, r, v = self._sgp4.state(s, None if self.seconds_given else tu)
        if err.any():
            self._raise_sgp4(i0, s, *first_failure(err, r, v))
        # SGP4 can also return a non-finite state with code 0: _derived tests |r|^2 and
        # |r x v|, which it computes anyway, and calls _raise_sgp4.
        return r, v

    def _raise_sgp4(self, i0, s, bad, code):
        """The whole run's PropagationError for the failures ``bad`` of the chunk of seconds
        ``s`` that starts at epoch ``i0`` (None: not a contiguous chunk, see :meth:`at`)."""
        prop = self._sgp4
        if i0 is None:
            raise prop.error(s, bad, code)
        i1 = i0 + s.size
        # The whole run's count: the epochs after this chunk, propagated once each.
        failures = bad.size
        for j0 in range(i1, len(self), self.chunk_size):
            j1 = min(j0 + self.chunk_size, len(self))
            more = first_failure(*prop.state(self.t_s[j0:j1],
                                             None if self.seconds_given else self.utc(slice(j0, j1))))[0]
            failures += 0 if more is None else more.size
        raise prop.error(s, bad, code, offset=i0, failures=failures, total=len(self))

    def _finite_or_raise(self, i0, s, x, r, v):
        """SGP4 can return a non-finite state with error code 0 (a time so far out that its
        secular terms overflow): one sum of |r|^2 or |r x v|, which are computed anyway,
        finds it."""
        if self._sgp4 is not None and not np.isfinite(x.sum()):
            self._raise_sgp4(i0, s, *first_failure(np.zeros(x.size, dtype=np.uint8), r, v))

    def _derived(self, i0, s, tu, r, v, r_sun, f, u, laps, out) -> Geometry:
        n = s.size
        rc = np.ascontiguousarray(r.T)          # (3, n): component form from here on
        vc = np.ascontiguousarray(v.T)
        sun3 = np.ascontiguousarray(r_sun.T)
        rx, ry, rz = rc
        r2 = rx * rx
        r2 += ry * ry
        r2 += rz * rz
        self._finite_or_raise(i0, s, r2, r, v)
        frac = self._shadow(r, r_sun, rc, sun3, r2, out.get("shadow"))
        laps("shadow")
        d = np.subtract(sun3, rc)                # satellite -> Sun, then its unit vector
        dist = d[0] * d[0]
        dist += d[1] * d[1]
        dist += d[2] * d[2]
        np.sqrt(dist, out=dist)
        inv = np.divide(1.0, dist)
        d *= inv
        axes, h, hn, rn = nadir_axes_components(rx, ry, rz, vc[0], vc[1], vc[2], r2=r2,
                                                out=np.empty((3, 3, n)))
        self._finite_or_raise(i0, s, hn, r, v)
        sb = out["sun_body"] if "sun_body" in out else np.empty((3, n))
        tmp = np.empty(n)
        for i in range(3):
            np.multiply(axes[i, 0], d[0], out=sb[i])
            sb[i] += np.multiply(axes[i, 1], d[1], out=tmp)
            sb[i] += np.multiply(axes[i, 2], d[2], out=tmp)
        sc = self.spacecraft
        ca, sa, alpha = array_angle_components(sb[0], sb[1], sb[2], sc.array_axis,
                                               sc.array_zero_normal)
        if f is None:
            f, u, cos_u, sin_u = _osculating_anomalies(rc, vc, h, hn, rn, tmp)
        else:
            cos_u, sin_u = np.cos(u), np.sin(u)
        laps("attitude")
        return Geometry(tu, s, r, v, r_sun, d.T, dist, frac, axes.transpose(2, 0, 1), sb.T,
                        alpha, f, u, self.propagator, self.shadow_model, self.elements, sc,
                        ca, sa, cos_u, sin_u, rn, hn)

    def _shadow(self, r, r_sun, rc, sun3, r2, out):
        if out is None:
            out = np.empty(r2.size)
        if self.shadow_model is None:
            out.fill(1.0)
            return out
        r_dot_s = rc[0] * sun3[0]
        r_dot_s += rc[1] * sun3[1]
        r_dot_s += rc[2] * sun3[2]
        s_norm = sun3[0] * sun3[0]
        s_norm += sun3[1] * sun3[1]
        s_norm += sun3[2] * sun3[2]
        np.sqrt(s_norm, out=s_norm)
        return fraction_from_terms(r, r_sun, r2, r_dot_s, s_norm, self.shadow_model, out=out)

    def whole(self) -> Geometry:
        """The geometry of every epoch, as one :class:`Geometry` (chunk by chunk, written
        into arrays for the whole axis)."""
        n = len(self)
        parts: dict[str, np.ndarray] = {}
        for sl, g in self.chunks():
            if not parts:
                parts = {k: _like(getattr(g, k), n) for k in _ARRAY_FIELDS}
            for k in _ARRAY_FIELDS:
                parts[k][sl] = getattr(g, k)
        if not parts:
            parts = {k: _like(None, 0, k) for k in _ARRAY_FIELDS}
        return Geometry(propagator=self.propagator, shadow_model=self.shadow_model,
                        elements=self.elements, spacecraft=self.spacecraft, **parts)


_ARRAY_FIELDS = ("t_utc", "t_s", "r_km", "v_km_s", "r_sun_km", "sun_dir", "sun_distance_km",
                 "shadow", "body_frame", "sun_body", "array_angle_rad", "f_rad", "u_rad",
                 "array_cos", "array_sin", "cos_u", "sin_u", "r_norm_km", "h_norm_km2_s")
_SHAPES = {"r_km": (3,), "v_km_s": (3,), "r_sun_km": (3,), "sun_dir": (3,), "sun_body": (3,),
           "body_frame": (3, 3)}


def join_geometries(parts) -> Geometry:
    """One :class:`Geometry` of the epochs of ``parts`` (geometries of one run, in time
    order) one after the other."""
    parts = list(parts)
    if len(parts) == 1:
        return parts[0]
    return replace(parts[0], **{k: np.concatenate([getattr(p, k) for p in parts])
                                for k in _ARRAY_FIELDS})


def field_layout(name: str) -> tuple[tuple[int, ...], np.dtype]:
    """The shape of one epoch's value of the :class:`Geometry` array ``name`` and its dtype:
    ``((3,), float64)`` for ``r_km``, ``((3, 3), float64)`` for ``body_frame``,
    ``((), datetime64[ns])`` for ``t_utc``, ...; ``ValueError`` naming the fields for
    another name."""
    if name not in _ARRAY_FIELDS:
        raise ValueError(f"keep: {name!r} is not an array of the geometry; expected any of "
                         f"{_ARRAY_FIELDS}")
    return _SHAPES.get(name, ()), np.dtype("datetime64[ns]" if name == "t_utc" else np.float64)


def _like(a, n, name=None):
    """An array for ``n`` epochs shaped like chunk field ``a`` (or field ``name`` with no
    chunk): (N, 3) fields as transposed views of (3, N) storage, like the chunks'."""
    if a is None:
        if name == "t_utc":
            return np.empty(0, dtype="datetime64[ns]")
        return np.empty((0,) + _SHAPES.get(name, ()))
    if a.ndim == 1:
        return np.empty(n, dtype=a.dtype)
    tail = a.shape[1:]
    return np.empty(tail + (n,)).transpose((a.ndim - 1,) + tuple(range(a.ndim - 1)))


def _osculating_anomalies(rc, vc, h, hn, rn, tmp):
    """f and u from the osculating state (module docstring), with cos u and sin u from the
    two legs of u's atan2 over their hypotenuse (no trigonometry)."""
    rx, ry, rz = rc
    hx, hy, hz = h
    # Node n = z x h = (-h_y, h_x, 0); h x n = (-h_z h_x, -h_z h_y, h_x^2 + h_y^2).
    nn2 = np.multiply(hx, hx)
    nn2 += np.multiply(hy, hy, out=tmp)
    r_dot_n = np.multiply(ry, hx)
    r_dot_n -= np.multiply(rx, hy, out=tmp)
    r_dot_hxn = np.multiply(rz, nn2, out=nn2)
    hr = np.multiply(rx, hx)
    hr += np.multiply(ry, hy, out=tmp)
    hr *= hz
    r_dot_hxn -= hr
    r_dot_n *= hn
    u = np.arctan2(r_dot_hxn, r_dot_n)
    leg = np.multiply(r_dot_hxn, r_dot_hxn, out=hr)  # sqrt, not np.hypot: several times faster
    leg += np.multiply(r_dot_n, r_dot_n, out=tmp)
    np.sqrt(leg, out=leg)
    cos_u = np.divide(r_dot_n, leg, out=r_dot_n)
    sin_u = np.divide(r_dot_hxn, leg, out=r_dot_hxn)
    vx, vy, vz = vc
    rv = np.multiply(rx, vx)
    rv += np.multiply(ry, vy, out=tmp)
    rv += np.multiply(rz, vz, out=tmp)
    rv *= hn
    rv /= rn                                    # |h| (r . v) / |r|
    x = np.multiply(hn, hn, out=leg)
    x /= rn
    x -= MU_WGS72_KM3_S2                        # |h|^2 / |r| - mu
    f = np.arctan2(rv, x, out=rv)
    return f, u, cos_u, sin_u


def compute_geometry(elements, t, *, propagator="sgp4", shadow="conical", spacecraft=None,
                     chunk_size=DEFAULT_CHUNK_SIZE) -> Geometry:
    """The :class:`Geometry` of every epoch of ``t`` (arguments of :class:`GeometryRun`),
    computed chunk by chunk: the same numbers whatever ``chunk_size``."""
    return GeometryRun(elements, t, propagator=propagator, shadow=shadow,
                       spacecraft=spacecraft, chunk_size=chunk_size).whole()
