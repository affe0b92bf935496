"""Nadir-pointing attitude, the Sun in body axes, and the single-axis Sun tracking of the
solar array.

Body axes (the local-vertical/local-horizontal frame of Markley & Crassidis 2014
Sec. 2.6.4 and Wertz 1978 Sec. 2.3; the roll-pitch-yaw axes of an Earth-pointing
satellite, Wertz & Larson 1999 SMAD Sec. 11.1):

* ``z_b = -r_hat``: toward nadir (yaw axis; the cameras look along +z_b);
* ``y_b = -h_hat``, ``h = r x v``: the negative orbit normal (pitch axis);
* ``x_b = y_b x z_b``: in the orbit plane, perpendicular to r, along the velocity for
  a circular orbit (roll axis).

``nadir_frame(r, v)`` returns the rotation matrix whose rows are x_b, y_b, z_b written
in the inertial (TEME or ECI) components of r and v, so ``v_body = A @ v_inertial``
(the convention of :mod:`cbers_srp.frames`: rows are the new unit vectors in the old
components).

Chapter 3 of the report.  The report's principal frame ``Ox*y*z*`` has z* along the
satellite's spin axis and x* turned by theta = W t about it (Eq. 3.17-3.18).  For a
nadir-pointing satellite the axes fixed in the LVLH frame stand in that relation to the
orbit: with the spin axis along the orbit normal (right ascension alpha = Omega - 90 deg,
declination delta = 90 deg - I), the satellite frame's e_x is the ascending node, and
theta = u turns e_x* onto r_hat.  So the principal frame at theta = u is the orbital frame
(x* = r_hat, y* = local horizontal, z* = h_hat), which turns once per orbit at the
orbital rate W; theta = W t counted from the ascending node equals u only on a circular
orbit.  That is how the report replaces W t by u (Eq. 5.9-5.11 -> 5.12-5.14).  The body
axes here are a fixed relabelling of those principal axes:

    x_b = y*,  y_b = -z*,  z_b = -x*,   i.e.  v_body = BODY_FROM_PRINCIPAL @ v_principal

(``tests/test_attitude.py::test_nadir_frame_is_report_principal_chain_with_theta_u``).
The Fuming-Kuga axes (Eq. 5.12-5.14) are the body axes here: their large torques lie
on x and z and the small one on y, as a Sun-tracking array on the pitch axis gives.

Array angle (the report's "painel girante", Sec. 6.2): the array turns about one body
axis ``a`` (y_b for CBERS-4A).  Its front normal at angle alpha is
``n(alpha) = n0 cos(alpha) + (a x n0) sin(alpha)``, n0 the normal at alpha = 0
(``-z_b``, toward zenith, for CBERS-4A) and alpha right-handed about a.  The tracking angle
puts n along the projection of the Sun direction on the plane perpendicular to a, which
gives the largest cos(incidence) that one axis allows:
``alpha = atan2(s . (a x n0), s . n0)``.  For CBERS-4A (a = y_b, n0 = -z_b) that is
``alpha = atan2(-s_x, -s_z)``: zero with the Sun at zenith, +90 deg with the Sun behind
(-x_b), and the array turns once per orbit relative to the body.
"""

from __future__ import annotations

import functools

import numpy as np

from ._kernels import sparse_dot
from ._validate import broadcast_vectors, finite_array, nonzero_vectors, vectors3

__all__ = [
    "nadir_frame",
    "nadir_axes",
    "sun_in_body",
    "array_angle_rad",
    "array_normal",
    "array_angle_components",
    "nadir_axes_components",
    "BODY_FROM_PRINCIPAL",
]

# v_body = BODY_FROM_PRINCIPAL @ v_principal for the report's principal frame with
# theta = u (x* = r_hat, y* = local horizontal, z* = orbit normal).
BODY_FROM_PRINCIPAL = np.array([[0.0, 1.0, 0.0],
                                [0.0, 0.0, -1.0],
                                [-1.0, 0.0, 0.0]])
BODY_FROM_PRINCIPAL.setflags(write=False)


_vectors = vectors3


def _unit3(x, name: str) -> np.ndarray:
    arr = _vectors(x, name)
    if arr.shape != (3,):
        raise ValueError(f"{name}: expected one 3-vector, got shape {arr.shape}")
    norm = float(np.sqrt(arr @ arr))
    if abs(norm - 1.0) > 1e-6:
        raise ValueError(f"{name}: must be a unit vector (norm within 1e-6 of 1), got norm {norm!r}")
    return arr / norm


def nadir_axes_components(rx, ry, rz, vx, vy, vz, r2=None, out=None):
    """The nadir axes in component form, for 1-D arrays of one length (the inner step of
    :mod:`cbers_srp.geometry`, which passes |r|^2 as ``r2`` when it has it): the same
    formulas as :func:`nadir_axes` (Markley & Crassidis 2014 Eq. 2.77), unchecked.

    Returns ``(axes, h, |h|, |r|)``: ``axes`` of shape ``(3, 3, N)`` with ``axes[i, j]`` the
    inertial component j of body axis i (x_b, y_b, z_b), written into ``out`` when given
    (a ``(3, 3, N)`` array); ``h = r x v`` as a tuple of three arrays.
    """
    tmp = np.empty(np.shape(rx))
    hx = np.multiply(ry, vz)
    hx -= np.multiply(rz, vy, out=tmp)
    hy = np.multiply(rz, vx)
    hy -= np.multiply(rx, vz, out=tmp)
    hz = np.multiply(rx, vy)
    hz -= np.multiply(ry, vx, out=tmp)
    hn = np.multiply(hx, hx)
    hn += np.multiply(hy, hy, out=tmp)
    hn += np.multiply(hz, hz, out=tmp)
    hn = np.sqrt(hn)
    if r2 is None:
        r2 = rx * rx
        r2 += ry * ry
        r2 += rz * rz
    rn = np.sqrt(r2)
    ih = -1.0 / hn
    ir = -1.0 / rn
    axes = np.empty((3, 3) + np.shape(rx)) if out is None else out
    h = (hx, hy, hz)
    r = (rx, ry, rz)
    for j in range(3):  # (axes[i, j, ...]: 0-d views too, for scalar input)
        np.multiply(h[j], ih, out=axes[1, j, ...])
        np.multiply(r[j], ir, out=axes[2, j, ...])
    y, z = axes[1], axes[2]
    for i, (a, b) in enumerate(((1, 2), (2, 0), (0, 1))):  # x = y cross z
        np.multiply(y[a, ...], z[b, ...], out=axes[0, i, ...])
        axes[0, i, ...] -= np.multiply(y[b, ...], z[a, ...], out=tmp)
    return axes, (hx, hy, hz), hn, rn


def nadir_axes(r_km, v_km_s):
    """The body axes x_b, y_b, z_b of the nadir-pointing attitude, each ``(..., 3)`` in the
    inertial components of ``r_km`` (position, km) and ``v_km_s`` (velocity, km/s).

    z_b = -r/|r|, y_b = -h/|h| with h = r x v, x_b = y_b x z_b (Markley & Crassidis 2014
    Eq. 2.77, LVLH).  Raises ``ValueError`` for r = 0 or r parallel to v.
    """
    r, v = broadcast_vectors(_vectors(r_km, "r_km"), "r_km", _vectors(v_km_s, "v_km_s"), "v_km_s")
    with np.errstate(divide="ignore", invalid="ignore"):
        axes, _, hn, rn = nadir_axes_components(*(r[..., i] for i in range(3)),
                                                *(v[..., i] for i in range(3)))
    if np.any(rn == 0.0):
        raise ValueError("r_km: the position must not be zero")
    vn = np.sqrt(np.sum(v * v, axis=-1))
    if np.any(hn <= 1e-12 * rn * vn):
        raise ValueError("v_km_s: the velocity must not be parallel to the position "
                         "(no orbit plane)")
    return tuple(np.moveaxis(axes[i], 0, -1) for i in range(3))


def nadir_frame(r_km, v_km_s) -> np.ndarray:
    """Rotation matrix inertial -> body of the nadir-pointing attitude, ``(..., 3, 3)``.

    Rows are the body axes (x_b along track, y_b = -orbit normal, z_b nadir) in the
    inertial components of ``r_km`` and ``v_km_s`` (TEME for SGP4), so
    ``v_body = A @ v_inertial``.  Markley & Crassidis (2014) Eq. 2.77 (LVLH); at theta = u
    it is ``BODY_FROM_PRINCIPAL`` times the report's principal frame (module docstring).
    """
    x, y, z = nadir_axes(r_km, v_km_s)
    return np.stack([x, y, z], axis=-2)


def sun_in_body(frame, sun_dir) -> np.ndarray:
    """The Sun direction in body axes, ``A @ s``, ``(..., 3)``.

    ``frame``: rotation matrices inertial -> body ``(..., 3, 3)`` (:func:`nadir_frame`);
    ``sun_dir``: unit vectors from the satellite toward the Sun in the same inertial
    frame ``(..., 3)``.  (Markley & Crassidis 2014 Eq. 2.11.)
    """
    a = finite_array(frame, "frame", expected="rotation matrices of shape (..., 3, 3)")
    if a.ndim < 2 or a.shape[-2:] != (3, 3):
        raise ValueError(f"frame: expected rotation matrices of shape (..., 3, 3), got {a.shape}")
    s = nonzero_vectors(sun_dir, "sun_dir", what="the direction toward the Sun")
    try:
        np.broadcast_shapes(a.shape[:-1], s.shape)
    except ValueError as exc:
        raise ValueError(f"frame {a.shape} and sun_dir {s.shape} do not broadcast") from exc
    return np.einsum("...ij,...j->...i", a, s)


def array_angle_rad(sun_body, axis=(0.0, 1.0, 0.0), zero_normal=(0.0, 0.0, -1.0)):
    """Single-axis Sun-tracking angle of a solar array, rad in (-pi, pi].

    ``alpha = atan2(s . (a x n0), s . n0)`` with ``sun_body`` s (unit vectors toward the
    Sun in body axes, ``(..., 3)``), ``axis`` a the array's rotation axis and
    ``zero_normal`` n0 its front normal at alpha = 0 (perpendicular to a).  The normal
    ``n(alpha) = n0 cos(alpha) + (a x n0) sin(alpha)`` is then the projection of s on the
    plane perpendicular to a, normalised: the largest cos(incidence) one axis allows
    (``sqrt(1 - (s . a)^2)``).  Defaults are CBERS-4A's: a = y_b, n0 = -z_b (zenith), so
    ``alpha = atan2(-s_x, -s_z)``.  With the Sun exactly on the axis the angle is 0
    (atan2(0, 0)): any angle is then edge-on.  A scalar-shaped (3,) input gives a float.
    A zero ``sun_body`` vector has no direction and is refused (``ValueError``).
    """
    s = nonzero_vectors(sun_body, "sun_body", what="the direction toward the Sun")
    a = _unit3(axis, "axis")
    n0 = _unit3(zero_normal, "zero_normal")
    if abs(float(a @ n0)) > 1e-9:
        raise ValueError("zero_normal: must be perpendicular to axis")
    m0 = np.cross(a, n0)
    sn = s[..., 0] * n0[0] + s[..., 1] * n0[1] + s[..., 2] * n0[2]
    sm = s[..., 0] * m0[0] + s[..., 1] * m0[1] + s[..., 2] * m0[2]
    out = np.arctan2(sm, sn)
    return float(out) if out.ndim == 0 else out


def array_normal(array_angle, axis=(0.0, 1.0, 0.0), zero_normal=(0.0, 0.0, -1.0)) -> np.ndarray:
    """Front normal of the array at angle ``array_angle`` (rad), body axes, ``angle.shape + (3,)``:
    ``n0 cos(alpha) + (a x n0) sin(alpha)`` (Rodrigues' formula, Markley & Crassidis 2014
    Eq. 2.109, for n0 perpendicular to a)."""
    alpha = finite_array(array_angle, "array_angle", expected="angles in rad", what="angle")
    a = _unit3(axis, "axis")
    n0 = _unit3(zero_normal, "zero_normal")
    if abs(float(a @ n0)) > 1e-9:
        raise ValueError("zero_normal: must be perpendicular to axis")
    m0 = np.cross(a, n0)
    return np.cos(alpha)[..., None] * n0 + np.sin(alpha)[..., None] * m0


@functools.lru_cache(maxsize=64)
def _tracking_basis(axis: tuple, zero_normal: tuple):
    """n0 and a x n0 of :func:`array_angle_components` (once per spacecraft)."""
    n0 = np.array(zero_normal)
    return n0, np.cross(np.array(axis), n0)


def array_angle_components(sx, sy, sz, axis=(0.0, 1.0, 0.0), zero_normal=(0.0, 0.0, -1.0),
                           alpha_out=None):
    """Cosine, sine and angle (rad) of the single-axis tracking angle of
    :func:`array_angle_rad` for the Sun's body components ``sx, sy, sz`` (1-D arrays of one
    length), the cosine and sine without trigonometry: the normal is the Sun's projection
    on the plane perpendicular to ``axis``, normalised.  With the Sun on the axis every
    angle is edge-on: alpha = 0 (cos 1, sin 0).  ``alpha_out``: an array for the angle.
    ``axis`` and ``zero_normal`` are used as given (checked by :func:`array_angle_rad` and
    by :class:`cbers_srp.spacecraft.Spacecraft`)."""
    n0, m0 = _tracking_basis(tuple(map(float, axis)), tuple(map(float, zero_normal)))
    s = (sx, sy, sz)
    sn = sparse_dot(n0, s)
    sm = sparse_dot(m0, s)
    if sn is None or sm is None:  # n0 or a x n0 is zero: bad axes (refused upstream)
        raise ValueError("zero_normal: must be a unit vector perpendicular to axis")
    # |(sn, sm)| by sqrt, not np.hypot (several times slower): components of a unit vector,
    # far from overflow and underflow.
    rho = sn * sn
    rho += sm * sm
    np.sqrt(rho, out=rho)
    alpha = np.arctan2(sm, sn, out=alpha_out)
    if rho.all():  # the usual case: no np.where passes
        return sn / rho, sm / rho, alpha
    edge_on = rho == 0.0
    safe = np.where(edge_on, 1.0, rho)
    return np.where(edge_on, 1.0, sn / safe), np.where(edge_on, 0.0, sm / safe), alpha
