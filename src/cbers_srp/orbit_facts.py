"""More facts the book's sentences state, computed for any elements: the seasons' eclipses
counted from the eclipse intervals, which half of an orbit is in shadow, the shape of the
Fuming-Kuga norm's ripple, the turn of the orbit plane, and the numbers of chapter 04's
facet table shown at the precision they have.

Like :mod:`cbers_srp.facts`, each function computes what a sentence says, so that the words
chosen from it are true for the satellite at hand (``tests/test_orbit_facts.py`` checks them
against independent numbers).
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from ._validate import finite_array, finite_float

__all__ = [
    "eclipse_per_orbit", "eclipse_runs", "half_orbit_shadow", "norm_ripple_pattern",
    "plane_turn", "comparison_rows", "NEAR_EQUATORIAL_DEG", "norm_ripple_words",
]

# Below this inclination the node (and its local time, its rate) names no direction that a
# sentence can use: the orbit plane is the equator's to within the angle itself.
NEAR_EQUATORIAL_DEG = 1.0


def _orbit_ends(orbits: pd.DataFrame) -> tuple[np.ndarray, np.ndarray]:
    starts = orbits["start"].to_numpy().astype("datetime64[ns]")
    ends = starts + (orbits["duration_s"].to_numpy() * 1e9).astype("timedelta64[ns]")
    return starts, ends


def eclipse_per_orbit(eclipses: pd.DataFrame, orbits: pd.DataFrame) -> pd.DataFrame:
    """Each orbit's eclipse over the span of a :func:`cbers_srp.seasons.per_orbit` table
    (``start``, ``duration_s``), from the eclipse intervals
    (:func:`cbers_srp.shadow.eclipse_intervals`): one row per whole eclipse whose middle lies
    in the span, at its penumbra entry (``start``, ``umbra_s``, ``shadow_s``), and a row of zeros
    at the start of each orbit that meets no shadow at all, in time order.

    A satellite goes round behind Earth once per revolution, so each eclipse is one orbit's;
    counting the eclipses that *begin* in each node-to-node orbit instead gives two to an
    orbit and none to the next whenever the entries drift across the node (the ~70 min
    spikes and the drops to zero of a binned figure)."""
    starts, ends = _orbit_ends(orbits)
    if starts.size == 0:
        return pd.DataFrame({"start": np.array([], "datetime64[ns]"), "umbra_s": [], "shadow_s": []})
    t0, t1 = starts[0], ends[-1]
    entry = eclipses["penumbra_entry"].to_numpy().astype("datetime64[ns]")
    exit_ = eclipses["penumbra_exit"].to_numpy().astype("datetime64[ns]")
    lo = np.where(np.isnat(entry), np.datetime64("1678-01-01", "ns"), entry)
    hi = np.where(np.isnat(exit_), np.datetime64("2261-01-01", "ns"), exit_)
    whole = ~np.isnat(entry) & ~np.isnat(exit_)
    mid = entry[whole] + (exit_[whole] - entry[whole]) // 2
    whole[whole] = (mid >= t0) & (mid < t1)      # one eclipse to each orbit of the span
    touched = ((lo[None, :] < ends[:, None]) & (hi[None, :] > starts[:, None])).any(axis=1)
    rows = pd.DataFrame({
        "start": np.concatenate([entry[whole], starts[~touched]]),
        "umbra_s": np.concatenate([eclipses["umbra_s"].to_numpy()[whole], np.zeros((~touched).sum())]),
        "shadow_s": np.concatenate([eclipses["shadow_s"].to_numpy()[whole], np.zeros((~touched).sum())]),
    })
    return rows.sort_values("start", kind="stable").reset_index(drop=True)


def eclipse_runs(per_orbit_eclipses: pd.DataFrame) -> dict:
    """The eclipse seasons and the eclipse-free spells of an :func:`eclipse_per_orbit` table:
    ``seasons`` and ``free`` (lists of ``(first_start, last_start, n_orbits)``, UTC: the runs
    of consecutive eclipsed orbits, and of consecutive orbits without eclipse),
    ``n_eclipsed`` and ``n_orbits``, and ``words_for``, ``"seasons"`` when the eclipses are
    the exception (fewer eclipsed orbits than free ones) and ``"free"`` when they are the
    rule: an orbit eclipsed all year but for a few spells has eclipse-free spells, not
    eclipse seasons."""
    lit = per_orbit_eclipses["shadow_s"].to_numpy() > 0.0
    starts = per_orbit_eclipses["start"].to_numpy()

    def runs(mask):
        idx = np.flatnonzero(mask)
        if idx.size == 0:
            return []
        groups = np.split(idx, np.flatnonzero(np.diff(idx) > 1) + 1)
        return [(starts[g[0]], starts[g[-1]], int(g.size)) for g in groups]

    n_ecl = int(lit.sum())
    return {"seasons": runs(lit), "free": runs(~lit), "n_eclipsed": n_ecl, "n_orbits": int(lit.size),
            "words_for": "seasons" if n_ecl < lit.size - n_ecl else "free"}


def half_orbit_shadow(u_deg, shadow) -> dict:
    """Where an orbit's shadow lies in argument of latitude u, from a sampled shadow column
    (``shadow``: the fraction of the Sun seen, 1 in sunlight, at the samples ``u_deg`` of one
    orbit): ``dark_share`` (the share of the samples in shadow), ``node_half_share`` (the share
    of the shadowed samples that lie in the half of the orbit about the ascending node,
    u from -90 to 90 deg; NaN when nothing is shadowed), and ``dark_from_deg``, ``dark_to_deg``
    (u, in [0, 360), of the first and last shadowed sample of the longest dark arc; NaN
    when nothing is shadowed)."""
    u = np.mod(finite_array(u_deg, "u_deg", expected="angles in deg"), 360.0)
    f = finite_array(shadow, "shadow", expected="shadow fractions in [0, 1]")
    if u.shape != f.shape or u.ndim != 1 or u.size < 2:
        raise ValueError(f"u_deg, shadow: expected two 1-D arrays of one shape, two samples or "
                         f"more; got {u.shape} and {f.shape}")
    dark = f < 1.0
    out = {"dark_share": float(dark.mean()), "node_half_share": float("nan"),
           "dark_from_deg": float("nan"), "dark_to_deg": float("nan")}
    if not dark.any():
        return out
    near_node = (u >= 270.0) | (u <= 90.0)
    out["node_half_share"] = float((dark & near_node).sum() / dark.sum())
    order = np.argsort(u)
    us, ds = u[order], dark[order]
    if ds.all():
        return out | {"dark_from_deg": 0.0, "dark_to_deg": 360.0}
    shift = int(np.flatnonzero(~ds)[0])           # start the circle in sunlight
    us, ds = np.roll(us, -shift), np.roll(ds, -shift)
    edges = np.flatnonzero(np.diff(ds.astype(int)) != 0) + 1
    arcs = [a for a in np.split(np.arange(us.size), edges) if ds[a[0]]]
    longest = max(arcs, key=len)
    return out | {"dark_from_deg": float(us[longest[0]]), "dark_to_deg": float(us[longest[-1]])}


def norm_ripple_pattern(n: int = 3600) -> dict:
    """The shape of the Fuming-Kuga norm's ripple over one turn of u (Eq. 5.12-5.14 on an
    ``n``-point grid): ``maxima_deg`` and ``maxima_Nm`` (u and |N| of its maxima),
    ``spacing_deg`` (from each maximum to the next, round the turn), ``period_deg`` (the
    smallest of 90, 180 and 360 deg by which the curve repeats, to 1e-6 of its ripple),
    ``mirror_about_node`` (|N|(-u) = |N|(u) to the same tolerance) and ``ripple_Nm``
    (max - min)."""
    from .facts import local_maxima
    from .srp import fuming_kuga_norm_Nm

    if n % 4:
        raise ValueError(f"n: expected a multiple of 4 (quarter turns on the grid), got {n}")
    u = np.linspace(0.0, 2 * np.pi, n, endpoint=False)
    norm = fuming_kuga_norm_Nm(u)
    ripple = float(norm.max() - norm.min())
    k = local_maxima(norm, periodic=True)
    u_max = np.degrees(u[k])
    tol = 1e-6 * ripple
    period = next(p for p in (90, 180, 360)
                  if np.abs(np.roll(norm, -n * p // 360) - norm).max() <= tol)
    mirror = bool(np.abs(np.roll(norm[::-1], 1) - norm).max() <= tol)
    return {"maxima_deg": u_max, "maxima_Nm": norm[k],
            "spacing_deg": np.diff(np.append(u_max, u_max[0] + 360.0)),
            "period_deg": float(period), "mirror_about_node": mirror, "ripple_Nm": ripple}


def plane_turn(inclination_deg, node_rate_deg_day) -> dict:
    """How the orbit plane turns: ``near_equatorial`` (inclination below
    :data:`NEAR_EQUATORIAL_DEG`, where the node names no direction), and ``normal_deg_day``,
    the angle the orbit normal moves in a day, ``2 asin(sin i |sin(dOmega/2)|)`` for the node's
    turn dOmega of a day (the normal goes round a cone of half-angle i about Earth's axis)."""
    i = np.radians(finite_float(inclination_deg, "inclination_deg"))
    d = np.radians(finite_float(node_rate_deg_day, "node_rate_deg_day"))
    normal = 2.0 * np.arcsin(min(1.0, abs(np.sin(i) * np.sin(d / 2.0))))
    return {"near_equatorial": bool(np.degrees(min(i, np.pi - i)) < NEAR_EQUATORIAL_DEG),
            "normal_deg_day": float(np.degrees(normal))}


def comparison_rows(cmp: pd.DataFrame, rel: float = 1e-7, phase_rel: float = 1e-6) -> pd.DataFrame:
    """:func:`cbers_srp.srp.fuming_kuga_comparison`'s table at the precision it has: a torque
    below ``rel`` times its model's scale (the largest amplitude or mean of that model over
    the axes) is 0.0, a phase below ``phase_rel`` of a turn is 0.0, a phase of a zero
    amplitude is NaN (there is none), and the amplitude ratio is that of the cleaned
    amplitudes (NaN where Fuming-Kuga's is zero).  The sums behind a mean or an amplitude
    cancel to ~1e-16 of their terms, the sampling of one orbit to ~1e-8."""
    from .prose import noise_free

    out = cmp.copy()
    for model in ("facet", "fk"):
        mean, amp, phase = f"{model}_mean_Nm", f"{model}_amplitude_Nm", f"{model}_phase_deg"
        scale = float(np.max(np.abs(cmp[[mean, amp]].to_numpy())))
        if scale > 0.0:
            out[mean] = noise_free(cmp[mean].to_numpy(), scale, rel)
            out[amp] = noise_free(cmp[amp].to_numpy(), scale, rel)
        out[phase] = noise_free(cmp[phase].to_numpy(), 360.0, phase_rel)
        out.loc[out[amp] == 0.0, phase] = np.nan
    fk = out["fk_amplitude_Nm"].to_numpy()
    out["amplitude_ratio"] = np.divide(out["facet_amplitude_Nm"].to_numpy(), fk,
                                       out=np.full(fk.shape, np.nan), where=fk != 0.0)
    return out


def norm_ripple_words(pattern: dict | None = None) -> str:
    """What :func:`norm_ripple_pattern` says, in words: where the maxima are, how far apart,
    which are higher, and after how much of a turn the curve repeats (``"its four maxima,
    at u = 41.8°, ..., lie 83.6° to 92.9° apart; those at u = 318.2° and 41.8° reach ...,
    those at ... reach ...: the curve repeats once per turn of u, not every quarter turn"``)."""
    from . import prose

    p = norm_ripple_pattern() if pattern is None else pattern
    u, v, gaps = p["maxima_deg"], p["maxima_Nm"], p["spacing_deg"]
    at = prose.join(f"{prose.fixed(x, 1)}°" for x in u)
    apart = (f"{prose.qty(gaps.min(), '°', 3)} to {prose.qty(gaps.max(), '°', 3)} apart"
             if gaps.max() - gaps.min() > 0.05 else f"{prose.qty(gaps.mean(), '°', 3)} apart")
    groups: dict[str, list[str]] = {}
    for x, y in sorted(zip(u, v, strict=True), key=lambda xy: (-xy[1], xy[0])):
        groups.setdefault(prose.qty(y, "N m", 4), []).append(x)
    if len(groups) == 1:
        heights = f"all reach {next(iter(groups))}"  # one height
    else:
        where = {h: prose.join(f"{prose.fixed(x, 1)}°" for x in sorted(us)) for h, us in groups.items()}
        heights = "; ".join(f"those at u = {at_u} reach {h}" for h, at_u in where.items())
    repeats = {90.0: "every quarter turn of u", 180.0: "every half turn of u, not every quarter turn",
               360.0: "once per turn of u, not every quarter turn"}[p["period_deg"]]
    mirror = ", and is symmetric about the node line (u = 0°)" if p["mirror_about_node"] else ""
    return (f"its {prose.count(u.size, 'maximum', 'maxima')}, at u = {at}, lie {apart}; {heights}: "
            f"the curve repeats {repeats}{mirror}")
