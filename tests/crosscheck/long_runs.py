"""Independent references for the cross-check tests: long runs of the exact switching
solver (:func:`hbfric.timedomain.simulate`) read without :mod:`hbfric.steady` --
stroboscopic samples ``x(t_end - j T)`` and the event kinds of the last period.

Measured when these references were written:

* y25-empty, eta0 = 27.04 mm at 1.5 Hz (A = 3): after 200 periods from rest the run
  repeats after one period to 1e-12 (scaled), one stick and one reversal per period;
* mu_s = 0.3, mu_k = 0.1, 0.5 Hz, A = 5: after 300 periods the stroboscopic samples
  repeat after 3 periods to 1e-11 and differ after 1 or 2 by 4.3 (scaled);
* same wagon, 0.9 Hz, A = 2: after 2000 periods the samples repeat with no k <= 8
  (smallest scaled difference 0.025, at k = 1); over 500..16000 periods that
  difference wanders between 0.04 and 3.8 with no sign of settling; peak |u| stays
  below 2.9 z_l.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from hbfric.model import Track, preset
from hbfric.timedomain import simulate

MODEL = preset("y25-empty")
#: kinetic friction a third of static: subharmonics and coexisting attractors
MU3 = dataclasses.replace(MODEL, mu_s=0.3, mu_k=0.1)
#: 1.5 Hz, A = 3 on y25-empty: an unstable symmetric two-stick orbit and a stable
#: asymmetric one-stick attractor (with its mirror image)
TRACK_15 = Track.harmonic(0.027043735178734735, 1.5)


def strobe_repeat(model, track, periods, kmax=8, n=8):
    """Scaled max difference of the stroboscopic states x(t_end - j T) (j < n) from
    x(t_end - (j + k) T), for k = 1..kmax, of a run from rest over ``periods``; and the run."""
    T = 1.0 / track.primary.freq_hz
    run = simulate(model, track, periods * T)
    st = run.evaluate(run.t_end - T * np.arange(n + kmax))
    U = float(np.max(np.abs(st.u)))
    w = 2 * math.pi / T
    d = [max(np.max(np.abs(st.u[:n] - st.u[k:n + k])) / U, np.max(np.abs(st.v[:n] - st.v[k:n + k])) / (U * w))
         for k in range(1, kmax + 1)]
    return np.array(d), run
