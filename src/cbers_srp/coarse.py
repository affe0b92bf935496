"""Slowly varying inputs on a coarse grid, interpolated to every epoch (issue 16).

The Earth's albedo and infrared, the geomagnetic field and the air density change smoothly
along the orbit, over minutes, while a run's step is often 10 s.  A torque model that
declares its slowly varying inputs (``TorqueModel.slow_inputs``) has them evaluated at the
*nodes* only: a subset of the run's own epochs, about ``step_s`` apart (:func:`coarse_nodes`),
and interpolated to every epoch by the cubic Lagrange polynomial through the four nodes
around it (two on each side; the first and last intervals use the four nodes at that end),
in log space for the inputs the model names (the density, which falls exponentially with
height).  A model may name the epochs where an input jumps (``slow_breaks``: NRLMSIS at
each UTC midnight, its day of the year being a whole number): the grid then has a node on
each side and no stencil reaches across.  The torque itself is then computed at every
epoch from the interpolated inputs and the epoch's own geometry (attitude, array angle,
wind).

The nodes are fixed for the whole run, whatever the chunks: each chunk
evaluates the nodes its epochs need, its own and the two beyond each end (their geometry
from :meth:`cbers_srp.geometry.GeometryRun.at`), so the numbers do not depend on the split.
At a node the interpolated value is the node's own, bit for bit.  The error against the
evaluation at every epoch is measured in ``make bench`` (a year) and in
``tests/test_coarse.py``: under 0.5 % of each torque's peak at the models' default steps.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from ._validate import shown
from .geometry import join_geometries

__all__ = [
    "coarse_nodes",
    "CoarseGrid",
    "utc_day_starts",
    "lagrange_weights",
    "interpolate_nodes",
    "SlowInputs",
    "check_env_step",
    "COARSE_MIN_EPOCHS",
]

COARSE_MIN_EPOCHS = 4096
"""With the default steps (``env_step_s=None``), runs of fewer epochs are evaluated at
every epoch: one orbit costs milliseconds either way, and its numbers stay the full
model's."""


def check_env_step(env_step_s) -> float | None:
    """``env_step_s`` checked: None (each model's default step), 0 (every epoch) or a
    positive number of seconds; ``ValueError`` naming it otherwise."""
    if env_step_s is None:
        return None
    try:
        ok = not isinstance(env_step_s, (bool, str)) and math.isfinite(float(env_step_s)) \
            and float(env_step_s) >= 0.0
    except (TypeError, ValueError):
        ok = False
    if not ok:
        raise ValueError(f"env_step_s: expected None (each torque's default), 0 (every epoch) "
                         f"or a positive number of seconds, got {shown(env_step_s)}")
    return float(env_step_s)


class CoarseGrid(NamedTuple):
    """The nodes of a coarse grid: ``nodes`` (increasing epoch indices), and for each node
    the positions in ``nodes`` of the first and the last node of its segment (``lo``,
    ``hi``): a stencil never reaches across a segment's end."""

    nodes: np.ndarray
    lo: np.ndarray
    hi: np.ndarray

    def starts(self, i: np.ndarray) -> np.ndarray:
        """The first of the four stencil nodes of each epoch index ``i``: the node interval
        [nodes[j], nodes[j + 1]) holding it, less one, kept inside its segment (in a segment
        of fewer than four nodes every epoch is a node, and any four around it will do)."""
        j = _intervals(self.nodes, i)
        if self.lo[0] == 0 and self.hi[0] == self.nodes.size - 1:  # one segment
            return np.clip(j - 1, 0, self.nodes.size - 4)
        lo, hi = self.lo[j], self.hi[j]
        inside = np.minimum(np.maximum(j - 1, lo), hi - 3)
        return np.where(hi - lo >= 3, inside, np.clip(j - 1, 0, self.nodes.size - 4))


def _intervals(nodes: np.ndarray, i: np.ndarray) -> np.ndarray:
    """``searchsorted(nodes, i, "right") - 1`` for consecutive epoch indices ``i``: the
    nodes' intervals spread by repetition over the span, no search per epoch."""
    a, b = np.searchsorted(nodes, [i[0], i[-1]], side="right") - 1
    js = np.arange(a, b + 1)
    edges = np.clip(nodes[js], i[0], None)
    counts = np.diff(np.append(edges, i[-1] + 1))
    return np.repeat(js, counts)


def _segment_nodes(t_s: np.ndarray, step_s: float, bounds: np.ndarray) -> np.ndarray:
    """In each segment ``[bounds[j], bounds[j + 1])`` of ``t_s``, the first epoch at or after
    each ``t_s[a] + k step_s`` (a the segment's first epoch) and the segment's last epoch:
    all segments at once, increasing (a grid time rounded past the last epoch gives it)."""
    a, last = bounds[:-1], bounds[1:] - 1
    counts = (np.floor_divide(t_s[last] - t_s[a], step_s)).astype(np.int64) + 1
    seg = np.repeat(np.arange(a.size), counts)
    k = np.arange(seg.size) - np.repeat(np.cumsum(counts) - counts, counts)
    grid = t_s[a].take(seg) + step_s * k
    idx = np.minimum(np.searchsorted(t_s, grid, side="left"), last.take(seg))
    return _unique_ints(np.concatenate([idx, last]))


def _unique_ints(x: np.ndarray) -> np.ndarray:
    """``np.unique`` of integer indices by a sort: numpy 2's hashing ``unique`` takes about
    0.1 s for a year's million node indices, the sort of these nearly sorted ones a few ms."""
    x = np.sort(x)
    return x[np.r_[True, x[1:] != x[:-1]]] if x.size else x


def coarse_nodes(t_s: np.ndarray, step_s: float, breaks=()) -> CoarseGrid | None:
    """The coarse grid of a run with times ``t_s`` (s, increasing) for ``step_s``: in each
    segment between ``breaks`` (the epochs where an input jumps, e.g. a new UTC day for
    NRLMSIS), the first epoch at or after each ``k step_s`` from the segment's start, and the
    segment's last epoch (every epoch of a segment too short for four nodes).  None where
    interpolation would not pay or not work: ``step_s`` 0, fewer than 4 nodes, or nodes for
    more than three epochs in four."""
    n = t_s.size
    if not step_s or n < 8:
        return None
    bounds = np.array([0, *(int(b) for b in breaks), n], dtype=np.int64)
    nodes = _segment_nodes(t_s, float(step_s), bounds)
    seg = np.searchsorted(bounds, nodes, side="right") - 1      # each node's segment
    per = np.bincount(seg, minlength=bounds.size - 1)
    short = np.flatnonzero(per < 4)
    if short.size:  # a segment too short for four nodes: all its epochs are nodes
        extra = np.concatenate([np.arange(bounds[j], bounds[j + 1]) for j in short])
        nodes = _unique_ints(np.concatenate([nodes, extra]))
        seg = np.searchsorted(bounds, nodes, side="right") - 1
        per = np.bincount(seg, minlength=bounds.size - 1)
    first = np.cumsum(per) - per                                # position of each segment's first
    grid = CoarseGrid(nodes, first.take(seg), (first + per - 1).take(seg))
    if grid.nodes.size < 4 or 4 * grid.nodes.size > 3 * n:
        return None
    return grid


def utc_day_starts(t_utc) -> np.ndarray:
    """The indices of the epochs that begin a new UTC day (after the first): where NRLMSIS's
    inputs (the integer day of the year, the seconds of the day) jump, and its density with
    them (by about 1 % for CBERS-4A)."""
    day = np.asarray(t_utc).astype("datetime64[D]")
    return np.flatnonzero(day[1:] != day[:-1]) + 1


def lagrange_weights(t_nodes: np.ndarray, start: np.ndarray, t: np.ndarray) -> np.ndarray:
    """The cubic Lagrange weights (4, n) at times ``t`` of the stencils
    ``t_nodes[start + m]``, m = 0..3: ``w_m = prod_{q != m} (t - t_q) / (t_m - t_q)``,
    the denominators once per stencil and the numerators from two pair products.  At a node,
    1 for it and 0 for the others, exactly: numerator and denominator are then the same
    products of the same differences, in the same order."""
    x = [t_nodes[m:t_nodes.size - 3 + m] for m in range(4)]           # each stencil's nodes
    dx = {(m, q): x[m] - x[q] for m in range(4) for q in range(4) if m != q}
    den = [dx[0, 1] * (dx[0, 2] * dx[0, 3]), dx[1, 0] * (dx[1, 2] * dx[1, 3]),
           (dx[2, 0] * dx[2, 1]) * dx[2, 3], (dx[3, 0] * dx[3, 1]) * dx[3, 2]]
    d = [t - xm.take(start) for xm in x]
    p01 = d[0] * d[1]
    p23 = d[2] * d[3]
    w = np.empty((4, t.size))
    for m, num in enumerate((d[1] * p23, d[0] * p23, p01 * d[3], p01 * d[2])):
        np.divide(num, den[m].take(start), out=w[m])
    return w


def interpolate_nodes(values: np.ndarray, start: np.ndarray, weights: np.ndarray,
                      log: bool = False) -> np.ndarray:
    """``sum_m w_m values[start + m]`` for values (M,) or (M, k) at the nodes: (n,) or
    (n, k) at the epochs, an (n, k) result as the transposed view of (k, n) rows (``log``:
    of log(values), then exp, for positive values; at a node, its value itself, as
    exp(log(x)) need not give x's last bit)."""
    v = np.log(values) if log else values
    rows = v[None] if v.ndim == 1 else np.ascontiguousarray(v.T)
    out = np.empty((rows.shape[0], start.size))
    tmp = np.empty(start.size)
    for row, o in zip(rows, out, strict=True):
        np.multiply(row.take(start), weights[0], out=o)
        for m in range(1, 4):
            o += np.multiply(row.take(start + m), weights[m], out=tmp)
    out = out[0] if v.ndim == 1 else out.T
    if not log:
        return out
    np.exp(out, out=out)
    at = weights == 1.0
    hit = at.any(axis=0)
    if hit.any():
        out[hit] = values[(start + np.argmax(at, axis=0))[hit]]
    return out


class SlowInputs:
    """The slowly varying inputs of the prepared models (``[(model, options)]``) that have
    them, for a run of times ``t_s``: grouped by step (``env_step_s``: None for each model's
    ``slow_step_s`` on runs of ``COARSE_MIN_EPOCHS`` epochs or more, 0 for none, else one
    step for all), one set of nodes per step.

    :meth:`for_chunk` ``(sl, g, node_geometry)`` returns ``{model name: inputs}`` for the
    epochs ``sl`` (geometry ``g``), the inputs interpolated from the nodes;
    ``node_geometry(idx)`` gives the geometry of nodes outside the chunk.  A model left out
    of the result computes its inputs at every epoch itself.  ``t_utc``: the run's times,
    or a function that returns them (called only if needed), for the models'
    ``slow_breaks`` (the epochs where an input jumps: segments of the grid).
    """

    def __init__(self, prepared, t_s: np.ndarray, env_step_s=None, t_utc=None):
        step = check_env_step(env_step_s)
        if step is None and t_s.size < COARSE_MIN_EPOCHS:
            step = 0.0
        self.t_s = t_s
        groups: dict[tuple, list] = {}
        for model, opts in prepared:
            if model.slow_inputs is None:
                continue
            h = model.slow_step_s if step is None else step
            groups.setdefault((float(h), model.slow_breaks), []).append((model, opts))
        self.groups = []
        for (h, breaks), members in groups.items():
            grid = coarse_nodes(t_s, h, () if breaks is None or not h or t_utc is None
                                else breaks(t_utc() if callable(t_utc) else t_utc))
            if grid is not None:
                self.groups.append((grid, members))

    def __bool__(self) -> bool:
        return bool(self.groups)

    def for_chunk(self, sl: slice, g, node_geometry, laps=None) -> dict:
        out: dict = {}
        i = np.arange(sl.start, sl.stop)
        plans = []
        for grid, members in self.groups:
            starts = grid.starts(i)
            lo = int(starts[0])
            plans.append((grid.nodes[lo:int(starts[-1]) + 4], starts - lo, members))
        # Every grid's nodes in one geometry: the chunk's own, taken from it, and those beyond
        # its ends (at most two at each end per grid) in one more geometry call, the only
        # epochs a run propagates twice.
        union = _unique_ints(np.concatenate([idx for idx, _, _ in plans]))
        inside = (union >= sl.start) & (union < sl.stop)
        parts = [g.take(union[inside] - sl.start)] if inside.any() else []
        if not inside.all():
            halo = node_geometry(union[~inside])
            before = int(np.count_nonzero(union < sl.start))
            parts = [halo.take(slice(0, before))] + parts + [halo.take(slice(before, None))]
        nodes_g = join_geometries([p for p in parts if len(p)])
        if laps is not None:
            laps("coarse")
        for idx, starts, members in plans:
            sub = nodes_g if idx.size == union.size else nodes_g.take(np.searchsorted(union, idx))
            weights = lagrange_weights(self.t_s[idx], starts, self.t_s[sl])
            for model, opts in members:
                values = model.slow_inputs(sub, sub.spacecraft, opts)
                out[model.name] = {k: interpolate_nodes(v, starts, weights,
                                                        log=k in model.log_inputs)
                                   for k, v in values.items()}
                if laps is not None:
                    laps(model.name)
        return out
