"""The momentum budget of an element set: one pass of the geometry and the torques, then
:mod:`cbers_srp.momentum` and :mod:`cbers_srp.dumping` on it (issue 13; chapter 06 and the
command line's ``momentum.csv`` call it).

The torques are the book's three views of the SRP torque on CBERS-4A, keyed by
``BUDGET_TORQUES``: Fuming & Kuga's (``"fk"``, report Eq. 5.12-5.14, no shadow), the facet
model without the shadow (``"facets_lit"``, like for like with Fuming & Kuga) and with the
conical shadow (``"facets_shadow"``).  One pass gives all three: the facet torque scales
with the visible fraction of the Sun's disc (``P = S0 (AU/d)^2 / c`` times the fraction,
:mod:`cbers_srp.torque_models`), so the shadowed torque is the lit one times that fraction
(``tests/test_momentum_chapter.py`` checks it against a run with the shadow in the torque).

Sign: the wheel momentum is ``h = +A H`` (``dh/dt = N - omega x h``, the physical sign of
:mod:`cbers_srp.momentum`); issue 13 writes ``-N``, which changes the sign only.
"""

from __future__ import annotations

import math
import warnings
from typing import NamedTuple

import numpy as np
import pandas as pd

from . import momentum as mo
from ._validate import MAX_EPOCHS, finite_float, shown
from .constants import DAY_S
from .geometry import compute_geometry
from .orbit import PropagationRangeWarning
from .tle import _as_tle
from .torque_table import run_torques

__all__ = [
    "BUDGET_TORQUES",
    "BudgetRun",
    "budget_run",
    "orbit_boundaries_s",
    "nodal_period_s",
    "SampledOrbits",
    "sampled_orbits",
    "SUMMARY_KEYS",
    "summary_keys",
]

# key: label, as the book's tables show them.
BUDGET_TORQUES = {
    "fk": "Fuming & Kuga",
    "facets_lit": "facets, no shadow",
    "facets_shadow": "facets, conical shadow",
}


class BudgetRun(NamedTuple):
    """One run of :func:`budget_run`: ``history`` (the :func:`cbers_srp.srp.torque_history`
    table of the facet model without the shadow and Fuming & Kuga, UTC index), ``t_s`` (N,)
    s since the epoch, ``body_frame`` (N, 3, 3) inertial -> body, ``u_rad`` (N,), ``r_km``
    (N, 3) inertial, ``shadow`` (N,) the visible fraction of the Sun (conical), ``torques``
    ``{key of BUDGET_TORQUES: (N, 3) body torque, N m}``, ``boundaries_s`` the whole orbits
    (:func:`orbit_boundaries_s`) and ``propagator``."""

    history: pd.DataFrame
    t_s: np.ndarray
    body_frame: np.ndarray
    u_rad: np.ndarray
    r_km: np.ndarray
    shadow: np.ndarray
    torques: dict
    boundaries_s: np.ndarray
    propagator: str

    def budget(self, capacity_Nms=mo.WHEEL_CAPACITY_NMS, windows_s=None) -> pd.DataFrame:
        """:func:`cbers_srp.momentum.momentum_budget` of the three torques over the whole
        orbits of the run, one row per key of ``BUDGET_TORQUES``."""
        return mo.momentum_budget(self.t_s, self.torques, self.body_frame, self.boundaries_s,
                                  capacity_Nms=capacity_Nms, windows_s=windows_s)

    def secular_cyclic(self, key: str) -> mo.SecularCyclic:
        """:func:`cbers_srp.momentum.secular_cyclic` of one torque over the whole orbits."""
        return mo.secular_cyclic(self.t_s, self.torques[key], self.body_frame,
                                 self.boundaries_s)

    def momentum_table(self) -> pd.DataFrame:
        """:func:`cbers_srp.momentum.momentum_table` of the three torques, prefixed
        ``"fk_"``, ``"lit_"`` and ``""`` (the facets with the shadow), UTC index."""
        prefixed = {"": self.torques["facets_shadow"], "lit_": self.torques["facets_lit"],
                    "fk_": self.torques["fk"]}
        return mo.momentum_table(self.t_s, prefixed, self.body_frame, index=self.history.index)


def orbit_boundaries_s(t_s, u_rad, period_s, propagator: str) -> np.ndarray:
    """The whole orbits of a run: ``t_0 + k P`` for Kepler (P the two-body period,
    :func:`cbers_srp.momentum.period_boundaries_s`); node to node for SGP4 when the span has
    two ascending nodes or more (:func:`cbers_srp.momentum.node_crossings_s`: the nodal
    period, over which the nadir frame turns exactly once), else the period."""
    if propagator == "sgp4":
        nodes = mo.node_crossings_s(t_s, u_rad)
        if nodes.size >= 2:
            return nodes
    return mo.period_boundaries_s(t_s, period_s)


def _torques(elements, t, propagator, spacecraft, chunk_size=None):
    """One pass: the torque table, the kept geometry and the three torques."""
    kw = {} if chunk_size is None else {"chunk_size": chunk_size}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", PropagationRangeWarning)
        hist, kept = run_torques(elements, t, ("srp", "fk"), spacecraft=spacecraft,
                                 propagator=propagator, shadow="conical",
                                 shadow_in_torque=False,
                                 keep=("body_frame", "u_rad", "r_km", "shadow"), **kw)
    read = mo.torques_from_table(hist, {"fk": "fk_", "facets_lit": ""})
    torques = {"fk": read["fk"], "facets_lit": read["facets_lit"],
               "facets_shadow": read["facets_lit"] * kept["shadow"][:, None]}
    return hist, kept, torques


def budget_run(elements, t, *, propagator: str = "kepler", spacecraft=None,
               chunk_size=None) -> BudgetRun:
    """The three torques of ``BUDGET_TORQUES`` at the times ``t`` (seconds since the epoch
    of ``elements``, or UTC) along the ``propagator``'s orbit, nadir pointing, from one pass
    of :func:`cbers_srp.torque_table.run_torques`, and the run's whole orbits.
    ``ValueError`` when the span holds no whole orbit."""
    elements = _as_tle(elements)
    hist, kept, torques = _torques(elements, t, propagator, spacecraft, chunk_size)
    t_s = hist["t_s"].to_numpy()
    b = orbit_boundaries_s(t_s, kept["u_rad"], elements.period_s, propagator)
    return BudgetRun(hist, t_s, kept["body_frame"], kept["u_rad"], kept["r_km"],
                     kept["shadow"], torques, b, propagator)


def nodal_period_s(elements, propagator: str = "sgp4") -> float:
    """The time between two ascending nodes, s: the two-body period for Kepler; for SGP4
    the mean of the node-to-node times over the first three orbits (J2 makes it differ from
    ``2 pi / n`` by about 1e-3 for a low orbit), or the period when they hold fewer than
    two nodes."""
    elements = _as_tle(elements)
    p = elements.period_s
    if propagator != "sgp4":
        return p
    nodes = _nodes_s(elements, np.linspace(0.0, 3.0 * p, 1801), propagator)
    return float(np.mean(np.diff(nodes))) if nodes.size >= 2 else p


def _nodes_s(elements, t, propagator: str) -> np.ndarray:
    """The ascending-node times in the span ``t`` (s since the epoch), from the geometry's u."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", PropagationRangeWarning)
        geometry = compute_geometry(elements, t, propagator=propagator, shadow=None)
    return mo.node_crossings_s(t, geometry.u_rad)


class SampledOrbits(NamedTuple):
    """Whole orbits sampled along a long span (:func:`sampled_orbits`): ``start`` (K,) UTC
    of each, ``start_s`` (K,) s since the epoch, ``period_s`` the orbit's length (nodal),
    ``impulse_Nms`` ``{key: (K, 3)}`` the inertial impulse of each orbit and
    ``shadow_share`` (K,) the time share of each orbit in shadow (umbra counted whole,
    penumbra by the hidden fraction)."""

    start: np.ndarray
    start_s: np.ndarray
    period_s: float
    impulse_Nms: dict
    shadow_share: np.ndarray

    def norms(self) -> pd.DataFrame:
        """|impulse| of each orbit and torque, N m s, indexed by the orbit's UTC start."""
        return pd.DataFrame({k: mo.vector_norms(v) for k, v in self.impulse_Nms.items()},
                            index=pd.DatetimeIndex(self.start, name="time_utc"))

    def build_up_Nms(self, key: str) -> np.ndarray:
        """The wheels' inertial momentum at each sampled orbit's start if nothing is dumped,
        N m s, (K, 3): the sampled orbits' impulses summed, each standing for the
        ``(start[k+1] - start[k]) / period_s`` orbits until the next sample (the
        rectangle rule over the orbits; zero at the first)."""
        per = self.impulse_Nms[key]
        gap = np.diff(self.start_s) / self.period_s
        return np.vstack([np.zeros((1, 3)), np.cumsum(per[:-1] * gap[:, None], axis=0)])


def sampled_orbits(elements, days: float, *, every_s: float = DAY_S, samples: int = 600,
                   propagator: str = "sgp4", spacecraft=None) -> SampledOrbits:
    """One whole orbit every ``every_s`` (default a day) over ``days`` from the epoch, the
    first from the first ascending node: each exactly one nodal period long
    (:func:`nodal_period_s`) in ``samples`` steps, with the inertial impulse of each of the
    ``BUDGET_TORQUES`` over it (trapezoid rule on its own samples).  Over exactly the period
    of the body's turn every harmonic of the orbital rate integrates to zero, whatever the
    start, so each is that orbit's secular build-up: orbit by orbit across the seasons, at
    a fraction of the cost of a continuous run.  ``every_s`` is raised to 1.01 periods when
    the orbit is longer."""
    elements = _as_tle(elements)
    d = finite_float(days, "days")
    if not d > 0:
        raise ValueError(f"days: expected a positive span, got {shown(days)}")
    if not (isinstance(samples, int) and samples >= 8):
        raise ValueError(f"samples: expected a whole number >= 8, got {shown(samples)}")
    period = nodal_period_s(elements, propagator)
    every = max(finite_float(every_s, "every_s"), 1.01 * period)
    first_node = _first_node_s(elements, propagator, period)
    k = int(math.floor((d * DAY_S - first_node - period) / every)) + 1
    if k < 1:
        raise ValueError(f"days: {shown(days)} days hold no whole orbit of "
                         f"{period / 60:.4g} min after the first node")
    if k * (samples + 1) > MAX_EPOCHS:  # refused before the grid is allocated
        raise ValueError(f"days = {d:g} at every_s = {every:g} s: {k:,} orbits of "
                         f"{samples + 1} samples, more than the {MAX_EPOCHS:,} epochs of "
                         f"cbers_srp._validate.MAX_EPOCHS; use fewer days or a larger every_s")
    starts = first_node + every * np.arange(k)
    grid = np.linspace(0.0, period, samples + 1)
    t = (starts[:, None] + grid[None, :]).ravel()
    hist, kept, torques = _torques(elements, t, propagator, spacecraft)
    n_i = {key: mo.inertial_torque_Nm(tq, kept["body_frame"]).reshape(k, samples + 1, 3)
           for key, tq in torques.items()}
    impulse = {key: np.trapezoid(v, grid, axis=1) for key, v in n_i.items()}
    hidden = 1.0 - kept["shadow"].reshape(k, samples + 1)
    share = np.trapezoid(hidden, grid, axis=1) / period
    start = hist.index.to_numpy().reshape(k, samples + 1)[:, 0]
    return SampledOrbits(start, starts, period, impulse, share)


def _first_node_s(elements, propagator: str, period: float) -> float:
    """The first ascending node after the epoch, s (0 when none is found in an orbit)."""
    nodes = _nodes_s(elements, np.linspace(0.0, 1.05 * period, 1201), propagator)
    return float(nodes[0]) if nodes.size else 0.0


# --- the command line's summary keys ------------------------------------------------------------

SUMMARY_KEYS = (
    "momentum_orbits", "facet_impulse_per_orbit_Nms", "fk_impulse_per_orbit_Nms",
    "facet_secular_rate_Nm", "fk_secular_rate_Nm", "facet_build_up_per_day_Nms",
    "fk_build_up_per_day_Nms", "facet_cyclic_peak_Nms", "facet_peak_wheel_Nms",
    "fk_peak_wheel_Nms", "wheel_capacity_Nms", "facet_time_to_capacity_secular_s",
    "facet_time_to_capacity_s",
)
"""The momentum keys of ``cbers-srp simulate``'s ``orbit_summary.csv``, in order."""


def summary_keys(t_s, torques, body_frame, u_rad, period_s, propagator: str,
                 capacity_Nms=mo.WHEEL_CAPACITY_NMS):
    """The ``(key, value)`` rows of ``SUMMARY_KEYS`` for a run's facet (``torques[""]``) and
    Fuming-Kuga (``torques["fk_"]``) torques, over its whole orbits
    (:func:`orbit_boundaries_s`), and a note: ``None``, or why the per-orbit keys are NaN
    (the span holds no whole orbit).  A time to capacity that is not reached is NaN; the
    wheel capacity is the assumption ``WHEEL_CAPACITY_NMS`` (``WHEEL_CAPACITY_SOURCE``)."""
    peak = {k: float(mo.vector_norms(mo.angular_impulse_inertial_Nms(t_s, v, body_frame)).max())
            for k, v in torques.items()}
    try:
        b = orbit_boundaries_s(t_s, u_rad, period_s, propagator)
    except ValueError as err:
        values = dict.fromkeys(SUMMARY_KEYS, math.nan)
        values.update(momentum_orbits=0, facet_peak_wheel_Nms=peak[""],
                      fk_peak_wheel_Nms=peak["fk_"], wheel_capacity_Nms=float(capacity_Nms))
        why = ("no whole orbit in the span" if "no whole orbit" in str(err) else
               "the steps are too long to find the orbits (more than half an orbit)")
        return [(k, values[k]) for k in SUMMARY_KEYS], why
    bud = mo.momentum_budget(t_s, {"facet": torques[""], "fk": torques["fk_"]}, body_frame, b,
                             capacity_Nms=capacity_Nms)
    f, k = bud.loc["facet"], bud.loc["fk"]
    secular = float(f["time_to_capacity_secular_s"])
    values = {
        "momentum_orbits": int(f["orbits"]),
        "facet_impulse_per_orbit_Nms": float(f["impulse_per_orbit_Nms"]),
        "fk_impulse_per_orbit_Nms": float(k["impulse_per_orbit_Nms"]),
        "facet_secular_rate_Nm": float(f["secular_rate_Nm"]),
        "fk_secular_rate_Nm": float(k["secular_rate_Nm"]),
        "facet_build_up_per_day_Nms": float(f["build_up_per_day_Nms"]),
        "fk_build_up_per_day_Nms": float(k["build_up_per_day_Nms"]),
        "facet_cyclic_peak_Nms": float(f["cyclic_peak_Nms"]),
        "facet_peak_wheel_Nms": peak[""], "fk_peak_wheel_Nms": peak["fk_"],
        "wheel_capacity_Nms": float(capacity_Nms),
        "facet_time_to_capacity_secular_s": secular if math.isfinite(secular) else math.nan,
        "facet_time_to_capacity_s": float(f["time_to_capacity_s"]),
    }
    return [(key, values[key]) for key in SUMMARY_KEYS], None
