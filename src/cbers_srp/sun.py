"""The geocentric position of the Sun, in SGP4's frame (TEME), km.

Method (Meeus 1998, *Astronomical Algorithms*, 2nd ed., ch. 25 "higher accuracy", ch. 22
and ch. 26):

1. Earth's heliocentric ecliptic longitude L, latitude B and distance R, referred to the mean
   ecliptic and equinox **of date**, from the VSOP87D series (Bretagnon & Francou 1988,
   A&A 202, 309), truncated to the terms that matter here (amplitudes >= 1e-6 rad in L0,
   >= 1e-6 AU in R0, the leading terms of L1, L2, B0, R1, R2; 1950-2050 means |tau| <= 0.05
   Julian millennia, so the higher powers of tau are below 1e-8 rad).
2. The Sun: lambda = L + 180 deg, beta = -B, corrected to the FK5 system (Meeus Eq. 25.9).
3. Nutation in longitude and obliquity, IAU 1980 leading terms (Meeus ch. 22, 0.5 arcsec in
   Delta-psi, 0.1 arcsec in Delta-epsilon); mean obliquity of date, IAU 1980 (Meeus Eq. 22.2).
4. Ecliptic of date to the true equator and equinox of date (TOD) with the true obliquity;
   then TOD to TEME by a rotation about z through the equation of the equinoxes
   Delta-psi cos(epsilon) (the 1982 form that defines TEME: Vallado et al. 2006, "Revisiting
   Spacetrack Report #3", Sec. "TEME"; Vallado 2013 Eq. 3-90 with ROT3(-Eq_equinox)). The
   IAU 1994 extra terms of the equation of the equinoxes are below 0.003 arcsec and left out.

Geometric, not apparent: no annual aberration (-20.5 arcsec / R in longitude, Meeus Eq. 25.10)
is applied, because the shadow model (Montenbruck & Gill 2000, Sec. 3.4.2) and the SRP force
models of Montenbruck & Gill (2000, Sec. 3.4) and Vallado (2013, Sec. 8.6.4) use the
geometric Sun.  The light-time correction of the Sun's own barycentric motion (~13 m/s
over 499 s, 0.01 arcsec) is far below the accuracy and is not applied either.  Compare this
with geometric (not apparent) places of an ephemeris: tests/test_sun.py does that against
JPL DE421.

Speed: the series is evaluated only at fixed nodes every 12 h of TT counted from J2000.0,
interpolated by a 4-point (cubic) Lagrange polynomial to a fixed 10 min grid (error below
0.05 km) and linearly from that grid to each epoch (error below 0.3 km, 2e-9 rad).  Both grids
are fixed, so the numbers for an epoch do not depend on the other epochs asked for: a scalar,
an array and the same array in chunks give the same bits.  A year at a 10 s step (3.15
million epochs) costs about 0.13 s, a tenth of SGP4 for the same epochs
(``srp.torque_history`` builds the grid once for its span: 0.08 s).

Measured accuracy (tests/test_sun.py::test_sun_against_jpl_de421): against JPL DE421 rotated
to TEME with the IAU 1976/1980 precession-nutation of ERFA, over 2,000 epochs from 1950 to
2050, the largest direction error is 0.00055 deg (2.0 arcsec) and the largest distance
error 6.7e-6 AU (1,000 km), far inside the 0.01 deg / 1e-4 AU the study needs.

Time: UTC in, TT = UTC + 69.184 s (``cbers_srp.timeutil``); TDB - TT (< 2 ms) is ignored.
"""

from __future__ import annotations

import numpy as np

from .constants import AU_KM, DEG
from .timeutil import TT_MINUS_UTC_S, as_datetime64_utc

__all__ = ["sun_position_km", "sun_distance_km", "sun_direction", "SunGrid", "FRAMES"]

FRAMES = ("teme", "tod", "mod")

_ARCSEC = DEG / 3600.0

# VSOP87D, Earth, heliocentric (Bretagnon & Francou 1988; the same terms are printed in
# Meeus 1998, Appendix III).  Rows (A, B, C): A cos(B + C tau), tau in Julian millennia of
# TT from J2000.0, A in rad (L, B) or AU (R).
_L0 = np.array([
    (1.75347045673, 0.0, 0.0),
    (0.03341656456, 4.66925680417, 6283.07584999140),
    (0.00034894275, 4.62610241759, 12566.15169998280),
    (0.00003417571, 2.82886579606, 3.52311834900),
    (0.00003497056, 2.74411800971, 5753.38488489680),
    (0.00003135896, 3.62767041758, 77713.77146812050),
    (0.00002676218, 4.41808351397, 7860.41939243920),
    (0.00002342687, 6.13516237631, 3930.20969621960),
    (0.00001273166, 2.03709655772, 529.69096509460),
    (0.00001324292, 0.74246356352, 11506.76976979360),
    (0.00000901855, 2.04505443513, 26.29831979980),
    (0.00001199167, 1.10962944315, 1577.34354244780),
    (0.00000857223, 3.50849156957, 398.14900340820),
    (0.00000779786, 1.17882652114, 5223.69391980220),
    (0.00000990250, 5.23268129594, 5884.92684658320),
    (0.00000753141, 2.53339053818, 5507.55323866740),
    (0.00000505264, 4.58292563052, 18849.22754997420),
    (0.00000492379, 4.20506639861, 775.52261132400),
    (0.00000356655, 2.91954116867, 0.06731030280),
    (0.00000284125, 1.89869034186, 796.29800681640),
    (0.00000242810, 0.34481140906, 5486.77784317500),
    (0.00000317087, 5.84901952218, 11790.62908865880),
    (0.00000271039, 0.31488607649, 10977.07880469900),
    (0.00000206160, 4.80646606059, 2544.31441988340),
    (0.00000205385, 1.86947813692, 5573.14280143310),
    (0.00000202261, 2.45767795458, 6069.77675455340),
    (0.00000126184, 1.08302630210, 20.77539549240),
    (0.00000155516, 0.83306073807, 213.29909543800),
    (0.00000115132, 0.64544911683, 0.98032106820),
    (0.00000102851, 0.63599846727, 4694.00295470760),
    (0.00000101724, 4.26679821365, 7.11354700080),
    (0.00000132212, 3.41118275555, 2942.46342329160),
    (0.00000101895, 0.97569221824, 15720.83878487840),
])
_L1 = np.array([
    (6283.31966747491, 0.0, 0.0),
    (0.00206058863, 2.67823455584, 6283.07584999140),
    (0.00004303430, 2.63512650414, 12566.15169998280),
    (0.00000425264, 1.59046980729, 3.52311834900),
])
_L2 = np.array([
    (0.00052918870, 0.0, 0.0),
    (0.00008719837, 1.07209665242, 6283.07584999140),
])
_B0 = np.array([
    (0.00000279620, 3.19870156017, 84334.66158130829),
    (0.00000101643, 5.42248619256, 5507.55323866740),
    (0.00000080445, 3.88013204458, 5223.69391980220),
    (0.00000043806, 3.70444689758, 2352.86615377180),
    (0.00000031933, 4.00026369781, 1577.34354244780),
])
_R0 = np.array([
    (1.00013988799, 0.0, 0.0),
    (0.01670699626, 3.09846350771, 6283.07584999140),
    (0.00013956023, 3.05524609620, 12566.15169998280),
    (0.00003083720, 5.19846674381, 77713.77146812050),
    (0.00001628461, 1.17387749012, 5753.38488489680),
    (0.00001575568, 2.84685245825, 7860.41939243920),
    (0.00000924799, 5.45292234084, 11506.76976979360),
    (0.00000542444, 4.56409149777, 3930.20969621960),
    (0.00000472110, 3.66100022149, 5884.92684658320),
    (0.00000328780, 5.89983646482, 5223.69391980220),
    (0.00000345983, 0.96368617687, 5507.55323866740),
    (0.00000306784, 0.29867139512, 5573.14280143310),
    (0.00000174844, 3.01193636534, 18849.22754997420),
    (0.00000243189, 4.27349536153, 11790.62908865880),
    (0.00000211829, 5.84714540314, 1577.34354244780),
    (0.00000185752, 5.02194447178, 10977.07880469900),
    (0.00000109835, 5.05510636285, 5486.77784317500),
])
_R1 = np.array([
    (0.00103018608, 1.10748969588, 6283.07584999140),
    (0.00001721238, 1.06442301418, 12566.15169998280),
    (0.00000702215, 3.14159265359, 0.0),
])
_R2 = np.array([
    (0.00004359385, 5.78455133738, 6283.07584999140),
])

# Interpolation nodes: every 12 h of TT from J2000.0 (2000-01-01 12:00 TT).
_NODE_STEP_NS = 43_200 * 10**9
_NODE_STEP_MILLENNIA = 0.5 / 365250.0
# The fine grid for the final linear interpolation: every 10 min of TT from J2000.0.
_SUB_STEP_NS = 600 * 10**9
# J2000.0 = 2000-01-01 12:00 TT, as a UTC datetime64 count of ns (TT = UTC + 69.184 s).
_J2000_TT_AS_UTC_NS = np.int64(
    np.datetime64("2000-01-01T12:00:00", "ns").view(np.int64) - round(TT_MINUS_UTC_S * 1e9))

# The series is used inside this span (UTC); outside it the truncation was not checked.
_VALID_FROM = np.datetime64("1900-01-01", "ns")
_VALID_TO = np.datetime64("2100-01-01", "ns")


def _series(table: np.ndarray, tau: np.ndarray) -> np.ndarray:
    """Sum of A cos(B + C tau) over the rows of ``table`` (VSOP87 form, Meeus Eq. 32.1)."""
    a, b, c = table[:, 0:1], table[:, 1:2], table[:, 2:3]
    return (a * np.cos(b + c * tau[None, :])).sum(axis=0)


def _sun_vectors_of_date(tau: np.ndarray):
    """Geometric Sun at ``tau`` (Julian millennia of TT from J2000.0): unit vectors in MOD,
    TOD and TEME (each (M, 3)) and the distance in km (M,).  Meeus ch. 22, 25, 26."""
    L = _series(_L0, tau) + _series(_L1, tau) * tau + _series(_L2, tau) * tau**2
    B = _series(_B0, tau)
    R = _series(_R0, tau) + _series(_R1, tau) * tau + _series(_R2, tau) * tau**2

    T = 10.0 * tau  # Julian centuries
    lam = L + np.pi
    beta = -B
    # FK5 correction, Meeus Eq. 25.9: VSOP87's dynamical equinox to the FK5 one.
    lam_p = lam - (1.397 * T + 0.00031 * T**2) * DEG
    beta = beta + 0.03916 * _ARCSEC * (np.cos(lam_p) - np.sin(lam_p))
    lam = lam - 0.09033 * _ARCSEC

    # Mean obliquity, IAU 1980 (Meeus Eq. 22.2); nutation, leading terms (Meeus ch. 22).
    eps0 = (84381.448 - 46.8150 * T - 0.00059 * T**2 + 0.001813 * T**3) * _ARCSEC
    omega = (125.04452 - 1934.136261 * T + 0.0020708 * T**2 + T**3 / 450000.0) * DEG
    l_sun = (280.4665 + 36000.7698 * T) * DEG
    l_moon = (218.3165 + 481267.8813 * T) * DEG
    dpsi = (-17.20 * np.sin(omega) - 1.32 * np.sin(2 * l_sun)
            - 0.23 * np.sin(2 * l_moon) + 0.21 * np.sin(2 * omega)) * _ARCSEC
    deps = (9.20 * np.cos(omega) + 0.57 * np.cos(2 * l_sun)
            + 0.10 * np.cos(2 * l_moon) - 0.09 * np.cos(2 * omega)) * _ARCSEC
    eps = eps0 + deps

    def to_equator(lon, lat, obl):
        cb = np.cos(lat)
        x = cb * np.cos(lon)
        yl = cb * np.sin(lon)
        zl = np.sin(lat)
        return np.stack([x, yl * np.cos(obl) - zl * np.sin(obl),
                         yl * np.sin(obl) + zl * np.cos(obl)], axis=-1)

    u_mod = to_equator(lam, beta, eps0)
    u_tod = to_equator(lam + dpsi, beta, eps)
    # TEME's x axis lies at right ascension Eq_eq = dpsi cos(eps) in TOD, so RA drops by it.
    q = dpsi * np.cos(eps)
    cq, sq = np.cos(q), np.sin(q)
    u_teme = np.stack([cq * u_tod[:, 0] + sq * u_tod[:, 1],
                       -sq * u_tod[:, 0] + cq * u_tod[:, 1], u_tod[:, 2]], axis=-1)
    return {"mod": u_mod, "tod": u_tod, "teme": u_teme}, R * AU_KM


def _node_positions_km(k: np.ndarray, frame: str) -> np.ndarray:
    """The series at the nodes ``k`` (integers, 12 h of TT from J2000.0), km, (M, 3)."""
    tau = k.astype(np.float64) * _NODE_STEP_MILLENNIA
    units, r_km = _sun_vectors_of_date(tau)
    return units[frame] * r_km[:, None]


def _check_frame(frame) -> str:
    if not isinstance(frame, str) or frame.lower() not in FRAMES:
        raise ValueError(f"frame: expected one of {FRAMES}, got {frame!r}")
    return frame.lower()


def _tt_ns_since_j2000(t) -> tuple[np.ndarray, tuple]:
    """int64 nanoseconds of TT since J2000.0 for UTC times ``t``, flattened, and t's shape."""
    t = as_datetime64_utc(t, "t")
    i8 = t.ravel().view(np.int64)
    if i8.size == 0:
        return i8, t.shape
    lo, hi = i8.min(), i8.max()
    if lo < _VALID_FROM.view(np.int64) or hi >= _VALID_TO.view(np.int64):
        bad = np.int64(lo if lo < _VALID_FROM.view(np.int64) else hi).view("datetime64[ns]")
        raise ValueError(f"t: {bad} is outside 1900-2100, the span where the truncated "
                         "VSOP87 series of cbers_srp.sun was checked")
    return i8 - _J2000_TT_AS_UTC_NS, t.shape


def _cubic_km(ns: np.ndarray, frame: str) -> np.ndarray:
    """The series at 12 h nodes, interpolated to ``ns`` (int64 ns of TT from J2000.0) by the
    4-point Lagrange cubic (Meeus 1998, Eq. 3.3 generalised), km, (M, 3)."""
    k = np.floor_divide(ns, _NODE_STEP_NS)
    s = ((ns - k * _NODE_STEP_NS) / _NODE_STEP_NS)[:, None]  # in [0, 1)
    kmin, kmax = int(k.min()), int(k.max())
    if kmax - kmin + 4 <= 4 * k.size + 64:
        # Dense times: every node of the span once.
        p = _node_positions_km(np.arange(kmin - 1, kmax + 3, dtype=np.int64), frame)
        j = k - kmin
        pm, p0, p1, p2 = p[j], p[j + 1], p[j + 2], p[j + 3]
    else:
        # Sparse times over a long span: only the four nodes around each interval asked for.
        ku, j = np.unique(k, return_inverse=True)
        p = _node_positions_km((ku[:, None] + np.arange(-1, 3)).ravel(), frame)
        p = p.reshape(-1, 4, 3)[j.ravel()]
        pm, p0, p1, p2 = p[:, 0], p[:, 1], p[:, 2], p[:, 3]
    c1 = -pm / 3.0 - p0 / 2.0 + p1 - p2 / 6.0
    c2 = (pm + p1) / 2.0 - p0
    c3 = (p2 - pm) / 6.0 + (p0 - p1) / 2.0
    return p0 + s * (c1 + s * (c2 + s * c3))


def sun_position_km(t, frame: str = "teme") -> np.ndarray:
    """Geometric geocentric position of the Sun, km.

    ``t``: UTC times (``numpy.datetime64``, ISO strings or aware ``datetime``), scalar or
    array.  Returns shape ``t.shape + (3,)``, so ``(N, 3)`` for 1-D ``t``; a scalar gives
    ``(1, 3)``, with the same numbers as a length-1 array.  (The result may be a transposed
    view, not C-contiguous: that is what makes it cheap.)
    ``frame``: ``"teme"`` (true equator, mean equinox of date: SGP4's output frame; the
    default), ``"tod"`` (true equator and equinox of date) or ``"mod"`` (mean equator and
    equinox of date, the frame of Vallado 2013 Algorithm 29 and Meeus Example 26.a).

    VSOP87D truncated + FK5 correction + IAU 1980 nutation (Meeus 1998, Eq. 25.9, 22.2,
    ch. 22 and 26), geometric (no aberration).  The series is evaluated at 12 h nodes of TT,
    interpolated by a cubic to a fixed 10 min grid (error < 0.05 km) and linearly from that
    grid to each epoch (error < 0.3 km, 2e-9 rad); both grids are counted from J2000.0, so
    the numbers for an epoch do not depend on the other epochs asked for (chunking gives the
    same bits).  Accuracy against JPL DE421, 1950-2050: see the module docstring.
    ``ValueError`` for times that are not UTC datetimes, NaT, or outside 1900-2100.
    """
    frame = _check_frame(frame)
    ns, shape = _tt_ns_since_j2000(t)
    if ns.size == 0:  # no times, no positions (CONTRIBUTING.md, "Empty input")
        return np.empty(shape + (3,))
    grid = SunGrid._covering_ns(ns, frame, always=True)
    return grid._at_ns(ns, sorted_=False).T.reshape(shape + (3,))


class SunGrid:
    """The Sun on this module's fixed 10 min grid, for one span of times: what
    :func:`sun_position_km` interpolates, built once so that a long run evaluated in chunks
    (:mod:`cbers_srp.geometry`) does not build it per chunk.  The grid points are absolute
    (counted from J2000.0), so :meth:`position_km` gives the same bits as
    :func:`sun_position_km` for every epoch it covers.

    ``SunGrid.covering(t_utc, frame)`` returns the grid for the sorted UTC times ``t_utc``
    (checked: 1900-2100), or None when the times are sparse (fewer than one per two grid
    steps): then :func:`sun_position_km` per chunk is cheaper.  Only the ends of ``t_utc``
    and its length matter: ``covering(ends, n_times=n)`` gives the same grid from the first
    and last of ``n`` times.
    """

    def __init__(self, k0: int, xp: np.ndarray, fp: np.ndarray, frame: str):
        self.k0, self.xp, self.fp, self.frame = k0, xp, fp, frame
        # Consecutive grid points (the usual case): the interval of a time is found by
        # subtraction, and each interval's slope is kept (np.interp's own formula).
        self.slopes = (np.diff(fp, axis=1) if xp.size > 1 and xp[-1] - xp[0] == xp.size - 1
                       else None)

    @classmethod
    def covering(cls, t_utc, frame: str = "teme", n_times: int | None = None) -> SunGrid | None:
        frame = _check_frame(frame)
        t = as_datetime64_utc(t_utc, "t").ravel()
        if t.size == 0:
            return None
        ns, _ = _tt_ns_since_j2000(t[[0, -1]])  # sorted: the ends check the span
        return cls._covering_ns(ns, frame, n_times=t.size if n_times is None else int(n_times))

    @classmethod
    def _covering_ns(cls, ns, frame, always=False, n_times=None):
        ks = np.floor_divide(ns, _SUB_STEP_NS)
        k0, k1 = int(ks.min()), int(ks.max()) + 1
        n = ks.size if n_times is None else n_times
        if k1 - k0 + 1 <= 2 * n + 64:
            sub = np.arange(k0, k1 + 1, dtype=np.int64)
        elif always:
            sub = np.unique(np.concatenate([ks, ks + 1]))
        else:
            return None
        xp, fp = _grid_km(sub, frame)
        return cls(k0, xp, fp, frame)

    def position_km(self, t_utc) -> np.ndarray:
        """The Sun at sorted UTC times ``t_utc`` (1-D datetime64[ns], inside the grid's span), km,
        ``(N, 3)``: a transposed view of a ``(3, N)`` array, each component contiguous."""
        t = np.asarray(t_utc, dtype="datetime64[ns]").ravel()
        return self._at_ns(t.view(np.int64) - _J2000_TT_AS_UTC_NS).T

    def _at_ns(self, ns, sorted_=True):
        ks, rem = np.divmod(ns, _SUB_STEP_NS)
        # Sorted times (a run's axis): the ends bound the span.  sun_position_km builds a
        # grid holding every point it asks for and skips the test.
        if sorted_ and ks.size and (ks[0] < self.xp[0] or ks[-1] + 1 > self.xp[-1]):
            raise ValueError("t_utc: outside the span this SunGrid was built for")
        if self.slopes is None:
            return _on_grid(ks, rem, self.xp, self.fp)
        return _on_consecutive_grid(ks, rem, int(self.xp[0]), self.fp, self.slopes)


def _grid_km(sub: np.ndarray, frame: str):
    """The Sun at the fine grid points ``sub`` (integers, 10 min of TT from J2000.0):
    ``(xp, fp)`` with ``xp`` the points as floats and ``fp`` the positions, km, (3, M), each
    component contiguous.  The points are absolute, so a grid for a whole span and one for
    a chunk of it agree where they overlap, bit for bit."""
    return sub.astype(np.float64), np.ascontiguousarray(_cubic_km(sub * _SUB_STEP_NS, frame).T)


def _on_consecutive_grid(ks, rem, k0: int, fp, slopes) -> np.ndarray:
    """:func:`_on_grid` where the grid points are k0, k0 + 1, ...: ``np.interp``'s
    ``slope (x - x_j) + f_j`` (its slope (f_j+1 - f_j) / (x_j+1 - x_j) with a denominator of
    exactly 1), the interval j = ks - k0 by subtraction rather than a search: the same bits."""
    x = rem.astype(np.float64)
    x /= _SUB_STEP_NS
    x += ks
    x -= ks                                   # x - x_j, exactly as np.interp forms it
    j = ks - k0
    out = np.empty((3, ks.size))
    for c in range(3):
        np.multiply(slopes[c].take(j), x, out=out[c])
        out[c] += fp[c].take(j)
    return out


def _on_grid(ks: np.ndarray, rem: np.ndarray, xp: np.ndarray, fp: np.ndarray) -> np.ndarray:
    """Linear interpolation on a fine grid ``(xp, fp)`` from :func:`_grid_km` that holds the
    points ``ks`` and ``ks + 1`` (``ks, rem = divmod(ns, 10 min)``), km, (3, N)."""
    # Position in grid steps, integer part exact: x lies in [ks, ks + 1], both grid points.
    x = rem.astype(np.float64)
    x /= _SUB_STEP_NS
    x += ks
    out = np.empty((3, ks.size))
    for c in range(3):
        out[c] = np.interp(x, xp, fp[c])
    return out


def sun_distance_km(t) -> np.ndarray:
    """Geocentric distance of the Sun, km, shape ``t.shape`` (scalar gives (1,))."""
    return np.linalg.norm(sun_position_km(t, "mod"), axis=-1)


def sun_direction(t, frame: str = "teme") -> np.ndarray:
    """Unit vector from Earth's centre toward the Sun, ``t.shape + (3,)``; see
    ``sun_position_km`` for ``frame``."""
    r = sun_position_km(t, frame)
    return r / np.linalg.norm(r, axis=-1, keepdims=True)

