"""The facts the book's sentences state about an orbit, computed for any TLE.

A chapter's prose says "the node moves 0.99° a day", "the umbra lasts 33.9 min of the
97.2 min orbit", "this orbit has no eclipse in the span": each such fact is one function
here, tested in ``tests/test_facts.py`` against an independent number (a closed form, a
second method), so that the sentence is true for the satellite the book is built for and
the chapters and the errata page, calling the same function, agree.  The functions call
the computing modules' public functions; the wording is :mod:`cbers_srp.prose`'s.
"""

from __future__ import annotations

import warnings

import numpy as np

from ._validate import epoch_count, finite_array, finite_float, real_array, vectors3
from .constants import DAY_S, EARTH_ROTATION_RAD_S, MU_EARTH_KM3_S2

__all__ = [
    "SUN_SYNCHRONOUS_DEG_DAY", "node_right_ascension_deg", "node_rate_deg_day",
    "sun_synchronous", "ascending_crossings", "westward_spacing_deg", "newton_steps",
    "rtn_components", "osculating_eccentricity", "propagation_limit", "eclipses",
    "first_eclipse", "fuming_kuga_norm_maxima_deg", "kepler_against_sgp4", "local_maxima",
    "table_6_2_check", "whole_orbit_step_s", "shadow_gap_deg", "eclipse_seasons",
    "j2_node_rate_deg_day", "J2_EGM96", "eclipse_summary", "dominance_words", "lever_arms",
    "SUN_SYNCHRONOUS_REL_TOL", "EQUATORIAL_MAX_INCLINATION_DEG", "GEOSYNCHRONOUS_REL_TOL",
    "SIDEREAL_REV_DAY", "equatorial", "geosynchronous", "orbit_kind", "crossing_spacing",
    "node_words",
]

# The Sun's mean motion in right ascension, which a sun-synchronous node must match:
# 360 deg per tropical year of 365.2422 days (Vallado 2013, Sec. 11.4.1).
SUN_SYNCHRONOUS_DEG_DAY = 360.0 / 365.2422
# How closely a node must keep pace with the mean Sun for the book to call the orbit
# sun-synchronous: 1 % of its rate, 0.0099 deg/day, 3.6 deg a year of drift in local time
# (15 min of the node's local time); CBERS-4A's SGP4 rate is 0.08 % off, the ISS's -5.0
# deg/day is nowhere near.
SUN_SYNCHRONOUS_REL_TOL = 0.01
# Below this inclination (or within it of 180 deg) the book calls an orbit equatorial: its
# track stays within a degree of the equator, and its node, the direction where that
# small tilt crosses the equator, is turned by the Sun and Moon (a GEO's by tens of
# degrees a month) more than by any secular rate a sentence could quote.
EQUATORIAL_MAX_INCLINATION_DEG = 1.0
# One turn per sidereal day, rev/day (1.0027379): a geosynchronous orbit's mean motion.
SIDEREAL_REV_DAY = EARTH_ROTATION_RAD_S * DAY_S / (2.0 * np.pi)
# How closely the mean motion must match it for the book to call the orbit
# geosynchronous: 1 %, 14 min in the period; its track then drifts under 3.6 deg a day.
GEOSYNCHRONOUS_REL_TOL = 0.01


def node_right_ascension_deg(r_km, v_km_s) -> np.ndarray:
    """Osculating right ascension of the ascending node, deg in [0, 360), from inertial
    position and velocity ``(N, 3)``: the node vector ``n = K x h`` with ``h = r x v``
    (Vallado 2013, Algorithm 9, RV2COE).  ``ValueError`` for an equatorial orbit, whose
    node is undefined (|n| below 1e-9 |h|)."""
    r = vectors3(r_km, "r_km", "km")
    v = vectors3(v_km_s, "v_km_s", "km/s")
    h = np.cross(r, v)
    nx, ny = -h[..., 1], h[..., 0]
    hn = np.linalg.norm(h, axis=-1)
    if np.any(np.hypot(nx, ny) <= 1e-9 * hn):
        raise ValueError("r_km, v_km_s: an equatorial orbit has no node (h is along z)")
    return np.degrees(np.arctan2(ny, nx)) % 360.0


def node_rate_deg_day(tle, fit_days: float = 30.0) -> float:
    """The node's secular rate in deg/day, positive eastward (the prograde precession of a
    sun-synchronous orbit), negative westward.

    Near-Earth orbits (period under 225 min, SGP4 proper): SGP4's own secular rate
    (``Satrec.nodedot``, rad/min: the J2 and J4 terms).  Deep-space orbits (SDP4), where
    the Sun and the Moon turn the node too and ``nodedot`` holds the oblateness part only:
    the slope of a straight line fitted to the osculating node
    (:func:`node_right_ascension_deg`) over ``fit_days`` of SGP4 at an hourly step, which
    averages out the short-period terms."""
    from .orbit import PropagationRangeWarning, sgp4_propagate

    sat = tle.satrec()
    if getattr(sat, "method", "n") != "d":
        return float(np.degrees(sat.nodedot) * 1440.0)
    days = propagation_limit(tle, fit_days)["days"]
    t = np.arange(0.0, days * DAY_S, 3600.0)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", PropagationRangeWarning)
        r, v = sgp4_propagate(tle, t)
    node = np.degrees(np.unwrap(np.radians(node_right_ascension_deg(r, v))))
    return float(np.polyfit(t / DAY_S, node, 1)[0])


def sun_synchronous(tle, rel_tol: float = SUN_SYNCHRONOUS_REL_TOL) -> bool:
    """True when the node turns with the Sun, ``SUN_SYNCHRONOUS_DEG_DAY``, to ``rel_tol``."""
    return abs(node_rate_deg_day(tle) / SUN_SYNCHRONOUS_DEG_DAY - 1.0) < rel_tol


def ascending_crossings(t_s, lat_deg, lon_deg):
    """The ascending equator crossings of a ground track: ``(t_s, lon_deg)`` arrays, with
    the time and the longitude interpolated linearly between the samples on either side
    (longitude unwrapped across the antimeridian first)."""
    t = finite_array(t_s, "t_s")
    lat = finite_array(lat_deg, "lat_deg")
    lon_deg = finite_array(lon_deg, "lon_deg")
    if t.ndim != 1 or lat.shape != t.shape or lon_deg.shape != t.shape:
        raise ValueError(f"t_s, lat_deg, lon_deg: expected three 1-D arrays of one length, got "
                         f"shapes {t.shape}, {lat.shape} and {lon_deg.shape}")
    lon = np.unwrap(np.radians(lon_deg))
    i = np.flatnonzero((lat[:-1] < 0.0) & (lat[1:] >= 0.0))
    w = -lat[i] / (lat[i + 1] - lat[i])
    tc = t[i] + w * (t[i + 1] - t[i])
    lc = np.degrees(lon[i] + w * (lon[i + 1] - lon[i]))
    return tc, (lc + 180.0) % 360.0 - 180.0


def westward_spacing_deg(lon_deg) -> float:
    """Mean westward step between successive equator crossings, deg (positive west),
    from their longitudes; NaN-free: ``ValueError`` with fewer than two crossings."""
    lon = finite_array(lon_deg, "lon_deg").ravel()
    if lon.size < 2:
        raise ValueError(f"lon_deg: needs two crossings or more, got {lon.size}")
    step = -np.diff(lon)
    return float(np.mean((step + 180.0) % 360.0 - 180.0))


def newton_steps(mean_anomaly_rad, eccentricity, start: str, tol_rad: float = 1e-12,
                 max_steps: int = 50) -> int:
    """Newton-Raphson steps on Kepler's equation (Eq. 4.2) until |E_k - E| <= ``tol_rad``
    from the ``start`` of :func:`cbers_srp.kepler.newton_iterates` (``"mean"``: E0 = M,
    the report's; ``"mikkola"``), against :func:`cbers_srp.kepler.solve_kepler`'s E.
    ``max_steps + 1`` when it has not got there."""
    from .kepler import newton_iterates, solve_kepler

    M = finite_float(mean_anomaly_rad, "mean_anomaly_rad")
    x = (M + np.pi) % (2 * np.pi) - np.pi
    exact = solve_kepler(x, eccentricity)
    it = newton_iterates(x, eccentricity, n_steps=max_steps, start=start)
    ok = np.flatnonzero(np.abs(it - exact) <= tol_rad)
    return int(ok[0]) if ok.size else max_steps + 1


def rtn_components(r_ref_km, v_ref_km_s, r_km) -> np.ndarray:
    """``r - r_ref`` in the radial, along-track (transverse) and cross-track axes of the
    reference state, km, ``(N, 3)`` (Vallado 2013, Sec. 3.3, the RSW frame)."""
    r0 = vectors3(r_ref_km, "r_ref_km", "km")
    v0 = vectors3(v_ref_km_s, "v_ref_km_s", "km/s")
    r = vectors3(r_km, "r_km", "km")
    R = r0 / np.linalg.norm(r0, axis=-1, keepdims=True)
    W = np.cross(r0, v0)
    W /= np.linalg.norm(W, axis=-1, keepdims=True)
    S = np.cross(W, R)
    d = r - r0
    return np.stack([np.einsum("...i,...i", d, R), np.einsum("...i,...i", d, S),
                     np.einsum("...i,...i", d, W)], axis=-1)


def osculating_eccentricity(r_km, v_km_s, mu_km3_s2: float = MU_EARTH_KM3_S2) -> np.ndarray:
    """|e| of the eccentricity vector ``((v^2 - mu/r) r - (r . v) v) / mu`` (Vallado 2013,
    Eq. 2-78) of inertial states ``(N, 3)``."""
    r = vectors3(r_km, "r_km", "km")
    v = vectors3(v_km_s, "v_km_s", "km/s")
    rn = np.linalg.norm(r, axis=-1, keepdims=True)
    v2 = np.einsum("...i,...i", v, v)[..., None]
    rv = np.einsum("...i,...i", r, v)[..., None]
    e = ((v2 - mu_km3_s2 / rn) * r - rv * v) / mu_km3_s2
    return np.linalg.norm(e, axis=-1)


def propagation_limit(tle, days: float, step_s: float = 600.0, margin_days: float = 1.0) -> dict:
    """How far SGP4 can propagate ``tle`` within ``days`` of its epoch.

    SGP4 is run on a ``step_s`` grid; at its first error (a decayed orbit: the error
    appears first at a few perigees and spreads) the usable span ends ``margin_days``
    before that sample.  Returns ``{"days": usable span, "failure": None or
    {"t_utc", "days", "code", "reason"}}``.
    """
    from .orbit import PropagationError, PropagationRangeWarning, sgp4_propagate

    epoch_count(days, step_s)  # types, signs and size, before the grid is allocated
    days = finite_float(days, "days")
    t = np.append(np.arange(0.0, days * DAY_S, step_s), days * DAY_S)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", PropagationRangeWarning)
        try:
            sgp4_propagate(tle, t)
        except PropagationError as exc:
            fail_days = float(exc.seconds_since_epoch / DAY_S)
            return {"days": max(0.0, fail_days - margin_days),
                    "failure": {"t_utc": exc.time, "days": fail_days, "code": exc.code,
                                "reason": exc.reason}}
    return {"days": days, "failure": None}


def whole_orbit_step_s(period_s: float, samples_per_orbit: int = 600,
                       shortest_s: float = 10.0) -> float:
    """A sampling step for spans of many orbits: ``period / samples_per_orbit``, but not
    below ``shortest_s`` (10 s, the report's step, for a low orbit)."""
    p = finite_float(period_s, "period_s")
    return max(shortest_s, p / samples_per_orbit)


def eclipses(tle, t_s, model: str = "conical"):
    """The eclipses of ``tle`` (SGP4, conical shadow) over the times ``t_s`` (s from the
    epoch): :func:`cbers_srp.shadow.eclipse_intervals` with the crossings refined, as a
    DataFrame with ``whole`` (True for an eclipse entered and left inside the span)."""
    from .orbit import PropagationRangeWarning, sgp4_propagate, time_axis
    from .shadow import eclipse_intervals, shadow_fraction
    from .sun import sun_position_km

    with warnings.catch_warnings():   # a span past 30 days is the caller's choice, said in its words
        warnings.simplefilter("ignore", PropagationRangeWarning)
        t = time_axis(t_s, tle.epoch_datetime64).t_utc   # the one check and conversion of seconds
        r, _ = sgp4_propagate(tle, t)
    s = sun_position_km(t)
    ecl = eclipse_intervals(t, shadow_fraction(r, s, model=model), r_sat_km=r, r_sun_km=s,
                            model=model)
    ecl["whole"] = ~(ecl["penumbra_entry"].isna() | ecl["penumbra_exit"].isna())
    return ecl


def first_eclipse(tle, days: float, step_s: float = 60.0):
    """The first eclipse that starts inside ``days`` from the epoch (searched on a
    ``step_s`` grid, crossings refined), as one row (a pandas Series) of
    :func:`eclipses`, or ``None`` when the satellite is not eclipsed in that span."""
    epoch_count(days, step_s)  # types, signs and size, before the grid is allocated
    span = propagation_limit(tle, days)["days"]
    t = np.arange(0.0, span * DAY_S, step_s)
    ecl = eclipses(tle, t)
    ecl = ecl[~ecl["penumbra_entry"].isna()]
    return None if ecl.empty else ecl.iloc[0]


def local_maxima(y, periodic: bool = False) -> np.ndarray:
    """Indices of the strict local maxima of ``y`` (1-D); ``periodic`` wraps the ends."""
    y = real_array(y, "y")
    if y.ndim != 1:
        raise ValueError(f"y: expected a 1-D array, got shape {y.shape}")
    if periodic:
        return np.flatnonzero((y > np.roll(y, 1)) & (y > np.roll(y, -1)))
    return np.flatnonzero((y[1:-1] > y[:-2]) & (y[1:-1] >= y[2:])) + 1


def fuming_kuga_norm_maxima_deg(n: int = 3600) -> np.ndarray:
    """The arguments of latitude u (deg) of the maxima of the Fuming-Kuga torque's norm
    over one turn of u (Eq. 5.12-5.14; a ``n``-point periodic grid)."""
    from .srp import fuming_kuga_norm_Nm

    u = np.linspace(0.0, 2 * np.pi, n, endpoint=False)
    return np.degrees(u[local_maxima(fuming_kuga_norm_Nm(u), periodic=True)])


def kepler_against_sgp4(tle, n_orbits: int, step_s: float | None = None, horizons=None):
    """The Keplerian orbit of the report against SGP4, and what the difference does to
    the facet torque, over ``n_orbits`` orbits from the epoch.

    Returns a dict: ``t_s``, ``dr_km`` (|r_Kepler - r_SGP4|), ``dN_Nm`` (|N_Kepler - N_SGP4|,
    facet model, conical shadow), ``sunlit`` (both lit: shadow fraction 1 in both runs),
    ``peak_N_Nm`` (the SGP4 run's peak |N|) and ``table``: one row per horizon in
    ``horizons`` (orbits; default 1, 10 and ``n_orbits``) with ``max_dr_km``,
    ``max_dN_Nm``, ``max_dN_sunlit_Nm`` (both lit) and ``shadow_disagree`` (samples where
    one run is in shadow, the other not).
    """
    import pandas as pd

    from .orbit import KeplerOrbit, PropagationRangeWarning, sgp4_propagate
    from .srp import torque_history

    if isinstance(n_orbits, bool) or not isinstance(n_orbits, (int, np.integer)) or n_orbits < 1:
        raise ValueError(f"n_orbits: expected a positive whole number, got {n_orbits!r}")
    step = whole_orbit_step_s(tle.period_s) if step_s is None else finite_float(step_s, "step_s")
    t = np.arange(0.0, n_orbits * tle.period_s, step)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", PropagationRangeWarning)
        r_k, _ = KeplerOrbit.from_tle(tle).propagate(t)
        r_s, _ = sgp4_propagate(tle, t)
        hk = torque_history(tle, t, propagator="kepler")
        hs = torque_history(tle, t, propagator="sgp4")
    cols = ["Nx_Nm", "Ny_Nm", "Nz_Nm"]
    dr = np.linalg.norm(r_k - r_s, axis=1)
    dN = np.linalg.norm(hk[cols].to_numpy() - hs[cols].to_numpy(), axis=1)
    lit_k, lit_s = hk["shadow"].to_numpy(), hs["shadow"].to_numpy()
    sunlit = (lit_k >= 1.0) & (lit_s >= 1.0)
    disagree = (lit_k < 1.0) != (lit_s < 1.0)
    horizons = sorted({1, min(10, n_orbits), n_orbits}) if horizons is None else list(horizons)
    rows = {}
    for h in horizons:
        m = t < h * tle.period_s
        rows[h] = {"max_dr_km": float(dr[m].max()), "max_dN_Nm": float(dN[m].max()),
                   "max_dN_sunlit_Nm": float(dN[m & sunlit].max()) if (m & sunlit).any() else 0.0,
                   "shadow_disagree": int(disagree[m].sum()), "samples": int(m.sum())}
    table = pd.DataFrame.from_dict(rows, orient="index")
    table.index.name = "orbits"
    return {"t_s": t, "step_s": step, "dr_km": dr, "dN_Nm": dN, "sunlit": sunlit,
            "peak_N_Nm": float(hs["N_norm_Nm"].max()), "table": table}


def table_6_2_check(mu_km3_s2: float = MU_EARTH_KM3_S2):
    """The report's Table 6.2 against the orbit of the TLE rebuilt from Table 6.1, with
    ``mu_km3_s2`` and the report's 6378 km radius: one row per printed number with the
    printed value, the computed one rounded to the printed decimals, and whether they
    agree (``agrees``); the rows the report prints as text (the apogee altitude, the
    period) are compared as the report writes them."""
    import pandas as pd

    from .constants import EARTH_RADIUS_REPORT_KM
    from .orbit import KeplerOrbit
    from .report import TABLE_6_2
    from .tle import load_tle

    s = KeplerOrbit.from_tle(load_tle(), mu_km3_s2=mu_km3_s2).summary(
        earth_radius_km=EARTH_RADIUS_REPORT_KM)
    rows = {}
    for key, printed in TABLE_6_2.items():
        if key == "period":
            p = s["period_s"]
            hms = f"{int(p // 3600)}h {int(p % 3600 // 60)}m {int(p % 60)}s"   # truncated, as printed
            rows[key] = {"printed": printed, "computed": hms, "agrees": hms == printed}
            continue
        value = s[key]
        if isinstance(printed, str):
            rows[key] = {"printed": printed, "computed": f"{value:.3f}", "agrees": False}
            continue
        decimals = len(repr(printed).split(".")[1]) if "." in repr(printed) else 0
        computed = round(float(value), decimals)
        rows[key] = {"printed": printed, "computed": computed,
                     "agrees": abs(computed - printed) < 0.5 * 10.0 ** -decimals}
    return pd.DataFrame.from_dict(rows, orient="index")


def shadow_gap_deg(r_sat_km, r_sun_km) -> np.ndarray:
    """How far the Sun's disc is from the edge of Earth's disc, seen from the satellite, deg:
    ``c - (a + b)`` of the conical shadow (Montenbruck & Gill 2000, Eq. 3.85-3.86), positive
    in full sunlight, zero where the penumbra begins."""
    from .shadow import contact_margins

    r = vectors3(r_sat_km, "r_sat_km", "km")
    s = np.broadcast_to(vectors3(r_sun_km, "r_sun_km", "km"), r.shape)
    return np.degrees(contact_margins(r, s, "conical")[0])


def eclipse_seasons(orbits, gap: int = 1):
    """The runs of consecutive orbits with an eclipse in a :func:`cbers_srp.seasons.per_orbit`
    table (``shadow_s`` > 0): a list of ``(first_start, last_start, n_orbits)``, UTC; two runs
    separated by ``gap`` or fewer eclipse-free orbits are joined."""
    shad = np.asarray(orbits["shadow_s"].fillna(1.0), float) > 0.0
    starts = orbits["start"].to_numpy()
    idx = np.flatnonzero(shad)
    if idx.size == 0:
        return []
    groups = np.split(idx, np.flatnonzero(np.diff(idx) > gap + 1) + 1)
    return [(starts[g[0]], starts[g[-1]], int(g.size)) for g in groups]


# J2 of EGM96 / WGS84 (Vallado 2013, Table D-1).
J2_EGM96 = 1.08262668e-3


def j2_node_rate_deg_day(a_km, e, inc_deg, mu_km3_s2: float = MU_EARTH_KM3_S2) -> np.ndarray:
    """The secular J2 rate of the node, deg/day: ``-3/2 n J2 (R/p)^2 cos i`` (Vallado 2013,
    Eq. 9-41), with ``n = sqrt(mu / a^3)``, ``p = a (1 - e^2)``, R the WGS84 equatorial radius."""
    from .constants import EARTH_RADIUS_KM

    a = finite_array(a_km, "a_km")
    e = finite_array(e, "e")
    inc = finite_array(inc_deg, "inc_deg")
    n = np.sqrt(mu_km3_s2 / a ** 3)
    p = a * (1.0 - e * e)
    rate = -1.5 * n * J2_EGM96 * (EARTH_RADIUS_KM / p) ** 2 * np.cos(np.radians(inc))
    return np.degrees(rate) * DAY_S


def eclipse_summary(tle, n_orbits: int = 3, step_s: float = 10.0) -> dict:
    """The eclipses of the first ``n_orbits`` orbits from the epoch (SGP4, conical shadow,
    a ``step_s`` grid, crossings refined): ``table`` (the whole eclipses, :func:`eclipses`),
    ``n`` (how many), and their means ``umbra_s``, ``shadow_s`` (penumbra to penumbra),
    ``penumbra_s`` (one edge), ``umbra_share`` and ``shadow_share`` (of the period);
    the means are 0 when there is no whole eclipse."""
    t = np.arange(0.0, n_orbits * tle.period_s, step_s)
    ecl = eclipses(tle, t)
    whole = ecl[ecl["whole"]]
    out = {"table": whole, "n": int(len(whole)), "period_s": float(tle.period_s)}
    if len(whole):
        umbra, shadow = float(whole["umbra_s"].mean()), float(whole["shadow_s"].mean())
    else:
        umbra = shadow = 0.0
    out.update(umbra_s=umbra, shadow_s=shadow, penumbra_s=(shadow - umbra) / 2.0,
               umbra_share=umbra / tle.period_s, shadow_share=shadow / tle.period_s)
    return out


def dominance_words(table) -> dict:
    """What an :func:`cbers_srp.environment.dominance_table` says, in words: ``verdict``
    (at which solar activities the aerodynamic torque beats the SRP torque on average, e.g.
    ``at mean and high activity, not at low``) and ``density_change`` (how the mean density
    changes from low to high activity, with the words :func:`cbers_srp.prose.factor` and
    :func:`cbers_srp.prose.orders_of_magnitude` allow)."""
    from . import prose

    yes = [a for a, v in table["aero_dominates"].items() if v]
    no = [a for a, v in table["aero_dominates"].items() if not v]
    if not no:
        verdict = "at every solar activity"
    elif not yes:
        verdict = "at no solar activity"
    else:
        verdict = f"at {prose.join(yes)} activity, not at {prose.join(no)}"
    out = {"verdict": verdict}
    if {"low", "high"} <= set(table.index):
        ratio = table.loc["high", "density_mean_kg_m3"] / table.loc["low", "density_mean_kg_m3"]
        oom = prose.orders_of_magnitude(ratio)
        change = f"by a factor of {prose.num(ratio, 2)} between low and high solar activity"
        if oom >= 1:
            change += (" (more than an order of magnitude)" if oom == 1 else
                       f" (more than {prose.number_word(oom)} orders of magnitude)")
        out["density_change"] = change
    return out


def lever_arms(tle) -> dict:
    """The Fuming-Kuga amplitude against the CBERS-4A facet model at the TLE epoch:
    ``beta_deg`` (the Sun's angle to the orbit plane), ``array_force_N`` (the sun-tracking
    array's in-plane force, :func:`cbers_srp.srp.array_in_plane_force_N`, at the epoch's
    Sun distance), ``implied_m`` (the lever arm that force needs to give Fuming-Kuga's
    amplitude) and ``model_m`` (the array's centre from the centre of mass in the model)."""
    from .orbit import sgp4_propagate
    from .seasons import beta_angle_rad
    from .spacecraft import cbers4a
    from .srp import array_in_plane_force_N, fuming_kuga_implied_lever_arm_m, solar_pressure_Pa
    from .sun import sun_distance_km, sun_position_km

    arr = cbers4a().table().set_index("facet").loc["array front"]
    r, v = sgp4_propagate(tle, np.array([0.0]))
    beta = float(beta_angle_rad(r, v, sun_position_km(tle.epoch_datetime64))[0])
    p = solar_pressure_Pa(sun_distance_km(tle.epoch_datetime64)[0])
    f = float(array_in_plane_force_N(arr["area_m2"], arr["specular"], arr["diffuse"], beta, p))
    return {"beta_deg": float(np.degrees(beta)), "array_force_N": f,
            "implied_m": float(fuming_kuga_implied_lever_arm_m(f)),
            "model_m": float(np.hypot(arr["r_cp_y_m"], arr["r_cp_z_m"]))}


def equatorial(tle, max_inclination_deg: float = EQUATORIAL_MAX_INCLINATION_DEG) -> bool:
    """True when the orbit plane is within ``max_inclination_deg`` of the equator (prograde
    or retrograde): the inclination of ``tle`` below it, or above 180 deg less it."""
    inc = finite_float(tle.inclination_deg, "tle.inclination_deg")
    limit = finite_float(max_inclination_deg, "max_inclination_deg")
    return bool(min(inc, 180.0 - inc) < limit)


def geosynchronous(tle, rel_tol: float = GEOSYNCHRONOUS_REL_TOL) -> bool:
    """True when the mean motion of ``tle`` is one turn per sidereal day
    (:data:`SIDEREAL_REV_DAY`) to ``rel_tol``: the orbit keeps pace with Earth's turn, so its
    ground track stays near one longitude (Vallado 2013, Sec. 11.4.2)."""
    n = finite_float(tle.mean_motion_rev_day, "tle.mean_motion_rev_day")
    return bool(abs(n / SIDEREAL_REV_DAY - 1.0) < finite_float(rel_tol, "rel_tol"))


def orbit_kind(tle) -> dict:
    """What kind of orbit ``tle`` is, for the sentences that depend on it: ``equatorial``
    (:func:`equatorial`), ``geosynchronous`` (:func:`geosynchronous`),
    ``node_rate_deg_day`` (:func:`node_rate_deg_day`), ``sun_synchronous`` (that rate within
    :data:`SUN_SYNCHRONOUS_REL_TOL` of the mean Sun's, and the orbit not equatorial, where
    the node has no use), ``geostationary`` (equatorial and geosynchronous) and
    ``eccentric`` (e above 0.1, where "the orbit's radius" is no longer one number), and
    ``inclination_deg``."""
    rate = node_rate_deg_day(tle)
    eq = equatorial(tle)
    geo = geosynchronous(tle)
    sso = (not eq) and abs(rate / SUN_SYNCHRONOUS_DEG_DAY - 1.0) < SUN_SYNCHRONOUS_REL_TOL
    return {"equatorial": eq, "geosynchronous": geo, "geostationary": eq and geo,
            "node_rate_deg_day": rate, "inclination_deg": float(tle.inclination_deg),
            "sun_synchronous": bool(sso),
            "eccentric": bool(finite_float(tle.eccentricity, "tle.eccentricity") > 0.1)}


def crossing_spacing(t_s, lon_deg, node_rate_deg_day: float, max_repeat: int = 4) -> dict:
    """The step in longitude between successive ascending equator crossings
    (:func:`ascending_crossings`) against the rule "Earth's turn less the node's": in one
    nodal period T Earth turns ``earth_deg`` = omega_E T and the node ``node_deg`` =
    Omega-dot T, so each crossing is ``formula_deg`` = their difference west of the one
    before, seen modulo a whole turn (Vallado 2013, Sec. 11.4).

    Returns ``nodal_s`` (the mean time between crossings), ``earth_deg``, ``node_deg``,
    ``formula_deg``, ``whole_turns`` (the turns the step hides), ``measured_deg`` (the mean
    westward step, taken modulo a turn next to ``formula_deg``, so that a step near 180 deg
    is not averaged across the wrap; in (-180, 180]), ``residual_deg`` (measured less the
    formula, modulo a turn), ``holds`` (|residual| below 0.05 deg + 1 % of the step) and
    ``repeat_orbits`` (the fewest orbits, up to ``max_repeat``, after which the track
    comes back within a degree of its start, or None).  ``ValueError`` with fewer than three
    crossings."""
    t = finite_array(t_s, "t_s").ravel()
    lon = finite_array(lon_deg, "lon_deg").ravel()
    if t.size < 3 or lon.shape != t.shape:
        raise ValueError(f"t_s, lon_deg: expected three crossings or more of one length, got "
                         f"{t.size} and {lon.size}")
    rate = finite_float(node_rate_deg_day, "node_rate_deg_day")
    nodal_s = float(np.mean(np.diff(t)))
    earth_deg = float(np.degrees(EARTH_ROTATION_RAD_S * nodal_s))
    node_deg = rate * nodal_s / DAY_S
    formula = earth_deg - node_deg
    wrapped = (formula + 180.0) % 360.0 - 180.0
    step = -np.diff(lon)
    residual = float(np.mean((step - wrapped + 180.0) % 360.0 - 180.0))
    measured = float((wrapped + residual + 180.0) % 360.0 - 180.0)
    repeat = next((k for k in range(1, max_repeat + 1)
                   if abs((k * measured + 180.0) % 360.0 - 180.0) < 1.0), None)
    return {"nodal_s": nodal_s, "earth_deg": earth_deg, "node_deg": node_deg,
            "formula_deg": formula, "whole_turns": int(round((formula - wrapped) / 360.0)),
            "measured_deg": measured, "residual_deg": residual,
            "holds": bool(abs(residual) < 0.05 + 0.01 * abs(measured)), "repeat_orbits": repeat}


def node_words(kind: dict) -> str:
    """How SGP4 moves the node, as a clause that follows "moves the node", for an
    :func:`orbit_kind` dict: with the Sun (a sun-synchronous orbit), hardly at all, eastward
    or westward at a rate that is not the Sun's, or, for an equatorial orbit, that the node
    has no meaning there.  Rates are signed positive eastward."""
    from . import prose

    rate = kind["node_rate_deg_day"]
    ssd = prose.qty(SUN_SYNCHRONOUS_DEG_DAY, "°", 4)
    if kind["equatorial"]:
        return (f"by no rate that has a meaning here: this orbit lies within "
                f"{prose.qty(EQUATORIAL_MAX_INCLINATION_DEG, '°', 1)} of the equator (I = "
                f"{prose.qty(kind['inclination_deg'], '°', 3)}), where the node, the line on which "
                f"so slight a tilt crosses the equator, is not defined well enough to follow")
    by = f"by {prose.qty(abs(rate), '°', 3)} a day"
    if kind["sun_synchronous"]:
        return (f"{by} eastward, with the mean Sun's {ssd} a day (to within "
                f"{prose.pct(SUN_SYNCHRONOUS_REL_TOL, 1)}): the orbit is sun-synchronous")
    if abs(rate) < 0.01:
        return f"{by}, hardly at all: this orbit's plane barely turns"
    return (f"{by} {'eastward' if rate > 0 else 'westward'}; the mean Sun moves {ssd} a day "
            f"eastward, so this orbit is not sun-synchronous")
