"""The cores this process may use, for those who run independent work side by side.

One run computes in its own process, chunk by chunk (:mod:`cbers_srp.torque_table`): no
process is forked, kept or shared for it, so a run called from several threads at once, or
from a Jupyter kernel, holds no other process and ends with its caller (issue 24; the kept
worker processes that shared a run's time grid are gone: they bought a run nothing unless a
second core was idle, cost 6-11 % more CPU and could hang a thread pool).  Parallelism goes
across independent runs, each in a process of its own: the book's notebooks
(``book/_ext/preexecute.py``) take :func:`usable_cores` processes at a time.
"""

from __future__ import annotations

import os

__all__ = ["usable_cores"]


def usable_cores() -> int:
    """The cores this process may run on: ``len(os.sched_getaffinity(0))`` where the
    platform has it (Linux: a container's or ``taskset``'s limit), else ``os.cpu_count()``,
    at least 1."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except (AttributeError, OSError):
        return max(1, os.cpu_count() or 1)
