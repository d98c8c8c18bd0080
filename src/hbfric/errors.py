"""The exception hierarchy of hbfric.

Every error that hbfric raises on purpose derives from :class:`HbfricError`, so a
caller (and the CLI) can tell a user mistake or a failed solve from a bug.

- :class:`ValidationError` -- an input breaks a rule (it names the field and the rule).
- :class:`SolverError` -- a computation did not reach its goal; it says why and
  carries what was reached (``.reached``), never a half result posing as a whole one.
"""

from __future__ import annotations

from typing import Any


class HbfricError(Exception):
    """Base class of every error hbfric raises on purpose."""


class ValidationError(HbfricError, ValueError):
    """An input value breaks a rule.

    Parameters
    ----------
    field : str
        The name of the offending input (as the user spells it, e.g. ``"mu_s"``).
    value : Any
        The value that was given.
    rule : str
        The rule it breaks, in words (e.g. ``"must be >= mu_k = 0.17"``).
    """

    def __init__(self, field: str, value: Any, rule: str):
        self.field = field
        self.value = value
        self.rule = rule
        text = repr(_plain(value))
        if len(text) > 60:  # one line: a 400-digit number or a long list is abbreviated
            text = f"{text[:40]}... ({len(text)} characters)"
        super().__init__(f"{field} = {text}: {rule}")


def _plain(value):
    """``value`` as the user wrote it: a numpy scalar as its Python number (``0.5``,
    not ``np.float64(0.5)``)."""
    item = getattr(value, "item", None)
    if callable(item) and getattr(value, "shape", None) == ():
        try:
            value = item()
        except (TypeError, ValueError):  # pragma: no cover - exotic scalar types
            pass
    return value


class SolverError(HbfricError, RuntimeError):
    """A solve failed.

    Parameters
    ----------
    reason : str
        Short machine-readable reason (``"no_convergence"``, ``"unbounded"``,
        ``"topology_change"``, ``"max_events"`` ...).
    message : str
        Human-readable explanation, including what was reached.
    reached : Any, optional
        The partial result or diagnostics at the point of failure.
    """

    def __init__(self, reason: str, message: str, reached: Any = None):
        self.reason = reason
        self.reached = reached
        super().__init__(f"{reason}: {message}")
