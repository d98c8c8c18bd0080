r"""A generic pseudo-arclength predictor-corrector (nothing here knows of friction).

A curve ``R(z, lambda) = 0`` (``R: R^{n+1} -> R^n``) is followed in ``y = (z, lambda)``
with a diagonal scaling ``S`` of the unknowns (``|y|_S = |S y|``)::

    predictor   y_p = y_k + h t_k                      (t_k the unit tangent, |t_k|_S = 1)
    corrector   R(y) = 0,   t_k^T S^2 (y - y_p) = 0      (Newton on the bordered system)
    tangent     [dR/dz  dR/dlambda; t_k^T S^2] t_{k+1} = [0; 1],  normalised

The first tangent is the null vector of ``[dR/dz  dR/dlambda] S^{-1}`` (the last right
singular vector) with ``d lambda`` of a given sign. The step ``h`` grows after an easy
corrector and shrinks after a hard or failed one (:class:`StepControl`). A fold
(turning point in ``lambda``) is where the tangent's ``lambda`` component changes sign;
:func:`locate_fold` bisects the arclength for it.

A problem is anything with ``jacobians(z, lam) -> (r, dR/dz, dR/dlambda)``,
``scale() -> S`` (the weights of ``(z, lambda)``) and ``tolerance(z, lam) -> float``
(the max-norm the corrector accepts); :func:`follow` traces a smooth curve of such a
problem between two parameter values.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..errors import ValidationError

__all__ = ["ArclengthOptions", "Curve", "StepControl", "correct", "follow", "locate_fold", "tangent"]

#: the bordering equation ``t^T S^2 (y - y_p) = 0`` is met when below this
BORDER_TOL = 1e-12


@dataclass(frozen=True)
class StepControl:
    """The arclength step: ``h <- min(grow h, h_max)`` after a corrector of at most
    ``easy`` evaluations, ``h <- max(shrink h, h_min)`` after at least ``hard`` (and
    ``shrink h`` after a failure, the caller stopping below ``h_min``).

    The corrector's count includes the evaluation that confirms convergence: 3 is a
    quadratic Newton from a good predictor (1e-3 -> 1e-6 -> 1e-12).
    """

    h_init: float = 0.02
    h_min: float = 1e-7
    h_max: float = 0.25
    grow: float = 1.5
    shrink: float = 0.5
    easy: int = 3
    hard: int = 6

    def __post_init__(self):
        if not (0 < self.h_min <= self.h_init <= self.h_max and math.isfinite(self.h_max)):
            raise ValidationError("step_init", self.h_init, "must lie in [step_min, step_max], all > 0")
        if not (self.grow > 1 and 0 < self.shrink < 1):
            raise ValidationError("grow", self.grow, "needs grow > 1 and 0 < shrink < 1")

    def after(self, h: float, evaluations: int) -> float:
        """The next step after a converged corrector of ``evaluations`` evaluations."""
        if evaluations <= self.easy:
            return min(self.grow * h, self.h_max)
        if evaluations >= self.hard:
            return max(self.shrink * h, self.h_min)
        return h


def _normalise(t, S):
    return t / np.linalg.norm(t * S)


def tangent(Jy, S, t_prev=None, direction: float = 1.0):
    """The unit tangent (``|t|_S = 1``) of the curve at a point with Jacobian
    ``Jy = [dR/dz  dR/dlambda]`` (shape ``(n, n + 1)``).

    With ``t_prev`` the tangent continues it (``t_prev^T S^2 t = 1`` before
    normalising: no reversal at a fold); without it the null vector of ``Jy S^{-1}``
    with ``d lambda`` of the sign of ``direction``.
    """
    S = np.asarray(S, float)
    Jy = np.asarray(Jy, float).reshape(-1, len(S))
    if t_prev is None:
        _, _, Vt = np.linalg.svd(Jy / S[None, :] if Jy.size else np.zeros((0, len(S))))
        t = Vt[-1] / S
        if t[-1] * direction < 0:
            t = -t
    else:
        B = np.vstack([Jy, (t_prev * S * S)[None, :]])
        rhs = np.zeros(len(S))
        rhs[-1] = 1.0
        t = np.linalg.solve(B, rhs)
    return _normalise(t, S)


def correct(jac, y_pred, t, S, tol: float, max_iter: int, *, residual=None):
    """Newton on the bordered system ``R(y) = 0``, ``t^T S^2 (y - y_pred) = 0``.

    Parameters
    ----------
    jac : callable
        ``jac(y) -> (r, Jy)``: the residual and ``[dR/dz  dR/dlambda]`` at ``y``.
    y_pred, t, S : ndarray
        The predicted point, the direction of the bordering hyperplane, the scaling.
    tol : float
        Accept when ``max |r| <= tol`` and the bordering equation is below
        :data:`BORDER_TOL`; after ``max_iter`` steps a point within ``10 tol`` is still
        accepted (quadratic convergence stalls at the rounding floor).
    residual : callable, optional
        ``residual(y) -> r`` alone, cheaper than ``jac``. After a Newton step from a
        residual below ``sqrt(tol)`` (quadratic convergence then predicts one near
        ``tol``) the new point is checked with it first; the Jacobian returned is then
        the one of the last iterate before it (a step of ``O(sqrt(tol))`` away).

    Returns
    -------
    (y, evaluations, (r, Jy))
        The corrected point (``None`` when Newton fails: a non-finite residual, a
        singular bordered matrix, no convergence), the number of evaluations (of
        ``jac`` or ``residual``), and the last Jacobian evaluation (at ``y``, or at the
        iterate before it, see ``residual``: the tangent there reuses it).
    """
    w = t * S * S
    y = np.array(y_pred, float)
    tol = float(tol)

    def below(nr):
        return nr <= tol

    last = None
    cheap = False
    evals = 0
    for it in range(1, max_iter + 1):
        if cheap:
            evals += 1
            r = np.asarray(residual(y), float).ravel()
            g = float(np.dot(w, y - y_pred))
            if np.all(np.isfinite(r)) and below(float(np.max(np.abs(r), initial=0.0))) and abs(g) <= BORDER_TOL:
                return y, evals, last
        evals += 1
        r, Jy = jac(y)
        last = (r, Jy)
        g = float(np.dot(w, y - y_pred))
        F = np.concatenate([r, [g]])
        if not np.all(np.isfinite(F)):
            return None, evals, last
        nr = float(np.max(np.abs(r), initial=0.0))
        if below(nr) and abs(g) <= BORDER_TOL:
            return y, evals, last
        try:
            dy = np.linalg.solve(np.vstack([Jy, w[None, :]]), -F)
        except np.linalg.LinAlgError:
            return None, evals, last
        y = y + dy
        cheap = residual is not None and nr <= math.sqrt(tol)
    evals += 1
    r, Jy = jac(y)
    last = (r, Jy)
    if np.all(np.isfinite(r)) and float(np.max(np.abs(r), initial=0.0)) <= 10 * tol:
        return y, evals, last
    return None, evals, last


def locate_fold(corrector, tangent_at, y, t, h, rtol: float = 1e-10, max_iter: int = 40):
    """Bisection in arclength for the turning point between ``y`` (tangent ``t``) and
    the point a step ``h`` ahead, whose tangent's ``lambda`` component has the other sign.

    ``corrector(y_pred, t) -> y or None`` corrects onto the curve on the hyperplane
    through ``y_pred`` normal to ``t``; ``tangent_at(y, t_prev) -> t``. Returns the last
    corrected point (``None`` if none converged) after the bracket shrinks below
    ``rtol h``.
    """
    a, b = 0.0, h
    best = None
    for _ in range(max_iter):
        m = 0.5 * (a + b)
        ym = corrector(y + m * t, t)
        if ym is None:
            break
        tm = tangent_at(ym, t)
        best = ym
        if tm[-1] * t[-1] > 0:
            a = m
        else:
            b = m
        if b - a < rtol * h:
            break
    return best


@dataclass(frozen=True)
class ArclengthOptions:
    """Options of :func:`follow`: the step control, the corrector, bounds on the work."""

    step: StepControl = field(default_factory=StepControl)
    max_corrector: int = 8
    max_points: int = 4000
    #: largest ``|d lambda|`` of one step as a fraction of the range (0: no limit)
    max_parameter_step: float = 0.0


@dataclass
class Curve:
    """What :func:`follow` traced: the points ``y = (z, lambda)`` (rows), the corrector
    evaluations per point, the folds located (points), and why it stopped."""

    points: list
    evaluations: list
    folds: list
    stop: str
    message: str = ""

    @property
    def lam(self) -> np.ndarray:
        return np.array([p[-1] for p in self.points])

    @property
    def z(self) -> np.ndarray:
        return np.array([p[:-1] for p in self.points])


def follow(problem, z0, lam0: float, lam_to: float, options: ArclengthOptions | None = None, *,
           lam_back: float | None = None, t0=None, on_point=None) -> Curve:
    """Follow the curve of ``problem`` through ``(z0, lam0)`` until ``lambda`` leaves
    ``[lam_back, lam_to]`` (landing exactly on the end), the step falls below its
    minimum, or ``max_points``.

    ``z0`` must solve ``R(z0, lam0) = 0`` to the problem's tolerance. The first tangent
    points towards ``lam_to`` (or along ``t0``). Folds are located with
    :func:`locate_fold` and the curve goes on through them. ``on_point(y, t)`` is called
    at every accepted point; returning a string stops the curve with that reason.

    Stop reasons: ``"end of range"``, ``"minimum step"``, ``"max points"`` or the one
    ``on_point`` returned.
    """
    opts = options or ArclengthOptions()
    sc = opts.step
    S = np.asarray(problem.scale(), float)
    n = len(S) - 1
    direction = 1.0 if lam_to >= lam0 else -1.0
    lo_end = lam_back

    def jac(y):
        r, Jz, Jl = problem.jacobians(y[:n], y[n])
        return np.asarray(r, float).ravel(), np.hstack([np.asarray(Jz, float).reshape(n, n),
                                                        np.asarray(Jl, float).reshape(n, 1)])

    def corrector(y_pred, t):
        tol = problem.tolerance(y_pred[:n], y_pred[n])
        y, it, last = correct(jac, y_pred, t, S, tol, opts.max_corrector)
        return y, it, last

    y = np.concatenate([np.asarray(z0, float), [float(lam0)]])
    _, J0 = jac(y)
    t = tangent(J0, S, None if t0 is None else np.asarray(t0, float), direction)
    curve = Curve([y.copy()], [0], [], "max points")
    h = sc.h_init
    span = abs(lam_to - lam0) or 1.0
    while len(curve.points) < opts.max_points:
        if opts.max_parameter_step > 0:
            h = min(h, max(opts.max_parameter_step * span / max(abs(t[n]), 1e-300), sc.h_min))
        y_new, it, last = corrector(y + h * t, t)
        if y_new is None:
            h *= sc.shrink
            if h < sc.h_min:
                curve.stop, curve.message = "minimum step", f"corrector fails with the minimum step at {y[n]:.6g}"
                return curve
            continue
        end = None
        if (y_new[n] - lam_to) * direction > 0:
            end = lam_to
        elif lo_end is not None and (y_new[n] - lo_end) * direction < 0:
            end = lo_end
        if end is not None:
            # land on the end: the hyperplane lambda = end, predicted by the chord
            e = np.zeros(n + 1)
            e[n] = 1.0 / S[n]
            frac = (end - y[n]) / (y_new[n] - y[n])
            y_end, it_e, _ = correct(jac, y + frac * (y_new - y), e / np.linalg.norm(e * S), S,
                                     problem.tolerance(y[:n], end), opts.max_corrector)
            if y_end is not None:
                curve.points.append(y_end)
                curve.evaluations.append(it_e)
                curve.stop = "end of range"
                if on_point is not None:
                    on_point(y_end, t)
                return curve
        t_new = tangent(last[1], S, t)
        if t_new[n] * t[n] < 0:
            yf = locate_fold(lambda yp, tt: corrector(yp, tt)[0],
                             lambda yy, tp: tangent(jac(yy)[1], S, tp), y, t, h)
            if yf is not None:
                curve.folds.append(yf)
        y, t = y_new, t_new
        curve.points.append(y.copy())
        curve.evaluations.append(it)
        if on_point is not None:
            why = on_point(y, t)
            if why:
                curve.stop = why
                return curve
        h = sc.after(h, it)
    curve.stop, curve.message = "max points", f"{opts.max_points} points"
    return curve
