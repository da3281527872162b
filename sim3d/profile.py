"""Where a run's time goes: each force term's share, the contact pass's, and the rest.

:func:`profiled` wraps the terms and the contact pass of a model with timers (a couple of
microseconds a call: opt-in, for ``run --profile`` and the cost scripts), and
:func:`shares` turns them into fractions of a run's wall time.
"""

import time

__all__ = ["Timed", "profiled", "shares"]


class Timed:
    """Wraps a callable, adding the seconds it takes to ``total``."""

    def __init__(self, function):
        self.function, self.total = function, 0.0

    def __call__(self, *args, **kwargs):
        start = time.perf_counter()
        try:
            return self.function(*args, **kwargs)
        finally:
            self.total += time.perf_counter() - start


def profiled(model) -> dict[str, Timed]:
    """Put timers on ``model``'s force terms, spring measurement, rigid bodies (a pymunk step)
    and contact pass; returns them."""
    timers = {}
    for term in model.terms:
        term.add_force = timers[term.name] = Timed(term.add_force)
    model.springs.measure = timers["spring geometry"] = Timed(model.springs.measure)
    if model.world is not None:
        model.world.advance = timers["rigid bodies"] = Timed(model.world.advance)
    if model.contacts is not None:
        model.contacts.apply = timers["contact"] = Timed(model.contacts.apply)
    return timers


def shares(timers: dict[str, Timed], wall: float) -> dict[str, float]:
    """Each timer's fraction of ``wall`` seconds, and "the rest" (integration, sampling, checks)."""
    fractions = {name: timer.total / wall for name, timer in timers.items()}
    fractions["the rest"] = max(0.0, 1.0 - sum(fractions.values()))
    return fractions
