"""Earth's shadow: the fraction of the Sun's disc seen from the satellite, and eclipse times.

Models (positions geocentric, km, both in one frame, e.g. TEME):

- ``"conical"``: Montenbruck & Gill (2000), Sec. 3.4.2, Eq. 3.85-3.87.  From the satellite,
  the Sun's disc has apparent radius a = asin(R_sun / |r_sun - r|), Earth's disc
  b = asin(R_earth / |r|), and their centres are c apart.  Full sun when c >= a + b, umbra when
  c <= b - a, and in between the visible fraction is 1 - A / (pi a^2), with A the area where
  two flat discs overlap (Eq. 3.87).  Spherical Earth of radius 6378.137 km (WGS84
  equatorial), Sun of radius 696000 km, as the issue fixes; no atmosphere.
- ``"cylindrical"``: the 0/1 cylinder of radius R_earth behind Earth, along the Sun line
  (Vallado 2013, Algorithm 34 "SHADOW" with the cylindrical option; Montenbruck & Gill 2000,
  Sec. 3.4.2, Eq. 3.83).

``eclipse_intervals`` turns a sampled fraction into a table of entries and exits.  Given
the positions too, it refines each crossing on the smooth shadow functions c - (a + b) and
c - (b - a) (or rho - R_earth for the cylinder) with a 4-point cubic through the grid samples
around the crossing, which on a 10 s grid places contacts to better than 1 ms
(tests/test_shadow.py compares against a brute-force 0.01 s grid).
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from ._validate import broadcast_vectors, real_array, vectors3
from .constants import EARTH_RADIUS_KM, SUN_RADIUS_KM
from .timeutil import as_datetime64_utc

__all__ = ["shadow_fraction", "fraction_from_terms", "contact_margins", "eclipse_intervals", "MODELS"]

MODELS = ("conical", "cylindrical")

def _as_vectors(x, name: str) -> np.ndarray:
    return vectors3(x, name, unit="km")


def _check_model(model) -> str:
    if not isinstance(model, str) or model not in MODELS:
        raise ValueError(f"model: expected one of {MODELS}, got {model!r}")
    return model


def _visible_fraction(a, b, c):
    """Visible fraction of a disc of radius ``a`` whose centre is ``c`` from that of an
    occulting disc of radius ``b`` (angles, rad, flat-disc geometry): Montenbruck & Gill
    (2000), Eq. 3.85-3.87, including the annular case c < a - b (1 - b^2/a^2)."""
    a, b, c = np.broadcast_arrays(*(np.asarray(v, dtype=np.float64) for v in (a, b, c)))
    nu = np.ones(a.shape)
    nu[c <= b - a] = 0.0
    annular = (c < a - b) & ~(c <= b - a)
    nu[annular] = 1.0 - (b[annular] / a[annular]) ** 2
    part = (c < a + b) & (c > np.abs(a - b))
    if part.any():
        ap, bp, cp = a[part], b[part], c[part]
        x = (cp * cp + ap * ap - bp * bp) / (2.0 * cp)
        y = np.sqrt(np.maximum(ap * ap - x * x, 0.0))
        area = (ap * ap * np.arccos(np.clip(x / ap, -1.0, 1.0))
                + bp * bp * np.arccos(np.clip((cp - x) / bp, -1.0, 1.0)) - cp * y)
        # Near a contact the overlap is a difference of nearly equal terms, which rounding
        # can leave a hair below 0 or above the disc's area: a fraction of 1 + 2.6e-10 seen
        # at a GEO's penumbra entry (INTELSAT 901, 2020-02-22).
        nu[part] = 1.0 - np.clip(area / (np.pi * ap * ap), 0.0, 1.0)
    return nu


def _abc(r, r_sun):
    """Apparent radii of the Sun (a) and Earth (b) and their separation (c), rad, seen from
    ``r`` (Montenbruck & Gill 2000, Eq. 3.85-3.86).  Written out by component: a run's
    penumbra is a few points per chunk, where np.cross and np.linalg.norm would cost more in
    calls than in arithmetic."""
    x, y, z = r[..., 0], r[..., 1], r[..., 2]
    dx, dy, dz = r_sun[..., 0] - x, r_sun[..., 1] - y, r_sun[..., 2] - z
    a = np.arcsin(SUN_RADIUS_KM / np.sqrt(dx * dx + dy * dy + dz * dz))
    b = np.arcsin(EARTH_RADIUS_KM / np.sqrt(x * x + y * y + z * z))
    # c between -r and d: atan2(|r x d|, -r . d), accurate near 0 and pi where acos is not.
    cx, cy, cz = y * dz - z * dy, z * dx - x * dz, x * dy - y * dx
    c = np.arctan2(np.sqrt(cx * cx + cy * cy + cz * cz), -(x * dx + y * dy + z * dz))
    return a, b, c


def shadow_fraction(r_sat_km, r_sun_km, model: str = "conical") -> np.ndarray:
    """Fraction of the Sun's disc seen from the satellite: 1 full sun, 0 umbra.

    ``r_sat_km``: satellite position, geocentric, km, ``(..., 3)``; ``r_sun_km``: the Sun's
    geocentric position in the same frame, km, ``(..., 3)`` or ``(3,)`` (broadcast).
    ``model``: ``"conical"`` (Montenbruck & Gill 2000, Sec. 3.4.2, Eq. 3.85-3.87: umbra and
    penumbra, with the disc-overlap area in penumbra) or ``"cylindrical"`` (0 inside the
    cylinder of radius R_earth behind Earth, else 1; Vallado 2013, Algorithm 34).
    Returns the broadcast shape without the last axis, float64.

    Lit and umbra points are told apart by the exact tangent cones (a few multiplications per
    point); the disc-overlap area is computed only for the few points in penumbra.  ``ValueError`` for an
    unknown model,
    non-finite positions, a wrong shape, or a satellite inside the Earth.
    """
    model = _check_model(model)
    r, s = broadcast_vectors(_as_vectors(r_sat_km, "r_sat_km"), "r_sat_km",
                             _as_vectors(r_sun_km, "r_sun_km"), "r_sun_km")
    shape = r.shape
    if r.size == 0:  # nothing in, nothing out: fraction_from_terms's min() needs an element
        return np.ones(shape[:-1])
    r = r.reshape(-1, 3)
    s = s.reshape(-1, 3)

    r2 = np.einsum("ij,ij->i", r, r)
    s_norm = np.sqrt(np.einsum("ij,ij->i", s, s))
    out = fraction_from_terms(r, s, r2, np.einsum("ij,ij->i", r, s), s_norm, model)
    return out.reshape(shape[:-1])


def fraction_from_terms(r, s, r2, r_dot_s, s_norm, model, out=None):
    """The body of :func:`shadow_fraction` for ``(N, 3)`` positions ``r`` (satellite) and
    ``s`` (Sun) given |r|^2, r . s and |s| (N,) (the geometry step,
    :mod:`cbers_srp.geometry`, has them in component form): the same numbers as
    :func:`shadow_fraction`.  The positions are not checked for shape or finiteness; a
    satellite inside the Earth and a Sun too near are refused.  Returns a float64 array
    (N,): ``out`` if given, else new."""
    if r2.min() <= EARTH_RADIUS_KM ** 2:
        i = int(np.argmin(r2))
        raise ValueError(f"r_sat_km: element {i} is {np.sqrt(r2[i]):.3f} km from Earth's "
                         f"centre, inside the Earth (R = {EARTH_RADIUS_KM} km)")
    if s_norm.min() <= SUN_RADIUS_KM + EARTH_RADIUS_KM:
        raise ValueError("r_sun_km: the Sun must be farther than its radius from Earth "
                         "(expected a geocentric position in km)")
    # Depth behind Earth along the anti-Sun line, and squared distance from the Sun line.
    depth = r_dot_s / s_norm
    np.negative(depth, out=depth)
    rho2 = depth * depth
    np.subtract(r2, rho2, out=rho2)

    if out is None:
        out = np.ones(r2.shape[0])
    else:
        out.fill(1.0)
    if model == "cylindrical":
        out[(depth > 0.0) & (rho2 < EARTH_RADIUS_KM ** 2)] = 0.0
        return out

    # Exact cones (Montenbruck & Gill 2000, Fig. 3.10): a point sees the two discs touch
    # (c = a + b) exactly on the cone tangent to both spheres between them, vertex x_p in
    # front of Earth, half-angle asin(k_p); and c = b - a on the cone tangent outside, vertex
    # x_u behind Earth.  Those tests are cheap; the disc-overlap formula runs only in between.
    # depth > 0: on the day side only satellites below 0.1 km altitude could see a partial
    # Sun, so the cone is tested on the night side only.
    night = np.flatnonzero(depth > 0.0)
    k_p = (SUN_RADIUS_KM + EARTH_RADIUS_KM) / s_norm[night]
    dn = depth[night]
    lim = (dn + EARTH_RADIUS_KM / k_p) * (k_p / np.sqrt(1.0 - k_p * k_p))
    pen = night[rho2[night] < lim * lim]
    if pen.size:
        k_u = (SUN_RADIUS_KM - EARTH_RADIUS_KM) / s_norm[pen]
        lim_u = (EARTH_RADIUS_KM / k_u - depth[pen]) * (k_u / np.sqrt(1.0 - k_u * k_u))
        umb = (lim_u > 0.0) & (rho2[pen] < lim_u * lim_u)
        out[pen[umb]] = 0.0
        part = pen[~umb]
        if part.size:
            a, b, c = _abc(r[part], s[part])
            out[part] = _visible_fraction(a, b, c)
    return out


def contact_margins(r, s, model: str):
    """Smooth functions of the geometry whose zeros are the contacts: (penumbra, umbra),
    positive in full sunlight; rad for the cone (c - (a + b), c - (b - a); Montenbruck &
    Gill 2000, Eq. 3.85-3.86), km for the cylinder (rho - R).  ``r``: the satellite,
    ``s``: the Sun, TEME km, ``(N, 3)`` each (checked by the caller)."""
    if model == "cylindrical":
        sn = np.linalg.norm(s, axis=-1)
        depth = -np.einsum("...i,...i", r, s) / sn
        rho = np.sqrt(np.maximum(np.einsum("...i,...i", r, r) - depth ** 2, 0.0))
        g = np.where(depth > 0.0, rho - EARTH_RADIUS_KM, np.abs(rho) + EARTH_RADIUS_KM)
        return g, g
    a, b, c = _abc(r, s)
    return c - (a + b), c - (b - a)


def _refine(ts, i, g_of):
    """Root of the shadow function between samples i and i+1 by the Lagrange cubic through
    4 samples around them (bisection on the cubic, 50 steps); linear if fewer than 4 samples
    exist or the cubic does not bracket.  ``ts`` float seconds; returns float seconds."""
    n = ts.size
    if i.size == 0:
        return np.empty(0)
    if n < 4:
        w = np.stack([i, i + 1], axis=1)
    else:
        start = np.clip(i - 1, 0, n - 4)
        w = start[:, None] + np.arange(4)
    tw = ts[w]
    gw = g_of(w)
    t0, t1 = ts[i], ts[i + 1]
    g0, g1 = g_of(i[:, None])[:, 0], g_of((i + 1)[:, None])[:, 0]
    lin = t0 + (t1 - t0) * g0 / (g0 - g1)

    def cubic(x):
        total = np.zeros_like(x)
        for m in range(tw.shape[1]):
            lm = np.ones_like(x)
            for q in range(tw.shape[1]):
                if q != m:
                    lm *= (x - tw[:, q]) / (tw[:, m] - tw[:, q])
            total += gw[:, m] * lm
        return total

    lo, hi = t0.copy(), t1.copy()
    flo = cubic(lo)
    ok = np.sign(flo) != np.sign(cubic(hi))
    for _ in range(50):
        mid = 0.5 * (lo + hi)
        fm = cubic(mid)
        left = np.sign(fm) == np.sign(flo)
        lo = np.where(left, mid, lo)
        flo = np.where(left, fm, flo)
        hi = np.where(left, hi, mid)
    return np.where(ok, 0.5 * (lo + hi), lin)


def eclipse_intervals(t, fraction, r_sat_km=None, r_sun_km=None,
                      model: str = "conical") -> pd.DataFrame:
    """Eclipses in a sampled shadow fraction: one row per eclipse.

    ``t``: increasing UTC times (N,); ``fraction``: ``shadow_fraction`` at those times (N,).
    Optional ``r_sat_km`` and ``r_sun_km`` (N, 3) (or (3,) for the Sun), the positions the
    fraction came from, with the same ``model``: then each crossing is refined on the smooth
    shadow functions (cubic through 4 samples; better than 1 ms on a 10 s grid).  Without
    them a crossing is put half-way between the samples on either side (accuracy half a step).

    Columns: ``penumbra_entry, umbra_entry, umbra_exit, penumbra_exit`` (datetime64[ns] UTC;
    for the cylinder, penumbra and umbra times coincide), ``umbra_s`` and ``shadow_s``
    (durations in s of the umbra and of the whole shadow, penumbra_entry to penumbra_exit).
    An eclipse already running at the first sample has NaT entries (and NaN durations); one
    still running at the last sample has NaT exits; an eclipse that never reaches the umbra
    has NaT umbra times and ``umbra_s`` = 0.  Umbra: fraction == 0; shadow: fraction < 1.
    """
    model = _check_model(model)
    t = as_datetime64_utc(t, "t").ravel()
    f = real_array(fraction, "fraction", "shadow fractions in [0, 1]").ravel()
    if f.shape != t.shape:
        raise ValueError(f"fraction: expected shape {t.shape} like t, got {f.shape}")
    if not np.isfinite(f).all() or (f < 0).any() or (f > 1).any():
        raise ValueError("fraction: expected finite values in [0, 1]")
    if t.size > 1 and (np.diff(t.view(np.int64)) <= 0).any():
        i = int(np.flatnonzero(np.diff(t.view(np.int64)) <= 0)[0])
        raise ValueError(f"t: times must be strictly increasing; element {i + 1} "
                         f"({t[i + 1]}) does not come after element {i} ({t[i]})")
    ts = (t - t[0]).view(np.int64) * 1e-9 if t.size else np.empty(0)

    g_of = _contact_functions(r_sat_km, r_sun_km, t.size, model)
    shadow = f < 1.0
    umbra = f <= 0.0

    def crossings(state, which):
        i = np.flatnonzero(state[:-1] != state[1:])
        if g_of is not None:
            x = _refine(ts, i, g_of[which])
        else:
            x = 0.5 * (ts[i] + ts[i + 1]) if i.size else np.empty(0)
        return i, x, state[i + 1]  # True: entry

    si, sx, s_entry = crossings(shadow, 0)
    ui, ux, u_entry = crossings(umbra, 1)

    # Eclipses as runs of shadow samples: [first index, last index].
    starts = list(si[s_entry] + 1)
    ends = list(si[~s_entry])
    start_t = list(sx[s_entry])
    end_t = list(sx[~s_entry])
    if t.size and shadow[0]:
        starts.insert(0, 0)
        start_t.insert(0, np.nan)
    if t.size and shadow[-1]:
        ends.append(t.size - 1)
        end_t.append(np.nan)
    ue, ux_, has_umbra = _umbra_of_each(np.asarray(starts, dtype=np.int64), ends, ui, ux,
                                        u_entry, umbra)

    return _eclipse_table(t, start_t, end_t, ue, ux_, has_umbra)


def _contact_functions(r_sat_km, r_sun_km, n, model):
    """(penumbra, umbra) shadow functions of sample indices for :func:`_refine`, from the
    positions (checked: both or neither, ``n`` of each), or None without them."""
    if (r_sat_km is None) != (r_sun_km is None):
        raise ValueError("r_sat_km, r_sun_km: give both positions or neither")
    if r_sat_km is None:
        return None
    r = _as_vectors(r_sat_km, "r_sat_km").reshape(-1, 3)
    s = _as_vectors(r_sun_km, "r_sun_km")
    s = np.broadcast_to(s, r.shape) if s.ndim == 1 else s.reshape(-1, 3)
    if r.shape[0] != n or s.shape[0] != n:
        raise ValueError(f"r_sat_km, r_sun_km: expected {n} positions like t")

    def g_factory(which):
        def g_of(idx):
            gp, gu = contact_margins(r[idx], s[idx], model)
            return gp if which == 0 else gu
        return g_of
    return g_factory(0), g_factory(1)


def _umbra_of_each(starts, ends, ui, ux, u_entry, umbra):
    """The umbra entry and exit (s, NaN where outside the span) of each eclipse, the
    eclipses being the runs of shadow samples ``starts[k]..ends[k]``, and whether it has
    an umbra at all."""
    n_ecl = starts.size
    ue = np.full(n_ecl, np.nan)
    ux_ = np.full(n_ecl, np.nan)
    has_umbra = np.zeros(n_ecl, dtype=bool)
    if n_ecl:
        k_ent = np.searchsorted(starts, ui[u_entry] + 1, side="right") - 1
        k_ext = np.searchsorted(starts, ui[~u_entry], side="right") - 1
        # At most one umbra per eclipse in any orbit; keep the first entry and last exit.
        for k, x in zip(k_ent[::-1], ux[u_entry][::-1], strict=True):
            ue[k] = x
        for k, x in zip(k_ext, ux[~u_entry], strict=True):
            ux_[k] = x
        has_umbra[k_ent] = True
        has_umbra[k_ext] = True
        for k in range(n_ecl):
            has_umbra[k] |= bool(umbra[starts[k]:ends[k] + 1].any())
    return ue, ux_, has_umbra


def _eclipse_table(t, start_t, end_t, ue, ux_, has_umbra) -> pd.DataFrame:
    """The table of :func:`eclipse_intervals` from the crossings (s after ``t[0]``)."""
    def to_time(x):
        x = np.asarray(x, dtype=np.float64)
        out = np.full(x.shape, np.datetime64("NaT"), dtype="datetime64[ns]")
        ok = np.isfinite(x)
        if not ok.any():
            return out
        out[ok] = t[0] + np.round(x[ok] * 1e9).astype(np.int64).astype("timedelta64[ns]")
        return out

    start_t = np.asarray(start_t, dtype=np.float64)
    end_t = np.asarray(end_t, dtype=np.float64)
    # Umbra still running at a boundary: unknown duration; never reached: zero.
    umbra_s = np.where(~has_umbra, 0.0, ux_ - ue)
    return pd.DataFrame({
        "penumbra_entry": to_time(start_t),
        "umbra_entry": to_time(ue),
        "umbra_exit": to_time(ux_),
        "penumbra_exit": to_time(end_t),
        "umbra_s": umbra_s,
        "shadow_s": end_t - start_t,
    })
