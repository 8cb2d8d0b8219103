"""Named exceptions of the package, in one place.

Every error a user can trigger with bad input names the field (or option), the value given and
what is allowed, so a one-line message is enough to fix the call.
"""

__all__ = [
    "CampaignError",
    "InputError",
    "SceneError",
    "RunFileError",
    "SolverDivergence",
    "CheckpointError",
    "WindowError",
]


class CampaignError(Exception):
    """Base class of every error raised on purpose by ``campaign``."""


class InputError(CampaignError, ValueError):
    """A user-supplied value is out of range, of the wrong kind, or unknown.

    Built from the field name, the offending value and a description of what is allowed, so every
    message has the same shape: ``<field> = <value>: <allowed>``.
    """

    def __init__(self, field: str, value: object, allowed: str):
        self.field = field
        self.value = value
        self.allowed = allowed
        super().__init__(f"{field} = {value!r}: {allowed}")


class SceneError(InputError):
    """An invalid physical scene (tank, fill depth, sway, probe, gravity)."""


class RunFileError(CampaignError):
    """A run file or table on disk is missing, unreadable or does not follow the schema."""


class CheckpointError(CampaignError):
    """A checkpoint cannot be used: unreadable, or written by a run with other settings."""


class SolverDivergence(CampaignError):
    """A simulation left its valid range (NaN, particle out of the tank, density or time step out of
    bounds, compressibility rule broken): it stops instead of continuing silently.

    ``reason`` says what went wrong, ``time`` (s) and ``step`` say when, ``particle`` is the index
    of the offending fluid particle (-1 when the failure is global, such as the time step).
    """

    def __init__(self, reason: str, time: float, step: int, particle: int = -1):
        self.reason = reason
        self.time = time
        self.step = step
        self.particle = particle
        super().__init__(f"SPH run diverged at t = {time:.6g} s (step {step}, particle {particle}): {reason}")


class WindowError(InputError):
    """A series is too short for its analysis window (post-transient part of a run).

    ``field`` names the option that set the window (e.g. ``transient_periods``), ``value`` its
    value, and ``allowed`` states both numbers: where the window starts and how long the run lasts.
    """
