"""All environmental torques along an orbit, on one geometry: solar radiation (the facet model
of :func:`cbers_srp.srp.torque_history`), the Earth's albedo and infrared
(:mod:`cbers_srp.albedo`), gravity gradient, aerodynamic drag and a residual magnetic
dipole (:mod:`cbers_srp.torques`); their summaries; and the table that answers the report's
claim that the aerodynamic torque dominates below about 800 km (issue 7).

The geometry is computed once per epoch (:mod:`cbers_srp.geometry`) and every torque of
the registry (:mod:`cbers_srp.torque_models`) uses it, in one pass
(:func:`cbers_srp.torque_table.run_torques`).  The summaries read the registry: a torque
registered there appears in them.
"""

from __future__ import annotations

import numpy as np

from ._validate import shown
from .torque_models import torque_models
from .geometry import compute_geometry
from .torque_table import run_torques, tabulate, table_columns

__all__ = [
    "environment_torques",
    "dominance_table",
    "torque_summary",
    "daily_axis_max",
    "daily_mean_norms",
    "INCLUDE_ALL",
    "environment_columns",
]

INCLUDE_ALL = ("srp", "albedo", "gravity_gradient", "aero", "magnetic")
"""The environment's torques built into the package (``environment_torques``' default)."""

DEFAULT_CHUNK = 16384  # epochs per chunk, as torque_history: the albedo chunks its own (cbers_srp.albedo)


def environment_columns(include=INCLUDE_ALL):
    """Column names :func:`environment_torques` returns for ``include`` (in order)."""
    return table_columns(include, altitude=True)


def environment_torques(tle, t, include=INCLUDE_ALL, spacecraft=None, propagator: str = "sgp4",
                        shadow="conical", chunk_size: int = DEFAULT_CHUNK, *,
                        env_step_s=None, **options):
    """The environmental torques on a nadir-pointing facet spacecraft along an orbit, body
    axes, as a ``pandas.DataFrame`` indexed like :func:`cbers_srp.srp.torque_history`
    (``DatetimeIndex`` ``"time_utc"``).

    Parameters
    ----------
    tle : cbers_srp.tle.Tle or the text of one TLE set
    t : UTC ``numpy.datetime64`` values (1-D, sorted) or seconds since the TLE epoch
    include : names of registered torques (:mod:`cbers_srp.torque_models`), by default
        ``INCLUDE_ALL`` = ``("srp", "albedo", "gravity_gradient", "aero", "magnetic")``
    spacecraft : :class:`cbers_srp.spacecraft.Spacecraft`, default ``cbers4a()``; the gravity
        gradient uses its mass properties (``Spacecraft.inertia_at`` the array angle)
    propagator, shadow : as for ``srp.torque_history`` (shadow applies to the direct SRP;
        the albedo uses each ground element's own sunlight)
    chunk_size : epochs per chunk (bounds the memory; the numbers are the same bit for bit
        whatever it is).  The run is computed in this process alone
    env_step_s : the step (s) of the coarse grid on which the slowly varying inputs are
        evaluated and interpolated to every epoch (:mod:`cbers_srp.coarse`): the albedo's
        and the infrared's torques, the IGRF field and the NRLMSIS density (in log).  None
        (the default): each torque's own, ``torque_models.ALBEDO_STEP_S`` (60 s),
        ``FIELD_STEP_S`` (120 s) and ``DENSITY_STEP_S`` (180 s), chosen to keep each
        torque within 0.5 % of its peak (``make bench`` measures a year), on runs of
        ``coarse.COARSE_MIN_EPOCHS`` (4096) epochs or more; 0: every epoch, the full
        evaluation.  Where the nodes would be nearly every epoch (a step as coarse as the
        grid's), that input is evaluated in full
    options : the torques' options, each going to the torque that declares it:
        ``solar_activity`` (aero: ``"low"``, ``"mean"``, ``"high"``, ``torques.SOLAR_ACTIVITY``,
        or ``{"f107", "f107a", "ap"}``), ``drag_coefficient`` (aero: Cd, scalar or per facet,
        default 2.2), ``residual_dipole_A_m2`` (magnetic: body axes, default 1 A m^2 on z_b),
        ``n_rings`` (albedo: rings of its grid), ``inertia_kg_m2`` (gravity gradient: one
        (3, 3) tensor instead of the spacecraft's), ``solar_constant_W_m2`` (srp)

    Returns
    -------
    DataFrame with, in order (``environment_columns(include)``): the geometry's columns of
    ``torque_history`` (``t_s``, ``true_anomaly_deg``, ``arg_latitude_deg``, ``shadow``,
    ``array_angle_deg``, ``sun_body_x/y/z``), ``altitude_km`` (the height above the WGS84
    ellipsoid), then each torque's columns:

    * ``Fx_N .. Fz_N``, ``Nx_Nm .. N_norm_Nm``: the direct SRP (facet model);
    * ``albedo_Nx_Nm .. albedo_N_norm_Nm``: albedo + infrared (Knocke 1988), and the norms
      of its two parts ``albedo_reflected_N_norm_Nm`` and ``albedo_ir_N_norm_Nm``;
    * ``gg_Nx_Nm .. gg_N_norm_Nm``: gravity gradient;
    * ``aero_Nx_Nm .. aero_N_norm_Nm``: drag, and ``density_kg_m3`` (NRLMSIS 2.1);
    * ``mag_Nx_Nm .. mag_N_norm_Nm``: the residual dipole, and ``B_norm_nT`` (IGRF-14).

    All torques N m, body axes (x_b along track, y_b = -orbit normal, z_b nadir), about the
    centre of mass.
    """
    return run_torques(tle, t, include, spacecraft=spacecraft, propagator=propagator,
                       shadow=shadow, chunk_size=chunk_size, altitude=True,
                       env_step_s=env_step_s, **options).table


def daily_axis_max(history):
    """Daily maximum of |N_x|, |N_y|, |N_z| of every torque in an :func:`environment_torques`
    table (whole UTC days only: ``seasons.whole_days``), N m: a DataFrame indexed by day
    with the table's torque-component columns (``Nx_Nm`` ... ``mag_Nz_Nm``, those present)."""
    import pandas as pd

    from .seasons import whole_days

    cols = [m.column(f"N{a}_Nm") for m in torque_models(environmental=True) for a in "xyz"]
    cols = [c for c in cols if c in history.columns]
    if not cols:
        raise ValueError("history: holds no torque-component columns (Nx_Nm, albedo_Nx_Nm, ...)")
    if not isinstance(history.index, pd.DatetimeIndex):
        raise ValueError("history: expected a table indexed by UTC time (environment_torques)")
    return whole_days(history[cols]).abs().resample("1D").max().dropna(how="all")


def daily_mean_norms(history):
    """The daily mean (whole UTC days only: ``seasons.whole_days``) of each environmental
    torque's norm in an :func:`environment_torques` table, N m: ``{label: Series}`` for the
    registered torques present (labels of :mod:`cbers_srp.torque_models`, e.g.
    ``"direct SRP"``)."""
    from .seasons import whole_days

    whole = whole_days(history)
    return {m.label: whole[m.column("N_norm_Nm")].resample("1D").mean()
            for m in torque_models(environmental=True) if m.column("N_norm_Nm") in history.columns}


def torque_summary(history):
    """Mean and peak of every torque's norm in an :func:`environment_torques` table, N m:
    a DataFrame indexed by torque (``srp``, ``albedo``, ``gravity_gradient``, ``aero``,
    ``magnetic``, those present) with ``mean_Nm``, ``peak_Nm`` and ``share_of_srp_mean``
    (the mean over the mean of the direct SRP, when it is present)."""
    import pandas as pd

    rows = {}
    for m in torque_models(environmental=True):
        c = m.column("N_norm_Nm")
        if c in history.columns:
            x = history[c].to_numpy()
            rows[m.name] = {"mean_Nm": float(x.mean()), "peak_Nm": float(x.max())}
    if not rows:
        raise ValueError("history: no torque column (*N_norm_Nm) in the table")
    out = pd.DataFrame.from_dict(rows, orient="index")
    if "srp" in rows:
        out["share_of_srp_mean"] = out["mean_Nm"] / rows["srp"]["mean_Nm"]
    return out


def dominance_table(tle=None, t=None, spacecraft=None, activities=("low", "mean", "high"),
                    step_s: float = 20.0, **kwargs):
    """Does the aerodynamic torque dominate the SRP torque?  The report's claim (after
    Markley & Crassidis) is that it does below about 800 km.

    Over one orbit from the TLE epoch (or the times ``t``), for each solar activity in
    ``activities``: the mean and the peak of |aero| and of |srp| (the direct SRP of the facet
    model, conical shadow), their ratio of means, and ``aero_dominates`` (mean |aero| > mean
    |srp|); with the mean altitude.  ``tle``: default ``cbers_srp.tle.load_tle()`` (the
    report's rebuilt CBERS-4A set); ``propagator``, ``shadow`` and ``chunk_size`` go to the
    geometry (computed once for every table), other keywords to the aero torque.
    Returns a DataFrame indexed by activity.
    """
    import pandas as pd

    from .tle import _as_tle, load_tle

    tle = load_tle() if tle is None else _as_tle(tle)
    if t is None:
        period_s = tle.period_s
        step = float(step_s)
        if not (np.isfinite(step) and step > 0):
            raise ValueError(f"step_s: must be positive, got {shown(step_s)}")
        t = np.arange(0.0, period_s + 0.5 * step, step)
    geo_args = {k: kwargs.pop(k) for k in ("propagator", "shadow", "chunk_size") if k in kwargs}
    # One geometry for every table: the orbit is propagated once.
    geometry = compute_geometry(tle, t, spacecraft=spacecraft, **geo_args)
    srp = tabulate(geometry, ("srp",), **{k: v for k, v in kwargs.items()
                                           if k == "solar_constant_W_m2"})
    s = srp["N_norm_Nm"].to_numpy()
    rows = {}
    for act in activities:
        h = tabulate(geometry, ("aero",), altitude=True, solar_activity=act,
                     **{k: v for k, v in kwargs.items() if k != "solar_constant_W_m2"})
        a = h["aero_N_norm_Nm"].to_numpy()
        values = tuple(act.values()) if isinstance(act, dict) else tuple(act)
        label = act if isinstance(act, str) else str(values)
        rows[label] = {
            "altitude_mean_km": float(h["altitude_km"].mean()),
            "density_mean_kg_m3": float(h["density_kg_m3"].mean()),
            "aero_mean_Nm": float(a.mean()), "aero_peak_Nm": float(a.max()),
            "srp_mean_Nm": float(s.mean()), "srp_peak_Nm": float(s.max()),
            "aero_over_srp_mean": float(a.mean() / s.mean()),
            "aero_dominates": bool(a.mean() > s.mean()),
        }
    return pd.DataFrame.from_dict(rows, orient="index")

