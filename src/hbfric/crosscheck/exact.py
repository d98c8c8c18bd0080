"""The exact side of a point: the periodic steady state the motion reaches from rest
(:func:`hbfric.steady.steady_state`) and, on request, the coexisting attractors from
other initial states (:func:`hbfric.steady.find_attractors`)."""

from __future__ import annotations

import numpy as np

from ..errors import ValidationError
from ..model import Oscillator, Track
from ..steady import find_attractors, steady_state
from .compare import failure_flag, same_orbit

__all__ = ["attractor_starts", "exact_attractors", "initial_states"]


def initial_states(model: Oscillator, track: Track, n: int) -> list:
    """``n`` initial states ``(u, u')`` at rest (m, m/s) spread over ``+-3`` times the
    larger of the lock zone and the frictionless response ``M omega^2 eta0 / |k - M
    omega^2|`` (capped at 1000 lock zones)."""
    h = track.primary
    w = h.omega
    X = model.M * w * w * h.amp_m / max(abs(model.k - model.M * w * w), 1e-300 * model.k)
    U = 3.0 * max(model.lock_zone, min(X, 1e3 * model.lock_zone))
    return [(float(u), 0.0) for u in np.linspace(-U, U, n)]


def exact_attractors(model: Oscillator, track: Track, n_starts: int = 1, options=None) -> tuple:
    """The exact solutions at one point: the one reached from rest first, then (with
    ``n_starts > 1``) the distinct attractors from ``n_starts - 1`` further initial
    states (:func:`initial_states`; one orbit once, :func:`same_orbit`), and at most one
    failed search per verdict not already given from rest.

    Parameters
    ----------
    model, track : the point
    n_starts : int
        Initial states in all, rest included (1..64).
    options : SteadyOptions, optional
    """
    if isinstance(n_starts, bool) or int(n_starts) != n_starts or not 1 <= n_starts <= 64:
        raise ValidationError("n_starts", n_starts, "must be an integer in 1..64")
    out = [steady_state(model, track, options)]
    if n_starts == 1:
        return tuple(out)
    for s in find_attractors(model, track, initial_states(model, track, int(n_starts) - 1), options):
        if s.success:
            if not any(o.success and same_orbit(s, o) for o in out):
                out.append(s)
        elif not any((not o.success) and failure_flag(o) == failure_flag(s) for o in out):
            out.append(s)
    return tuple(out)


def attractor_starts(attractors, n_starts) -> int:
    """The initial states of the exact side: ``n_starts`` (1..64) with ``attractors``,
    else 1 (the motion from rest)."""
    if not isinstance(attractors, (bool, np.bool_)):
        raise ValidationError("attractors", attractors, "must be True or False")
    if isinstance(n_starts, bool) or not isinstance(n_starts, (int, np.integer)) or not 1 <= n_starts <= 64:
        raise ValidationError("n_starts", n_starts, "must be an integer in 1..64")
    return int(n_starts) if attractors else 1
