"""The seasons: the Sun's angle to the orbit plane, eclipses per orbit, daily torque statistics.

The report follows one orbit; the geometry of a sun-synchronous orbit changes over a year
as the Sun's declination and the Earth-Sun distance change.  These functions turn the
per-epoch tables of :func:`cbers_srp.srp.torque_history` into per-orbit and per-day
statistics, and give the beta angle.

A year propagated from one TLE is far beyond the 30 days after which SGP4's position
errors grow to many km along-track; the seasonal geometry (the orbit plane's
orientation, which SGP4's secular J2 node rate keeps sun-synchronous) is still right to a
fraction of a degree, and that is all the seasons need.  :func:`year_history` records how
far it went instead of letting the propagator warn once per call.
"""

from __future__ import annotations

import time
import warnings

import numpy as np
import pandas as pd

from ._validate import broadcast_vectors, epoch_count, finite_array, shown, vectors3
from .constants import EARTH_RADIUS_KM
from .geometry import DEFAULT_CHUNK_SIZE
from .momentum import node_crossings_s, per_orbit_impulse, torques_from_table
from .orbit import PropagationRangeWarning
from .shadow import eclipse_intervals
from .timeutil import as_datetime64_utc
from .tle import _as_tle
from .torque_table import run_torques

__all__ = [
    "beta_angle_rad",
    "eclipse_free_beta_rad",
    "orbit_numbers",
    "orbit_u_deg",
    "per_orbit",
    "whole_days",
    "daily",
    "year_history",
]


def beta_angle_rad(r_km, v_km_s, r_sun_km):
    """The Sun's angle to the orbit plane, rad in [-pi/2, pi/2]: beta = asin(h_hat . s_hat).

    ``h = r x v`` (any inertial frame; ``r_km``, ``v_km_s`` (N, 3)), ``s_hat`` the direction of
    ``r_sun_km`` (N, 3) from Earth's centre (Vallado 2013, Sec. 5.3, "beta angle"; positive
    when the Sun is on the side of the orbit normal).
    """
    r, v = broadcast_vectors(vectors3(r_km, "r_km", "km"), "r_km",
                             vectors3(v_km_s, "v_km_s", "km/s"), "v_km_s")
    s = vectors3(r_sun_km, "r_sun_km", "km")
    h = np.cross(r, v)
    hn = np.linalg.norm(h, axis=-1)
    sn = np.linalg.norm(s, axis=-1)
    if np.any(hn == 0.0) or np.any(sn == 0.0):
        raise ValueError("r_km, v_km_s, r_sun_km: r x v and r_sun must not be zero")
    return np.arcsin(np.clip(np.einsum("...i,...i->...", h, s) / (hn * sn), -1.0, 1.0))


def eclipse_free_beta_rad(radius_km, earth_radius_km=EARTH_RADIUS_KM):
    """The |beta| above which a circular orbit of radius ``radius_km`` sees no cylindrical
    shadow: sin(beta*) = R / r (Vallado 2013, Sec. 5.3)."""
    r = finite_array(radius_km, "radius_km")
    if np.any(r <= earth_radius_km):
        raise ValueError(f"radius_km: must be above Earth's radius ({earth_radius_km} km), "
                         f"found {shown(r[r <= earth_radius_km].ravel()[0])}")
    return np.arcsin(earth_radius_km / r)


def orbit_u_deg(history: pd.DataFrame) -> np.ndarray:
    """The argument of latitude that counts the orbits of a :func:`torque_history` table,
    deg in [0, 360): its ``arg_latitude_deg`` where that increases from sample to sample;
    else, for a near-equatorial orbit, whose osculating node wanders with SGP4's short-period
    terms (SES-1, i = 0.06 deg: u runs backwards between samples), the straight line fitted
    to the unwrapped u in time, so that the orbits are equal turns from the epoch's u (the
    node has no meaning there; the period stays the mean one)."""
    u = np.unwrap(np.radians(history["arg_latitude_deg"].to_numpy()))
    if u.size < 2 or np.all(np.diff(u) > 0.0):
        return history["arg_latitude_deg"].to_numpy()
    t = history["t_s"].to_numpy()
    slope, intercept = np.polyfit(t - t[0], u, 1)
    if slope <= 0.0:
        raise ValueError("history: the argument of latitude does not advance over the span")
    return np.degrees(np.mod(intercept + slope * (t - t[0]), 2.0 * np.pi))


def orbit_numbers(arg_latitude_deg):
    """Orbit counter for each sample: 0 until the first ascending-node crossing (u wrapping
    from near 360 deg to near 0 deg), then 1, 2, ...; ``arg_latitude_deg`` sampled finely
    enough that u advances less than 180 deg between samples."""
    u = finite_array(arg_latitude_deg, "arg_latitude_deg", expected="angles in deg")
    if u.ndim != 1:
        raise ValueError(f"arg_latitude_deg: expected a 1-D array, got shape {u.shape}")
    if u.size == 0:  # no samples, no orbit numbers (CONTRIBUTING.md, "Empty input")
        return np.zeros(0, dtype=np.int64)
    return np.concatenate([[0], np.cumsum(np.diff(u) < -180.0)])


def per_orbit(history: pd.DataFrame, eclipses: pd.DataFrame | None = None,
              body_frame=None) -> pd.DataFrame:
    """One row per complete orbit (node to node) of a :func:`torque_history` table.

    Columns: ``start`` (UTC of the ascending node sample), ``duration_s``, ``sunlit_share``
    (mean shadow fraction), the facet model's ``mean_N_Nm``, ``max_N_Nm``,
    ``abs_impulse_Nms`` = sum |N| dt (a bound on the impulse) and ``body_axis_sum_Nms`` =
    |sum N_b dt| (rectangle rule on the sample step), and the same ``fk_*`` for
    Fuming-Kuga.  ``body_axis_sum_Nms`` is not an angular impulse: the nadir-pointing body
    turns once per orbit (chapter 04 read it as one before issue 13; the errata page's own
    corrections).  With ``body_frame`` (N, 3, 3), inertial -> body, the angular impulse of
    each orbit, ``impulse_Nms`` and ``fk_impulse_Nms`` = |H(node_{k+1}) - H(node_k)| in
    inertial axes (:func:`cbers_srp.momentum.per_orbit_impulse` between the interpolated
    nodes): what the wheels absorb each orbit.
    With ``eclipses`` (:func:`cbers_srp.shadow.eclipse_intervals`), ``umbra_s`` and
    ``shadow_s`` of the eclipse that begins in that orbit (0 when none, NaN when the span
    ends before that eclipse does); an orbit whose entries drift across its node gets two
    eclipses and the next none, so a figure of each orbit's eclipse takes
    :func:`cbers_srp.orbit_facts.eclipse_per_orbit` instead.
    The partial orbits before the first and after the last node are left out.
    """
    if len(history) < 3:
        raise ValueError("history: needs at least three samples")
    t_s = history["t_s"].to_numpy()
    dt = np.diff(t_s)
    if np.any(dt <= 0):
        raise ValueError("history: times must increase")
    dt = np.append(dt, dt[-1])
    k = orbit_numbers(orbit_u_deg(history))
    df = pd.DataFrame({"orbit": k, "dt": dt, "shadow": history["shadow"].to_numpy()})
    for tag, prefix in (("", "N"), ("fk_", "fk_N")):
        comps = [history[f"{prefix}{a}_Nm"].to_numpy() for a in "xyz"]
        df[f"{tag}norm"] = history[f"{prefix}_norm_Nm"].to_numpy()
        for a, c in zip("xyz", comps, strict=True):
            df[f"{tag}J{a}"] = c * dt
        df[f"{tag}absJ"] = df[f"{tag}norm"] * dt
    df["start"] = history.index.to_numpy()
    inner = df[(df["orbit"] > 0) & (df["orbit"] < df["orbit"].max())]
    if inner.empty:
        raise ValueError("history: spans no complete orbit (node to node)")
    g = inner.groupby("orbit")
    out = pd.DataFrame({
        "start": g["start"].first(),
        "duration_s": g["dt"].sum(),
        "sunlit_share": g["shadow"].mean(),
        "mean_N_Nm": g["norm"].mean(),
        "max_N_Nm": g["norm"].max(),
        "body_axis_sum_Nms": np.sqrt(g["Jx"].sum() ** 2 + g["Jy"].sum() ** 2 + g["Jz"].sum() ** 2),
        "abs_impulse_Nms": g["absJ"].sum(),
        "fk_mean_N_Nm": g["fk_norm"].mean(),
        "fk_max_N_Nm": g["fk_norm"].max(),
        "fk_body_axis_sum_Nms": np.sqrt(g["fk_Jx"].sum() ** 2 + g["fk_Jy"].sum() ** 2
                                        + g["fk_Jz"].sum() ** 2),
        "fk_abs_impulse_Nms": g["fk_absJ"].sum(),
    })
    if body_frame is not None:
        _inertial_impulses(out, history, body_frame)
    if eclipses is not None:
        starts = out["start"].to_numpy()
        ends = np.append(starts[1:], starts[-1] + np.timedelta64(int(out["duration_s"].iloc[-1] * 1e9), "ns"))
        entry = eclipses["penumbra_entry"].to_numpy()
        idx = np.searchsorted(starts, entry, side="right") - 1
        ok = (idx >= 0) & (entry < ends[np.clip(idx, 0, None)]) & ~np.isnat(entry)
        umbra = np.zeros(len(out))
        shad = np.zeros(len(out))
        # An eclipse cut by the end of the span has NaN durations: that orbit gets NaN.
        np.add.at(umbra, idx[ok], eclipses["umbra_s"].to_numpy()[ok])
        np.add.at(shad, idx[ok], eclipses["shadow_s"].to_numpy()[ok])
        out["umbra_s"] = umbra
        out["shadow_s"] = shad
    out.index.name = "orbit"
    return out


def _inertial_impulses(out: pd.DataFrame, history: pd.DataFrame, body_frame) -> None:
    """Add ``impulse_Nms`` and ``fk_impulse_Nms`` (inertial, node to node) to the rows of
    :func:`per_orbit`: orbit k lies between the k-th and (k+1)-th node crossings."""
    t_s = history["t_s"].to_numpy()
    nodes = node_crossings_s(t_s, np.radians(orbit_u_deg(history)))
    torques = torques_from_table(history, {"impulse_Nms": "", "fk_impulse_Nms": "fk_"})
    per = per_orbit_impulse(t_s, torques, body_frame, nodes)
    if len(per) != len(out):
        raise ValueError(f"history: {len(per)} node-to-node orbits against {len(out)} whole "
                         f"orbits of the argument of latitude")
    for key in torques:
        out[key] = per[key].to_numpy()


def whole_days(history: pd.DataFrame) -> pd.DataFrame:
    """The rows of a UTC-indexed table that fall on whole UTC days: the first (last) day is
    dropped unless the samples start (end) within one sample step of its midnight, so a
    daily statistic never stands on part of a day (a span that ends at midnight has one
    sample in its last day)."""
    if not isinstance(history.index, pd.DatetimeIndex):
        raise ValueError("history: expected a table indexed by UTC time")
    if len(history) == 0:
        return history                       # no samples, no day (CONTRIBUTING: empty input)
    if len(history) < 2:
        raise ValueError("history: needs two samples or more to tell whole days, got 1")
    t = history.index.to_numpy().astype("datetime64[ns]")
    day = t.astype("datetime64[D]")
    step = np.median(np.diff(t))
    one_day = np.timedelta64(1, "D")
    first = day[0] if t[0] - day[0].astype("datetime64[ns]") < step else day[0] + one_day
    last = day[-1] if (day[-1] + one_day).astype("datetime64[ns]") - t[-1] <= step else day[-1] - one_day
    return history[(day >= first) & (day <= last)]


def daily(history: pd.DataFrame) -> pd.DataFrame:
    """Daily statistics of a :func:`torque_history` table (whole UTC days only, see
    :func:`whole_days`): mean and max of the facet and Fuming-Kuga torque norms, N m, and
    the sunlit share."""
    g = whole_days(history).resample("1D")
    return pd.DataFrame({
        "mean_N_Nm": g["N_norm_Nm"].mean(),
        "max_N_Nm": g["N_norm_Nm"].max(),
        "fk_mean_N_Nm": g["fk_N_norm_Nm"].mean(),
        "fk_max_N_Nm": g["fk_N_norm_Nm"].max(),
        "sunlit_share": g["shadow"].mean(),
    }).dropna()


def year_history(tle, days: float = 365.0, step_s: float = 60.0, start=None, *,
                 propagator: str = "sgp4", shadow="conical", spacecraft=None,
                 chunk_size: int = DEFAULT_CHUNK_SIZE, include=("srp", "fk"), **options):
    """Everything the seasons need over ``days`` days from ``start`` (default the TLE epoch)
    at a ``step_s`` step, from one pass of the geometry (:func:`cbers_srp.torque_table.run_torques`):
    a dict with ``history`` (the :func:`cbers_srp.srp.torque_history` table of ``include``,
    with ``propagator``, ``shadow``, ``spacecraft``, ``chunk_size`` and the torques'
    ``options``), ``eclipses`` (:func:`eclipse_intervals` of the same positions, crossings
    refined on them; the conical shadow when ``shadow`` is None, which only takes the shadow
    out of the torque), ``orbits`` (:func:`per_orbit`, with the inertial impulse of each
    orbit), ``daily`` (:func:`daily`), ``beta``
    (a Series of the beta angle in deg, one per sample of a 1-hour grid, from the same
    positions and velocities), ``compute_s`` (wall-clock seconds of the whole computation)
    and ``max_days_from_epoch``.  ``tle``: a :class:`cbers_srp.tle.Tle` or the text of one
    set.  With ``propagator="kepler"`` the torques, the eclipses and beta all come from the
    Kepler orbit.
    """
    tle = _as_tle(tle)
    # Sizes and types first, from the arguments alone: nothing is allocated for a request
    # that cannot be met (issue 23 item 6).
    n = epoch_count(days, step_s)
    days, step_s = float(days), float(step_s)
    if days * 86400.0 < tle.period_s:
        raise ValueError(f"days: {days:g} days is shorter than one orbit of this satellite "
                         f"({tle.period_s / 60.0:.1f} min); the seasons need whole orbits")
    t0 = tle.epoch_datetime64 if start is None else as_datetime64_utc(start, "start")[0]
    t = t0 + (np.arange(n) * step_s * 1e9).astype("timedelta64[ns]")
    clock = time.perf_counter()
    model = shadow or "conical"
    with warnings.catch_warnings():
        # One year from one TLE is deliberate here; the distance is reported instead.
        warnings.simplefilter("ignore", PropagationRangeWarning)
        hist, kept = run_torques(tle, t, include, spacecraft=spacecraft, propagator=propagator,
                                 shadow=model, shadow_in_torque=shadow is not None,
                                 chunk_size=chunk_size,
                                 keep=("r_km", "v_km_s", "r_sun_km", "shadow", "body_frame"),
                                 **options)
    r, v, s = kept["r_km"], kept["v_km_s"], kept["r_sun_km"]
    ecl = eclipse_intervals(t, kept["shadow"], r_sat_km=r, r_sun_km=s, model=model)
    hourly = slice(None, None, max(1, int(round(3600.0 / step_s))))
    beta = pd.Series(np.degrees(beta_angle_rad(r[hourly], v[hourly], s[hourly])),
                     index=pd.DatetimeIndex(t[hourly], name="time_utc"), name="beta_deg")
    try:
        orbits = per_orbit(hist, ecl, body_frame=kept["body_frame"])
    except ValueError as exc:
        if "no complete orbit" not in str(exc):
            raise
        raise ValueError(f"days: {days:g} days from this start hold no complete orbit (node to "
                         f"node) of a {tle.period_s / 60.0:.1f} min orbit; give more days") from None
    result = {"history": hist, "eclipses": ecl, "orbits": orbits, "daily": daily(hist),
              "beta": beta}
    result["compute_s"] = time.perf_counter() - clock
    days_out = (t[[0, -1]] - tle.epoch_datetime64) / np.timedelta64(1, "D")
    result["max_days_from_epoch"] = float(np.abs(days_out).max())
    return result
