"""Solar radiation pressure on flat plates and facet models (report chapter 5): the
pressure, the flat-plate force and its torque, the closed form of a Sun-tracking array's
in-plane force, and the summed force and torque of a facet spacecraft.

Frames and units: vectors are ``(..., 3)`` with time on the leading axis; forces in N,
torques in N m, lengths in m (spacecraft) or km (Sun distance), angles in rad.  Body axes
are those of :mod:`cbers_srp.attitude` (x_b along track, y_b = -orbit normal, z_b nadir).

The report's formulas as printed, with their errors, are in :mod:`cbers_srp.errata`;
the Fuming-Kuga model is in :mod:`cbers_srp.fuming_kuga`.  Errata of chapter 5 corrected
here (each shown by the named test in ``tests/test_srp.py``; see ``book/errata.md``):

* Eq. 5.4: K = 1.01e17 is S0 AU^2 / c, whose unit is N (kg m / s^2), not "kg m/s";
  the value is right (``test_errata_eq_5_4_georgevic_constant_units``).
* Eq. 5.5: the specular term is printed ``4 beta gamma cos^2``; momentum gives
  ``2 beta gamma cos^2`` (Markley & Crassidis 2014 Eq. 3.167; Montenbruck & Gill 2000
  Eq. 3.74 with 3.73).  The printed formula makes a perfect mirror at normal incidence
  feel 4 P A, twice the momentum the light can deliver
  (``test_errata_eq_5_5_specular_coefficient``).
* Eq. 5.6 and 5.8 close a brace early so that the u-term loses the factor -K/R^2
  (``test_errata_eq_5_6_u_term_loses_pressure_factor``).
"""

from __future__ import annotations

import numpy as np

from ._validate import (broadcast_vectors, finite_array, in_unit_interval, nonnegative,
                        scalar_out, unit_vectors, vectors3)
from .attitude import array_angle_components
from .constants import AU_KM, C_M_S, SOLAR_CONSTANT_REPORT_W_M2, SOLAR_CONSTANT_W_M2

__all__ = [
    "solar_pressure_Pa",
    "pressure_constant_km2",
    "georgevic_constant_N",
    "plate_force_N",
    "plate_torque_Nm",
    "array_in_plane_force_N",
    "reflection_coefficients",
    "FacetSums",
    "facet_force_torque_body",
]

AU_M = AU_KM * 1e3

_finite = finite_array


def reflection_coefficients(specular, diffuse):
    """``(Cs, Cd)`` as float arrays, each in [0, 1], with Cs + Cd <= 1 (the reflected share
    gamma cannot exceed 1); ``ValueError`` naming the argument otherwise."""
    cs = in_unit_interval(specular, "specular", "a reflection coefficient ")
    cd = in_unit_interval(diffuse, "diffuse", "a reflection coefficient ")
    total = cs + cd
    if np.any(total > 1.0 + 1e-12):
        raise ValueError("specular, diffuse: specular + diffuse is the reflected share "
                         f"gamma and cannot exceed 1, found {float(total[total > 1.0 + 1e-12].ravel()[0]):g}")
    return cs, cd


# --- Eq. 5.3-5.4: the pressure ---------------------------------------------------------

def solar_pressure_Pa(sun_distance_km, solar_constant_W_m2=SOLAR_CONSTANT_W_M2):
    """Solar radiation pressure on a black plate facing the Sun, Pa (N/m^2).

    ``P = S0 (AU / R)^2 / c`` (report Eq. 5.3-5.4; Montenbruck & Gill 2000 Eq. 3.70;
    Markley & Crassidis 2014 Eq. 3.165), with ``sun_distance_km`` the distance R from the
    Sun (km) and ``solar_constant_W_m2`` the irradiance S0 at 1 AU: 1361 W/m^2 by default
    (Kopp & Lean 2011), or the report's 1353 (``SOLAR_CONSTANT_REPORT_W_M2``).  At 1 AU,
    P = 4.540e-6 Pa (1361) or 4.513e-6 Pa (1353).  A scalar gives a float, an array an
    array of the same shape.
    """
    r = _finite(sun_distance_km, "sun_distance_km")
    if np.any(r <= 0.0):
        raise ValueError(f"sun_distance_km: must be positive, found {float(r[r <= 0].ravel()[0]):g}")
    s0 = _finite(solar_constant_W_m2, "solar_constant_W_m2")
    if np.any(s0 <= 0.0):
        raise ValueError("solar_constant_W_m2: must be positive")
    x = AU_KM / r
    return scalar_out(s0 * (x * x) / C_M_S)


def georgevic_constant_N(solar_constant_W_m2=SOLAR_CONSTANT_REPORT_W_M2) -> float:
    """The report's K of Eq. 5.4, ``K = S0 AU^2 / c`` with AU in m, in N (kg m s^-2).

    Then P = K / R^2 with R in m.  With the report's S0 = 1353 W/m^2 this is 1.0100e17 N,
    which the report (after Georgevic 1971) prints as 1.01e17 "kg m/s": the value is
    right, the unit is not (W m^2 / m^2 / (m/s) = J/m = N).
    """
    s0 = float(_finite(solar_constant_W_m2, "solar_constant_W_m2"))
    return s0 * AU_M * AU_M / C_M_S


# --- Eq. 5.5-5.6: the flat plate -------------------------------------------------------

def plate_force_N(normal, sun_dir, area_m2, specular, diffuse, pressure_Pa):
    """Solar radiation force on a flat plate, N, in the frame of ``normal`` and ``sun_dir``.

    ``F = -P A cos(th) [ (1 - Cs) s + 2 (Cs cos(th) + Cd / 3) n ]`` for cos(th) = n . s > 0,
    and zero otherwise (the back of the plate faces the Sun, or grazing incidence).
    Markley & Crassidis (2014) Eq. 3.167 (their Eq. 3.164-3.166 summed); Montenbruck &
    Gill (2000) Eq. 3.73-3.74 with their photon direction e = -s; Vallado (2013) Eq. 8-44.
    This is the report's Eq. 5.5 with its specular coefficient corrected from 4 to 2
    (see :func:`plate_force_report_eq_5_5_N`).

    Arguments (all broadcast against each other, so plates ``(1, K, 3)`` and times
    ``(T, 1, 3)`` give ``(T, K, 3)``):

    * ``normal``: outward unit normal n, ``(..., 3)``.
    * ``sun_dir``: unit vector s from the plate toward the Sun, ``(..., 3)``; the photons
      travel along u = -s, and the force is never toward the Sun (F . s <= 0).
    * ``area_m2``: area A >= 0, m^2.
    * ``specular``: Cs = beta gamma (report symbols), the share reflected as a mirror.
    * ``diffuse``: Cd = gamma (1 - beta), the share reflected as a Lambertian surface;
      1 - Cs - Cd is absorbed.  Both in [0, 1], Cs + Cd <= 1.
    * ``pressure_Pa``: P >= 0 (:func:`solar_pressure_Pa`, times a shadow fraction).

    Closed forms: a black plate gives -P A cos(th) s; a perfect mirror at normal
    incidence 2 P A along -n; a Lambertian white plate at normal incidence (5/3) P A
    along -n.  |F| <= 2 P A always.
    """
    n = unit_vectors(normal, "normal")
    s = unit_vectors(sun_dir, "sun_dir")
    area = nonnegative(area_m2, "area_m2")
    cs, cd = reflection_coefficients(specular, diffuse)
    p = nonnegative(pressure_Pa, "pressure_Pa")
    try:
        np.broadcast_shapes(n.shape, s.shape, area.shape + (1,), cs.shape + (1,),
                            cd.shape + (1,), p.shape + (1,))
    except ValueError as exc:
        raise ValueError(
            f"normal {n.shape}, sun_dir {s.shape}, area_m2 {area.shape}, specular "
            f"{cs.shape}, diffuse {cd.shape}, pressure_Pa {p.shape}: shapes do not "
            "broadcast (vectors carry a trailing axis of 3)") from exc
    # The dot product written out: the same bits whatever the broadcast shape.
    cos_th = n[..., 0] * s[..., 0] + n[..., 1] * s[..., 1] + n[..., 2] * s[..., 2]
    lit = np.maximum(cos_th, 0.0)
    pa = p * area * lit
    a_s = (pa * (1.0 - cs))[..., None]
    a_n = (2.0 * pa * (cs * lit + cd / 3.0))[..., None]
    return -(a_s * s + a_n * n)


def pressure_constant_km2(solar_constant_W_m2=SOLAR_CONSTANT_W_M2) -> float:
    """``S0 AU^2 / c`` with AU in km, N km^2 / m^2: the pressure at a distance d (km) from
    the Sun is this over d^2 (:func:`solar_pressure_Pa` without the checks, for a run of
    epochs)."""
    s0 = float(_finite(solar_constant_W_m2, "solar_constant_W_m2"))
    if s0 <= 0.0:
        raise ValueError("solar_constant_W_m2: must be positive")
    return s0 * AU_KM * AU_KM / C_M_S


# --- Eq. 5.7-5.8: the torque -------------------------------------------------------------

def plate_torque_Nm(r_cp_m, force_N):
    """Torque of a force about the centre of mass, ``N = r x F``, N m (report Eq. 5.7-5.8;
    Markley & Crassidis 2014 Eq. 3.168).

    ``r_cp_m``: centre of pressure relative to the centre of mass, m, ``(..., 3)``;
    ``force_N``: the force, N, ``(..., 3)``, same frame; the two broadcast.
    """
    r, f = broadcast_vectors(vectors3(r_cp_m, "r_cp_m"), "r_cp_m", vectors3(force_N, "force_N"),
                             "force_N")
    return np.cross(r, f)


def array_in_plane_force_N(area_m2, specular, diffuse, beta_rad, pressure_Pa):
    """Force on a Sun-tracking array in the plane of its tracking, N (closed form).

    An array turning about the orbit normal tracks the in-plane part of the Sun
    direction; the Sun is at the angle beta from the orbit plane, so cos(th) = cos(beta)
    and (:func:`plate_force_N`) the force component along the in-plane Sun direction is
    ``P A cos(beta) [ (1 + Cs) cos(beta) + 2 Cd / 3 ]``.  Times the lever arm from the
    centre of mass, it is the amplitude of the torque's once-per-orbit term.
    """
    cb = np.cos(_finite(beta_rad, "beta_rad"))
    cs, cd = reflection_coefficients(specular, diffuse)
    return scalar_out(np.asarray(nonnegative(pressure_Pa, "pressure_Pa")
                                  * nonnegative(area_m2, "area_m2")
                                  * cb * ((1.0 + cs) * cb + 2.0 * cd / 3.0)))


# --- the facet model -------------------------------------------------------------------

class _Sums:
    """Accumulators of n epochs that start with their first term (no zeros to add to):
    ``add(row, weight, coef)`` does row += weight * coef, ``tmp`` is scratch."""

    def __init__(self, rows: int, n: int):
        self.data = np.empty((rows, n))
        self.used = [False] * rows
        self.tmp = np.empty(n)

    def add(self, row: int, weight, coef: float = 1.0) -> None:
        if coef == 0.0:
            return
        if not self.used[row]:
            if coef == 1.0:
                np.copyto(self.data[row], weight)
            else:
                np.multiply(weight, coef, out=self.data[row])
            self.used[row] = True
        elif coef == 1.0:
            self.data[row] += weight
        else:
            self.data[row] += np.multiply(weight, coef, out=self.tmp)

    def add3(self, row: int, weight, coef) -> None:
        """Rows ``row .. row + 2`` += weight * the 3-vector ``coef``."""
        for i in range(3):
            self.add(row + i, weight, float(coef[i]))

    def rows(self):
        """The accumulated rows (zero where nothing was added)."""
        for i, used in enumerate(self.used):
            if not used:
                self.data[i].fill(0.0)
        return self.data


def _cosine_into(out, normal, s):
    """out = normal . s for a constant 3-vector and three (n,) components, leaving out exact
    zeros (a body face's normal has one non-zero component)."""
    first = True
    for c, x in zip(normal, s, strict=True):
        c = float(c)
        if c == 0.0:
            continue
        if first:
            if c == 1.0:
                np.copyto(out, x)
            elif c == -1.0:
                np.negative(x, out=out)
            else:
                np.multiply(x, c, out=out)
            first = False
        elif c == 1.0:
            out += x
        elif c == -1.0:
            out -= x
        else:
            out += x * c
    if first:
        out.fill(0.0)


class FacetSums:
    """The summed solar-radiation force and torque of a facet spacecraft, body axes, for
    runs of epochs given in component form (1-D arrays of one length): the per-facet
    constants are computed once per spacecraft.

    Every facet k gives F_k = -P (ws_k s + wn_k n_k) with ws = A c+ (1 - Cs) and
    wn = A c+ (2 Cs c+ + 2 Cd/3) (Eq. 5.5 corrected; :func:`plate_force_N`; Markley &
    Crassidis 2014 Eq. 3.167), so F = -P [(sum ws) s + sum wn n] and
    N = -P [(sum ws r) x s + sum wn (r x n)] (Eq. 3.168): the Sun direction and the attitude
    are computed once per epoch and every facet shares them.  The loop runs over facets
    (a handful), never over epochs; every sum is taken in facet order with element-wise
    operations, so a chunk gives the same bits as the whole span.  No self-shadowing.
    """

    def __init__(self, spacecraft):
        sc = spacecraft
        self.plan = []
        for k in range(len(sc.facets)):
            area = float(sc.area_m2[k])
            if area == 0.0:
                continue
            cs, cd = float(sc.specular[k]), float(sc.diffuse[k])
            r = np.array(sc.r_cp_m[k])
            n0 = np.array(sc.normals[k])
            m0 = np.array(sc.normals_quarter[k])
            self.plan.append((bool(sc.articulated[k]), n0, m0, area * (1.0 - cs), 2.0 * area * cs,
                              2.0 * area * cd / 3.0, r, np.cross(r, n0), np.cross(r, m0)))

    def _sums(self, s, ca, sa):
        """sum ws, sum ws r (3, n), sum wn n (3, n), sum wn r x n (3, n), for pressure 1
        (rows 0, 1-3, 4-6 and 7-9 of one array), and a scratch array."""
        n = s[0].shape[0]
        acc = _Sums(10, n)
        lit, wn, tmp = np.empty(n), np.empty(n), acc.tmp
        for art, n0, m0, a_s, a_cs, a_cd, r, rxn0, rxm0 in self.plan:
            _cosine_into(lit, n0, s)
            if art:
                lit *= ca
                _cosine_into(tmp, m0, s)
                tmp *= sa
                lit += tmp
            np.maximum(lit, 0.0, out=lit)
            if art and not lit.any():  # unlit over the whole chunk (the array's back)
                continue
            # wn = lit (a_cs lit + a_cd), ws = a_s lit
            if a_cs:
                np.multiply(lit, a_cs, out=wn)
                if a_cd:
                    wn += a_cd
                wn *= lit
            else:
                np.multiply(lit, a_cd, out=wn)
            if a_s != 0.0:
                if a_s != 1.0:
                    lit *= a_s  # lit now holds ws
                acc.add(0, lit)
                acc.add3(1, lit, r)
            if art:
                for trig, normal, arm in ((ca, n0, rxn0), (sa, m0, rxm0)):
                    np.multiply(wn, trig, out=lit)  # ws is used: lit is free again
                    acc.add3(4, lit, normal)
                    acc.add3(7, lit, arm)
            else:
                acc.add3(4, wn, n0)
                acc.add3(7, wn, rxn0)
        rows = acc.rows()
        return rows[0], rows[1:4], rows[4:7], rows[7:10], tmp

    def force_torque(self, sx, sy, sz, pressure, ca, sa, out=None):
        """``(Fx, Fy, Fz, Nx, Ny, Nz)`` in body axes, N and N m, for the Sun's body
        components (sx, sy, sz), the pressure P (Pa, shadow included) and the array angle's
        cosine and sine (ca, sa); ``out``: six arrays to write into, else new ones."""
        s = (sx, sy, sz)
        s1, r1, gn, gt, tmp = self._sums(s, ca, sa)
        n = sx.shape[0]
        fx, fy, fz, nx, ny, nz = (np.empty(n) for _ in range(6)) if out is None else out
        mp = -pressure
        # F = -P [(sum ws) s + Gn]
        for f_i, s_i, g_i in ((fx, sx, gn[0]), (fy, sy, gn[1]), (fz, sz, gn[2])):
            np.multiply(s1, s_i, out=f_i)
            f_i += g_i
            f_i *= mp
        # N = -P [(R1 x s) + Gt]
        for n_i, (ra, sb), (rb, sa_), g_i in ((nx, (r1[1], sz), (r1[2], sy), gt[0]),
                                              (ny, (r1[2], sx), (r1[0], sz), gt[1]),
                                              (nz, (r1[0], sy), (r1[1], sx), gt[2])):
            np.multiply(ra, sb, out=n_i)
            np.multiply(rb, sa_, out=tmp)
            n_i -= tmp
            n_i += g_i
            n_i *= mp
        return fx, fy, fz, nx, ny, nz


def facet_force_torque_body(spacecraft, sun_body, pressure_Pa, array_angle_rad=None):
    """Total solar-radiation force (N) and torque about the centre of mass (N m) on a
    :class:`~cbers_srp.spacecraft.Spacecraft`, body axes; returns ``(force, torque)``,
    each ``(N, 3)``.

    ``sun_body``: unit vectors toward the Sun in body axes ``(N, 3)``; ``pressure_Pa``:
    P times the shadow fraction ``(N,)`` or scalar; ``array_angle_rad``: the array angle
    ``(N,)``, or None for ideal single-axis tracking
    (:func:`cbers_srp.attitude.array_angle_rad`).  Each facet is a flat plate
    (:func:`plate_force_N`, :func:`plate_torque_Nm`; Markley & Crassidis 2014
    Eq. 3.167-3.168), summed (:class:`FacetSums`); no self-shadowing.
    """
    s = np.atleast_2d(unit_vectors(sun_body, "sun_body"))
    if s.ndim != 2:
        raise ValueError(f"sun_body: expected shape (N, 3), got {s.shape}")
    n = s.shape[0]
    p = np.broadcast_to(_finite(pressure_Pa, "pressure_Pa"), (n,)).astype(float)
    if np.any(p < 0.0):
        raise ValueError("pressure_Pa: must be >= 0")
    sx, sy, sz = (np.ascontiguousarray(s[:, i]) for i in range(3))
    if array_angle_rad is None:
        ca, sa, _ = array_angle_components(sx, sy, sz, spacecraft.array_axis,
                                           spacecraft.array_zero_normal)
    else:
        alpha = np.broadcast_to(_finite(array_angle_rad, "array_angle_rad"), (n,))
        ca, sa = np.cos(alpha), np.sin(alpha)
    fx, fy, fz, nx, ny, nz = FacetSums(spacecraft).force_torque(sx, sy, sz, p, ca, sa)
    return np.stack([fx, fy, fz], axis=1), np.stack([nx, ny, nz], axis=1)
