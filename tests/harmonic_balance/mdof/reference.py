"""The time-domain reference of the N-DOF harmonic balance tests and benchmarks: the
attractor from rest and its harmonics (helpers, no assertions)."""

from __future__ import annotations

import math
import time

import numpy as np


def time_domain():
    """``(name, simulate)`` of the best time domain available, or ``(None, None)``."""
    try:
        from hbfric.timedomain.mdof import simulate_structure

        return "closed form", simulate_structure
    except ImportError:
        pass
    try:
        from hbfric.timedomain.mdof.ivp import simulate_structure_ivp

        return "solve_ivp (DOP853, rtol 1e-12)", simulate_structure_ivp
    except ImportError:
        return None, None


def exact_steady(structure, track, simulate, *, tol=1e-10, chunk=10, max_periods=600, samples=4096):
    """The attractor from rest by the time domain: chunks of ``chunk`` periods until the
    last period repeats the one before to ``tol`` of the contact scale (max |g(t) -
    g(t - T)| over ``samples`` points, over ``max |g|``); then the harmonics of every DOF
    and contact over the last period (FFT), the carbody acceleration rms, the wheels'
    peak dQ and the contacts' stick fractions. Returns a dict (``periods``, ``change``,
    ``seconds``)."""
    T = 1.0 / track.primary.freq_hz
    t0 = time.perf_counter()
    x0 = v0 = mode0 = None
    t = 0.0
    periods = 0
    change = math.inf
    traj = None
    while periods < max_periods:
        kw = {} if x0 is None else {"x0": x0, "v0": v0, "mode0": mode0}
        traj = simulate(structure, track, t + chunk * T, t0=t, **kw)
        periods += chunk
        t += chunk * T
        x0, v0 = traj.final_x, traj.final_v
        mode0 = traj.final_mode
        ts = t - T + T * np.arange(samples) / samples
        a = traj.evaluate(ts)["g"]
        b = traj.evaluate(ts - T)["g"]
        change = float(np.max(np.abs(a - b)) / max(float(np.max(np.abs(a))), 1e-300))
        if change <= tol:
            break
    secs = time.perf_counter() - t0
    ts = t - T + T * np.arange(samples) / samples
    ev = traj.evaluate(ts)
    w = 2 * math.pi / T

    def harm(y):  # x(t) = Re sum X_n e^{i n w t} over the last period, t from the track's origin
        Y = np.fft.rfft(y, axis=0) / samples
        Y[1:] *= 2.0
        n = np.arange(Y.shape[0]).reshape((-1,) + (1,) * (Y.ndim - 1))
        return Y * np.exp(-1j * n * w * ts[0])

    r = np.zeros(structure.n_dofs) if structure.inertial is None else np.asarray(structure.inertial)
    acc = ev["a"] + np.outer(track.eta_ddot(ts), r)
    pd = structure.primary_dof
    out = {"periods": periods, "change": change, "seconds": secs,
           "g_h": harm(ev["g"]), "x_h": harm(ev["x"]),
           "rms_acc": float(np.sqrt(np.mean(acc[:, pd] ** 2))),
           "stick_fraction": [float(np.mean(ev["mode"][:, j] == 0)) for j in range(structure.n_contacts)]}
    try:
        from hbfric.structure import Forcing
        from hbfric.timedomain.mdof.monodromy import MonodromyBuilder

        Mx = MonodromyBuilder(structure, Forcing.of(structure, track)).product(traj.segments, t - T, t)
        out["max_abs_multiplier"] = float(np.max(np.abs(np.linalg.eigvals(Mx))))
    except ImportError:
        pass
    if structure.wheels:
        wl = structure.wheels[0]
        d = ts - wl.delay_s
        eta, eta_d, eta_dd = track.eta(d), eta_dot(track, d), track.eta_ddot(d)
        dq = (wl.m * eta_dd - (ev["x"] @ np.asarray(wl.kx) + ev["v"] @ np.asarray(wl.cx) - wl.k_track * eta
                               - wl.c_track * eta_d + ev["f"] @ np.asarray(wl.friction)))
        out["peak_dq"] = float(np.max(np.abs(dq)))
    return out


def eta_dot(track, t):
    t = np.asarray(t, float)
    return sum(c.amp_m * c.omega * np.cos(c.omega * t + c.phase_rad) for c in track.components)
