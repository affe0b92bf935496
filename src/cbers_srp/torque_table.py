"""The torque table: one pass over a run's geometry, every included torque on it, written
in place into one table.

:func:`run_torques` checks the inputs once (:class:`cbers_srp.geometry.GeometryRun`, the
models of :mod:`cbers_srp.torque_models` with their options), then, chunk by chunk, computes
the geometry and hands it to each model; :class:`TorqueTable` writes the geometry's columns
and each model's into a preallocated ``(ncol, N)`` block that the DataFrame wraps without
a copy, so the peak memory is the table plus a few chunk-sized temporaries.  Everything is
element-wise along the time axis: the chunk size does not change a bit.

Columns: ``GEOMETRY_COLUMNS`` (``t_s``, ``true_anomaly_deg`` f and ``arg_latitude_deg`` u in
[0, 360), ``shadow`` the fraction of the Sun's disc seen, ``array_angle_deg``,
``sun_body_x/y/z``), ``altitude_km`` when asked for, then each model's columns
(:attr:`cbers_srp.torque_models.TorqueModel.columns`) in registration order.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from typing import NamedTuple

import numpy as np

from ._kernels import DEG_PER_RAD, deg360_into, norm_into
from ._timing import Laps
from ._validate import check_epochs
from .coarse import SlowInputs
from .geometry import DEFAULT_CHUNK_SIZE, GEOMETRY_STAGES, Geometry, GeometryRun, field_layout
from .orbit import fresh_empty
from .torque_models import TorqueOutput, prepare_models, resolve_include

__all__ = [
    "GEOMETRY_COLUMNS",
    "TorqueTable",
    "TorqueRun",
    "run_torques",
    "tabulate",
    "table_columns",
    "profile_stages",
]

GEOMETRY_COLUMNS = ("t_s", "true_anomaly_deg", "arg_latitude_deg", "shadow", "array_angle_deg",
                    "sun_body_x", "sun_body_y", "sun_body_z")


def table_columns(include, *, altitude: bool = False) -> tuple[str, ...]:
    """The columns :func:`run_torques` writes for ``include`` (in order)."""
    cols = list(GEOMETRY_COLUMNS) + (["altitude_km"] if altitude else [])
    for m in resolve_include(include):
        cols += m.columns
    return tuple(cols)


def profile_stages(include) -> tuple[str, ...]:
    """The keys a ``profile`` dict receives: the geometry's stages, ``coarse`` (the geometry
    of the coarse grid's nodes, when a model has slow inputs), ``columns`` (the geometry's
    columns written), one per model (its name, its nodes included), ``assembly`` (the
    DataFrame)."""
    models = resolve_include(include)
    coarse = ("coarse",) if any(m.slow_inputs is not None for m in models) else ()
    return GEOMETRY_STAGES + coarse + ("columns",) + tuple(m.name for m in models) + ("assembly",)


def _columns(prepared, altitude: bool) -> tuple[str, ...]:
    cols = list(GEOMETRY_COLUMNS) + (["altitude_km"] if altitude else [])
    for m, _ in prepared:
        cols += m.columns
    return tuple(cols)


class TorqueTable:
    """The ``(ncol, N)`` block of a run's table and the writer of its chunks.

    ``TorqueTable(prepared, n, altitude=False, block=None)``: ``prepared`` from
    :func:`cbers_srp.torque_models.prepare_models`; ``block`` an array of the table's shape to
    write into, else a new one (:func:`cbers_srp.orbit.fresh_empty`).  :meth:`write`
    ``(sl, geometry)`` fills the columns of epochs ``sl``; :meth:`frame` wraps the block in a
    DataFrame.
    """

    def __init__(self, prepared, n: int, *, altitude: bool = False, block=None):
        self.prepared = list(prepared)
        self.altitude = altitude
        self.columns = _columns(self.prepared, altitude)
        self.index = {c: i for i, c in enumerate(self.columns)}
        shape = (len(self.columns), n)
        if block is None:
            block = fresh_empty(shape)
        elif block.shape != shape:
            raise ValueError(f"block: expected shape {shape}, got {block.shape}")
        self.block = block
        self.t_s_written = False  # set when the t_s row was written whole (run_torques)

    def geometry_out(self, sl: slice, shadow: bool = True) -> dict:
        """The table's ``shadow`` (unless not ``shadow``) and ``sun_body_x/y/z`` columns of
        epochs ``sl``, for :meth:`cbers_srp.geometry.GeometryRun.chunk` to write into
        (``sun_body`` as the (3, n) rows of the block: they are consecutive)."""
        j = self.index["sun_body_x"]
        out = {"sun_body": self.block[j:j + 3, sl]}
        if shadow:
            out["shadow"] = self.block[self.index["shadow"], sl]
        return out

    def write(self, sl: slice, g: Geometry, laps: Laps | None = None,
              inputs: dict | None = None) -> None:
        """The columns of epochs ``sl`` from the geometry ``g`` of those epochs
        (``inputs``: ``{model name: its slow inputs interpolated to these epochs}``,
        :class:`cbers_srp.coarse.SlowInputs`; a slow model not in it evaluates them itself)."""
        laps = laps or Laps(None)
        col = {name: self.block[j, sl] for j, name in enumerate(self.columns)}
        tmp = np.empty(len(g))
        if not self.t_s_written:
            np.copyto(col["t_s"], g.t_s)
        sgp4 = g.propagator == "sgp4"  # atan2's (-pi, pi]: a shift, not a remainder
        deg360_into(col["true_anomaly_deg"], g.f_rad, sgp4, tmp)
        deg360_into(col["arg_latitude_deg"], g.u_rad, sgp4, tmp)
        if not np.may_share_memory(g.shadow, col["shadow"]):  # see geometry_out
            np.copyto(col["shadow"], g.shadow)
        np.multiply(g.array_angle_rad, DEG_PER_RAD, out=col["array_angle_deg"])  # np.degrees
        if not np.may_share_memory(g.sun_body, col["sun_body_x"]):
            for i, a in enumerate("xyz"):
                np.copyto(col[f"sun_body_{a}"], g.sun_body[:, i])
        if self.altitude:
            from .groundtrack import ecef_to_geodetic, teme_to_ecef

            col["altitude_km"][:] = ecef_to_geodetic(teme_to_ecef(g.r_km, g.t_utc))[2]
        laps("columns")
        for model, opts in self.prepared:
            if model.writes_into:
                j = self.index[model.columns[0]]
                rows = self.block[j:j + (6 if model.force else 3), sl]
                out = model.function(g, g.spacecraft, opts, out=rows)
            elif model.slow_inputs is not None:
                out = model.function(g, g.spacecraft, opts, inputs=(inputs or {}).get(model.name))
            else:
                out = model.function(g, g.spacecraft, opts)
            if not isinstance(out, TorqueOutput):
                out = TorqueOutput(out)
            self._put(model, out, col, len(g), tmp)
            laps(model.name)

    def _put(self, model, out: TorqueOutput, col, n, tmp):
        torque = np.asarray(out.torque_Nm)
        if torque.shape != (n, 3):
            raise ValueError(f"torque {model.name!r}: its function returned shape {torque.shape} "
                             f"for {n} epochs, expected ({n}, 3)")
        comps = [col[f"{model.prefix}N{a}_Nm"] for a in "xyz"]
        if not np.may_share_memory(torque, comps[0]):  # writes_into: already there
            if model.force and out.force_N is not None:
                for i, a in enumerate("xyz"):
                    np.copyto(col[f"{model.prefix}F{a}_N"], out.force_N[:, i])
            for i in range(3):
                np.copyto(comps[i], torque[:, i])
        norm_into(col[f"{model.prefix}N_norm_Nm"], comps[0], comps[1], comps[2], tmp)
        for name in model.extra_columns:
            np.copyto(col[name], out.extras[name])

    def frame(self, t_utc, copy: bool = True):
        """The table as a DataFrame indexed by UTC time (``DatetimeIndex`` ``"time_utc"``),
        wrapping the block without a copy (``copy=False``: the index wraps ``t_utc`` too, an
        array of the run's own that nothing else holds)."""
        import pandas as pd

        index = pd.DatetimeIndex(t_utc, name="time_utc", copy=copy)
        return pd.DataFrame(self.block.T, index=index, columns=list(self.columns), copy=False)


class TorqueRun(NamedTuple):
    """What :func:`run_torques` returns: the ``table`` (DataFrame) and the geometry fields
    asked for with ``keep``, whole (name -> array over every epoch)."""

    table: object
    kept: dict


def run_torques(elements, t, include=("srp", "fk"), *, spacecraft=None, propagator="sgp4",
                shadow="conical", shadow_in_torque: bool = True,
                chunk_size=DEFAULT_CHUNK_SIZE, altitude: bool = False,
                keep: Iterable[str] = (), progress: Callable[[float], None] | None = None,
                profile=None, env_step_s=None, **options) -> TorqueRun:
    """One pass: the geometry of ``t`` (arguments of :class:`cbers_srp.geometry.GeometryRun`)
    and the torques ``include`` names (:func:`cbers_srp.torque_models.resolve_include`) with
    ``options`` (each model's, :func:`cbers_srp.torque_models.prepare_models`), in this
    process, chunk by chunk (``chunk_size`` epochs each: the memory stays bounded, and the
    numbers are the same bit for bit whatever the chunk size).  No other process is started:
    to use several cores, run independent runs in processes of their own.

    ``shadow_in_torque=False``: the torques see the whole Sun while the geometry (and what
    ``keep`` keeps) has the ``shadow`` model's fraction, e.g. for the eclipses of a run whose
    torque leaves the shadow out.  ``altitude``: add ``altitude_km`` (WGS84).  ``keep``: names
    of :class:`cbers_srp.geometry.Geometry` arrays to return whole (``r_km``, ``r_sun_km``,
    ``shadow``, ...).  ``progress(fraction)`` after each chunk; ``profile``: a dict that
    receives the wall time of each stage (:func:`profile_stages`).

    ``env_step_s``: the step of the coarse grid on which the slowly varying inputs of the
    environment's torques (albedo and infrared, the IGRF field, the NRLMSIS density) are
    evaluated and interpolated (:mod:`cbers_srp.coarse`): None for each torque's default
    (``torque_models.ALBEDO_STEP_S``, ``FIELD_STEP_S``, ``DENSITY_STEP_S``) on runs of
    ``coarse.COARSE_MIN_EPOCHS`` epochs or more, 0 to evaluate them at every epoch."""
    check_epochs(t, "t")  # before the table of len(t) rows is allocated (issue 23 item 6)
    laps = Laps(profile)
    models = resolve_include(include)
    run = GeometryRun(elements, t, propagator=propagator, shadow=shadow, spacecraft=spacecraft,
                      chunk_size=chunk_size)
    prepared = prepare_models(models, run.spacecraft, options)
    layouts = {k: field_layout(k) for k in keep}
    n = len(run)
    table = TorqueTable(prepared, n, altitude=altitude)
    kept = {k: np.empty((n,) + tail, dtype) for k, (tail, dtype) in layouts.items()}
    # The index's UTC times: written chunk by chunk from the chunks' own (converted there
    # from the seconds) unless the caller gave them.
    utc = np.empty(n, "datetime64[ns]") if run.seconds_given else None
    slow = SlowInputs(prepared, run.t_s, env_step_s, lambda: run.t_utc)
    laps("setup")
    _one_pass(run, table, kept, utc, slow, shadow_in_torque, laps, progress)
    frame = table.frame(run.t_utc) if utc is None else table.frame(utc, copy=False)
    laps("assembly")
    return TorqueRun(frame, kept)


def _one_pass(run, table, kept, utc, slow, shadow_in_torque, laps, progress) -> None:
    """The pass of :func:`run_torques`: chunk by chunk, the geometry then the torques written
    into the table, the kept arrays and the UTC times."""

    def node_geometry(idx):
        g = run.at(idx)
        return g if shadow_in_torque else g.without_shadow()

    n = len(run)
    for c0 in range(0, n, run.chunk_size):
        sl = slice(c0, min(c0 + run.chunk_size, n))
        g = run.chunk(sl.start, sl.stop, laps, table.geometry_out(sl, shadow_in_torque))
        if utc is not None:
            utc[sl] = g.t_utc
        for k in kept:
            kept[k][sl] = getattr(g, k)
        if not shadow_in_torque:
            g = g.without_shadow()
        inputs = slow.for_chunk(sl, g, node_geometry, laps) if slow else None
        table.write(sl, g, laps, inputs)
        if progress is not None:
            progress(sl.stop / n)


def tabulate(geometry: Geometry, include=("srp", "fk"), *, altitude: bool = False,
             env_step_s=None, **options):
    """The torque table of a geometry already computed
    (:func:`cbers_srp.geometry.compute_geometry`): the torques ``include`` names on it, with
    ``options``, as :func:`run_torques` would write them (same columns, same numbers), without
    propagating again.  For several tables on one geometry (e.g. one per solar activity)."""
    if not isinstance(geometry, Geometry):
        raise ValueError(f"geometry: expected a cbers_srp.geometry.Geometry, got "
                         f"{type(geometry).__name__}")
    prepared = prepare_models(resolve_include(include), geometry.spacecraft, options)
    table = TorqueTable(prepared, len(geometry), altitude=altitude)
    if len(geometry):
        slow = SlowInputs(prepared, geometry.t_s, env_step_s, geometry.t_utc)
        sl = slice(0, len(geometry))
        table.write(sl, geometry, None, slow.for_chunk(sl, geometry, None) if slow else None)
    return table.frame(geometry.t_utc)
