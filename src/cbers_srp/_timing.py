"""Stage timing for the ``profile=`` hook of the torque pipeline (private module)."""

from __future__ import annotations

from time import perf_counter

__all__ = ["Laps"]


class Laps:
    """Adds the wall time since the previous lap to ``profile[stage]`` (a dict); a no-op
    without one.  ``make bench`` reads the stages of :func:`cbers_srp.srp.torque_history`
    through it."""

    def __init__(self, profile: dict | None):
        if profile is not None and not isinstance(profile, dict):
            raise ValueError(f"profile: expected None or a dict, got {type(profile).__name__}")
        self.profile = profile
        self.last = perf_counter()

    def __call__(self, stage: str) -> None:
        if self.profile is not None:
            now = perf_counter()
            self.profile[stage] = self.profile.get(stage, 0.0) + (now - self.last)
            self.last = now

    def __bool__(self) -> bool:
        return True
