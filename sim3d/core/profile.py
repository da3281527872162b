"""Where a run's time goes: each force term's share, the contact pass's, and the rest.

A :class:`Timers` handed to a run (``simulate(..., timers=...)``, ``run --profile``) is filled
by the run's :class:`~sim3d.core.model.Dynamics` around each force term, the spring
measurement, the rigid bodies' step and the contact pass (a couple of microseconds a call:
opt-in); :func:`shares` turns it into fractions of the run's wall time. Nothing is patched.
"""

import time

__all__ = ["CONSTRAINTS", "Timer", "Timers", "force_seconds", "shares"]

#: The timers of the constraints at the end of a step; every other timer is a force's.
CONSTRAINTS = ("rigid bodies", "contact")


class Timer:
    """A context manager that adds the seconds spent inside it to ``total``."""

    def __init__(self):
        self.total = 0.0

    def __enter__(self):
        self._start = time.perf_counter()
        return self

    def __exit__(self, *exception):
        self.total += time.perf_counter() - self._start


class Timers(dict):
    """Timers by name, each made on first use."""

    def __missing__(self, name: str) -> Timer:
        timer = self[name] = Timer()
        return timer


def force_seconds(timers: Timers) -> float:
    """The time spent evaluating forces [s]: every force term's, and measuring the springs."""
    return sum(timer.total for name, timer in timers.items() if name not in CONSTRAINTS)


def shares(timers: Timers, wall: float) -> dict[str, float]:
    """Each timer's fraction of ``wall`` seconds, and "the rest" (integration, sampling, checks)."""
    fractions = {name: timer.total / wall for name, timer in timers.items()}
    fractions["the rest"] = max(0.0, 1.0 - sum(fractions.values()))
    return fractions
