"""Response curves of the harmonic balance over the track amplitude or frequency:
the public entry points :func:`continue_amplitude` and :func:`continue_frequency`."""

from __future__ import annotations

import math
import time

from ..errors import ValidationError
from ..model import Oscillator, Track
from .branch import Branch
from .lenses import AmplitudeLens, FrequencyLens, ParameterLens, frequency_branch_track
from .options import ContinuationOptions
from .switching import switch_all
from .tracing import Engine, branch_of, trace

__all__ = ["continue_amplitude", "continue_frequency", "continue_lens"]


def continue_lens(model: Oscillator, lens: ParameterLens, lam_from: float, lam_to: float,
                  options: ContinuationOptions | None = None, progress=None) -> Branch:
    """The branch of the harmonic balance along ``lens`` from ``lam_from`` to
    ``lam_to``, with the branches switched onto at its bifurcations."""
    opts = options or ContinuationOptions()
    t_start = time.perf_counter()
    direction = 1.0 if lam_to >= lam_from else -1.0
    eng = Engine(model, lens, opts, lam_to - lam_from, progress)
    stop, message = trace(eng, lam_from, lam_to, direction)
    switched = switch_all(eng, lam_from, lam_to, direction) if opts.switch_branches else []
    return branch_of(eng, stop, message, [lam_from, lam_to], t_start, switched)


def continue_amplitude(model: Oscillator, freq_hz: float, A_from: float, A_to: float,
                       options: ContinuationOptions | None = None, *, track: Track | None = None,
                       progress=None) -> Branch:
    """Response curve versus the non-dimensional amplitude ``A`` at ``freq_hz``.

    Parameters
    ----------
    model : Oscillator
    freq_hz : float
        Excitation frequency (Hz).
    A_from, A_to : float
        Range of ``A = M omega^2 eta0 / (mu_s N)`` (>= 0); either order.
    options : ContinuationOptions
    track : Track, optional
        A base track whose components all scale with ``A`` (default: one harmonic).
    progress : callable, optional
        ``progress(n_points, A)`` after each point.

    Returns
    -------
    Branch
    """
    for name, v in (("A_from", A_from), ("A_to", A_to)):
        if not (isinstance(v, (int, float)) and math.isfinite(v) and v >= 0):
            raise ValidationError(name, v, "must be a finite number >= 0")
    if A_from == A_to:
        raise ValidationError("A_to", A_to, "must differ from A_from")
    base = track or Track.harmonic(model.amplitude_for_ratio(1.0, freq_hz), freq_hz)
    return continue_lens(model, AmplitudeLens(model, base), float(A_from), float(A_to), options, progress)


def continue_frequency(model: Oscillator, amp_m: float, f_from: float, f_to: float,
                       options: ContinuationOptions | None = None, *, track: Track | None = None,
                       progress=None) -> Branch:
    """Response curve versus the excitation frequency (Hz) at track amplitude ``amp_m``.

    Parameters are as :func:`continue_amplitude`; ``f_from``, ``f_to`` > 0 (Hz).
    """
    base = frequency_branch_track(amp_m, f_from, f_to, track)
    return continue_lens(model, FrequencyLens(model, base), float(f_from), float(f_to), options, progress)
