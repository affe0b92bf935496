"""Spacecraft as a set of flat facets, with a solar array that turns about one body axis
(the report's "painel girante", Sec. 6.2), and the CBERS-4A model built from public
figures.

Frame: body axes of :mod:`cbers_srp.attitude` (x_b along track, y_b = -orbit normal,
z_b nadir).  Lengths in m, areas in m^2, masses in kg.  Every facet carries its area,
its outward unit normal, its centre of pressure relative to the centre of mass, and its
specular and diffuse reflection coefficients (Cs = beta gamma, Cd = gamma (1 - beta) in
the report's symbols, Sec. 5.2; Markley & Crassidis 2014 Sec. 3.3.6.3).  Facets marked
``articulated`` belong to the solar array: their normals turn with the array angle
about ``array_axis`` (see :meth:`Spacecraft.facet_normals`).  The same facets serve
the solar-pressure model here and, later, the albedo and aerodynamic models (issue 7).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ._validate import finite_array, finite_float, real_array, shown

__all__ = ["Facet", "Spacecraft", "cbers4a", "check_inertia", "CBERS4A_ASSUMPTIONS",
           "CBERS4A_INERTIA_ASSUMPTIONS", "CBERS4A_NAME"]


def _vec3(x, name: str) -> np.ndarray:
    arr = real_array(x, name, "a 3-vector of reals")
    if arr.shape != (3,) or not np.all(np.isfinite(arr)):
        raise ValueError(f"{name}: expected a finite 3-vector, got {x!r}")
    return arr


def _unit3(x, name: str) -> np.ndarray:
    arr = _vec3(x, name)
    norm = float(np.linalg.norm(arr))
    if abs(norm - 1.0) > 1e-6:
        raise ValueError(f"{name}: must be a unit vector (norm within 1e-6 of 1), got norm {norm!r}")
    return arr / norm


def check_inertia(x, name: str = "inertia_kg_m2", rigid: bool = True) -> np.ndarray:
    """``x`` as a 3 x 3 inertia tensor, kg m^2: finite, symmetric (to 1e-9 of its largest
    entry), positive definite and, for a whole rigid body (``rigid``), with principal moments
    that obey the triangle inequality I1 + I2 >= I3 (Markley & Crassidis 2014 Sec. 3.1.3);
    else ``ValueError`` naming ``name`` and what is wrong.  Also takes a stack
    ``(..., 3, 3)`` (every tensor is checked)."""
    arr = real_array(x, name, "a 3 x 3 tensor of numbers")  # strings and booleans refused
    if arr.ndim < 2 or arr.shape[-2:] != (3, 3) or not np.all(np.isfinite(arr)):
        raise ValueError(f"{name}: expected a finite 3 x 3 tensor, got shape {arr.shape}")
    scale = float(np.abs(arr).max()) if arr.size else 0.0
    if not np.all(np.abs(arr - np.swapaxes(arr, -1, -2)) <= 1e-9 * max(scale, 1e-300)):
        raise ValueError(f"{name}: an inertia tensor must be symmetric (I_ij = I_ji)")
    moments = np.linalg.eigvalsh(arr)
    if np.any(moments <= 0.0):
        bad = moments[np.any(moments <= 0.0, axis=-1)].reshape(-1, 3)[0]
        raise ValueError(f"{name}: not positive definite (principal moments "
                         f"{', '.join(f'{m:.6g}' for m in bad)} kg m^2); every principal "
                         "moment of inertia must be > 0")
    if rigid and np.any(moments[..., 0] + moments[..., 1] < moments[..., 2] * (1.0 - 1e-9)):
        raise ValueError(f"{name}: principal moments break the triangle inequality "
                         "I1 + I2 >= I3 that every rigid body obeys")
    return arr


@dataclass(frozen=True)
class Facet:
    """One flat facet.

    * ``name``: label (e.g. ``"+x"``, ``"array front"``).
    * ``area_m2``: area, m^2, >= 0.
    * ``normal``: outward unit normal in body axes (for an articulated facet, at array
      angle 0).
    * ``r_cp_m``: centre of pressure relative to the centre of mass, body axes, m (the
      facet's centroid: uniform pressure over a flat facet).
    * ``specular``, ``diffuse``: reflection coefficients Cs, Cd in [0, 1], Cs + Cd <= 1.
    * ``articulated``: True for solar-array facets that turn with the array angle.
    * ``edge``: unit vector in the facet's plane along its first side (for drawing);
      ``size_m``: (length along ``edge``, length along ``normal x edge``), m.  The two
      sides' product must equal the area.
    """

    name: str
    area_m2: float
    normal: tuple
    r_cp_m: tuple
    specular: float
    diffuse: float
    articulated: bool = False
    edge: tuple | None = None
    size_m: tuple | None = None

    def __post_init__(self):
        if not (np.isfinite(self.area_m2) and self.area_m2 >= 0.0):
            raise ValueError(f"area_m2: facet {self.name!r} needs a finite area >= 0, "
                             f"got {shown(self.area_m2)}")
        n = _unit3(self.normal, f"normal of facet {self.name!r}")
        _vec3(self.r_cp_m, f"r_cp_m of facet {self.name!r}")
        for value, what in ((self.specular, "specular"), (self.diffuse, "diffuse")):
            if not (np.isfinite(value) and 0.0 <= value <= 1.0):
                raise ValueError(f"{what}: facet {self.name!r} needs a coefficient in [0, 1], "
                                 f"got {shown(value)}")
        if self.specular + self.diffuse > 1.0 + 1e-12:
            raise ValueError(f"specular, diffuse: facet {self.name!r} reflects more than it receives "
                             f"(Cs + Cd = {float(self.specular + self.diffuse):g} > 1)")
        if (self.edge is None) != (self.size_m is None):
            raise ValueError(f"edge, size_m: facet {self.name!r} needs both or neither")
        if self.edge is not None:
            e = _unit3(self.edge, f"edge of facet {self.name!r}")
            if abs(float(e @ n)) > 1e-9:
                raise ValueError(f"edge: facet {self.name!r} edge must lie in the facet's plane")
            a, b = (float(x) for x in self.size_m)
            if not (a > 0 and b > 0 and abs(a * b - self.area_m2) <= 1e-9 * max(1.0, self.area_m2)):
                raise ValueError(f"size_m: facet {self.name!r} sides {self.size_m!r} must be positive "
                                 f"and multiply to area_m2 = {shown(self.area_m2)}")


@dataclass(frozen=True)
class Spacecraft:
    """A set of facets, a mass, and the solar array's rotation axis.

    * ``facets``: the :class:`Facet` tuple.
    * ``mass_kg``: total mass (not used by the SRP torque; kept for the dynamics and the
      environment chapter).
    * ``array_axis``: unit vector of the array's rotation axis, body axes; the array
      turns by the angle alpha, right-handed about it.
    * ``array_zero_normal``: the array's front normal at alpha = 0 (perpendicular to
      ``array_axis``); at angle alpha it is ``n0 cos(alpha) + (a x n0) sin(alpha)``.
    * ``array_pivot_m``: a point of the rotation axis, relative to the centre of mass, m.
      Articulated facets must have their centre of pressure on this axis (a wing that
      turns about its own centre line, as CBERS's does), so their lever arms do not move.
    * ``assumptions``: text lines that say what is assumed (shown in the book).

    Mass properties (what the gravity-gradient torque and the attitude dynamics need):

    * ``inertia_kg_m2``: the inertia tensor about the centre of mass, body axes, kg m^2,
      with the array at angle 0 (3 x 3, symmetric, positive definite, principal moments
      obeying the triangle inequality); None when unknown (then the torques that need it
      refuse this spacecraft, naming it).
    * ``array_inertia_kg_m2``: the articulated array's own inertia about its own centre of
      mass, body axes at angle 0, kg m^2 (None: the array's turning does not change the
      inertia).  Its centre of mass lies on the rotation axis (as its facets' centres of
      pressure do), so only its orientation moves: :meth:`inertia_at` gives
      ``I(alpha) = I0 - J0 + R(alpha) J0 R(alpha)^T``, R the rotation by alpha about
      ``array_axis`` (Rodrigues' formula).
    * ``centre_of_mass_m``: where the centre of mass lies in the structure's own frame (for
      :func:`cbers4a` the body box's centre), m; every ``r_cp_m`` and ``array_pivot_m`` is
      already relative to the centre of mass, so the torques are about it.

    Arrays for vectorised use (K facets): ``area_m2`` (K,), ``normals`` (K, 3) at
    alpha = 0, ``normals_quarter`` (K, 3) = ``a x n0`` for articulated facets (zero for
    fixed ones), ``r_cp_m`` (K, 3), ``specular`` (K,), ``diffuse`` (K,),
    ``articulated`` (K,) bool, ``names`` (K,).
    """

    name: str
    facets: tuple
    mass_kg: float
    array_axis: tuple = (0.0, 1.0, 0.0)
    array_zero_normal: tuple = (0.0, 0.0, -1.0)
    array_pivot_m: tuple = (0.0, 0.0, 0.0)
    assumptions: tuple = ()
    inertia_kg_m2: object = field(default=None, repr=False, compare=False)
    array_inertia_kg_m2: object = field(default=None, repr=False, compare=False)
    centre_of_mass_m: tuple = (0.0, 0.0, 0.0)
    area_m2: np.ndarray = field(init=False, repr=False, compare=False)
    normals: np.ndarray = field(init=False, repr=False, compare=False)
    normals_quarter: np.ndarray = field(init=False, repr=False, compare=False)
    r_cp_m: np.ndarray = field(init=False, repr=False, compare=False)
    specular: np.ndarray = field(init=False, repr=False, compare=False)
    diffuse: np.ndarray = field(init=False, repr=False, compare=False)
    articulated: np.ndarray = field(init=False, repr=False, compare=False)
    names: tuple = field(init=False, repr=False, compare=False)

    def __post_init__(self):
        facets = tuple(self.facets)
        if not facets or not all(isinstance(f, Facet) for f in facets):
            raise ValueError("facets: expected a non-empty sequence of Facet")
        if not (np.isfinite(self.mass_kg) and self.mass_kg > 0):
            raise ValueError(f"mass_kg: must be positive, got {shown(self.mass_kg)}")
        a = _unit3(self.array_axis, "array_axis")
        n0 = _unit3(self.array_zero_normal, "array_zero_normal")
        if abs(float(a @ n0)) > 1e-9:
            raise ValueError("array_zero_normal: must be perpendicular to array_axis")
        pivot = _vec3(self.array_pivot_m, "array_pivot_m")
        normals = np.array([f.normal for f in facets], dtype=float)
        normals /= np.linalg.norm(normals, axis=1, keepdims=True)
        art = np.array([f.articulated for f in facets], dtype=bool)
        r_cp = np.array([f.r_cp_m for f in facets], dtype=float)
        for f, n, r in zip(facets, normals, r_cp, strict=True):
            if not f.articulated:
                continue
            if abs(float(n @ a)) > 1e-9:
                raise ValueError(f"normal: articulated facet {f.name!r} must contain the array "
                                 "axis (normal perpendicular to array_axis)")
            d = (r - pivot) - float((r - pivot) @ a) * a
            if float(np.linalg.norm(d)) > 1e-9:
                raise ValueError(f"r_cp_m: articulated facet {f.name!r} must have its centre of "
                                 "pressure on the array's rotation axis")
        quarter = np.where(art[:, None], np.cross(a, normals), 0.0)
        object.__setattr__(self, "facets", facets)
        object.__setattr__(self, "array_axis", tuple(a))
        object.__setattr__(self, "array_zero_normal", tuple(n0))
        object.__setattr__(self, "area_m2", np.array([f.area_m2 for f in facets], dtype=float))
        object.__setattr__(self, "normals", normals)
        object.__setattr__(self, "normals_quarter", quarter)
        object.__setattr__(self, "r_cp_m", r_cp)
        object.__setattr__(self, "specular", np.array([f.specular for f in facets], dtype=float))
        object.__setattr__(self, "diffuse", np.array([f.diffuse for f in facets], dtype=float))
        object.__setattr__(self, "articulated", art)
        object.__setattr__(self, "names", tuple(f.name for f in facets))
        for arr in (self.area_m2, self.normals, self.normals_quarter, self.r_cp_m,
                    self.specular, self.diffuse, self.articulated):
            arr.setflags(write=False)
        self._set_mass_properties()

    def _set_mass_properties(self):
        object.__setattr__(self, "centre_of_mass_m",
                           tuple(_vec3(self.centre_of_mass_m, "centre_of_mass_m")))
        for name in ("inertia_kg_m2", "array_inertia_kg_m2"):
            value = getattr(self, name)
            if value is not None:
                arr = check_inertia(value, name, rigid=name == "inertia_kg_m2")
                arr.setflags(write=False)
                object.__setattr__(self, name, arr)
        if self.array_inertia_kg_m2 is not None and self.inertia_kg_m2 is None:
            raise ValueError("array_inertia_kg_m2: give inertia_kg_m2 (the whole spacecraft's) too")

    def inertia_at(self, array_angle_rad=0.0) -> np.ndarray:
        """The inertia tensor about the centre of mass, body axes, kg m^2, at the array
        angles ``array_angle_rad`` (rad, any shape): ``angle.shape + (3, 3)``;
        ``I0 - J0 + R J0 R^T`` with R the rotation by alpha about ``array_axis``
        (Rodrigues' formula, Markley & Crassidis 2014 Eq. 2.109; the parallel-axis term of
        the array does not change, its centre being on the axis).  ``ValueError`` when the
        spacecraft carries no inertia."""
        if self.inertia_kg_m2 is None:
            raise ValueError(f"spacecraft: {self.name!r} carries no inertia_kg_m2 "
                             "(give Spacecraft(..., inertia_kg_m2=...))")
        alpha = finite_array(array_angle_rad, "array_angle_rad", expected="angles in rad")
        i0 = np.asarray(self.inertia_kg_m2)
        if self.array_inertia_kg_m2 is None:
            return np.broadcast_to(i0, alpha.shape + (3, 3)).copy()
        j0 = np.asarray(self.array_inertia_kg_m2)
        a = np.asarray(self.array_axis)
        k = np.array([[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]])
        c = np.cos(alpha)[..., None, None]
        s = np.sin(alpha)[..., None, None]
        rot = np.eye(3) + s * k + (1.0 - c) * (k @ k)
        return (i0 - j0) + rot @ j0 @ np.swapaxes(rot, -1, -2)

    def inertia_terms(self) -> dict[str, np.ndarray]:
        """The inertia of :meth:`inertia_at` as constant (3, 3) tensors to be weighted by
        the array angle's cosine c and sine s: ``I(alpha) = T["1"] + s T["s"] + c T["c"] +
        s^2 T["ss"] + s c T["sc"] + c^2 T["cc"]`` (R = P + s K + c Q with P = 1 + K^2,
        Q = -K^2 in Rodrigues' formula; every product of R J0 R^T); only ``"1"`` without an
        array inertia.  For runs of epochs that have c and s already (the geometry)."""
        if self.inertia_kg_m2 is None:
            raise ValueError(f"spacecraft: {self.name!r} carries no inertia_kg_m2 "
                             "(give Spacecraft(..., inertia_kg_m2=...))")
        i0 = np.asarray(self.inertia_kg_m2, dtype=float)
        if self.array_inertia_kg_m2 is None:
            return {"1": i0}
        j0 = np.asarray(self.array_inertia_kg_m2, dtype=float)
        a = np.asarray(self.array_axis, dtype=float)
        k = np.array([[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]])
        f = {"": np.eye(3) + k @ k, "s": k, "c": -(k @ k)}

        def pair(x, y):
            m = f[x] @ j0 @ f[y].T
            return m if x == y else m + f[y] @ j0 @ f[x].T

        return {"1": i0 - j0 + pair("", ""), "s": pair("", "s"), "c": pair("", "c"),
                "ss": pair("s", "s"), "sc": pair("s", "c"), "cc": pair("c", "c")}

    def facet_normals(self, array_angle_rad=0.0) -> np.ndarray:
        """Outward unit normals of every facet in body axes, ``angle.shape + (K, 3)``.

        Articulated facets: ``n(alpha) = n0 cos(alpha) + (a x n0) sin(alpha)`` (Rodrigues'
        formula for n0 perpendicular to the axis a; Markley & Crassidis 2014 Eq. 2.109);
        fixed facets keep ``n0``.
        """
        alpha = finite_array(array_angle_rad, "array_angle_rad", expected="angles in rad",
                             what="value")
        c = np.cos(alpha)[..., None, None]
        s = np.sin(alpha)[..., None, None]
        art = self.articulated[:, None]
        return np.where(art, self.normals * c + self.normals_quarter * s, self.normals)

    def polygons_m(self, array_angle_rad: float = 0.0) -> dict:
        """Corners of every drawable facet in body axes relative to the centre of mass, m,
        at the given array angle: ``{name: (4, 3) array}``, counter-clockwise about the
        outward normal.  Facets without ``edge``/``size_m`` are left out."""
        alpha = finite_float(array_angle_rad, "array_angle_rad")
        a = np.array(self.array_axis)
        normals = self.facet_normals(alpha)
        out = {}
        for k, f in enumerate(self.facets):
            if f.edge is None:
                continue
            e1 = np.array(f.edge, dtype=float)
            if f.articulated:
                # Rodrigues' rotation of the edge about the array axis.
                e1 = (e1 * np.cos(alpha) + np.cross(a, e1) * np.sin(alpha)
                      + a * (a @ e1) * (1.0 - np.cos(alpha)))
            n = normals[k]
            e2 = np.cross(n, e1)
            la, lb = (float(x) for x in f.size_m)
            c = self.r_cp_m[k]
            out[f.name] = np.array([c - 0.5 * la * e1 - 0.5 * lb * e2,
                                    c + 0.5 * la * e1 - 0.5 * lb * e2,
                                    c + 0.5 * la * e1 + 0.5 * lb * e2,
                                    c - 0.5 * la * e1 + 0.5 * lb * e2])
        return out

    def table(self):
        """The facets as a pandas DataFrame (one row per facet) for the book."""
        import pandas as pd

        return pd.DataFrame({
            "facet": self.names,
            "area_m2": self.area_m2,
            "normal_x": self.normals[:, 0], "normal_y": self.normals[:, 1],
            "normal_z": self.normals[:, 2],
            "r_cp_x_m": self.r_cp_m[:, 0], "r_cp_y_m": self.r_cp_m[:, 1],
            "r_cp_z_m": self.r_cp_m[:, 2],
            "specular": self.specular, "diffuse": self.diffuse,
            "articulated": self.articulated,
        })


# --- CBERS-4A ----------------------------------------------------------------------------

# Body: "Body dimensions (1.8 x 2.0 x 2.2) m" (INPE, CBERS-1, 2 and 2B description,
# cbers.inpe.br/ingles/satellites/description_cbers1_2_2b.php); the same box is given for
# CBERS-4 ("formato de um cubo com arestas de 1,8 x 2,0 x 2,2 m", pt.wikipedia, CBERS-4),
# and INPE's CBERS-04A description says its configuration "e parecida com a dos satelites
# CBERS-3&4" (gov.br/inpe, CBERS 04A, Descricao).
BODY_X_M, BODY_Y_M, BODY_Z_M = 1.8, 2.0, 2.2
# Solar array: one wing of 6.3 m x 2.6 m (report Fig. 6.9 caption; INPE CBERS-1/2 table;
# Orbital Engenharia 2019, "Gerador Solar e integrado ao Satelite CBERS 4A": 6.3 x 2.6 m,
# "mais de 16 metros quadrados", 55 kg, triple-junction cells).
ARRAY_LENGTH_M, ARRAY_WIDTH_M = 6.3, 2.6
ARRAY_MASS_KG = 55.0
# Total mass 1730 kg (report ch. 4, after CBERS/INPE 2020); the body carries the rest.
CBERS4A_MASS_KG = 1730.0
BODY_MASS_KG = CBERS4A_MASS_KG - ARRAY_MASS_KG
CBERS4A_NAME = "CBERS-4A"
"""The name of :func:`cbers4a`'s spacecraft: the Fuming-Kuga model holds for it only."""
# Gap from the body's -y face to the array's inner edge (the yoke): no public figure;
# assumed 0.5 m from the CBERS drawings' short yoke.  See fuming_kuga_implied_lever_arm_m.
ARRAY_YOKE_M = 0.5

# Optical coefficients.  Solar cells: solar absorptance 0.88 for GaAs cells (Fortescue,
# Swinerd & Stark 2011, Spacecraft Systems Engineering 4th ed., Table 11.3), so 0.12
# reflected, assumed mostly specular off the cover glass (0.10 specular, 0.02 diffuse).
ARRAY_FRONT_SPECULAR, ARRAY_FRONT_DIFFUSE = 0.10, 0.02
# Array back (CFRP substrate, Orbital Engenharia 2019): assumed absorptance 0.90, the rest
# diffuse.
ARRAY_BACK_SPECULAR, ARRAY_BACK_DIFFUSE = 0.0, 0.10
# Body: multilayer insulation with an aluminized-Kapton outer layer, Kapton outside, solar
# absorptance 0.40 (Fortescue et al. 2011, Table 11.3): 0.60 reflected, split evenly
# between specular and diffuse (assumed: wrinkled film).
BODY_SPECULAR, BODY_DIFFUSE = 0.30, 0.30

CBERS4A_ASSUMPTIONS = (
    "Attitude: nadir pointing, body axes x_b along track, y_b = -orbit normal, z_b nadir "
    "(cbers_srp.attitude); the same axes as the Fuming-Kuga model (Eq. 5.12-5.14).",
    "Body: a box of 1.8 m (x_b) x 2.0 m (y_b) x 2.2 m (z_b), the CBERS-1/2/2B/4 box "
    "(INPE); the assignment of the three sides to the axes is assumed.",
    "Solar array: one flat wing of 6.3 m x 2.6 m (report Fig. 6.9) on the -y_b side (the "
    "side of the Sun for a 10:30 descending-node orbit), its long side along y_b, its "
    "inner edge 0.5 m from the body (assumed yoke), turning about the y_b axis through "
    "its centre line (x_b = z_b = 0 of the body's centre) to follow the Sun.",
    "Array angle: the array normal is the projection of the Sun direction on the x_b-z_b "
    "plane (ideal single-axis tracking); zero with the normal toward zenith (-z_b).",
    "Centre of mass: the body's 1675 kg at its geometric centre plus the array's 55 kg at "
    "its centre (Orbital Engenharia 2019), total 1730 kg (report ch. 4).",
    "Optics: solar cells absorb 0.88 (GaAs, Fortescue et al. 2011 Table 11.3), reflect "
    "0.10 specularly and 0.02 diffusely; array back absorbs 0.90, diffuse 0.10; body MLI "
    "(aluminized Kapton, Kapton outside) absorbs 0.40, reflects 0.30 specular + 0.30 "
    "diffuse.",
    "Left out: antennas, camera apertures, thermal re-emission, self-shadowing of the "
    "body by the array and of the array by the body, array flexibility.",
)


CBERS4A_INERTIA_ASSUMPTIONS = (
    "Geometry and masses of spacecraft.cbers4a(): body box 1.8 (x_b) x 2.0 (y_b) x 2.2 (z_b) m "
    "of 1675 kg, one 6.3 m x 2.6 m wing of 55 kg (Orbital Engenharia 2019), 1730 kg in all "
    "(report ch. 4), inner edge of the wing 0.5 m from the body (yoke).",
    "Body: a homogeneous solid box (I = m (b^2 + c^2) / 12 about each centre axis); real "
    "spacecraft concentrate mass nearer the centre, so these are upper-end values.",
    "Array: a homogeneous thin plate turning about y_b through its centre line: "
    "m L^2 / 12 about the width axis, m w^2 / 12 about its long axis y_b, m (L^2 + w^2) / 12 "
    "about its normal; rotated with the array angle, so I_xx, I_zz and I_xz follow it.",
    "Yoke: massless (its mass, unknown, is inside the body's 1675 kg, as in cbers4a()'s "
    "centre of mass); propellant, antennas and the cameras are inside the box.",
    "Parallel-axis theorem about the centre of mass of cbers4a() (0.148 m from the body's "
    "centre toward the array).",
)


def _cbers4a_inertia(array_centre_y: float, cm_y: float):
    """(whole inertia at angle 0, the array's own inertia) about the centre of mass, body
    axes, kg m^2 (``CBERS4A_INERTIA_ASSUMPTIONS``): a solid box and a thin plate, each
    moved by the parallel-axis theorem ``I = I_c + m (|d|^2 E - d d^T)``."""
    bx, by, bz = BODY_X_M, BODY_Y_M, BODY_Z_M
    mb, ma = BODY_MASS_KG, ARRAY_MASS_KG
    body = np.diag([mb * (by ** 2 + bz ** 2) / 12.0, mb * (bx ** 2 + bz ** 2) / 12.0,
                    mb * (bx ** 2 + by ** 2) / 12.0])
    # Plate at angle 0: width along x_b, length along y_b, normal along z_b.
    length, width = ARRAY_LENGTH_M, ARRAY_WIDTH_M
    plate = np.diag([ma * length ** 2 / 12.0, ma * width ** 2 / 12.0,
                     ma * (length ** 2 + width ** 2) / 12.0])
    shift = np.diag([1.0, 0.0, 1.0])  # |d|^2 E - d d^T for d along y_b, per unit d^2
    db, da = -cm_y, array_centre_y - cm_y
    whole = body + mb * db * db * shift + plate + ma * da * da * shift
    return whole, plate


def _box_facets(dx, dy, dz, centre, specular, diffuse):
    """Six outward-facing faces of a box of sides dx, dy, dz centred at ``centre``."""
    faces = []
    half = np.array([dx, dy, dz]) / 2.0
    sides = np.array([dx, dy, dz])
    for axis, label in enumerate("xyz"):
        other = [i for i in range(3) if i != axis]
        for sign in (+1.0, -1.0):
            n = np.zeros(3)
            n[axis] = sign
            c = np.array(centre, dtype=float)
            c[axis] += sign * half[axis]
            e1 = np.zeros(3)
            e1[other[0]] = 1.0
            la, lb = sides[other[0]], sides[other[1]]
            faces.append(Facet(name=f"{'+' if sign > 0 else '-'}{label}", area_m2=float(la * lb),
                               normal=tuple(n), r_cp_m=tuple(c), specular=specular,
                               diffuse=diffuse, edge=tuple(e1), size_m=(float(la), float(lb))))
    return faces


def cbers4a(yoke_m: float = ARRAY_YOKE_M) -> Spacecraft:
    """The CBERS-4A facet model from public figures (sources in the module's comments).

    Body axes of :mod:`cbers_srp.attitude`; every centre of pressure is relative to the
    estimated centre of mass.  Eight facets: the six body faces and the array's front
    (cells) and back.  ``yoke_m`` sets the assumed gap between the body's -y face and the
    array's inner edge (m).  What is assumed (listed in ``.assumptions`` and in
    ``CBERS4A_ASSUMPTIONS``):

    * nadir pointing; x_b along track, y_b = -orbit normal, z_b nadir;
    * body box 1.8 x 2.0 x 2.2 m along x_b, y_b, z_b (INPE; axis assignment assumed);
    * one 6.3 m x 2.6 m wing (report Fig. 6.9) on -y_b, long side along y_b, inner edge
      ``yoke_m`` (0.5 m assumed) from the body, turning about y_b through its centre line;
    * centre of mass: body 1675 kg at its centre, array 55 kg at its centre (1730 kg);
    * inertia: a solid box and a thin plate (``CBERS4A_INERTIA_ASSUMPTIONS``), the plate's
      share turning with the array (:meth:`Spacecraft.inertia_at`);
    * optics: cells 0.88 absorbed / 0.10 specular / 0.02 diffuse; array back 0.90 / 0 /
      0.10; body MLI 0.40 / 0.30 / 0.30;
    * no self-shadowing, antennas, thermal re-emission or flexibility.
    """
    if not (np.isfinite(yoke_m) and yoke_m >= 0.0):
        raise ValueError(f"yoke_m: must be a finite length >= 0, got {shown(yoke_m)}")
    array_centre_y = -(BODY_Y_M / 2.0 + yoke_m + ARRAY_LENGTH_M / 2.0)  # from the body centre
    # The body's mass sits at its centre, so only the array moves the centre of mass.
    cm = np.array([0.0, ARRAY_MASS_KG * array_centre_y / CBERS4A_MASS_KG, 0.0])
    body = _box_facets(BODY_X_M, BODY_Y_M, BODY_Z_M, -cm, BODY_SPECULAR, BODY_DIFFUSE)
    array_c = tuple(np.array([0.0, array_centre_y, 0.0]) - cm)
    area = ARRAY_LENGTH_M * ARRAY_WIDTH_M
    # At alpha = 0 the cells face zenith (-z_b); the long side runs along y_b.
    front = Facet("array front", area, (0.0, 0.0, -1.0), array_c, ARRAY_FRONT_SPECULAR,
                  ARRAY_FRONT_DIFFUSE, articulated=True, edge=(0.0, 1.0, 0.0),
                  size_m=(ARRAY_LENGTH_M, ARRAY_WIDTH_M))
    back = Facet("array back", area, (0.0, 0.0, 1.0), array_c, ARRAY_BACK_SPECULAR,
                 ARRAY_BACK_DIFFUSE, articulated=True, edge=(0.0, 1.0, 0.0),
                 size_m=(ARRAY_LENGTH_M, ARRAY_WIDTH_M))
    whole, plate = _cbers4a_inertia(array_centre_y, float(cm[1]))
    return Spacecraft(name=CBERS4A_NAME, facets=tuple(body) + (front, back),
                      mass_kg=CBERS4A_MASS_KG, array_axis=(0.0, 1.0, 0.0),
                      array_zero_normal=(0.0, 0.0, -1.0), array_pivot_m=array_c,
                      assumptions=CBERS4A_ASSUMPTIONS, inertia_kg_m2=whole,
                      array_inertia_kg_m2=plate, centre_of_mass_m=tuple(cm))
