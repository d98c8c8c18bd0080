"""The approximations the cross-check judges, each as a
:class:`~hbfric.solution.PeriodicSolution` at one point:

- :func:`hb_solution`: the event-based harmonic balance (tailed or truncated) of the
  orbit the exact motion settles on;
- :func:`slip_only_solution`: the harmonic balance that assumes pure sliding whatever
  the motion does (the usual assumption of friction-damper HB);
- :func:`describing_solution`: the single-harmonic describing function.

A solve that cannot start or fails still returns a solution (its status and message
say why), so a point's verdict never needs an exception.
"""

from __future__ import annotations

import math

import numpy as np

from ..harmonic_balance import describing_response
from ..errors import SolverError
from ..harmonic_balance import HBOptions, guess_from_steady_state, solve_hb
from ..model import Oscillator, Track
from ..solution import Method, PeriodicSolution, Status, Topology
from ..timedomain import SteadyOptions, steady_state
from ..validation import MAX_HARMONICS

__all__ = ["describing_solution", "hb_solution", "slip_only_solution", "unsolved"]


def unsolved(model: Oscillator, track: Track, method: Method, message: str, status: Status = Status.FAILED,
             period_multiple: int = 1) -> PeriodicSolution:
    """A solution that was not reached: every value ``nan``, ``status`` and ``message``
    saying why."""
    nan = math.nan
    empty = np.zeros(0, complex)
    return PeriodicSolution(
        model=model, track=track, method=method, status=status, message=message, period_multiple=period_multiple,
        topology=Topology(()), events=(), stick_intervals=np.zeros((0, 2)), stick_fraction=nan,
        u_harmonics=empty, F_harmonics=empty, acc_harmonics=empty, dq_harmonics=empty, u1_amplitude=nan,
        peak_u=nan, rms_acc=nan, peak_acc=nan, rms_dq=nan, peak_dq=nan, dq_over_q0=nan, residual=nan,
        residual_norm="none", iterations=0, evaluations=0, consistent=False)


def _period_one_guess(model, track, states):
    """Topology and unknowns to start a period-``T`` HB from: the exact period-``T``
    attractor when there is one, else the first period-``T`` orbit the exact search
    finds, stable or not (what a period-``T`` balance can converge to there); ``None``
    when there is none."""
    for s in states:
        if s.success and s.period_multiple == 1:
            return guess_from_steady_state(s)
    s = steady_state(model, track, SteadyOptions(attractor=False))
    if s.success and s.period_multiple == 1:
        return guess_from_steady_state(s)
    return None


def hb_solution(model: Oscillator, track: Track, states, harmonics: int, tail: bool) -> PeriodicSolution:
    """The event-based HB at a point: the balance of the orbit the motion settles on
    (``states[0]``; a period-``k`` one at base frequency ``omega / k`` with ``k`` times
    the harmonics, the same content per track period), started on it; where the motion
    settles on no periodic orbit, the period-``T`` balance of the first period-``T``
    orbit found."""
    first = states[0]
    if first.success and first.period_multiple > 1:
        k = int(first.period_multiple)
        topo, z = guess_from_steady_state(first)
        opts = HBOptions(harmonics=min(k * harmonics, MAX_HARMONICS), tail=tail, period_multiple=k)
        return solve_hb(model, track, opts, topology=topo, guess=z)
    g = _period_one_guess(model, track, states)
    if g is None:
        return unsolved(model, track, Method.EVENTS, "no period-T orbit to start from")
    return solve_hb(model, track, HBOptions(harmonics=harmonics, tail=tail), topology=g[0], guess=g[1])


def slip_only_solution(model: Oscillator, track: Track, harmonics: int = 25, tail: bool = True) -> PeriodicSolution:
    """The HB that assumes pure sliding (two reversals per period) whatever the exact
    motion does, started at the extremes of the describing-function harmonic. Its
    consistency check is switched off: it reports what that assumption computes."""
    p = track.primary
    try:
        dp = describing_response(model, p.freq_hz, p.amp_m)
        a, phase = dp.amplitude_m, dp.phase_rad
    except SolverError:
        a, phase = 0.0, 0.0
    if not a > 0:
        a, phase = model.lock_zone, -math.pi / 2
    t_max = phase % (2 * math.pi)  # u = a cos(tau - phase) is largest at tau = phase
    opts = HBOptions(harmonics=harmonics, tail=tail, check_consistency=False)
    return solve_hb(model, track, opts, topology=Topology.pure_slip(), guess=np.array([t_max, t_max + math.pi]))


_DESCRIBING_TOPOLOGY = {"locked": Topology(()), "slip": Topology.pure_slip(), "stick-slip": Topology.two_stick()}


def describing_solution(model: Oscillator, track: Track) -> PeriodicSolution:
    """The single-harmonic describing-function solution (:func:`hbfric.harmonic_balance.describing_response`).

    Its ``u`` is one harmonic ``X_1 = a e^{-i phase}`` (``u ~ a cos(omega t - phase)``),
    so ``z'' = -omega^2 (X_1 + E_1)`` (``E_1 = -i eta0 e^{i phi}`` of ``eta = eta0
    sin(omega t + phi)``; ``u = 0`` when locked) and ``dQ = m eta'' + M z''`` are single
    harmonics too: rms = amplitude / sqrt(2), peak = amplitude. The friction force's
    first harmonic is ``(k_eq + i omega c_eq) X_1`` (``M omega^2 E_1`` when locked). It
    has no event instants and no Floquet analysis; a waveform whose stick force leaves
    ``+-mu_s N`` is ``INCONSISTENT``.
    """
    p = track.primary
    try:
        dp = describing_response(model, p.freq_hz, p.amp_m)
    except SolverError as exc:  # no finite describing-function solution (e.g. resonance)
        return unsolved(model, track, Method.DESCRIBING, exc.reason)
    w = p.omega
    locked = dp.regime == "locked"
    X1 = 0j if locked else dp.amplitude_m * np.exp(-1j * dp.phase_rad)
    E1 = -1j * p.amp_m * np.exp(1j * p.phase_rad)
    acc = -w * w * (X1 + E1)
    dq = model.m * (-w * w * E1) + model.M * acc
    F1 = model.M * w * w * E1 if locked else (dp.k_eq + 1j * w * dp.c_eq) * X1
    consistent = bool(dp.consistent)
    return PeriodicSolution(
        model=model, track=track, method=Method.DESCRIBING,
        status=Status.CONVERGED if consistent else Status.INCONSISTENT,
        message="first-harmonic balance" if consistent else "the stick force leaves +-mu_s N while stuck",
        period_multiple=1, topology=_DESCRIBING_TOPOLOGY[dp.regime], events=(), stick_intervals=np.zeros((0, 2)),
        stick_fraction=1.0 if locked else dp.stick_fraction,
        u_harmonics=np.array([0j, X1]), F_harmonics=np.array([0j, F1]), acc_harmonics=np.array([0j, acc]),
        dq_harmonics=np.array([0j, dq]), u1_amplitude=abs(X1), peak_u=abs(X1), rms_acc=abs(acc) / math.sqrt(2),
        peak_acc=abs(acc), rms_dq=abs(dq) / math.sqrt(2), peak_dq=abs(dq), dq_over_q0=abs(dq) / model.Q0,
        residual=0.0, residual_norm="none (closed-form first-harmonic balance)", iterations=0, evaluations=0,
        consistent=consistent,
        violations=() if consistent else ("stick force beyond mu_s N while stuck",))
