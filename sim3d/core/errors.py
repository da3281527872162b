"""Errors a user can cause. The CLI prints them as one line and exits with status 2."""

__all__ = ["BlowUpError", "SceneError", "SimulationError"]


class SimulationError(ValueError):
    """Base of every error that is the input's fault, not a bug: printed, never a traceback."""


class SceneError(SimulationError):
    """A scene file or value is malformed: the message names the file, the key and the problem."""


class BlowUpError(SimulationError):
    """A run diverged: the message names the step, the time and a smaller ``dt`` to try."""
