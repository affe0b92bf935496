"""The torque models, registered once each: what the torque table, the plots, the command
line and the summaries read to know which torques exist.

A :class:`TorqueModel` has a ``name`` (what ``include=`` names), a column ``prefix``, a
``function`` of ``(geometry, spacecraft, options)`` returning the body-axes torque in N m
(:class:`TorqueOutput`, or just the ``(N, 3)`` array), a ``label`` for plots and tables,
the spacecraft properties it ``needs``, its ``extra_columns`` and its ``options`` with
their defaults.  The table gives each model the columns ``{prefix}Nx_Nm, {prefix}Ny_Nm,
{prefix}Nz_Nm, {prefix}N_norm_Nm`` (after ``{prefix}Fx_N .. {prefix}Fz_N`` when the model
gives its ``force``), then its extra columns, in the order the models were registered.

Registered here, in this order (``book/design.md``, "How to add a torque"):

=================  =========  ============================================================
name               prefix     model
=================  =========  ============================================================
srp                ""         direct solar radiation on the facets (:mod:`cbers_srp.plates`)
fk                 fk_        Fuming & Kuga 1999, Eq. 5.12-5.14, CBERS only (:mod:`cbers_srp.fuming_kuga`)
albedo             albedo_    Earth's albedo and infrared (:mod:`cbers_srp.albedo`)
gravity_gradient   gg_        gravity gradient (:func:`cbers_srp.torques.gravity_gradient_Nm`)
aero               aero_      aerodynamic drag (:func:`cbers_srp.torques.aerodynamic_force_torque_body`)
magnetic           mag_       a residual dipole in IGRF-14 (:func:`cbers_srp.torques.magnetic_Nm`)
=================  =========  ============================================================

``fk`` is not an environmental torque but a fitted model of the SRP torque, shown beside
it; ``environmental=False`` keeps it out of the environment's summaries and plots.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any, NamedTuple

import numpy as np

from ._kernels import rotate3
from ._validate import finite_array, vectors3
from .albedo import DEFAULT_N_RINGS, earth_radiation_force_N, ring_grid
from .coarse import utc_day_starts
from .fuming_kuga import fuming_kuga_components
from .geometry import Geometry
from .igrf import igrf_field_teme_nT
from .plates import FacetSums, pressure_constant_km2
from .constants import EARTH_ROTATION_RAD_S, SOLAR_CONSTANT_W_M2
from .spacecraft import CBERS4A_NAME, Spacecraft, check_inertia
from .torques import (DEFAULT_DRAG_COEFFICIENT, DEFAULT_RESIDUAL_DIPOLE_A_M2, DragSums,
                      GravityGradient, atmospheric_density_kg_m3, solar_activity_indices)

__all__ = [
    "TorqueModel",
    "TorqueOutput",
    "register_torque",
    "unregister_torque",
    "torque_model",
    "torque_models",
    "resolve_include",
    "prepare_models",
    "torque_columns",
    "ALBEDO_STEP_S",
    "FIELD_STEP_S",
    "DENSITY_STEP_S",
]

_AXES = "xyz"

# The coarse steps of the slowly varying inputs (cbers_srp.coarse): the largest that keep
# each torque within 0.5 % of its peak over a year at 10 s against evaluation at every
# epoch, with room to spare (make bench measures it; tests/test_coarse.py tests it).
ALBEDO_STEP_S = 60.0
FIELD_STEP_S = 120.0
DENSITY_STEP_S = 180.0


class TorqueOutput(NamedTuple):
    """What a torque model's function returns for N epochs: ``torque_Nm`` (N, 3), body
    axes, about the centre of mass; ``force_N`` (N, 3) or None; ``extras``: the model's
    extra columns, name -> (N,) array."""

    torque_Nm: np.ndarray
    force_N: np.ndarray | None = None
    extras: Mapping[str, np.ndarray] = {}


def torque_columns(prefix: str) -> tuple[str, ...]:
    """``{prefix}Nx_Nm, {prefix}Ny_Nm, {prefix}Nz_Nm, {prefix}N_norm_Nm``."""
    return tuple(f"{prefix}N{a}_Nm" for a in _AXES) + (f"{prefix}N_norm_Nm",)


@dataclass(frozen=True)
class TorqueModel:
    """One torque model (module docstring).

    * ``name``: what ``include=`` names; ``prefix``: of its columns; ``label``: for plots.
    * ``function(geometry, spacecraft, options)``: the torque for a
      :class:`cbers_srp.geometry.Geometry` (N epochs), :class:`TorqueOutput` or (N, 3) N m.
    * ``needs``: names of :class:`cbers_srp.spacecraft.Spacecraft` attributes that must
      not be None (an option of the same name may stand in for one).
    * ``extra_columns``: full names of the extra (N,) columns its output carries.
    * ``options``: option name -> default; the table fills the defaults in.
    * ``force``: it also gives the force, ``{prefix}Fx_N .. {prefix}Fz_N``.
    * ``environmental``: counted among the environment's torques (summaries, plots).
    * ``prepare(spacecraft, options)``: checks them before any work and returns the options
      the function gets (it may add precomputed values); None: the options as given.
    * ``writes_into``: the function takes ``out=``, the table's ``(k, N)`` rows of its
      force (if any) and torque components, and writes there (saves a copy).
    * ``slow_inputs(geometry, spacecraft, options)``: the model's slowly varying inputs at
      the geometry's epochs, ``{name: (N,) or (N, k) array}`` (the albedo's torques, the
      field, the density): the table evaluates them on a coarse grid ``slow_step_s`` apart
      and interpolates (:mod:`cbers_srp.coarse`), and calls ``function(geometry,
      spacecraft, options, inputs=...)`` with them; ``inputs=None`` (or no call with it):
      the function evaluates them at every epoch.  ``log_inputs``: the names interpolated
      in log space; ``slow_breaks(t_utc)``: the epochs where the inputs jump (the grid's
      segments start there).
    """

    name: str
    prefix: str
    function: Callable[..., Any]
    label: str
    needs: tuple[str, ...] = ()
    extra_columns: tuple[str, ...] = ()
    options: Mapping[str, Any] = field(default_factory=dict)
    force: bool = False
    environmental: bool = True
    prepare: Callable[[Spacecraft, dict], dict] | None = None
    writes_into: bool = False
    slow_inputs: Callable[..., Mapping[str, np.ndarray]] | None = None
    slow_step_s: float = 0.0
    log_inputs: tuple[str, ...] = ()
    slow_breaks: Callable[[np.ndarray], np.ndarray] | None = None

    @property
    def columns(self) -> tuple[str, ...]:
        """Its columns in the table, in order."""
        force = tuple(f"{self.prefix}F{a}_N" for a in _AXES) if self.force else ()
        return force + torque_columns(self.prefix) + tuple(self.extra_columns)

    def column(self, what: str) -> str:
        """``prefix + what``, e.g. ``column("N_norm_Nm")``."""
        return f"{self.prefix}{what}"


_REGISTRY: dict[str, TorqueModel] = {}


def register_torque(model: TorqueModel, *, replace: bool = False) -> TorqueModel:
    """Add ``model`` to the registry (after the others: its columns come last).  A name,
    a prefix or a column already taken is a ``ValueError`` unless ``replace`` (same name)."""
    if not isinstance(model, TorqueModel):
        raise ValueError(f"model: expected a TorqueModel, got {type(model).__name__}")
    if not model.name.isidentifier():
        raise ValueError(f"name: a torque's name must be an identifier, got {model.name!r}")
    others = [m for m in _REGISTRY.values() if m.name != model.name]
    if model.name in _REGISTRY and not replace:
        raise ValueError(f"name: a torque named {model.name!r} is registered already")
    taken = {c for m in others for c in m.columns}
    clash = [c for c in model.columns if c in taken]
    if any(m.prefix == model.prefix for m in others) or clash:
        raise ValueError(f"prefix: {model.prefix!r} gives columns that another torque has "
                         f"({', '.join(clash) or 'the same prefix'})")
    _REGISTRY[model.name] = model
    return model


def unregister_torque(name: str) -> None:
    """Remove a registered torque (``KeyError`` naming it if there is none)."""
    del _REGISTRY[name]


def torque_model(name: str) -> TorqueModel:
    """The registered torque ``name``; ``ValueError`` listing the names otherwise."""
    try:
        return _REGISTRY[name]
    except (KeyError, TypeError):
        raise ValueError(f"include: unknown torque {name!r}; expected any of "
                         f"{tuple(_REGISTRY)}") from None


def torque_models(environmental: bool | None = None) -> tuple[TorqueModel, ...]:
    """Every registered torque in registration order (only the environmental ones, or only
    the others, with ``environmental=True`` / ``False``)."""
    return tuple(m for m in _REGISTRY.values()
                 if environmental is None or m.environmental == environmental)


def resolve_include(include) -> tuple[TorqueModel, ...]:
    """The models ``include`` names (a name or a sequence of names), each once, in
    registration order; ``ValueError`` for an unknown name or none at all."""
    names = (include,) if isinstance(include, str) else include
    try:
        names = tuple(names)
    except TypeError:
        raise ValueError(f"include: expected a sequence of torque names "
                         f"{tuple(_REGISTRY)}, got {include!r}") from None
    if not names:
        raise ValueError("include: name at least one torque")
    wanted = {torque_model(n).name for n in names}
    return tuple(m for m in _REGISTRY.values() if m.name in wanted)


def prepare_models(models, spacecraft: Spacecraft, options: Mapping[str, Any]):
    """``[(model, its prepared options)]`` for ``models`` on ``spacecraft``: each model's
    defaults with the given ``options`` that it declares, its ``needs`` checked, its
    ``prepare`` run (before any work).  An option that no model in ``models`` declares is a
    ``ValueError`` naming it (and the torque that has it, if any)."""
    declared = {k for m in models for k in m.options}
    for key in options:
        if key not in declared:
            owners = [m.name for m in _REGISTRY.values() if key in m.options]
            where = (f"an option of {', '.join(repr(o) for o in owners)}; name it in include=(...)"
                     if owners else "no torque has this option")
            raise ValueError(f"{key}: {where}")
    out = []
    for m in models:
        opts = {k: options.get(k, v) for k, v in m.options.items()}
        for need in m.needs:
            if getattr(spacecraft, need, None) is None and opts.get(need) is None:
                raise ValueError(f"spacecraft: {spacecraft.name!r} carries no {need}, which the "
                                 f"{m.name!r} torque needs (give it to the Spacecraft, or "
                                 f"{need}=...)")
        out.append((m, dict(m.prepare(spacecraft, opts)) if m.prepare else opts))
    return out


# --- the six models -------------------------------------------------------------------

def _srp_prepare(spacecraft, opts):
    return {**opts, "pressure_constant": pressure_constant_km2(opts["solar_constant_W_m2"]),
            "facets": FacetSums(spacecraft)}


def _srp(g: Geometry, spacecraft, opts, out=None) -> TorqueOutput:
    """Direct SRP on the facets: P = S0 (AU / d)^2 / c times the shadow fraction, d the
    satellite-to-Sun distance (Eq. 5.3-5.4), each facet a flat plate (Eq. 5.5 corrected,
    5.7; :class:`cbers_srp.plates.FacetSums`).  ``out``: the (6, N) rows to write the force
    and the torque into."""
    p = np.multiply(g.sun_distance_km, g.sun_distance_km)
    np.divide(opts["pressure_constant"], p, out=p)
    p *= g.shadow
    n = len(g)
    out = np.empty((6, n)) if out is None else out
    s = g.sun_body
    opts["facets"].force_torque(s[:, 0], s[:, 1], s[:, 2], p, g.array_cos, g.array_sin, out=out)
    return TorqueOutput(out[3:].T, out[:3].T)


def _fk_prepare(spacecraft, opts):
    if spacecraft.name != CBERS4A_NAME:
        raise ValueError(f"spacecraft: the Fuming-Kuga torque 'fk' (Eq. 5.12-5.14) is a fit for "
                         f"CBERS (Fuming & Kuga 1999), not for {spacecraft.name!r}: give "
                         "spacecraft.cbers4a(), or leave 'fk' out of include")
    return opts


def _fk(g: Geometry, spacecraft, opts, out=None) -> np.ndarray:
    """Eq. 5.12-5.14 at the geometry's u (``out``: the (3, N) rows to write into)."""
    out = np.empty((3, len(g))) if out is None else out
    fuming_kuga_components(g.cos_u, g.sin_u, out=out)
    return out.T


def _albedo_prepare(spacecraft, opts):
    ring_grid(opts["n_rings"])  # checks n_rings
    return opts


def _albedo_inputs(g: Geometry, spacecraft, opts) -> dict:
    """The albedo's and the infrared's torques, body axes (N, 3): smooth along the orbit."""
    er = earth_radiation_force_N(g.r_km, g.r_sun_km, g.t_utc, spacecraft, g.body_frame,
                                 array_angle_rad=g.array_angle_rad, n_rings=opts["n_rings"])
    return {"reflected": er.albedo_torque_Nm, "infrared": er.ir_torque_Nm}


def _albedo(g: Geometry, spacecraft, opts, inputs=None) -> TorqueOutput:
    x = _albedo_inputs(g, spacecraft, opts) if inputs is None else inputs
    return TorqueOutput(x["reflected"] + x["infrared"], None, {
        "albedo_reflected_N_norm_Nm": _norms(x["reflected"]),
        "albedo_ir_N_norm_Nm": _norms(x["infrared"])})


def _norms(x) -> np.ndarray:
    """|x| of (N, 3) vectors, summed left to right (the table's own norm)."""
    return np.sqrt(x[:, 0] * x[:, 0] + x[:, 1] * x[:, 1] + x[:, 2] * x[:, 2])


def _gg_prepare(spacecraft, opts):
    inertia = opts["inertia_kg_m2"]
    if inertia is not None:
        inertia = check_inertia(inertia, "inertia_kg_m2")
        if inertia.shape != (3, 3):
            raise ValueError(f"inertia_kg_m2: expected one (3, 3) tensor, got shape {inertia.shape}")
    return {**opts, "inertia_kg_m2": inertia, "kernel": GravityGradient(spacecraft, inertia)}


def _axes(g: Geometry) -> np.ndarray:
    """The body axes as (3, 3, N): axes[i, j] the inertial component j of body axis i."""
    return g.body_frame.transpose(1, 2, 0)


def _gg(g: Geometry, spacecraft, opts) -> np.ndarray:
    """(3 mu / r^3) r_hat x (I r_hat) with r in body axes and I at the array angle
    (:func:`cbers_srp.torques.gravity_gradient_Nm`, :class:`~cbers_srp.torques.GravityGradient`)."""
    rb = rotate3(_axes(g), g.r_km.T)
    return np.stack(opts["kernel"].torque(*rb, g.array_cos, g.array_sin), axis=1)


def _aero_prepare(spacecraft, opts):
    cd = finite_array(opts["drag_coefficient"], "drag_coefficient")
    if np.any(cd < 0) or cd.ndim > 1 or cd.size not in (1, len(spacecraft.facets)):
        raise ValueError("drag_coefficient: expected Cd >= 0, one value or one per facet")
    return {**opts, "solar_activity": solar_activity_indices(opts["solar_activity"]),
            "kernel": DragSums(spacecraft, cd)}


def _aero_inputs(g: Geometry, spacecraft, opts) -> dict:
    """NRLMSIS's density at the satellite (N,): smooth along the orbit, interpolated in log."""
    return {"density_kg_m3": atmospheric_density_kg_m3(g.r_km, g.t_utc, opts["solar_activity"])}


def _aero(g: Geometry, spacecraft, opts, inputs=None) -> TorqueOutput:
    """Facet drag in the wind v - omega_E x r turned into body axes, at the density of
    NRLMSIS (:func:`cbers_srp.torques.aerodynamic_force_torque_body`,
    :class:`~cbers_srp.torques.DragSums`)."""
    rho = (_aero_inputs(g, spacecraft, opts) if inputs is None else inputs)["density_kg_m3"]
    r, v = g.r_km.T, g.v_km_s.T
    w = EARTH_ROTATION_RAD_S
    wind = rotate3(_axes(g), ((v[0] + w * r[1]) * 1e3, (v[1] - w * r[0]) * 1e3, v[2] * 1e3))
    out = opts["kernel"].force_torque(*wind, rho, g.array_cos, g.array_sin)
    return TorqueOutput(np.stack(out[3:], axis=1), None, {"density_kg_m3": rho})


def _magnetic_prepare(spacecraft, opts):
    m = vectors3(opts["residual_dipole_A_m2"], "residual_dipole_A_m2")
    if m.shape != (3,):
        raise ValueError(f"residual_dipole_A_m2: expected one 3-vector, got shape {m.shape}")
    return {**opts, "residual_dipole_A_m2": m}


def _magnetic_inputs(g: Geometry, spacecraft, opts) -> dict:
    """IGRF-14 at the satellite, TEME (N, 3), nT: smooth along the orbit."""
    return {"b_teme_nT": igrf_field_teme_nT(g.r_km, g.t_utc)}


def _magnetic(g: Geometry, spacecraft, opts, inputs=None) -> TorqueOutput:
    """m x B with B of IGRF-14 turned into body axes, in tesla."""
    b = (_magnetic_inputs(g, spacecraft, opts) if inputs is None else inputs)["b_teme_nT"]
    bb = [x * 1e-9 for x in rotate3(_axes(g), b.T)]
    m = opts["residual_dipole_A_m2"]
    torque = np.stack([m[1] * bb[2] - m[2] * bb[1], m[2] * bb[0] - m[0] * bb[2],
                       m[0] * bb[1] - m[1] * bb[0]], axis=1)
    return TorqueOutput(torque, None, {"B_norm_nT": _norms(b)})


for _model in (
    TorqueModel("srp", "", _srp, "direct SRP", needs=("facets",),
                options={"solar_constant_W_m2": SOLAR_CONSTANT_W_M2}, force=True,
                prepare=_srp_prepare, writes_into=True),
    TorqueModel("fk", "fk_", _fk, "Fuming & Kuga (Eq. 5.12-5.14)", environmental=False,
                prepare=_fk_prepare, writes_into=True),
    TorqueModel("albedo", "albedo_", _albedo, "albedo + infrared", needs=("facets",),
                extra_columns=("albedo_reflected_N_norm_Nm", "albedo_ir_N_norm_Nm"),
                options={"n_rings": DEFAULT_N_RINGS}, prepare=_albedo_prepare,
                slow_inputs=_albedo_inputs, slow_step_s=ALBEDO_STEP_S),
    TorqueModel("gravity_gradient", "gg_", _gg, "gravity gradient", needs=("inertia_kg_m2",),
                options={"inertia_kg_m2": None}, prepare=_gg_prepare),
    TorqueModel("aero", "aero_", _aero, "aerodynamic", needs=("facets",),
                extra_columns=("density_kg_m3",),
                options={"solar_activity": "mean", "drag_coefficient": DEFAULT_DRAG_COEFFICIENT},
                prepare=_aero_prepare, slow_inputs=_aero_inputs, slow_step_s=DENSITY_STEP_S,
                log_inputs=("density_kg_m3",), slow_breaks=utc_day_starts),
    TorqueModel("magnetic", "mag_", _magnetic, "magnetic", extra_columns=("B_norm_nT",),
                options={"residual_dipole_A_m2": DEFAULT_RESIDUAL_DIPOLE_A_M2},
                prepare=_magnetic_prepare, slow_inputs=_magnetic_inputs, slow_step_s=FIELD_STEP_S),
):
    register_torque(_model)
del _model
