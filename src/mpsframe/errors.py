"""The exceptions of mpsframe, at the bottom of the import layers.

Every module raises these and none of them imports anything of mpsframe, so that
a component can report a config problem or a numerical failure without
importing the config machinery or the run loop.
"""

from __future__ import annotations


class ConfigError(ValueError):
    """A config problem, reported as one line naming the dotted key (exit status 2)."""


class RestartError(ConfigError):
    """A restart file that cannot be continued (missing, incomplete, or from another scene)."""


class NumericalFailure(RuntimeError):
    """The run went unstable (exit status 3); ``reason`` is a one-line diagnostic.

    Parameters
    ----------
    reason : str
        What failed, where (particle, position) and which limit it broke.
    time : float
        Simulated time of the failure [s].
    step : int
        Steps completed when it was detected.
    """

    def __init__(self, reason: str, time: float, step: int):
        self.reason, self.time, self.step = reason, time, step
        super().__init__(f"{reason} at step {step}, t={time:.6g} s")


class UnknownComponentError(KeyError):
    """A component name that no plugin registered for its kind."""

    def __init__(self, kind, name, known):
        self.kind, self.name, self.known = kind, name, known
        super().__init__(f"unknown {kind} {name!r}; registered: {', '.join(known) or '(none)'}")

    def __str__(self):
        return self.args[0]


def allowed_text(err: dict) -> str:
    """What is allowed, for one error of a pydantic ``ValidationError.errors()`` list."""
    t = err["type"]
    ctx = err.get("ctx") or {}
    if t == "extra_forbidden":
        return "unknown key for the chosen component"
    if t == "literal_error":
        return f"allowed: {ctx.get('expected')}"
    if t == "missing":
        return "required key is missing"
    return err["msg"]
