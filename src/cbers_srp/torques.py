"""The environmental torques besides solar radiation: gravity gradient, aerodynamic drag and
a residual magnetic dipole in the geomagnetic field (issue 7), with an inertia tensor for
CBERS-4A and the space-weather presets of the drag.

Frames and units: body axes of :mod:`cbers_srp.attitude` (x_b along track, y_b = -orbit
normal, z_b nadir); positions km, velocities km/s (inertial, TEME for SGP4), densities
kg/m^3, fields nT, dipoles A m^2, inertia kg m^2, torques N m.  Time on the leading axis.

Sources: Markley & Crassidis (2014) Sec. 3.3.6 (environmental torques); Wertz (1978)
Sec. 17.2; Wertz & Larson (1999, SMAD) Sec. 11.1.  Density: NRLMSIS 2.1 (Emmert et al.
2022, Earth Space Sci. 9, e2020EA001321) through the ``pymsis`` package, which ships its
parameter file; the field: IGRF-14 (IAGA V-MOD, released December 2024), :mod:`cbers_srp.igrf`.
``pymsis`` is not allowed to fetch anything: the solar and geomagnetic indices are always
passed to it (it downloads CelesTrak's index file only when one of them is missing).
"""

from __future__ import annotations

import numpy as np

from ._kernels import sparse_dot
from ._validate import finite_array, shown, vectors3
from .constants import EARTH_ROTATION_RAD_S, MU_EARTH_KM3_S2
from .igrf import igrf_field_ecef_nT, igrf_field_teme_nT
from .spacecraft import CBERS4A_INERTIA_ASSUMPTIONS, check_inertia

__all__ = [
    "gravity_gradient_Nm",
    "cbers4a_inertia_kg_m2",
    "GravityGradient",
    "DragSums",
    "CBERS4A_INERTIA_ASSUMPTIONS",
    "SOLAR_ACTIVITY",
    "solar_activity_indices",
    "atmospheric_density_kg_m3",
    "relative_wind_m_s",
    "facet_drag_force_torque_body",
    "aerodynamic_force_torque_body",
    "aerodynamic_Nm",
    "DEFAULT_DRAG_COEFFICIENT",
    "igrf_field_ecef_nT",
    "igrf_field_teme_nT",
    "magnetic_Nm",
    "DEFAULT_RESIDUAL_DIPOLE_A_M2",
    "MSIS_TOP_HEIGHT_KM",
]


_finite = finite_array  # the shared check (same messages, plus the value found)


def _positions_and_times(r_km, name, t):
    """``(N, 3)`` positions and one UTC time per position (a single time is repeated)."""
    from .timeutil import as_datetime64_utc

    r = np.atleast_2d(_vectors(r_km, name))
    if r.ndim != 2:
        raise ValueError(f"{name}: expected shape (N, 3) or (3,), got {np.shape(r_km)}")
    n = r.shape[0]
    tt = as_datetime64_utc(t, "t").ravel()
    if tt.size == 1 and n > 1:
        tt = np.repeat(tt, n)
    if tt.size != n:
        raise ValueError(f"t: {tt.size} times for {n} positions")
    return r, tt


_vectors = vectors3  # the shared check ([] is no vectors, as everywhere)


def _frames(body_frame, n, name="body_frame"):
    a = _finite(body_frame, name)
    if a.shape == (3, 3):
        a = np.broadcast_to(a, (n, 3, 3))
    if a.shape != (n, 3, 3):
        raise ValueError(f"{name}: expected shape ({n}, 3, 3) or (3, 3), got {a.shape}")
    return a


# --- gravity gradient ---------------------------------------------------------------------

def gravity_gradient_Nm(r_body_km, inertia_kg_m2, mu_km3_s2: float = MU_EARTH_KM3_S2):
    """Gravity-gradient torque, N m, body axes: ``N = (3 mu / r^3) r_hat x (I r_hat)``.

    ``r_body_km``: the satellite's position from the Earth's centre in body axes, km,
    ``(..., 3)`` (for the nadir attitude, ``A @ r`` = (0, 0, -|r|)); ``inertia_kg_m2``: the
    inertia tensor about the centre of mass in body axes, ``(3, 3)`` or ``(..., 3, 3)``
    (broadcast); ``mu_km3_s2``: the Earth's mu (EGM96).  mu / r^3 is in 1/s^2 whatever the
    length unit, so the torque is in N m for I in kg m^2.  Markley & Crassidis (2014)
    Sec. 3.3.6.1 (Eq. 3.155 as cited in issue 7); Wertz (1978) Sec. 17.2.  The torque
    vanishes when r_hat lies along a principal axis; with r_hat at 45 deg between the
    principal axes y and z it is ``(3 mu / 2 r^3) |I_z - I_y|`` about x.
    """
    r = _vectors(r_body_km, "r_body_km")
    inertia = check_inertia(inertia_kg_m2, "inertia_kg_m2")
    mu = float(_finite(mu_km3_s2, "mu_km3_s2"))
    # Products written out: the same bits whatever the broadcast shape (einsum may reorder).
    rn = np.sqrt(r[..., 0] * r[..., 0] + r[..., 1] * r[..., 1] + r[..., 2] * r[..., 2])
    if np.any(rn <= 0.0):
        raise ValueError("r_body_km: the position must not be zero")
    u = r / rn[..., None]
    iu = (inertia[..., 0] * u[..., 0, None] + inertia[..., 1] * u[..., 1, None]
          + inertia[..., 2] * u[..., 2, None])
    return (3.0 * mu / (rn * rn * rn))[..., None] * np.cross(u, iu)


class GravityGradient:
    """:func:`gravity_gradient_Nm` for runs of epochs in component form (1-D arrays of one
    length), the inertia of a spacecraft whose array turns (its
    :meth:`~cbers_srp.spacecraft.Spacecraft.inertia_terms`, weighted by the array angle's
    cosine and sine) or one fixed tensor (``inertia_kg_m2``, checked by the caller)."""

    def __init__(self, spacecraft=None, inertia_kg_m2=None, mu_km3_s2: float = MU_EARTH_KM3_S2):
        self.terms = ({"1": np.asarray(inertia_kg_m2, dtype=float)} if inertia_kg_m2 is not None
                      else spacecraft.inertia_terms())
        self.mu = float(mu_km3_s2)

    def _inertia(self, ca, sa):
        """The six distinct entries I_ij (i <= j) per epoch, as (n,) arrays or floats."""
        coef = {"1": None, "s": sa, "c": ca, "ss": sa * sa if "ss" in self.terms else None,
                "sc": sa * ca if "sc" in self.terms else None,
                "cc": ca * ca if "cc" in self.terms else None}
        out = {}
        for i, j in ((0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2)):
            acc = 0.0
            for name, t in self.terms.items():
                c = float(t[i, j])
                if c != 0.0:
                    acc = acc + (c if coef[name] is None else coef[name] * c)
            out[i, j] = out[j, i] = acc
        return out

    def torque(self, rx, ry, rz, ca, sa):
        """``(Nx, Ny, Nz)``, N m, body axes: ``(3 mu / r^3) r_hat x (I r_hat)`` for the
        satellite's position in body axes (km) and the array angle's cosine and sine."""
        rn = np.sqrt(rx * rx + ry * ry + rz * rz)
        u = (rx / rn, ry / rn, rz / rn)
        inertia = self._inertia(ca, sa)
        iu = [inertia[i, 0] * u[0] + inertia[i, 1] * u[1] + inertia[i, 2] * u[2]
              for i in range(3)]
        k = 3.0 * self.mu / (rn * rn * rn)
        return (k * (u[1] * iu[2] - u[2] * iu[1]), k * (u[2] * iu[0] - u[0] * iu[2]),
                k * (u[0] * iu[1] - u[1] * iu[0]))


def cbers4a_inertia_kg_m2(array_angle_rad=0.0, yoke_m: float | None = None):
    """CBERS-4A's inertia tensor about its centre of mass, body axes, kg m^2, ``(..., 3, 3)``
    for array angles of shape ``(...)``: :meth:`cbers_srp.spacecraft.Spacecraft.inertia_at`
    of :func:`cbers_srp.spacecraft.cbers4a` (``yoke_m``: its yoke, default 0.5 m).  A solid box
    of 1675 kg at the body's centre and a 55 kg thin plate (6.3 m along y_b, 2.6 m wide)
    centred on the y_b axis and turned by the array angle about y_b, by the parallel-axis
    theorem (``spacecraft.CBERS4A_INERTIA_ASSUMPTIONS``).  At angle 0: about
    diag(2567, 1159, 2375) kg m^2."""
    from .spacecraft import ARRAY_YOKE_M, cbers4a

    yoke = ARRAY_YOKE_M if yoke_m is None else float(_finite(yoke_m, "yoke_m"))
    if yoke < 0:
        raise ValueError(f"yoke_m: must be >= 0, got {shown(yoke_m)}")
    return cbers4a(yoke).inertia_at(_finite(array_angle_rad, "array_angle_rad"))


# --- aerodynamic drag ---------------------------------------------------------------------

DEFAULT_DRAG_COEFFICIENT = 2.2
"""Cd of every facet: 2.2, the value commonly taken for satellites in free-molecular flow
(Montenbruck & Gill 2000 Sec. 3.5; Vallado 2013 Sec. 8.6)."""

SOLAR_ACTIVITY = {
    "low": {"f107": 65.0, "f107a": 65.0, "ap": 0.0},
    "mean": {"f107": 140.0, "f107a": 140.0, "ap": 15.0},
    "high": {"f107": 250.0, "f107a": 250.0, "ap": 45.0},
}
"""Space-weather presets: the long-term low, moderate and high solar and geomagnetic activity
of ECSS-E-ST-10-04C (2008) Sec. 6.2 / Table 6-3 (F10.7 = F10.7a = 65, 140, 250 sfu; Ap = 0,
15, 45), which ECSS prescribes for analyses longer than a week.  The numbers are as widely
quoted from the standard; they were not checked against its text here.  ``"mean"`` is the
standard's "moderate"."""


def solar_activity_indices(solar_activity="mean"):
    """``(f107, f107a, ap)`` of a preset name (``SOLAR_ACTIVITY``) or of a mapping with the
    keys ``f107``, ``f107a``, ``ap`` (sfu, sfu, and the daily Ap), or of a 3-sequence."""
    if isinstance(solar_activity, str):
        if solar_activity not in SOLAR_ACTIVITY:
            raise ValueError(f"solar_activity: expected one of {tuple(SOLAR_ACTIVITY)} or "
                             f"(f107, f107a, ap), got {solar_activity!r}")
        d = SOLAR_ACTIVITY[solar_activity]
        vals = (d["f107"], d["f107a"], d["ap"])
    elif isinstance(solar_activity, dict):
        try:
            vals = (solar_activity["f107"], solar_activity["f107a"], solar_activity["ap"])
        except KeyError as exc:
            raise ValueError(f"solar_activity: a mapping needs the keys f107, f107a, ap; "
                             f"missing {exc.args[0]!r}") from exc
    else:
        try:
            vals = tuple(solar_activity)
        except TypeError as exc:
            raise ValueError(f"solar_activity: expected a preset name, a mapping or "
                             f"(f107, f107a, ap), got {solar_activity!r}") from exc
        if len(vals) != 3:
            raise ValueError(f"solar_activity: expected (f107, f107a, ap), got {solar_activity!r}")
    f107, f107a, ap = (float(_finite(v, "solar_activity")) for v in vals)
    if f107 <= 0 or f107a <= 0 or ap < 0:
        raise ValueError(f"solar_activity: F10.7 and F10.7a must be positive and Ap >= 0, "
                         f"got {(f107, f107a, ap)!r}")
    return f107, f107a, ap


# The top of the heights NRLMSIS is fitted to: "from the ground to the lower exosphere
# (0 to 1,000,000 m)" (MathWorks, atmosnrlmsise00; AGI STK Components, ScalarDensityMsis2000:
# "applicable from 0 km to 1000 km").  Above it the model still returns a density: its
# diffusive-equilibrium profiles carried on at the exospheric temperature, dominated by H
# and He (at 36,000 km a few 1e-19 kg/m^3, the order of the hydrogen geocorona).
MSIS_TOP_HEIGHT_KM = 1000.0


def atmospheric_density_kg_m3(r_teme_km, t, solar_activity="mean", version: float = 2.1):
    """Total mass density of the neutral atmosphere at the satellite, kg/m^3, ``(N,)``.

    Above ``MSIS_TOP_HEIGHT_KM`` (1000 km) NRLMSIS is outside the heights it is fitted to
    and the density is its own extrapolation (monotonic, finite, tiny: see the constant);
    callers that state a drag torque there should say so.

    NRLMSIS 2.1 (default; 2.0 or 0 = NRLMSISE-00 with ``version``) through ``pymsis``, at
    the WGS84 geodetic latitude, longitude and height of ``r_teme_km`` (TEME, km, (N, 3))
    at the UTC times ``t`` (via :func:`cbers_srp.groundtrack.teme_to_ecef` and
    ``ecef_to_geodetic``).  ``solar_activity``: a preset of ``SOLAR_ACTIVITY``, a mapping
    ``{"f107", "f107a", "ap"}``, or a 3-sequence; the same indices at every epoch.  All three
    are always given to ``pymsis``, so nothing is downloaded.
    """
    import pymsis

    from .groundtrack import ecef_to_geodetic, teme_to_ecef

    r, tt = _positions_and_times(r_teme_km, "r_teme_km", t)
    n = r.shape[0]
    if version not in (0, 2.0, 2.1):
        raise ValueError(f"version: expected 0 (NRLMSISE-00), 2.0 or 2.1, got {version!r}")
    f107, f107a, ap = solar_activity_indices(solar_activity)
    lat, lon, h = ecef_to_geodetic(teme_to_ecef(r, tt))
    if np.any(h < 0.0):
        raise ValueError("r_teme_km: below the ellipsoid")
    out = pymsis.calculate(tt, lon, lat, h, np.full(n, f107), np.full(n, f107a),
                           np.full((n, 7), ap), version=version)
    rho = np.asarray(out, dtype=float).reshape(n, -1)[:, 0]
    # MSIS flags densities it does not compute with NaN: never pass one on silently.
    if not np.all(np.isfinite(rho)):
        raise ValueError("atmospheric_density_kg_m3: NRLMSIS returned a non-finite density")
    return rho


def relative_wind_m_s(r_teme_km, v_teme_km_s):
    """Velocity of the satellite relative to the co-rotating atmosphere, m/s, inertial:
    ``v_rel = v - omega_E x r`` with omega_E along the TEME z axis (Montenbruck & Gill 2000
    Sec. 3.5; Vallado 2013 Sec. 8.6).  The air meets the spacecraft along ``-v_rel``."""
    r = _vectors(r_teme_km, "r_teme_km")
    v = _vectors(v_teme_km_s, "v_teme_km_s")
    w = EARTH_ROTATION_RAD_S
    out = np.array(np.broadcast_arrays(v, r)[0], dtype=float, copy=True)
    out[..., 0] += w * r[..., 1]
    out[..., 1] -= w * r[..., 0]
    return out * 1e3


def _drag_coefficients(drag_coefficient, k):
    cd = np.broadcast_to(_finite(drag_coefficient, "drag_coefficient"), (k,))
    if np.any(cd < 0):
        raise ValueError("drag_coefficient: must be >= 0")
    return cd


def facet_drag_force_torque_body(spacecraft, v_rel_body_m_s, density_kg_m3, array_angle_rad=0.0,
                                 drag_coefficient=DEFAULT_DRAG_COEFFICIENT):
    """Free-molecular drag on each facet, body axes: ``(force_N, torque_Nm)``, each
    ``(N, K, 3)``.

    ``F_k = -0.5 rho Cd_k A_k |v|^2 cos(theta_k) v_hat`` for ``cos(theta_k) = n_k . v_hat > 0``
    (facets facing the flow; zero otherwise), torque ``r_cp,k x F_k``: the Newtonian
    flat-plate model (Markley & Crassidis 2014 Sec. 3.3.6; Wertz 1978 Sec. 17.2).  No
    shielding of one facet by another, no lift.  ``v_rel_body_m_s``: the velocity relative
    to the air in body axes, m/s, ``(N, 3)``; ``density_kg_m3`` (N,); ``array_angle_rad``
    (N,) or scalar; ``drag_coefficient`` scalar or per facet (K,), default 2.2.
    """
    from .spacecraft import Spacecraft

    if not isinstance(spacecraft, Spacecraft):
        raise ValueError(f"spacecraft: expected a cbers_srp.spacecraft.Spacecraft, got "
                         f"{type(spacecraft).__name__}")
    v = np.atleast_2d(_vectors(v_rel_body_m_s, "v_rel_body_m_s"))
    n = v.shape[0]
    rho = np.broadcast_to(_finite(density_kg_m3, "density_kg_m3"), (n,))
    if np.any(rho < 0):
        raise ValueError("density_kg_m3: must be >= 0")
    alpha = np.broadcast_to(_finite(array_angle_rad, "array_angle_rad"), (n,))
    cd = _drag_coefficients(drag_coefficient, spacecraft.area_m2.size)
    speed = np.sqrt(np.einsum("ni,ni->n", v, v))
    with np.errstate(invalid="ignore", divide="ignore"):
        vhat = np.where(speed[:, None] > 0, v / speed[:, None], 0.0)
    normals = spacecraft.facet_normals(alpha)                      # (N, K, 3)
    cos_th = np.maximum(np.einsum("nki,ni->nk", normals, vhat), 0.0)
    mag = 0.5 * rho[:, None] * (speed * speed)[:, None] * cd * spacecraft.area_m2 * cos_th
    force = -mag[..., None] * vhat[:, None, :]
    return force, np.cross(spacecraft.r_cp_m, force)


class DragSums:
    """The drag of :func:`facet_drag_force_torque_body`, summed over the facets, for runs
    of epochs in component form: ``F = -(sum_k m_k) v_hat``, ``N = -(sum_k m_k r_k) x
    v_hat`` with ``m_k = 0.5 rho |v|^2 Cd_k A_k max(n_k . v_hat, 0)``; the per-facet
    constants once per spacecraft, the sums in facet order."""

    def __init__(self, spacecraft, drag_coefficient=DEFAULT_DRAG_COEFFICIENT):
        cd = _drag_coefficients(drag_coefficient, spacecraft.area_m2.size)
        self.plan = [(bool(spacecraft.articulated[k]), spacecraft.normals[k],
                      spacecraft.normals_quarter[k], float(cd[k] * spacecraft.area_m2[k]),
                      spacecraft.r_cp_m[k])
                     for k in range(spacecraft.area_m2.size) if cd[k] * spacecraft.area_m2[k] != 0.0]

    def force_torque(self, wx, wy, wz, rho, ca, sa):
        """``(Fx, Fy, Fz, Nx, Ny, Nz)``, N and N m, body axes, for the wind ``w`` (the
        velocity relative to the air, body axes, m/s), the density (kg/m^3) and the array
        angle's cosine and sine."""
        speed = np.sqrt(wx * wx + wy * wy + wz * wz)
        with np.errstate(invalid="ignore", divide="ignore"):
            inv = np.where(speed > 0.0, 1.0 / speed, 0.0)
        v = (wx * inv, wy * inv, wz * inv)
        q = 0.5 * rho * speed * speed
        total = np.zeros_like(q)
        arm = [np.zeros_like(q) for _ in range(3)]
        for art, n0, m0, cd_area, r in self.plan:
            c = sparse_dot(n0, v)
            c = 0.0 if c is None else c
            if art:
                m = sparse_dot(m0, v)
                c = c * ca + (0.0 if m is None else m * sa)
            mag = np.maximum(c, 0.0)
            mag *= q
            mag *= cd_area
            total += mag
            for i in range(3):
                if r[i] != 0.0:
                    arm[i] += mag * float(r[i])
        return (-total * v[0], -total * v[1], -total * v[2],
                -(arm[1] * v[2] - arm[2] * v[1]), -(arm[2] * v[0] - arm[0] * v[2]),
                -(arm[0] * v[1] - arm[1] * v[0]))


def aerodynamic_force_torque_body(r_teme_km, v_teme_km_s, t, body_frame, spacecraft=None,
                                  array_angle_rad=0.0, solar_activity="mean",
                                  drag_coefficient=DEFAULT_DRAG_COEFFICIENT,
                                  density_kg_m3=None):
    """Total drag force (N) and torque (N m) about the centre of mass, body axes, each
    ``(N, 3)``, and the density used (kg/m^3, (N,)): ``(force, torque, density)``.

    The wind ``v - omega_E x r`` (:func:`relative_wind_m_s`) turned into body axes with
    ``body_frame`` (inertial -> body, (N, 3, 3)); the density of NRLMSIS 2.1
    (:func:`atmospheric_density_kg_m3` with ``solar_activity``) unless ``density_kg_m3`` is
    given; the facets of :func:`facet_drag_force_torque_body`, summed.
    """
    from .spacecraft import cbers4a

    if spacecraft is None:
        spacecraft = cbers4a()
    r = np.atleast_2d(_vectors(r_teme_km, "r_teme_km"))
    v = np.atleast_2d(_vectors(v_teme_km_s, "v_teme_km_s"))
    if r.shape != v.shape or r.ndim != 2:
        raise ValueError(f"r_teme_km {r.shape} and v_teme_km_s {v.shape}: expected equal (N, 3)")
    n = r.shape[0]
    a = _frames(body_frame, n)
    wind = np.einsum("nij,nj->ni", a, relative_wind_m_s(r, v))
    rho = (atmospheric_density_kg_m3(r, t, solar_activity) if density_kg_m3 is None
           else np.broadcast_to(_finite(density_kg_m3, "density_kg_m3"), (n,)))
    f, tq = facet_drag_force_torque_body(spacecraft, wind, rho, array_angle_rad, drag_coefficient)
    return f.sum(axis=1), tq.sum(axis=1), rho


def aerodynamic_Nm(r_teme_km, v_teme_km_s, t, body_frame, spacecraft=None, array_angle_rad=0.0,
                   solar_activity="mean", drag_coefficient=DEFAULT_DRAG_COEFFICIENT,
                   density_kg_m3=None):
    """Aerodynamic torque about the centre of mass, N m, body axes, ``(N, 3)``: the torque of
    :func:`aerodynamic_force_torque_body` (same arguments; facet drag, Cd 2.2 by default,
    NRLMSIS 2.1 density with ``solar_activity`` "low", "mean" or "high" or given indices,
    the wind relative to the rotating atmosphere)."""
    return aerodynamic_force_torque_body(r_teme_km, v_teme_km_s, t, body_frame, spacecraft,
                                         array_angle_rad, solar_activity, drag_coefficient,
                                         density_kg_m3)[1]


# --- the geomagnetic field and a residual dipole -----------------------------------------

DEFAULT_RESIDUAL_DIPOLE_A_M2 = (0.0, 0.0, 1.0)
"""CBERS-4A's residual dipole, A m^2, body axes: 1 A m^2, the value SMAD's worked example
takes for a spacecraft without magnetic cleanliness measures (Wertz & Larson 1999
Sec. 11.1; 0.1-10 A m^2 is the usual range for 100 kg - 2 t spacecraft).  No CBERS figure is
public; the axis (z_b) is an arbitrary choice: |N| <= |m| |B| whatever the axis."""

def magnetic_Nm(r_teme_km, t, residual_dipole_A_m2=DEFAULT_RESIDUAL_DIPOLE_A_M2, body_frame=None,
                b_teme_nT=None):
    """Torque of a residual magnetic dipole in the geomagnetic field, N m: ``N = m x B``
    (Markley & Crassidis 2014 Sec. 3.3.6; Wertz 1978 Sec. 17.2), ``(N, 3)``.

    ``r_teme_km``: positions (TEME, km), ``t``: UTC times; ``residual_dipole_A_m2``: m in
    body axes, A m^2, (3,) or (N, 3) (default 1 A m^2 along z_b,
    ``DEFAULT_RESIDUAL_DIPOLE_A_M2``); ``body_frame``: inertial -> body rotations (N, 3, 3)
    (:func:`cbers_srp.attitude.nadir_frame`); None means m and the torque are in TEME axes.
    B is IGRF-14 (:func:`igrf_field_teme_nT`, or ``b_teme_nT`` when given), in tesla for
    the product.  N is perpendicular to both m and B.
    """
    r = np.atleast_2d(_vectors(r_teme_km, "r_teme_km"))
    n = r.shape[0]
    m = np.broadcast_to(_vectors(residual_dipole_A_m2, "residual_dipole_A_m2"), (n, 3))
    b = (igrf_field_teme_nT(r, t) if b_teme_nT is None
         else np.broadcast_to(_vectors(b_teme_nT, "b_teme_nT"), (n, 3)))
    if body_frame is not None:
        b = np.einsum("nij,nj->ni", _frames(body_frame, n), b)
    return np.cross(m, b * 1e-9)
