"""Parameter lenses: the continuation parameter ``lambda`` as a track.

A lens maps ``lambda`` to the :class:`~hbfric.model.Track` of a branch point and gives
the rates ``d(amp_m)/d lambda`` and ``d(freq_hz)/d lambda`` of every track component,
from which a problem forms ``dR/d lambda`` by the chain rule. Every component keeps its
order (its frequency over the primary's), so a problem's structure (the orders of the
excitation) does not change along a branch.

- :class:`AmplitudeLens`: ``lambda = A = M omega^2 eta_0 / (mu_s N)`` of the primary
  harmonic; every component's amplitude scales with it, ``eta_c = eta_c^0 lambda / A_0``.
- :class:`FrequencyLens`: ``lambda = f`` (Hz) of the primary; every frequency scales
  with it, ``f_c = f_c^0 lambda / f_0``; amplitudes fixed.

A speed lens (``f = v / wavelength`` for a fixed track geometry) is a
:class:`FrequencyLens` in another unit: subclass :class:`ParameterLens` with
``track`` and ``rates``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import ValidationError
from ..model import Harmonic, Oscillator, Track

__all__ = ["AmplitudeLens", "FrequencyLens", "ParameterLens", "TrackRates", "frequency_branch_track",
           "holding_ratio"]


@dataclass(frozen=True)
class TrackRates:
    """``d(amp_m)/d lambda`` (m per unit of lambda) and ``d(freq_hz)/d lambda`` (Hz per
    unit) of each track component, in the track's component order."""

    amp_m: tuple
    freq_hz: tuple


class ParameterLens:
    """``lambda -> Track`` for a continuation of ``model`` from the base track ``base``.

    Attributes
    ----------
    name : str
        The branch's parameter column (``"A"``, ``"freq_hz"``).
    model : Oscillator
    base : Track
    """

    name = ""

    def __init__(self, model: Oscillator, base: Track):
        if base.is_flat:
            raise ValidationError("track", "flat", "a continuation needs a track irregularity")
        self.model = model
        self.base = base

    def components(self, lam: float):
        """``(amp_m, freq_hz)`` arrays of the track components at ``lambda``, unchecked
        (a Newton trial may step outside the physical range, e.g. ``A < 0``)."""
        raise NotImplementedError  # pragma: no cover - abstract

    def track(self, lam: float) -> Track:
        """The track at ``lambda`` (zero-amplitude components dropped)."""
        amp, fr = self.components(lam)
        return Track(tuple(Harmonic(a, f, c.phase_rad) for a, f, c in zip(amp, fr, self.base.components)))

    def rates(self, lam: float) -> TrackRates:  # pragma: no cover - abstract
        raise NotImplementedError

    def A(self, lam: float) -> float:
        """``A`` of the primary harmonic at ``lambda``."""
        tr = self.track(lam)
        return 0.0 if tr.is_flat else self.model.amplitude_ratio(tr.primary.amp_m, tr.primary.freq_hz)

    def primary_freq_hz(self, lam: float) -> float:
        """The primary frequency at ``lambda`` (Hz)."""
        return self.track(lam).primary.freq_hz

    def holding_ratio(self, lam: float) -> float:
        """:func:`holding_ratio` of the track at ``lambda`` (locked while ``<= 1``)."""
        return holding_ratio(self.model, self.track(lam))


class AmplitudeLens(ParameterLens):
    """``lambda = A`` of the primary harmonic; every component scales with it."""

    name = "A"

    def __init__(self, model: Oscillator, base: Track):
        super().__init__(model, base)
        p = base.primary
        self.A0 = model.amplitude_ratio(p.amp_m, p.freq_hz)
        if self.A0 <= 0:
            raise ValidationError("amp", p.amp_m, "the base track needs a non-zero primary amplitude")

    def components(self, lam: float):
        f = lam / self.A0
        return (np.array([c.amp_m * f for c in self.base.components]),
                np.array([c.freq_hz for c in self.base.components]))

    def rates(self, lam: float) -> TrackRates:
        n = len(self.base.components)
        return TrackRates(tuple(c.amp_m / self.A0 for c in self.base.components), (0.0,) * n)

    def A(self, lam: float) -> float:
        return float(lam)

    def holding_ratio(self, lam: float) -> float:
        # linear in lambda: the base track's ratio per unit of A (exactly 1 for one
        # harmonic, so the lock ends at A = 1 to the last bit)
        if not hasattr(self, "_hold"):
            self._hold = holding_ratio(self.model, self.base) / self.A0
        return float(lam) * self._hold

    def primary_freq_hz(self, lam: float) -> float:
        return self.base.primary.freq_hz


class FrequencyLens(ParameterLens):
    """``lambda = f`` (Hz) of the primary harmonic; the others keep their order."""

    name = "freq_hz"

    def __init__(self, model: Oscillator, base: Track):
        super().__init__(model, base)
        self.f0 = base.primary.freq_hz

    def components(self, lam: float):
        k = lam / self.f0
        return (np.array([c.amp_m for c in self.base.components]),
                np.array([c.freq_hz * k for c in self.base.components]))

    def rates(self, lam: float) -> TrackRates:
        n = len(self.base.components)
        return TrackRates((0.0,) * n, tuple(c.freq_hz / self.f0 for c in self.base.components))

    def A(self, lam: float) -> float:
        return self.model.amplitude_ratio(self.base.primary.amp_m, lam)

    def primary_freq_hz(self, lam: float) -> float:
        return float(lam)


#: samples of the primary period for :func:`holding_ratio`
HOLD_SAMPLES = 4096


def holding_ratio(model: Oscillator, track: Track) -> float:
    """``max_t |M eta''(t)| / (mu_s N)`` over one primary period, sampled at
    :data:`HOLD_SAMPLES` points as ``|sum_c A_c sin(omega_c t + phi_c)|`` with
    ``A_c = M omega_c^2 a_c / (mu_s N)`` (:meth:`Oscillator.amplitude_ratio`): exactly
    ``A`` for one harmonic, whose maximum is a sample.

    The rigidly riding (locked) state holds while this is ``<= 1``: the friction
    contact must carry the body's inertia force ``M eta''`` without slipping.
    """
    if track.is_flat:
        return 0.0
    T = 1.0 / track.primary.freq_hz
    t = np.arange(HOLD_SAMPLES) * (T / HOLD_SAMPLES)
    g = np.zeros_like(t)
    for c in track.components:
        g += model.amplitude_ratio(c.amp_m, c.freq_hz) * np.sin(c.omega * t + c.phase_rad)
    return float(np.max(np.abs(g)))


def lock_end(lens: ParameterLens, lam: float, lam_to: float) -> float:
    """Where :func:`holding_ratio` reaches 1 going from ``lam`` towards ``lam_to``
    (bisection to 1e-15 relative), or ``lam_to`` when it stays below."""

    ratio = lens.holding_ratio

    if ratio(lam_to) <= 1.0:
        return lam_to
    a, b = lam, lam_to
    for _ in range(200):
        m = 0.5 * (a + b)
        if ratio(m) <= 1.0:
            a = m
        else:
            b = m
        if abs(b - a) <= 1e-15 * max(1.0, abs(a)):
            break
    return a


def frequency_branch_track(amp_m: float, f_from: float, f_to: float, track: Track | None = None) -> Track:
    """The track a frequency branch starts from: ``track`` with its components scaled so
    that the primary one is at ``f_from`` (Hz), or ``amp_m sin(2 pi f_from t)``.

    Raises
    ------
    ValidationError
        Unless ``f_from`` and ``f_to`` are finite frequencies > 0 Hz that differ.
    """
    for name, v in (("f_from", f_from), ("f_to", f_to)):
        if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
            raise ValidationError(name, v, "must be a finite frequency > 0 Hz")
    if f_from == f_to:
        raise ValidationError("f_to", f_to, "must differ from f_from")
    base = track or Track.harmonic(amp_m, f_from)
    if track is not None and abs(track.primary.freq_hz - f_from) > 1e-12 * f_from:
        base = Track(tuple(Harmonic(c.amp_m, c.freq_hz * f_from / track.primary.freq_hz, c.phase_rad)
                           for c in track.components))
    return base
