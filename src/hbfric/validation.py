"""Reusable validators of scalar inputs, shared by every options and model class.

This module owns the rules "a real number", "an integer in a range" and "true or
false" as they apply to values coming from Python callers, study files and the
command line: each validator returns the normalised value or raises
:class:`~hbfric.errors.ValidationError` naming the field. A ``bool`` is not a number
here (``True`` is almost always a mistake for ``1.0``), a string is not a number
(``"5"`` is a mistake in Python, the command line converts its words itself), and an
integer too large for a float (``10**400``) is refused instead of overflowing.
"""

from __future__ import annotations

import math
import numbers

from .errors import ValidationError

#: The largest harmonic order ``H`` accepted by the harmonic balance. The tailed
#: balance adds every harmonic above ``H`` in closed form, so beyond a few tens of
#: harmonics its accuracy no longer improves, and one solve at ``H = 200`` already takes
#: about 5 s (the cost grows as ``H^2``).
MAX_HARMONICS = 200


def real(name: str, value, *, lo: float | None = None, hi: float | None = None,
         lo_open: bool = False) -> float:
    """``value`` as a finite float, optionally within ``[lo, hi]`` (``(lo, hi]`` with
    ``lo_open``).

    Raises
    ------
    ValidationError
        For a bool, a string, a non-number, an integer beyond the float range, a
        non-finite value or one outside the range.
    """
    if isinstance(value, (bool, str, bytes)) or not isinstance(value, numbers.Real):
        raise ValidationError(name, value, "must be a real number")
    try:
        x = float(value)
    except (OverflowError, TypeError, ValueError):
        raise ValidationError(name, short_value(value), "must be a real number within the float range") from None
    if not math.isfinite(x):
        raise ValidationError(name, x, "must be finite")
    if lo is not None:
        if lo_open and not x > lo:
            raise ValidationError(name, x, f"must be > {lo:g}")
        if not lo_open and not x >= lo:
            raise ValidationError(name, x, f"must be >= {lo:g}")
    if hi is not None and not x <= hi:
        raise ValidationError(name, x, f"must be <= {hi:g}")
    return x


def integer(name: str, value, *, lo: int | None = None, hi: int | None = None) -> int:
    """``value`` as an int (an integral float such as ``25.0`` is accepted), within
    ``[lo, hi]``.

    Raises
    ------
    ValidationError
        For a bool, a string, ``None``, ``nan``/``inf``, a fractional value or one
        outside the range.
    """
    if isinstance(value, (bool, str, bytes)) or not isinstance(value, numbers.Real):
        raise ValidationError(name, value, "must be an integer")
    if isinstance(value, numbers.Integral):
        n = int(value)
    else:
        x = float(value)
        if not math.isfinite(x) or x != int(x):
            raise ValidationError(name, value, "must be an integer")
        n = int(x)
    if lo is not None and n < lo:
        raise ValidationError(name, short_value(n), f"must be an integer >= {lo}")
    if hi is not None and n > hi:
        raise ValidationError(name, short_value(n), f"must be an integer <= {hi}")
    return n


def harmonics(name: str, value) -> int:
    """The harmonic order ``H``: an integer in ``1..MAX_HARMONICS``."""
    return integer(name, value, lo=1, hi=MAX_HARMONICS)


def boolean(name: str, value) -> bool:
    """``value`` if it is a bool (numpy bools included)."""
    if isinstance(value, bool) or type(value).__name__ == "bool_":
        return bool(value)
    raise ValidationError(name, value, "must be true or false")


def short_value(value):
    """A value fit for a one-line message (a 400-digit integer is abbreviated)."""
    text = repr(value)
    if len(text) > 40:
        return f"{text[:12]}...({len(text)} digits)" if isinstance(value, int) else text[:40] + "..."
    return value


def check_fields(obj, *, harmonics=(), ints=(), positive=(), bools=(), max_harmonics: int = MAX_HARMONICS) -> None:
    """Validate and normalise fields of a frozen options dataclass in place.

    ``harmonics``: integers in ``1..max_harmonics``; ``ints``: integers >= 1;
    ``positive``: finite reals > 0; ``bools``: true or false. Call it first in
    ``__post_init__`` so the later, class-specific rules see clean values.
    """
    set_ = object.__setattr__
    for k in harmonics:
        set_(obj, k, integer(k, getattr(obj, k), lo=1, hi=max_harmonics))
    for k in ints:
        set_(obj, k, integer(k, getattr(obj, k), lo=1))
    for k in positive:
        set_(obj, k, real(k, getattr(obj, k), lo=0.0, lo_open=True))
    for k in bools:
        set_(obj, k, boolean(k, getattr(obj, k)))


#: The largest ``H`` of the AFT balance with the dynamic Lagrangian (:mod:`hbfric.harmonic_balance.dlft`):
#: its harmonic ladder stops converging on the Y25 stick-slip point above ``H = 50``
#: (at ``H = 100`` it fails after 30 s), and its cost grows as ``H^3``.
DLFT_MAX_HARMONICS = 50
