"""Earth's rediffused radiation: sunlight reflected by the Earth (albedo) and the Earth's own
infrared emission, on the facets of a spacecraft (issue 7).

Model: Knocke, Ries & Tapley (1988), "Earth radiation pressure effects on satellites",
AIAA 88-4292 (the model of Orekit's ``KnockeRediffusedForceModel`` and of CNES PATRIUS's
``KnockeRiesModel``, whose coefficients are the ones below).  Each surface element of the
part of the Earth the satellite sees is a Lambertian source of exitance

* albedo (reflected sunlight, only where the element is sunlit):
  ``M_a = a(phi, t) S cos(theta_sun)``, theta_sun the Sun's zenith angle at the element;
* infrared (emitted, day and night): ``M_e = e(phi, t) S / 4``;

with S the solar irradiance at the Earth (``S0 (AU / |r_sun|)^2``), phi the element's
latitude, and the zonal models (P1, P2 the Legendre polynomials of sin phi)

    a = a0 + a1 P1(sin phi) + a2 P2(sin phi),  a1 = c0 + c1 cos w(JD - t0) + c2 sin w(JD - t0)
    e = e0 + e1 P1(sin phi) + e2 P2(sin phi),  e1 = k0 + k1 cos w(JD - t0) + k2 sin w(JD - t0)

a0 = 0.34, c0 = 0, c1 = 0.10, c2 = 0, a2 = 0.29; e0 = 0.68, k0 = 0, k1 = -0.07, k2 = 0,
e2 = -0.18; t0 = JD 2444960.5 (1981-12-22 0h, the northern winter solstice),
w = 2 pi / 365.25 d (Knocke et al. 1988, Table 1 and Eq. 2-3; the same numbers in Orekit
``KnockeRediffusedForceModel`` and PATRIUS ``KnockeRiesModel``).  With c1 > 0 the winter
hemisphere is the brighter one, with k1 < 0 the colder, as observed.

A Lambertian element of exitance M has radiance L = M / pi in every direction, so an element
that subtends the solid angle Omega at the satellite gives the irradiance ``(M / pi) Omega``
on a surface facing it (Knocke's ``M A cos(alpha) / (pi rho^2)``, since
``Omega = A cos(alpha) / rho^2``).  That light arrives from the element, and each facet feels
it through the flat-plate model of the direct SRP (:func:`cbers_srp.srp.plate_force_N`,
Markley & Crassidis 2014 Eq. 3.167) with the satellite-to-element direction as the light
direction and ``(M / pi) Omega / c`` as the pressure.

The grid ("rings").  The visible cap, seen from the satellite, is the disc of nadir angles
eta < eta0 = asin(R / r).  It is cut into a central cap and ``n_rings`` rings of equal width
in eta (edges ``eta0 k / (n_rings + 1)``), ring k cut into 6k segments in azimuth: Knocke's
layout (a cap and rings of 6 and 12 segments for n_rings = 2).  Each element is weighted by
its exact solid angle ``Omega = (2 pi / 6k) (cos eta_in - cos eta_out)`` and represented by
one direction: mid azimuth, and the nadir angle whose cosine is the element's mean cosine,
``cos eta_c = (cos eta_in + cos eta_out) / 2`` (its centroid in solid angle; the cap by the
nadir).  Cutting in eta rather than in the ground's central angle puts the elements where
the light comes from: the weight is exact and only the integrand (albedo, terminator, facet
cosines) is sampled.  Against the closed form for a uniform Earth the error is 0.07 % with
3 rings (37 elements) and falls as 1/n_rings^2 beyond (``tests/test_albedo.py``).  The ground point
of direction eta is at the central
angle ``lambda = asin((r / R) sin eta) - eta``; the Earth is a sphere of radius
``EARTH_RADIUS_KM`` and latitudes are geocentric (the zonal model has no more accuracy).

Frames: the element directions are built in the body axes of
:mod:`cbers_srp.attitude` (x_b along track, y_b = -orbit normal, z_b nadir), whose x_b and
y_b lie in the local horizontal plane, so the azimuth is measured from x_b toward y_b.
Positions are inertial (TEME for SGP4), km; forces N, torques N m, body axes.

Assumptions, listed for the book: the same optical coefficients for the infrared as for
sunlight (a simplification: in the infrared most spacecraft surfaces absorb more); no
self-shadowing between facets; the Sun's direction from an element is that from the Earth's
centre (0.004 deg at most).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from ._validate import finite_array
from .constants import AU_KM, C_M_S, EARTH_RADIUS_KM, SOLAR_CONSTANT_W_M2

__all__ = [
    "KnockeCoefficients",
    "KNOCKE_1988",
    "EarthRadiation",
    "earth_radiation_force_N",
    "albedo_emissivity",
    "ring_grid",
    "DEFAULT_N_RINGS",
    "KNOCKE_T0_JD",
    "KNOCKE_PERIOD_DAYS",
]

# Knocke et al. (1988): the epoch of the seasonal terms, 1981-12-22 0h UTC, and their period.
KNOCKE_T0_JD = 2444960.5
KNOCKE_PERIOD_DAYS = 365.25

# Three rings (37 elements): over a CBERS-4A orbit the force and torque stay within 0.8 % of
# the peak of the converged (80-ring) values and the mean |torque| within 0.2 %
# (tests/test_albedo.py::test_rings_converge_on_cbers4a_with_knocke_coefficients).
DEFAULT_N_RINGS = 3

_EPOCH_CHUNK = 512  # epochs per chunk: the (37, chunk) temporaries (150 kB each) stay in cache


class KnockeCoefficients(NamedTuple):
    """The coefficients of the zonal albedo and emissivity models (module docstring)."""

    a0: float = 0.34
    c0: float = 0.0
    c1: float = 0.10
    c2: float = 0.0
    a2: float = 0.29
    e0: float = 0.68
    k0: float = 0.0
    k1: float = -0.07
    k2: float = 0.0
    e2: float = -0.18


KNOCKE_1988 = KnockeCoefficients()
"""Knocke, Ries & Tapley (1988) Table 1 (as in Orekit and PATRIUS)."""


class EarthRadiation(NamedTuple):
    """Result of :func:`earth_radiation_force_N`; body axes, N and N m.

    ``force_N``, ``torque_Nm``: albedo + infrared, summed over facets, ``(N, 3)``;
    ``albedo_force_N`` .. ``ir_torque_Nm``: the reflected and the emitted parts, ``(N, 3)``;
    ``facet_force_N``, ``facet_torque_Nm``: per facet ``(N, K, 3)`` (None unless
    ``per_facet=True``).  A single epoch given as (3,) vectors drops the leading axis.
    """

    force_N: np.ndarray
    torque_Nm: np.ndarray
    albedo_force_N: np.ndarray
    albedo_torque_Nm: np.ndarray
    ir_force_N: np.ndarray
    ir_torque_Nm: np.ndarray
    facet_force_N: np.ndarray | None
    facet_torque_Nm: np.ndarray | None


_finite = finite_array  # the shared check (same messages, plus the value found)


def _check_n_rings(n_rings):
    if isinstance(n_rings, bool) or not isinstance(n_rings, (int, np.integer)) or n_rings < 0:
        raise ValueError(f"n_rings: expected an integer >= 0, got {n_rings!r}")
    return int(n_rings)


def ring_grid(n_rings: int = DEFAULT_N_RINGS):
    """The element layout of the visible cap, in units of the horizon's nadir angle eta0.

    Returns ``(eta_in, eta_out, psi, dpsi)``, each ``(J,)`` with ``J = 1 + 3 n (n + 1)``:
    the element's inner and outer nadir angle (fractions of eta0), the centre's azimuth
    (rad, from x_b toward y_b) and the segment's azimuth width (rad).  Element 0 is the
    central cap (inner edge 0).
    """
    n = _check_n_rings(n_rings)
    width = 1.0 / (n + 1)
    lo, hi, psi, dpsi = [0.0], [width], [0.0], [2.0 * np.pi]
    for k in range(1, n + 1):
        m = 6 * k
        d = 2.0 * np.pi / m
        for i in range(m):
            lo.append(k * width)
            hi.append((k + 1) * width)
            psi.append((i + 0.5) * d)
            dpsi.append(d)
    return tuple(np.array(x) for x in (lo, hi, psi, dpsi))


def _julian_days(t):
    from .timeutil import as_datetime64_utc, julian_date_utc

    whole, frac = julian_date_utc(as_datetime64_utc(t, "t").ravel())
    return (whole - KNOCKE_T0_JD) + frac  # days since t0, split kept for precision


def albedo_emissivity(sin_lat, t, coefficients: KnockeCoefficients = KNOCKE_1988):
    """Knocke's albedo a and emissivity e (dimensionless) at ``sin_lat`` (sine of the
    latitude, any shape with time on the leading axis) and UTC times ``t`` (N,).

    ``a = a0 + a1 P1 + a2 P2``, ``e = e0 + e1 P1 + e2 P2`` with P1 = sin(phi),
    P2 = (3 sin^2(phi) - 1) / 2 and the seasonal a1, e1 of the module docstring
    (Knocke et al. 1988 Eq. 2-3).  Returns ``(a, e)`` shaped like ``sin_lat``.
    """
    x = _finite(sin_lat, "sin_lat")
    if np.any(np.abs(x) > 1.0 + 1e-12):
        raise ValueError("sin_lat: must lie in [-1, 1]")
    c = KnockeCoefficients(*coefficients)
    days = _julian_days(t)
    w = 2.0 * np.pi / KNOCKE_PERIOD_DAYS * days
    cw, sw = np.cos(w), np.sin(w)
    a1 = c.c0 + c.c1 * cw + c.c2 * sw
    e1 = c.k0 + c.k1 * cw + c.k2 * sw
    if x.ndim == 0:
        if days.size != 1:
            raise ValueError("t: one time for a scalar sin_lat")
        a1, e1 = float(a1[0]), float(e1[0])
    else:
        if days.size not in (1, x.shape[0]):
            raise ValueError(f"t: {days.size} times for {x.shape[0]} rows of sin_lat")
        shape = (-1,) + (1,) * (x.ndim - 1)
        a1, e1 = a1.reshape(shape), e1.reshape(shape)
    p2 = 1.5 * x * x - 0.5
    return c.a0 + a1 * x + c.a2 * p2, c.e0 + e1 * x + c.e2 * p2


def earth_radiation_force_N(r_sat_km, r_sun_km, t, spacecraft, body_frame, array_angle_rad=None,
                            n_rings: int = DEFAULT_N_RINGS, per_facet: bool = False,
                            coefficients: KnockeCoefficients = KNOCKE_1988,
                            solar_constant_W_m2: float = SOLAR_CONSTANT_W_M2,
                            earth_radius_km: float = EARTH_RADIUS_KM,
                            chunk_size: int = _EPOCH_CHUNK) -> EarthRadiation:
    """Force and torque of the Earth's albedo and infrared on every facet, body axes.

    Knocke et al. (1988) rediffused radiation, integrated over the visible cap in a central
    cap and ``n_rings`` rings (module docstring); each element lights the facets through the
    flat-plate model of :func:`cbers_srp.srp.plate_force_N` (Markley & Crassidis 2014
    Eq. 3.167), and the torque is ``r_cp x F`` (Eq. 3.168).

    Parameters
    ----------
    r_sat_km : satellite position, inertial (TEME for SGP4), km, ``(N, 3)`` or (3,)
    r_sun_km : the Sun's position, same frame, km (``sun.sun_position_km``)
    t : UTC times (N,) (numpy.datetime64 or ISO strings): the seasonal terms
    spacecraft : :class:`cbers_srp.spacecraft.Spacecraft` (facet areas, normals, r_cp, Cs, Cd)
    body_frame : rotation matrices inertial -> body ``(N, 3, 3)``, rows the body axes
        (:func:`cbers_srp.attitude.nadir_frame`); the azimuth of the rings is counted from
        its first row, which must be horizontal (perpendicular to r) as it is there
    array_angle_rad : the array angle (N,), or None for ideal single-axis Sun tracking
        (:func:`cbers_srp.attitude.array_angle_rad` of the Sun in body axes)
    n_rings : rings around the central cap (>= 0); 1 + 3 n (n + 1) elements
    per_facet : also return the force and torque on each facet ``(N, K, 3)``
    coefficients : :class:`KnockeCoefficients` (default Knocke 1988); uniform Earths for
        tests set the latitude and season terms to zero
    solar_constant_W_m2 : S0 at 1 AU (1361, Kopp & Lean 2011)
    earth_radius_km : radius of the spherical Earth (WGS84 equatorial by default)
    chunk_size : epochs per chunk (bounds the memory; the result does not depend on it)

    Returns
    -------
    :class:`EarthRadiation`
    """
    from .spacecraft import Spacecraft

    if not isinstance(spacecraft, Spacecraft):
        raise ValueError(f"spacecraft: expected a cbers_srp.spacecraft.Spacecraft, got "
                         f"{type(spacecraft).__name__}")
    if isinstance(chunk_size, bool) or not isinstance(chunk_size, (int, np.integer)) or chunk_size < 1:
        raise ValueError(f"chunk_size: expected a positive integer, got {chunk_size!r}")
    r, rs, a, days, single = _checked_states(r_sat_km, r_sun_km, t, body_frame)
    n = r.shape[0]
    re = float(_finite(earth_radius_km, "earth_radius_km"))
    s0 = float(_finite(solar_constant_W_m2, "solar_constant_W_m2"))
    if re <= 0 or s0 <= 0:
        raise ValueError("earth_radius_km, solar_constant_W_m2: must be positive")
    rn = np.sqrt(np.einsum("ij,ij->i", r, r))
    if np.any(rn <= re):
        raise ValueError(f"r_sat_km: the satellite must be above the Earth's surface "
                         f"(|r| > {re} km), found |r| = {float(rn[rn <= re][0]):g} km")
    # The first body axis must be horizontal for the ring azimuths to be on the ground.
    if np.any(np.abs(np.einsum("ij,ij->i", a[:, 0], r)) > 1e-6 * rn):
        raise ValueError("body_frame: its first row (x_b) must be perpendicular to r_sat_km "
                         "(a nadir-pointing frame, attitude.nadir_frame)")
    alpha = _array_angles(array_angle_rad, spacecraft, r, rs, a)
    grid = ring_grid(n_rings)  # checks n_rings
    coef = KnockeCoefficients(*coefficients)
    out = {key: np.empty((n, 3)) for key in ("fa", "ta", "fi", "ti")}
    k_facets = spacecraft.area_m2.size
    ff = np.empty((n, k_facets, 3) if per_facet else (0, k_facets, 3))
    ft = np.empty_like(ff)
    for i0 in range(0, n, chunk_size):
        sl = slice(i0, min(i0 + chunk_size, n))
        parts = _chunk(r[sl], rs[sl], a[sl], rn[sl], days[sl], alpha[sl], spacecraft, grid,
                       coef, s0, re)
        for key, (f, tq) in zip((("fa", "ta"), ("fi", "ti")), parts, strict=True):
            out[key[0]][sl] = np.add.reduce(f, axis=0).T               # facet after facet
            out[key[1]][sl] = np.add.reduce(tq, axis=0).T
        if per_facet:
            ff[sl] = (parts[0][0] + parts[1][0]).transpose(2, 0, 1)
            ft[sl] = (parts[0][1] + parts[1][1]).transpose(2, 0, 1)
    res = [out["fa"] + out["fi"], out["ta"] + out["ti"], out["fa"], out["ta"], out["fi"], out["ti"]]
    res += [ff, ft] if per_facet else []
    if single:
        res = [x[0] for x in res]
    return EarthRadiation(*res, *([] if per_facet else [None, None]))


def _checked_states(r_sat_km, r_sun_km, t, body_frame):
    """Positions (N, 3), Sun (N, 3), frames (N, 3, 3), Knocke days (N,), and whether one
    epoch was given as (3,) vectors."""
    r = _finite(r_sat_km, "r_sat_km")
    single = r.ndim == 1
    r = np.atleast_2d(r)
    if r.ndim != 2 or r.shape[1] != 3:
        raise ValueError(f"r_sat_km: expected shape (N, 3) or (3,), got {np.shape(r_sat_km)}")
    n = r.shape[0]
    rs = np.atleast_2d(_finite(r_sun_km, "r_sun_km"))
    if rs.shape not in ((n, 3), (1, 3)):
        raise ValueError(f"r_sun_km: expected shape ({n}, 3) or (3,), got {np.shape(r_sun_km)}")
    a = _finite(body_frame, "body_frame")
    if a.shape == (3, 3):
        a = a[None]
    if a.shape != (n, 3, 3):
        raise ValueError(f"body_frame: expected shape ({n}, 3, 3), got {a.shape}")
    days = _julian_days(t)
    if days.size not in (1, n):
        raise ValueError(f"t: {days.size} times for {n} positions")
    return r, np.broadcast_to(rs, (n, 3)), a, np.broadcast_to(days, (n,)), single


def _array_angles(array_angle_rad, spacecraft, r, rs, a):
    """The given array angles (N,), or ideal single-axis tracking of the Sun."""
    from .attitude import array_angle_rad as tracking_angle

    n = r.shape[0]
    if array_angle_rad is not None:
        return np.broadcast_to(_finite(array_angle_rad, "array_angle_rad"), (n,))
    sun_dir = rs - r
    sun_dir /= np.linalg.norm(sun_dir, axis=1, keepdims=True)
    sun_body = np.einsum("nij,nj->ni", a, sun_dir)
    return np.atleast_1d(tracking_angle(sun_body, spacecraft.array_axis,
                                        spacecraft.array_zero_normal))


def _rings(grid):
    """The ring structure of a grid (:func:`ring_grid`): the edges (fractions of eta0,
    increasing, from 0), each element's ring, whether it is the cap, cos and sin of its
    azimuth and its azimuth width."""
    eta_in, eta_out, psi, dpsi = grid
    edges = np.unique(np.concatenate([eta_in, eta_out]))
    ring = np.searchsorted(edges, eta_in)
    return edges, ring, eta_in == 0.0, np.cos(psi), np.sin(psi), dpsi


def _ring_geometry(rnc, edges, re):
    """Per ring (R, T): the element's solid angle over its azimuth width, the cosine and
    sine of its nadir angle eta (the solid-angle centroid; the cap by the nadir), and the
    cosine and sine of the central angle lambda = asin((r / R) sin eta) - eta of its ground
    point, without trigonometry past the edges' cosines."""
    eta0 = np.arcsin(re / rnc)                                        # (T,)
    c_edge = np.cos(edges[:, None] * eta0)                            # (R + 1, T)
    c_in, c_out = c_edge[:-1], c_edge[1:]
    dcos = c_in - c_out
    ce = 0.5 * (c_in + c_out)
    ce[0] = 1.0                                                       # the cap: the nadir
    se = np.sqrt(np.maximum(1.0 - ce * ce, 0.0))
    q = np.minimum(se * (rnc / re), 1.0)                              # sin(lambda + eta)
    cq = np.sqrt(1.0 - q * q)
    return dcos, ce, se, cq * ce + q * se, q * ce - cq * se


def _dot_rows(a, b, buf):
    """sum_j a[j] b[j] for (J, T) arrays, T >= 2, row after row for every epoch (T,):
    the same bits for an epoch whatever the batch it comes in (einsum's vector loops may
    fuse a multiply-add where its scalar tail does not).  ``buf``: (J, T) scratch."""
    np.multiply(a, b, out=buf)
    return np.add.reduce(buf, axis=0)


def _dot3(a, b):
    """Row-wise a . b of (T, 3) arrays, left to right."""
    return a[:, 0] * b[:, 0] + a[:, 1] * b[:, 1] + a[:, 2] * b[:, 2]


def _chunk(rc, rsc, ac, rnc, days, alpha, spacecraft, grid, coef, s0, re):
    """((albedo force, torque), (infrared force, torque)) per facet, (K, 3, T) each, for one
    chunk of epochs (the module docstring's grid and model).  Arrays are (J, T), epochs on
    the contiguous axis, and every sum over elements runs in element order.  One epoch is
    computed twice (T >= 2: a sum over the rows of a (J, 1) array would run pairwise)."""
    if rc.shape[0] == 1:
        twice = (np.repeat(x, 2, axis=0) for x in (rc, rsc, ac, rnc, days, alpha))
        return tuple((f[..., :1], tq[..., :1])
                     for f, tq in _chunk(*twice, spacecraft, grid, coef, s0, re))
    s, pressures = _elements(rc, rsc, ac, rnc, days, grid, coef, s0, re)
    normals = spacecraft.facet_normals(alpha)                          # (T, K, 3)
    t, n_facets = rc.shape[0], normals.shape[1]
    out = [(np.zeros((n_facets, 3, t)), np.zeros((n_facets, 3, t))) for _ in pressures]
    w, buf = np.empty_like(s[2]), np.empty_like(s[2])
    for kf in range(n_facets):
        lit = _lit(spacecraft, kf, normals[:, kf], s)
        if lit is None:
            continue
        axis = _axis(spacecraft, kf)
        for (force, torque), p in zip(out, pressures, strict=True):
            np.multiply(p, lit, out=w)                                 # w = p cos
            w_lit = _dot_rows(w, lit, buf)
            # A face whose normal is +-e_a is lit by s_a = +-cos itself: sum w s_a = +-sum w cos.
            sums = [(w_lit if axis[1] > 0 else -w_lit) if i == axis[0] else _dot_rows(w, s[i], buf)
                    for i in range(3)]
            _facet_force(spacecraft, kf, normals[:, kf], sums + [w_lit, np.add.reduce(w, axis=0)],
                         force[kf], torque[kf])
    return tuple(out)


def _axis(spacecraft, kf) -> tuple[int, float]:
    """(a, +-1) when facet ``kf`` is fixed with the normal +-e_a, else (-1, 0)."""
    n = spacecraft.normals[kf]
    if spacecraft.articulated[kf] or np.count_nonzero(n) != 1:
        return -1, 0.0
    a = int(np.flatnonzero(n)[0])
    return (a, float(n[a])) if abs(float(n[a])) == 1.0 else (-1, 0.0)


def _elements(rc, rsc, ac, rnc, days, grid, coef, s0, re):
    """Each element's light direction in body axes ``(sx, sy, sz)`` and its reflected and
    emitted pressures (M / pi) Omega / c, Pa: (J, T) arrays."""
    edges, ring, cap, cpsi, spsi, dpsi = _rings(grid)
    cpsi, spsi, dpsi = cpsi[:, None], spsi[:, None], dpsi[:, None]
    dcos, ce_r, se_r, cl_r, sl_r = _ring_geometry(rnc, edges, re)
    se = se_r[ring]
    # Light direction (satellite -> element) in body axes: nadir is +z_b, azimuth from x_b.
    s = (se * cpsi, se * spsi, ce_r[ring])
    del se
    # The ground point p = cos(lambda) r_hat + sin(lambda) (cos psi x_b + sin psi y_b):
    # only its cosine to the Sun and its z (the sine of its latitude) are needed.
    rhat = rc / rnc[:, None]
    sun_n = np.sqrt(_dot3(rsc, rsc))
    sun_hat = rsc / sun_n[:, None]
    xb, yb = ac[:, 0], ac[:, 1]
    cl, sl = cl_r[ring], sl_r[ring]

    def ground(ru, xu, yu, cl, sl):  # p . u from r_hat . u, x_b . u, y_b . u (T,)
        h = cpsi * xu
        h += spsi * yu
        h *= sl
        h += cl * ru
        return h

    cos_sun = ground(*(_dot3(e, sun_hat) for e in (rhat, xb, yb)), cl, sl)
    sin_lat = np.clip(ground(rhat[:, 2], xb[:, 2], yb[:, 2], cl, sl), -1.0, 1.0)
    del cl, sl
    irr = s0 * (AU_KM / sun_n) ** 2                                   # S at the Earth, W/m^2
    w = 2.0 * np.pi / KNOCKE_PERIOD_DAYS * days
    cw, sw = np.cos(w), np.sin(w)
    p2 = 1.5 * sin_lat * sin_lat - 0.5
    alb = coef.a0 + (coef.c0 + coef.c1 * cw + coef.c2 * sw) * sin_lat + coef.a2 * p2
    emi = coef.e0 + (coef.k0 + coef.k1 * cw + coef.k2 * sw) * sin_lat + coef.e2 * p2
    # Pressures (M / pi) Omega / c of each element, Pa: reflected and emitted.
    k = irr / (np.pi * C_M_S) * (dcos[ring] * dpsi)
    return s, (k * alb * np.maximum(cos_sun, 0.0), k * emi * 0.25)


def _lit(spacecraft, kf, normal, s):
    """cos(incidence) of every element's light on facet ``kf``, 0 where it comes from
    behind (J, T); None where no element lights it.  A fixed facet's normal is the same at
    every epoch: its zero components are left out."""
    fixed = not spacecraft.articulated[kf]
    lit = None
    for i in range(3):
        if fixed:
            c = float(spacecraft.normals[kf, i])
            if c == 0.0:
                continue
            term = s[i] * c
        else:
            term = s[i] * normal[:, i]
        lit = term if lit is None else np.add(lit, term, out=lit)
    if lit is None:
        return None
    np.maximum(lit, 0.0, out=lit)
    return lit if lit.any() else None


def _facet_force(spacecraft, kf, normal, sums, force, torque):
    """plate_force_N summed over the elements, for facet ``kf``: with w = p cos, ``sums``
    are sum_j w s_j (three components), sum_j w cos and sum_j w (T,), and
    F = -A [(1 - Cs) sum_j w s_j + 2 (Cs sum_j w cos + Cd/3 sum_j w) n]; and r_cp x F.
    Written into ``force`` and ``torque`` (3, T)."""
    cs, cd = float(spacecraft.specular[kf]), float(spacecraft.diffuse[kf])
    area = float(spacecraft.area_m2[kf])
    q = cs * sums[3] + (cd / 3.0) * sums[4]
    q *= 2.0
    for i in range(3):
        f = np.multiply(sums[i], 1.0 - cs, out=force[i])
        f += q * normal[:, i]
        f *= -area
    r = [float(x) for x in spacecraft.r_cp_m[kf]]
    for i, (a, b) in enumerate(((1, 2), (2, 0), (0, 1))):  # r x F
        np.multiply(force[b], r[a], out=torque[i])
        torque[i] -= r[b] * force[a]
