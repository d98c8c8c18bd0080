"""An independent peak search for the tests: dense sampling of every smooth piece plus
a bounded scalar refinement (scipy's Brent) of each piece's best samples.

It shares no code with :func:`hbfric.metrics.peaks_abs`: a piece ``[a, b]`` is sampled
at ``n_total (b - a) / T`` (at least 2000) points from ``a + e`` to ``b - e``
(``e = 1e-12 max(1, |a|, |b|)`` s, so a one-sided limit at a jump counts), and the
three best local maxima of the samples (piece ends included) are refined by a bounded
search to ``xatol = 1e-15 T`` inside their two neighbouring cells.
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import minimize_scalar


def dense_peak_abs(fun, breakpoints, t0, period, n_total=10**6):
    """``max |fun(t)|`` over ``[t0, t0 + period]``; ``fun`` is smooth between ``breakpoints``."""
    bps = np.sort(np.asarray([b for b in np.ravel(breakpoints) if t0 < b < t0 + period], dtype=float))
    edges = np.r_[t0, bps, t0 + period]
    best = 0.0
    for a, b in zip(edges[:-1], edges[1:]):
        e = 1e-12 * max(1.0, abs(a), abs(b))
        if b - a <= 4 * e:
            continue
        m = max(2000, int(n_total * (b - a) / period))
        t = np.linspace(a + e, b - e, m)
        v = np.abs(np.asarray(fun(t), dtype=float))
        up = np.r_[True, v[1:] >= v[:-1]] & np.r_[v[:-1] >= v[1:], True]
        cand = np.flatnonzero(up)
        for i in cand[np.argsort(v[cand])[::-1][:3]]:
            lo, hi = t[max(i - 1, 0)], t[min(i + 1, m - 1)]
            best = max(best, float(v[i]))
            if hi > lo:
                r = minimize_scalar(lambda s: -abs(float(np.asarray(fun(np.array([s])), dtype=float)[0])),
                                    bounds=(lo, hi), method="bounded", options={"xatol": 1e-15 * period})
                best = max(best, -float(r.fun))
    return best
