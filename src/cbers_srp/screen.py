"""Many independent runs: a catalogue of element sets screened for the solar-radiation
torque, one row of numbers per satellite (issue 24 item 2; ``cbers-srp screen``).

Each satellite is one independent run on a common UTC time grid (``days`` from ``start`` at
``step_s``): SGP4 for blocks of ``block_size`` satellites at once (``sgp4.api.SatrecArray``,
the same C code per satellite as ``Satrec.sgp4_array``), then per satellite the package's
geometry (:meth:`cbers_srp.geometry.GeometryRun.from_states`) and the facet model's torque
(:class:`cbers_srp.torque_table.TorqueTable`, the ``"srp"`` torque of the spacecraft given,
CBERS-4A's by default), reduced to the numbers asked for instead of a table per satellite:

* ``peak_torque_Nm``, ``mean_torque_Nm``: the largest and the mean |N| of the facet model's
  SRP torque over the grid, N m (body axes, shadow included);
* ``impulse_per_orbit_Nms``: the norm of the torque's angular impulse in inertial axes over
  the span (trapezoid rule; A^T N as :func:`cbers_srp.momentum.inertial_torque_Nm`), scaled
  to one orbital period, N m s: the secular momentum a wheel set gathers per orbit;
* ``sunlit_fraction``: the mean fraction of the Sun's disc seen (conical shadow), 0-1.

A satellite whose SGP4 fails on the grid (decayed, or elements SGP4 refuses) gets NaN and a
``note`` saying why; the others are unaffected.  Parallelism goes across the blocks: a task
is one block, run in this process (``jobs=1``, or a single block), on a local process pool
(``jobs`` processes that exit before the call returns; one stopped for ``STOPPED_BOUND_S``
ends the call with :class:`PoolStoppedError`), or on any ``concurrent.futures.Executor``
given (a Dask cluster's ``client.get_executor()``).
The blocks and the code do not depend on where they run, so the rows are the same bit for
bit whatever the engine and the number of jobs (``tests/test_screen.py``).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from ._validate import finite_float, shown
from .workers import usable_cores

__all__ = ["screen", "screen_block", "screen_times", "SCREEN_COLUMNS", "DEFAULT_BLOCK_SIZE",
           "MAX_SCREEN_EPOCHS", "PoolStoppedError", "STOPPED_BOUND_S"]

DEFAULT_BLOCK_SIZE = 256
"""Satellites per SGP4 call (``SatrecArray``) and per task."""

MAX_SCREEN_EPOCHS = 100_000
"""Most epochs of a screening's grid (a block's states then take 256 x 100,000 x 48 bytes,
1.2 GB): a screening is a survey over days, not a year at 10 s (``torque_history`` is)."""

SCREEN_COLUMNS = ("norad_id", "name", "period_min", "peak_torque_Nm", "mean_torque_Nm",
                  "impulse_per_orbit_Nms", "sunlit_fraction", "note")
"""The columns of :func:`screen`, in order."""


def screen_times(start, days, step_s) -> np.ndarray:
    """The screening's UTC grid: ``floor(days * 86400 / step_s) + 1`` epochs from ``start``
    (``datetime64`` or ISO 8601 UTC text) at ``step_s`` seconds, ``datetime64[ns]``;
    ``ValueError`` naming the argument for a span under one step or over
    ``MAX_SCREEN_EPOCHS`` epochs (checked before anything is allocated)."""
    from .timeutil import as_datetime64_utc

    days, step_s = _positive(days, "days"), _positive(step_s, "step_s")
    n = math.floor(days * 86400.0 / step_s) + 1
    if n < 2:
        raise ValueError(f"days: {shown(days)} days is less than one step of {step_s:g} s")
    if n > MAX_SCREEN_EPOCHS:
        raise ValueError(f"days: {shown(days)} days at {step_s:g} s is {n:,} epochs, over the "
                         f"{MAX_SCREEN_EPOCHS:,} of a screening; a longer step fits")
    t0 = as_datetime64_utc(start, "start")
    if t0.size != 1:
        raise ValueError(f"start: expected one time, got {t0.size}")
    step_ns = np.int64(round(step_s * 1e9))
    return t0[0] + (np.arange(n, dtype=np.int64) * step_ns).astype("timedelta64[ns]")


def _positive(x, name: str) -> float:
    if isinstance(x, bool):
        raise ValueError(f"{name}: expected a number > 0, got {shown(x)}")
    v = finite_float(x, name)
    if v <= 0.0:
        raise ValueError(f"{name}: expected a number > 0, got {shown(x)}")
    return v


def _element_sets(elements) -> list:
    """``elements``: a catalogue (path, text or bytes, :func:`cbers_srp.catalogue.read_tles`,
    unreadable sets skipped with one warning) or a sequence of element sets."""
    from .catalogue import as_elements, read_tles

    if isinstance(elements, (str, bytes)) or hasattr(elements, "__fspath__"):
        return list(read_tles(elements, on_error="skip"))
    if not isinstance(elements, Sequence):
        raise ValueError(f"elements: expected a catalogue (path or text) or a sequence of "
                         f"element sets, got {type(elements).__name__}")
    return [as_elements(e) for e in elements]


def screen(elements, days=1.0, step_s=60.0, *, start=None, spacecraft=None, jobs=None,
           block_size: int = DEFAULT_BLOCK_SIZE, executor=None):
    """Screen a catalogue: one row per satellite (:data:`SCREEN_COLUMNS`, the module's
    docstring), a ``pandas.DataFrame`` in the catalogue's order.

    ``elements``: a path, TLE or OMM text, or a sequence of element sets.  ``days``,
    ``step_s``: the grid (:func:`screen_times`) from ``start`` (default the newest epoch of
    the catalogue).  ``spacecraft``: the facet model of every satellite (default CBERS-4A's).
    ``jobs``: processes of the local pool (default the usable cores,
    :func:`cbers_srp.workers.usable_cores`; 1 or a single block: this process alone);
    ``executor``: a ``concurrent.futures.Executor`` to run the blocks on instead (e.g. a
    Dask client's ``get_executor()``).  The rows are the same bit for bit whatever ``jobs``
    and ``executor``."""
    import pandas as pd

    from .spacecraft import Spacecraft, cbers4a

    sets = _element_sets(elements)
    if not sets:
        raise ValueError("elements: no element set to screen")
    block_size = _count(block_size, "block_size")
    if start is None:
        start = max(np.datetime64(e.epoch_datetime64, "ns") for e in sets)
    t_utc = screen_times(start, days, step_s)
    sc = cbers4a() if spacecraft is None else spacecraft
    if not isinstance(sc, Spacecraft):
        raise ValueError(f"spacecraft: expected a cbers_srp.spacecraft.Spacecraft, got "
                         f"{type(spacecraft).__name__}")
    blocks = [sets[i:i + block_size] for i in range(0, len(sets), block_size)]
    jobs = usable_cores() if jobs is None else _count(jobs, "jobs")
    args = ([b, t_utc, sc] for b in blocks)
    if executor is not None:
        parts = list(executor.map(screen_block, *zip(*args, strict=True)))
    elif jobs == 1 or len(blocks) == 1:
        parts = [screen_block(*a) for a in args]
    else:
        parts = _on_pool(min(jobs, len(blocks)), args)
    rows = [row for part in parts for row in part]
    return pd.DataFrame(rows, columns=list(SCREEN_COLUMNS))


def _count(x, name: str) -> int:
    if isinstance(x, bool) or not isinstance(x, (int, np.integer)) or x < 1:
        raise ValueError(f"{name}: expected an integer >= 1, got {shown(x)}")
    return int(x)


def _on_pool(jobs: int, args) -> list:
    """The blocks on a pool of ``jobs`` processes (``concurrent.futures``), forked where the
    platform forks safely (Linux: no helper process, no re-import of the caller's script),
    else spawned (then a script must guard its call with ``if __name__ == "__main__":``).
    The pool's processes exit before this returns; an exception here (Ctrl-C) cancels the
    blocks not started and waits for the running ones (one block each: bounded).  A pool
    process stopped (SIGSTOP) for ``STOPPED_BOUND_S`` ends the call with
    :class:`PoolStoppedError`, the pool's processes killed, rather than a wait without end."""
    import multiprocessing
    import sys
    from concurrent.futures import ProcessPoolExecutor

    method = "fork" if sys.platform.startswith("linux") else "spawn"
    before = set(multiprocessing.active_children())
    pool = ProcessPoolExecutor(max_workers=jobs, mp_context=multiprocessing.get_context(method),
                               initializer=_pool_process_start)
    ours: list = []
    try:
        futures = [pool.submit(screen_block, *a) for a in args]
        ours = [p for p in multiprocessing.active_children() if p not in before]
        return [_result(f, ours) for f in futures]
    except PoolStoppedError:
        for p in ours:  # SIGKILL ends a stopped process too; the pool then shuts down
            p.kill()
        raise
    finally:
        pool.shutdown(wait=True, cancel_futures=True)


class PoolStoppedError(RuntimeError):
    """A process of :func:`screen`'s pool stayed stopped (SIGSTOP) for ``STOPPED_BOUND_S``."""


STOPPED_BOUND_S = 10.0
"""How long a pool process may stay stopped (SIGSTOP, a debugger) before :func:`screen`
gives up on it."""


def _result(future, processes):
    """``future.result()``, waiting while no process of ``processes`` stays stopped."""
    import time

    stopped_since = None
    while True:
        try:
            return future.result(timeout=0.2)
        except TimeoutError:
            pass
        if not any(_stopped(p.pid) for p in processes):
            stopped_since = None
        elif stopped_since is None:
            stopped_since = time.monotonic()
        elif time.monotonic() - stopped_since > STOPPED_BOUND_S:
            raise PoolStoppedError(f"a process of the pool has been stopped for more than "
                                   f"{STOPPED_BOUND_S:g} s (SIGSTOP?); the pool was ended")


def _stopped(pid) -> bool:
    """Whether process ``pid`` is stopped (state T in /proc; False where there is none)."""
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().rsplit(")", 1)[1].split()[0] in ("T", "t")
    except (OSError, IndexError, TypeError):
        return False


def _pool_process_start() -> None:
    """In a pool's process: Ctrl-C is the caller's to handle (it reaches the whole process
    group; here it would end the process with a traceback), SIGTERM ends it at once."""
    import signal

    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)


def screen_block(sets, t_utc, spacecraft=None) -> list[tuple]:
    """The rows of :func:`screen` for the element sets ``sets`` on the UTC grid ``t_utc``:
    one ``SatrecArray`` call for all of them, then each satellite's geometry and torque,
    reduced (a task of :func:`screen`; pure: the same rows wherever it runs)."""
    from sgp4.api import SatrecArray

    from .spacecraft import cbers4a
    from .sun import sun_position_km
    from .timeutil import julian_date_utc
    from .torque_models import prepare_models, resolve_include

    sc = cbers4a() if spacecraft is None else spacecraft
    prepared = prepare_models(resolve_include(("srp",)), sc, {})  # once: the same for all
    jd, fr = julian_date_utc(t_utc)
    err, r, v = SatrecArray([e.satrec() for e in sets]).sgp4(jd, fr)
    r_sun = sun_position_km(t_utc)  # one Sun for the block: the same bits as each run's own
    return [_row(e, t_utc, (err[k], r[k], v[k], r_sun), sc, prepared)
            for k, e in enumerate(sets)]


def _row(elements, t_utc, states, spacecraft, prepared) -> tuple:
    """One satellite's row from its SGP4 ``states`` (codes, r, v) and the Sun's."""
    from .geometry import GeometryRun
    from .orbit import PropagationError

    err, r, v, r_sun = states
    head = (int(elements.norad_id), str(elements.name or ""), elements.period_s / 60.0)
    nan = (math.nan,) * 4
    if err.any():
        k = int(np.flatnonzero(err)[0])
        return head + nan + (f"SGP4 error {int(err[k])} at {np.datetime_as_string(t_utc[k], 's')}Z",)
    if not (np.isfinite(r).all() and np.isfinite(v).all()):
        return head + nan + ("SGP4 gave a non-finite state",)
    try:
        run = GeometryRun(elements, t_utc, spacecraft=spacecraft)
        g = run.from_states(r, v, r_sun)
    except (PropagationError, ValueError) as exc:
        return head + nan + (str(exc).splitlines()[0][:200],)
    return head + _reduce(g, elements.period_s, prepared) + ("",)


def _reduce(g, period_s: float, prepared) -> tuple[float, float, float, float]:
    """peak |N|, mean |N|, the inertial impulse per orbit and the mean sunlit fraction of
    the geometry ``g`` (``prepared``: the ``"srp"`` model prepared for its spacecraft)."""
    from .torque_table import TorqueTable

    n = len(g)
    table = TorqueTable(prepared, n)
    table.write(slice(0, n), g)
    col = table.index
    norm = table.block[col["N_norm_Nm"]]
    j = col["Nx_Nm"]
    nx, ny, nz = table.block[j:j + 3]
    a = g.body_frame  # inertial -> body: the inertial torque is A^T N (momentum.inertial_torque_Nm)
    span_s = g.t_s[-1] - g.t_s[0]
    dt = span_s / (n - 1)  # a uniform grid: the trapezoid rule is a sum less half the ends
    impulse = []
    for k in range(3):
        c = a[:, 0, k] * nx
        c += a[:, 1, k] * ny
        c += a[:, 2, k] * nz
        impulse.append(dt * (float(c.sum()) - 0.5 * (c[0] + c[-1])))
    per_orbit = math.sqrt(impulse[0] ** 2 + impulse[1] ** 2 + impulse[2] ** 2) * period_s / span_s
    return (float(norm.max()), float(norm.mean()), per_orbit, float(g.shadow.mean()))
