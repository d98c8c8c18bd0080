"""Continuation of harmonic-balance solutions over track amplitude and frequency.

This module owns the response *curves*: pseudo-arclength continuation of the
event-based harmonic balance (:mod:`hbfric.harmonic_balance`) over the non-dimensional
amplitude ``A = M omega^2 eta0 / (mu_s N)`` at a fixed frequency, or over the
frequency (Hz) at a fixed track amplitude, with topology changes along the branch.

Method. With the event unknowns ``z`` and the parameter ``lambda``, the branch solves
``R(z, lambda) = 0`` (``R`` the condensed HB residual; casadi gives ``dR/dz`` and
``dR/dP`` exactly, ``dP/dlambda`` is analytic). Each step::

    predictor   y_p = y_k + h t_k                 (t_k the unit tangent, y = (z, lambda))
    corrector   R(y) = 0,  t_k . S (y - y_p) = 0  (Newton on the bordered system)
    tangent     [dR/dz  dR/dlambda; t_k^T S] t_{k+1} = [0; 1],  normalised

with the scaling ``S`` of the unknowns (instants in rad, displacements in units of the
lock zone, ``lambda`` over its range). The step ``h`` grows by 1.5 after an easy
corrector (<= 3 evaluations) and halves after a hard (>= 6) or failed one, within
``[step_min, step_max]``. A fold is where the tangent's ``lambda`` component changes
sign; it is located by bisection in arclength.

Topology. The locked state (``A <= A_lock``, the suspension riding rigidly) is exact
and needs no solve. Along a branch two monitors watch the topology: the length
``tau_b - tau_a`` of each stick interval (zero: the stick vanishes, the event becomes a
reversal) and the hold margin ``|x - g| - 1`` at each reversal (zero: the reversal starts
to stick). A sign change is located to ``1e-12`` by the secant method on ``lambda``, and
the branch continues from that point in the new formulation. Any other violated
assumption (``harmonic_balance.check_solution``) is located by bisection and the branch
is re-seeded from the exact time-domain steady state just beyond it.

Stability. Every point carries the Floquet multipliers of its orbit: the exact
monodromy at the balance's events (:mod:`hbfric.stability`; closed-form slip flows and
saltation matrices), so ``stable`` and ``max |lambda|`` are as exact as the events; a
locked stretch is neutral (``lambda = 1``, stable). Between consecutive points of one
topology the smooth test functions of :meth:`hbfric.stability.Floquet.test_functions`
are watched; a sign change is located by the Illinois secant on ``lambda`` with the
balance re-solved at each trial (to ``locate_tol``, 1e-10 relative) and classified:
``"fold"`` (``lambda = +1``; at a turning point of the tangent it is the fold located
in arclength), ``"symmetry-breaking"`` (a symmetric orbit's half-period multiplier
``mu = -1``: ``lambda = +1`` with an antisymmetric eigenvector), ``"period-doubling"``
(``lambda = -1``), ``"neimark-sacker"`` (a complex pair on the unit circle). Where the
stability changes across a topology change the multipliers jump (a non-smooth
bifurcation): noted between the two points, classified the same way.

Branch switching (``switch_branches``). At a symmetry-breaking point ``dR/dz`` is
singular with an antisymmetric null vector ``v`` (the event system is not
symmetry-constrained); the asymmetric branch is entered on the hyperplane
``v . (z - z_c) = h`` and continued like any other (``Branch.switched``, saved beside the
branch as ``<stem>_asym.csv``). When the pitchfork is subcritical (the asymmetric orbits
born there are unstable or turn back), the attractor from rest just beyond it is
continued as a further switched branch (``<stem>_attractor.csv``). A switched branch
stops at a re-seed (the time domain would return the attractor, not its continuation)
and where it rejoins the symmetric orbit (``"branch point"``).

At a period doubling (multiplier ``-1`` of an asymmetric period-``k`` orbit) the orbit
is written as a period-``2k`` one (its events repeated a period later, the balance at
the base frequency ``omega / 2k``, ``HBOptions(period_multiple=2k)``, with twice the
harmonics so that the doubled orbit solves it as exactly as the original). Its
condensed event system is singular there with a null vector ``v`` that alternates
between the two copies; the period-``2k`` branch is entered on ``v . (z_2 - z_c) = h``
and continued like any other, with the multipliers of its ``2k T`` map
(``<stem>_period2.csv``; it stops where it rejoins the period-``k`` orbit,
``"branch point"``).

Stop reasons: ``"end of range"``, ``"minimum step"``, ``"corrector failure"``,
``"unbounded"`` (the response grows without bound: at resonance with
``mu_k N < pi/4`` of the forcing), ``"topology change"`` (one that cannot be
continued), ``"max points"``, ``"branch point"`` (a switched branch rejoins the
symmetric one, or a period-2k branch the period-k one).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field, replace

import numpy as np

from . import harmonic_balance as hbm
from . import stability
from .errors import SolverError, ValidationError
from .validation import MAX_HARMONICS, check_fields
from .harmonic_balance import REVERSAL, STICK_EVENT, HBOptions, Topology
from .model import Harmonic, Oscillator, Track

STOP_END = "end of range"
STOP_MIN_STEP = "minimum step"
STOP_CORRECTOR = "corrector failure"
STOP_UNBOUNDED = "unbounded"
STOP_TOPOLOGY = "topology change"
STOP_MAX_POINTS = "max points"
STOP_BRANCH_POINT = "branch point"


@dataclass(frozen=True)
class ContinuationOptions:
    """Options of the continuation.

    Parameters
    ----------
    harmonics : int
        ``H`` of the harmonic balance.
    tail : bool
        Closed-form harmonics above ``H`` (default on).
    step_init, step_min, step_max : float
        Arclength steps in the scaled unknowns (``lambda`` scaled by its range).
    tol : float
        Corrector tolerance (max-norm of the non-dimensional residual).
    max_corrector : int
        Corrector iterations per step.
    max_points : int
        Upper limit of points on a branch.
    locked_points : int
        Points drawn on a locked stretch (the locked state is exact).
    unbounded_amplitude : float
        Stop with ``"unbounded"`` when ``|u_1|`` exceeds this many lock zones.
    max_parameter_step : float
        Largest step of the parameter, as a fraction of its range (so a curve has at
        least ``1/max_parameter_step`` points per topology even where it is straight).
    jit : bool
        Compile the HB functions with casadi's JIT (see ``HBOptions.jit``).
    switch_branches : bool
        At a located symmetry-breaking point of a symmetric orbit, also follow the
        asymmetric branch that bifurcates there, and at a located period doubling the
        period-2 branch born there (sub-branches of the result, see
        :attr:`Branch.switched`); default on, so the response curve includes the orbit
        the system settles on past the loss of stability.
    locate_tol : float
        Relative tolerance on the parameter of a located loss or gain of stability.
    """

    harmonics: int = 25
    tail: bool = True
    step_init: float = 0.02
    step_min: float = 1e-7
    step_max: float = 0.25
    tol: float = 1e-11
    max_corrector: int = 8
    max_points: int = 4000
    locked_points: int = 21
    unbounded_amplitude: float = 1e3
    max_parameter_step: float = 0.025
    jit: bool = False
    switch_branches: bool = True
    locate_tol: float = 1e-10

    def __post_init__(self):
        check_fields(self, harmonics=("harmonics",), ints=("max_corrector", "max_points", "locked_points"), bools=("tail", "jit"))  # noqa: E501
        if not isinstance(self.switch_branches, bool):
            raise ValidationError("switch_branches", self.switch_branches, "must be true or false")
        if isinstance(self.locate_tol, bool) or not (isinstance(self.locate_tol, (int, float))
                                                     and 0 < self.locate_tol <= 1e-6):
            raise ValidationError("locate_tol", self.locate_tol, "must be a number in (0, 1e-6]")
        HBOptions(harmonics=self.harmonics, tail=self.tail, tol=self.tol)  # validates those
        for k in ("step_init", "step_min", "step_max", "unbounded_amplitude", "max_parameter_step"):
            v = getattr(self, k)
            if isinstance(v, bool) or not (isinstance(v, (int, float)) and v > 0 and math.isfinite(v)):
                raise ValidationError(k, v, "must be a positive finite number")
        if not self.step_min <= self.step_init <= self.step_max:
            raise ValidationError("step_init", self.step_init, "must lie in [step_min, step_max]")
        for k in ("max_corrector", "max_points", "locked_points"):
            v = getattr(self, k)
            if int(v) != v or v < 1:
                raise ValidationError(k, v, "must be an integer >= 1")

    def hb_options(self, period_multiple: int = 1) -> HBOptions:
        return HBOptions(harmonics=self.harmonics, tail=self.tail, tol=self.tol, jit=self.jit,
                         period_multiple=period_multiple)


# ----------------------------------------------------------------------------------
# the parameter
# ----------------------------------------------------------------------------------
class _Parameter:
    """Maps the continuation parameter ``lambda`` to the track and to the HB
    parameter vector ``P`` (with ``dP/dlambda``)."""

    name = ""

    def __init__(self, model: Oscillator, base: Track, period_multiple: int = 1):
        self.model = model
        self.base = base
        #: ``k`` of the period-``k T`` orbits followed (the balance at ``omega / k``)
        self.period_multiple = int(period_multiple)
        self.nd0 = hbm.nondimensional(model, base, self.period_multiple)

    def with_period_multiple(self, k: int) -> "_Parameter":
        """The same parameter for period-``k T`` orbits."""
        return type(self)(self.model, self.base, k)

    def track(self, lam) -> Track:
        raise NotImplementedError

    def P(self, lam):
        return hbm.nondimensional(self.model, self.track(lam), self.period_multiple).vector

    def dP(self, lam):
        raise NotImplementedError


class _AmplitudeParameter(_Parameter):
    """``lambda = A`` of the primary harmonic; every component scales with it."""

    name = "A"

    def __init__(self, model, base, period_multiple=1):
        super().__init__(model, base, period_multiple)
        p = base.primary
        self.A0 = model.amplitude_ratio(p.amp_m, p.freq_hz)
        if self.A0 <= 0:
            raise ValidationError("amp", p.amp_m, "the base track needs a non-zero primary amplitude")

    def track(self, lam) -> Track:
        f = lam / self.A0
        return Track(tuple(Harmonic(c.amp_m * f, c.freq_hz, c.phase_rad) for c in self.base.components))

    def P(self, lam):
        v = self.nd0.vector.copy()
        v[3:] *= lam / self.A0
        return v

    def dP(self, lam):
        d = np.zeros_like(self.nd0.vector)
        d[3:] = self.nd0.vector[3:] / self.A0
        return d

    def A(self, lam):
        return lam


class _FrequencyParameter(_Parameter):
    """``lambda = f`` (Hz) of the primary harmonic; the others keep their order."""

    name = "freq_hz"

    def __init__(self, model, base, period_multiple=1):
        super().__init__(model, base, period_multiple)
        self.f0 = base.primary.freq_hz

    def track(self, lam) -> Track:
        k = lam / self.f0
        return Track(tuple(Harmonic(c.amp_m, c.freq_hz * k, c.phase_rad) for c in self.base.components))

    def P(self, lam):
        v = self.nd0.vector.copy()
        k = lam / self.f0
        v[0] *= k * k
        v[1] *= k
        v[3:] *= k * k
        return v

    def dP(self, lam):
        v = self.nd0.vector
        k = lam / self.f0
        d = np.zeros_like(v)
        d[0] = 2 * k * v[0] / self.f0
        d[1] = v[1] / self.f0
        d[3:] = 2 * k * v[3:] / self.f0
        return d

    def A(self, lam):
        p = self.base.primary
        return self.model.amplitude_ratio(p.amp_m, lam)


# ----------------------------------------------------------------------------------
# the branch
# ----------------------------------------------------------------------------------
#: scalar columns of a branch, in CSV order
COLUMNS = (
    "freq_hz", "amp_m", "A", "rms_acc_m_s2", "peak_acc_m_s2", "rms_dq_N", "peak_dq_N", "dq_over_q0",
    "stick_fraction", "u1_amplitude_m", "u1_phase_rad", "peak_u_m", "topology", "n_stick",
    "residual", "iterations", "step", "consistent", "stable", "max_abs_multiplier",
)

#: kinds of the located losses and gains of stability (:class:`hbfric.stability.Bifurcation` values)
BIFURCATION_KINDS = tuple(b.value for b in stability.Bifurcation)


@dataclass(frozen=True)
class SpecialPoint:
    """A special point of a branch.

    Attributes
    ----------
    kind : str
        ``"fold"``, ``"symmetry-breaking"``, ``"period-doubling"``, ``"neimark-sacker"``
        (a Floquet multiplier crosses the unit circle: :data:`BIFURCATION_KINDS`),
        ``"topology change"``, ``"breakaway"`` or ``"end"``.
    parameter : float
        Where (the branch parameter: ``A`` or Hz).
    A : float
    detail : str
    multipliers : tuple of (float, float)
        The Floquet multipliers ``(re, im)`` over the orbit period at the point (empty
        for the topology kinds).
    """

    kind: str
    parameter: float
    A: float
    detail: str
    multipliers: tuple = ()

    def __post_init__(self):
        object.__setattr__(self, "multipliers", tuple(tuple(float(x) for x in m) for m in self.multipliers))


@dataclass(frozen=True)
class Branch:
    """A response curve: one row per point (arrays in ``columns``), the events of each
    point (``event_tau``, ``event_kind``), the harmonics of ``u`` (``u_harmonics``,
    complex, SI), the Floquet multipliers, special points and the stop reason.

    Attributes
    ----------
    parameter : str
        ``"A"`` (amplitude continuation) or ``"freq_hz"``.
    columns : dict of str -> ndarray
        See :data:`COLUMNS` (SI units in the names). ``stable`` (bool): every Floquet
        multiplier ``|lambda| < 1 - 1e-9`` or the neutral locked state;
        ``max_abs_multiplier``: ``max |lambda|`` (1 on a locked stretch).
    event_tau : tuple of ndarray
        Transition instants (rad of ``omega t / k``, ``k`` = ``meta["period_multiple"]``) per point.
    event_kind : tuple of tuple of str
    u_harmonics : ndarray, shape (n_points, H + 1)
    special : tuple of SpecialPoint
    stop_reason : str
    message : str
    meta : dict
        Model, base track, options, timings and package versions (the JSON sidecar).
    floquet_multipliers : ndarray of complex, shape (n_points, 2)
        The multipliers of each point over its orbit period, by decreasing modulus.
    switched : tuple of Branch
        Branches switched onto at bifurcations of this one (the asymmetric branch at a
        symmetry-breaking point, the period-2 branch at a period doubling). Each has
        ``meta["switched_from"]``: the kind and the parameter of the point it starts from
        (its first row), and ``meta["name"]``, the suffix of its file (``"asym"``,
        ``"asym2"``, ``"attractor"``, ``"period2"``, ``"period2_2"``, ...).

    ``meta["period_multiple"]`` is ``k`` of the period-``k T`` orbits of the branch (1, or
    2 on a period-2 branch): ``event_tau`` are then in rad of ``(omega / k) t`` over the
    orbit period ``k T``, ``u_harmonics`` are multiples of ``omega / k`` (the excitation
    frequency is harmonic ``k``; ``u1_amplitude_m`` is ``|X_k|``), and the multipliers
    are those of the ``k T`` map.
    """

    parameter: str
    columns: dict
    event_tau: tuple
    event_kind: tuple
    u_harmonics: np.ndarray
    special: tuple
    stop_reason: str
    message: str
    meta: dict = field(default_factory=dict)
    floquet_multipliers: np.ndarray | None = None
    switched: tuple = ()

    def __post_init__(self):
        if self.floquet_multipliers is None and "floquet_multipliers" in self.columns:
            object.__setattr__(self, "floquet_multipliers", np.asarray(self.columns["floquet_multipliers"], complex))

    def __len__(self):
        return len(self.columns["A"])

    def __getitem__(self, key):
        return self.columns[key]

    @property
    def parameter_values(self) -> np.ndarray:
        return self.columns[self.parameter]

    @property
    def stable(self) -> np.ndarray:
        """Per point: asymptotically stable (or neutral locked)."""
        return self.columns.get("stable")

    @property
    def max_abs_multiplier(self) -> np.ndarray:
        return self.columns.get("max_abs_multiplier")

    def topology_changes(self):
        return [s for s in self.special if s.kind in ("topology change", "breakaway")]

    def folds(self):
        return [s for s in self.special if s.kind == "fold"]

    def bifurcations(self):
        """The located crossings of the unit circle (folds included)."""
        return [s for s in self.special if s.kind in BIFURCATION_KINDS]

    def all_branches(self):
        """This branch and every branch switched onto from it (depth first)."""
        out = [self]
        for b in self.switched:
            out += b.all_branches()
        return out

    # -- files ------------------------------------------------------------------
    def save(self, csv_path, json_path=None):
        """Write the branch as CSV plus a JSON sidecar (atomically, both or neither).

        Every switched branch goes beside it as ``<stem>_<name>.csv`` (+ ``.json``), e.g.
        ``branch_1p5Hz.csv`` and ``branch_1p5Hz_asym.csv``; the sidecar lists them under
        ``"switched_branches"``. Returns the paths ``(csv, json)`` of this branch.
        """
        from pathlib import Path

        from .io import files

        csv_path = files.check_writable(csv_path, "csv")
        json_path = files.check_writable(json_path or str(csv_path) + ".json", "json")
        p = Path(csv_path)
        children = []
        for child in self.switched:
            cp = p.with_name(f"{p.stem}_{child.meta.get('name', 'switched')}{p.suffix or '.csv'}")
            child.save(cp)
            children.append({"csv": cp.name, **child.meta.get("switched_from", {})})
        cols = {k: self.columns[k] if k in self.columns else np.full(len(self), math.nan) for k in COLUMNS}
        lam = (np.full((len(self), 2), np.nan + 0j) if self.floquet_multipliers is None
               else np.asarray(self.floquet_multipliers, complex).reshape(len(self), -1))
        for i in range(lam.shape[1]):
            cols[f"multiplier{i + 1}_re"] = lam[:, i].real
            cols[f"multiplier{i + 1}_im"] = lam[:, i].imag
        cols["wheel_unloading"] = np.asarray(cols["dq_over_q0"], float) >= 1.0
        cols["events_rad"] = [";".join(repr(float(x)) for x in ev) for ev in self.event_tau]
        cols["event_kinds"] = [";".join(k) for k in self.event_kind]
        H = self.u_harmonics.shape[1] - 1 if self.u_harmonics.size else 0
        for n in range(H + 1):
            cols[f"u{n}_re_m"] = self.u_harmonics[:, n].real
            cols[f"u{n}_im_m"] = self.u_harmonics[:, n].imag
        side = dict(self.meta)
        side.update({
            "parameter": self.parameter,
            "stop_reason": self.stop_reason,
            "message": self.message,
            "special_points": [dict(s.__dict__, multipliers=[list(m) for m in s.multipliers]) for s in self.special],
            "csv": csv_path.name,
            "switched_branches": children,
        })
        return files.write_pair(csv_path, files.csv_text(cols), side, json_path)

    @classmethod
    def load(cls, csv_path, json_path=None) -> "Branch":
        """Read a branch written by :meth:`save` (the pair is verified by
        :func:`hbfric.io.read_pair`; a damaged file raises ValidationError)."""
        try:
            return cls._load(csv_path, json_path)
        except (KeyError, ValueError, TypeError, AttributeError) as exc:
            if isinstance(exc, ValidationError):
                raise
            raise ValidationError("branch", str(csv_path), f"is not a branch file written by hbfric "
                                  f"({type(exc).__name__}: {exc})") from None

    @classmethod
    def _load(cls, csv_path, json_path=None) -> "Branch":
        import csv
        import io
        from pathlib import Path

        from .io import files

        p = Path(csv_path)
        text, side = files.read_pair(csv_path, json_path, "branch")
        rows = list(csv.DictReader(io.StringIO(text, newline="")))
        if not rows:
            raise ValidationError("branch", str(csv_path), "has no points")
        txt = {"topology"}
        cols = {}
        for k in COLUMNS:
            if rows and k not in rows[0] and k in ("stable", "max_abs_multiplier"):
                # a branch written without stability
                cols[k] = np.full(len(rows), False) if k == "stable" else np.full(len(rows), math.nan)
                continue
            vals = [r[k] for r in rows]
            if k in txt:
                cols[k] = np.array(vals, dtype=object)
            elif k in ("consistent", "stable"):
                cols[k] = np.array([v == "True" for v in vals], dtype=bool)
            elif k in ("n_stick", "iterations"):
                cols[k] = np.array([int(v) for v in vals])
            else:
                cols[k] = np.array([float(v) for v in vals])
        nm = 0
        while rows and f"multiplier{nm + 1}_re" in rows[0]:
            nm += 1
        lam = (np.array([[complex(float(r[f"multiplier{i + 1}_re"]), float(r[f"multiplier{i + 1}_im"]))
                          for i in range(nm)] for r in rows], dtype=complex).reshape(len(rows), nm)
               if nm else None)
        ev = tuple(np.array([float(x) for x in r["events_rad"].split(";") if x]) for r in rows)
        kinds = tuple(tuple(x for x in r["event_kinds"].split(";") if x) for r in rows)
        H = 0
        while rows and f"u{H + 1}_re_m" in rows[0]:
            H += 1
        uh = np.array([[complex(float(r[f"u{n}_re_m"]), float(r[f"u{n}_im_m"])) for n in range(H + 1)]
                       for r in rows]) if rows else np.zeros((0, 1), complex)
        special = tuple(SpecialPoint(**s) for s in side.pop("special_points", []))
        parameter = side.pop("parameter")
        stop = side.pop("stop_reason")
        msg = side.pop("message")
        side.pop("csv", None)
        children = tuple(cls.load(p.with_name(c["csv"])) for c in side.pop("switched_branches", []))
        return cls(parameter, cols, ev, kinds, uh, special, stop, msg, side, lam, children)


# ----------------------------------------------------------------------------------
# the engine
# ----------------------------------------------------------------------------------
class _Engine:
    def __init__(self, model, param: _Parameter, opts: ContinuationOptions, lam_span: float, progress=None):
        self.model, self.param, self.opts = model, param, opts
        self.hbo = opts.hb_options(param.period_multiple)
        self.lam_scale = max(abs(lam_span), 1e-12)
        self.rows, self.special = [], []
        self.progress = progress
        self.build_s = 0.0
        self.solve_s = 0.0
        self.metrics_s = 0.0
        self.stability_s = 0.0
        self.stability_evals = 0
        self.locate_s = 0.0
        #: whether the orbits of the current segment are symmetric (None: detect)
        self.symmetric = None
        #: located bifurcations to switch at: (kind, lam, z, topology)
        self.switch_requests = []
        #: this engine follows a branch switched onto at a bifurcation
        self.branch_switched = False
        #: the next recorded point starts a segment seeded from the time domain
        self.seeded_next = False
        #: indices i of the rows such that a crossing between rows i-1 and i was located
        self.bif_rows = set()

    # -- residuals --------------------------------------------------------------
    def funs(self, topo):
        key = (topo, self.opts.harmonics, tuple(self.param.nd0.p), self.opts.tail, self.opts.jit)
        self.build_s += hbm.build_time(*key)  # 0 when the graph is cached
        return hbm._compiled(*key)[0]

    def RJ(self, topo, z, lam):
        r, Jz, JP = self.funs(topo)[2](z, self.param.P(lam))
        r = np.asarray(r, float).ravel()
        Jz = np.asarray(Jz, float)
        Jl = np.asarray(JP, float) @ self.param.dP(lam)
        return r, Jz, Jl

    def scale(self, topo):
        s = []
        for kind, _ in topo.events:
            s += [1.0, 1.0, 1.0] if kind == STICK_EVENT else [1.0]
        return np.array(s + [1.0 / self.lam_scale])  # weights of (z, lambda)

    def floor(self, topo, z, lam):
        """Rounding scale of the residual at ``(z, lambda)`` (see ``harmonic_balance.rounding_scale``)."""
        return hbm.rounding_scale(topo, z, self._nd_from_P(self.param.P(lam)), self.opts.harmonics)

    def correct_natural(self, topo, z, lam):
        """Newton at fixed lambda."""
        zz, res, it, ok, why = hbm._newton(self.funs(topo), z, self.param.P(lam), self.opts.tol, 30,
                                           floor=lambda zv: self.floor(topo, zv, lam))
        return zz, ok

    def tangent(self, topo, z, lam, t_prev=None, direction=1.0):
        r, Jz, Jl = self.RJ(topo, z, lam)
        A = np.hstack([Jz, Jl[:, None]])
        S = self.scale(topo)
        if t_prev is None:
            # null vector of A (in scaled coordinates) with d lambda of the given sign
            _, _, Vt = np.linalg.svd(A / S[None, :] if A.size else np.zeros((0, len(S))))
            t = Vt[-1] / S
            if t[-1] * direction < 0:
                t = -t
        else:
            B = np.vstack([A, (t_prev * S * S)[None, :]])
            rhs = np.zeros(len(S))
            rhs[-1] = 1.0
            t = np.linalg.solve(B, rhs)
        t = t / np.linalg.norm(t * S)
        return t

    def corrector(self, topo, y_pred, t):
        S = self.scale(topo)
        y = y_pred.copy()
        n = len(y) - 1
        # near a resonance of the linear part the residual's rounding error grows (see
        # harmonic_balance.rounding_scale): the tolerance follows it
        sc = self.floor(topo, y[:n], y[n]) if np.all(np.isfinite(y)) else 1.0
        tol = self.opts.tol * (sc if math.isfinite(sc) else 1.0)  # nan: events beyond one period
        for it in range(1, self.opts.max_corrector + 1):
            r, Jz, Jl = self.RJ(topo, y[:n], y[n])
            g = float(np.dot(t * S * S, y - y_pred))
            F = np.concatenate([r, [g]])
            if not np.all(np.isfinite(F)):
                return None, it
            if np.max(np.abs(r)) <= tol and abs(g) <= 1e-12:
                return y, it
            B = np.vstack([np.hstack([Jz, Jl[:, None]]), (t * S * S)[None, :]])
            try:
                dy = np.linalg.solve(B, -F)
            except np.linalg.LinAlgError:
                return None, it
            y = y + dy
        r, _, _ = self.RJ(topo, y[:n], y[n])
        nr = float(np.max(np.abs(r)))
        if nr <= 10 * tol:
            return y, self.opts.max_corrector
        return None, it

    # -- monitors -----------------------------------------------------------------
    def monitors(self, topo, z, lam):
        """Values whose sign change is a topology change (one per event)."""
        P = self.param.P(lam)
        nd = self._nd_from_P(P)
        ev = None
        out = []
        # the series needs ordered pieces: a stick of negative length (past the point
        # where it vanishes) is evaluated as a zero-length one for the reversal monitors
        zc = np.array(z, float)
        j = 0
        for kind, _ in topo.events:
            if kind == STICK_EVENT:
                zc[j + 1] = max(zc[j + 1], zc[j])
                j += 3
            else:
                j += 1
        j = 0
        for kind, s in topo.events:
            if kind == STICK_EVENT:
                out.append(float(z[j + 1] - z[j]))
                j += 3
            else:
                if ev is None:
                    ev = hbm._Evaluator(self.opts.harmonics, topo, zc, nd, self.opts.tail)
                x = float(ev(np.array([z[j]]), 0)[0])
                out.append(abs(x - float(hbm._g(z[j], nd))) - 1.0)
                j += 1
        return np.array(out)

    def _nd_from_P(self, P):
        nd0 = self.param.nd0
        Omega = math.sqrt(P[0])
        zeta = P[1] / (2 * Omega) if Omega > 0 else 0.0
        al = tuple(P[3 + 2 * i] for i in range(len(nd0.p)))
        be = tuple(P[4 + 2 * i] for i in range(len(nd0.p)))
        return hbm._NonDim(Omega, zeta, P[2], nd0.p, al, be, nd0.period_multiple)

    # -- stability ----------------------------------------------------------------
    def floquet(self, topo, z, lam, ev=None, symmetric=None):
        """Floquet multipliers of the orbit ``(topo, z)`` at ``lambda`` (exact monodromy
        at the balance's events, :func:`hbfric.stability.floquet_from_segments`).

        The segments are the phases between the events: a stick at its stuck ``x_s``,
        a slip from each reversal (``u`` there from the balanced series) or breakaway.
        ``symmetric`` asks for (True) or forbids (False) the half-period map; ``None``
        detects it. A locked state (or no excitation) is neutral.
        """
        t0 = time.perf_counter()
        track = self.param.track(lam)
        # the orbit period k T (the balance's tau = (omega / k) t runs over 2 pi in it)
        T = self.param.period_multiple / track.primary.freq_hz if not track.is_flat else 1.0
        zl = self.model.lock_zone
        if topo.locked or track.is_flat:
            u = float(z[0]) * zl if len(z) else 0.0
            fl = stability.floquet_from_segments(self.model, track if not track.is_flat else self.param.base,
                                                 [stability.Segment(stability.STICK, 0.0, T, u)], period=T)
            self.stability_s += time.perf_counter() - t0
            return fl
        omega = 2.0 * math.pi / T
        if ev is None:
            ev = hbm._Evaluator(self.opts.harmonics, topo, z, self._nd_from_P(self.param.P(lam)), self.opts.tail)
        tau_b, phases, u_at = [], [], []
        j = 0
        for kind, sgn in topo.events:
            if kind == STICK_EVENT:
                tau_b += [z[j], z[j + 1]]
                phases += [stability.STICK, sgn]
                u_at += [z[j + 2] * zl, z[j + 2] * zl]
                j += 3
            else:
                tau_b.append(z[j])
                phases.append(sgn)
                u_at.append(float(ev(np.array([z[j]]), 0)[0]) * zl)
                j += 1
        tb = np.asarray(tau_b, float) / omega
        segs = [stability.Segment(phases[i], float(tb[i]), float(tb[i + 1] if i + 1 < len(tb) else tb[0] + T),
                                  float(u_at[i])) for i in range(len(tb))]
        try:
            fl = stability.floquet_from_segments(self.model, track, segs, period=T, symmetric=symmetric)
        except ValidationError:  # asked for a half-period map of an orbit that is not symmetric
            fl = stability.floquet_from_segments(self.model, track, segs, period=T, symmetric=None)
        self.stability_s += time.perf_counter() - t0
        self.stability_evals += 1
        return fl

    # -- points -------------------------------------------------------------------
    def record(self, topo, z, lam, it=0, step=0.0, residual=0.0):
        t0 = time.perf_counter()
        track = self.param.track(lam)
        if track.is_flat:  # A = 0: no excitation, no motion
            H = self.opts.harmonics
            self.rows.append({
                "freq_hz": self.param.base.primary.freq_hz, "amp_m": 0.0, "A": 0.0, "rms_acc_m_s2": 0.0,
                "peak_acc_m_s2": 0.0, "rms_dq_N": 0.0, "peak_dq_N": 0.0, "dq_over_q0": 0.0, "stick_fraction": 1.0,
                "u1_amplitude_m": 0.0, "u1_phase_rad": 0.0, "peak_u_m": 0.0, "topology": "locked", "n_stick": 0,
                "residual": 0.0, "iterations": 0, "step": float(step), "consistent": True,
                "_events": np.zeros(0), "_kinds": (), "_uh": np.zeros(H + 1, complex), "_violations": (),
            })
            self._stability(self.rows[-1], self.floquet(Topology(()), [0.0], lam))
            return None
        nd = hbm.nondimensional(self.model, track, self.param.period_multiple)
        sol = hbm._finish(self.model, track, self.hbo, topo, np.array(z, float), nd, residual, it, True,
                          "continuation", 0.0)
        self.metrics_s += time.perf_counter() - t0
        p = track.primary
        self.rows.append({
            "freq_hz": p.freq_hz, "amp_m": p.amp_m, "A": sol.A, "rms_acc_m_s2": sol.rms_acc,
            "peak_acc_m_s2": sol.peak_acc, "rms_dq_N": sol.rms_dq, "peak_dq_N": sol.peak_dq,
            "dq_over_q0": sol.dq_over_q0, "stick_fraction": sol.stick_fraction,
            "u1_amplitude_m": sol.u1_amplitude, "u1_phase_rad": float(np.angle(sol.u_harmonics[sol.period_multiple])),
            "peak_u_m": sol.peak_u, "topology": topo.label, "n_stick": topo.n_stick if not topo.locked else 0,
            "residual": float(residual), "iterations": int(it), "step": float(step),
            "consistent": bool(sol.consistent), "_events": sol.detail.event_tau, "_kinds": sol.detail.event_kind,
            "_uh": sol.u_harmonics, "_violations": sol.violations,
        })
        if not any(v.startswith("events out of order") for v in sol.violations):
            fl = getattr(sol, "floquet", None) or self.floquet(topo, np.array(z, float), lam, ev=sol.detail.evaluator,
                                                               symmetric=self.symmetric)
        else:
            fl = None
        self._stability(self.rows[-1], fl)
        self.rows[-1]["_seeded"] = self.seeded_next
        self.seeded_next = False
        if self.progress:
            self.progress(len(self.rows), lam)
        return sol

    @staticmethod
    def _stability(row, fl):
        row["_floquet"] = fl
        if fl is None:
            row.update(stable=False, max_abs_multiplier=math.nan, _mult=np.full(2, np.nan + 0j))
            return
        mult = np.full(2, 0j)
        mult[:len(fl.multipliers)] = fl.multipliers[:2]
        row.update(stable=bool(fl.stable), max_abs_multiplier=float(fl.max_abs), _mult=mult)

    def note(self, kind, lam, detail, fl=None):
        mult = [] if fl is None else [(z.real, z.imag) for z in fl.multipliers]
        self.special.append(SpecialPoint(kind, float(lam), float(self.param.A(lam)), detail, tuple(mult)))


def _switch(topo: Topology, z, index: int, x_at=None):
    """Topology and unknowns after event ``index`` changes kind at a located point."""
    events = list(topo.events)
    zl = list(z)
    # position of the event's unknowns
    j = sum(3 if k == STICK_EVENT else 1 for k, _ in events[:index])
    kind, s = events[index]
    if kind == STICK_EVENT:
        before = events[index - 1][1]
        del zl[j + 1:j + 3]
        if s == -before:
            events[index] = (REVERSAL, s)
        else:  # a stick inside a slip of one direction vanishes altogether
            del events[index]
            del zl[j]
    else:
        events[index] = (STICK_EVENT, s)
        zl[j + 1:j + 1] = [zl[j], x_at]
    return Topology(tuple(events)), np.array(zl, float)


def _trace(eng: _Engine, lam, lam_to, direction, start=None, lam_back=None):
    """Follow one branch from ``lam`` towards ``lam_to`` through locked stretches,
    topology changes and re-seeds; returns ``(stop, message)``.

    ``start = (topology, z, lambda, tangent)`` begins on a given orbit (a switched
    branch) instead of the seed at ``lam``; ``lam_back`` is the range end behind it."""
    model, param, opts = eng.model, eng.param, eng.opts
    stop, message = STOP_END, ""

    def beyond(lv):
        return (lv - lam_to) * direction >= 0

    segments = 0
    pending = start
    while True:
        segments += 1
        if segments > 200:
            return STOP_TOPOLOGY, "more than 200 topology segments"
        if pending is not None:
            topo, z, lam, t_init = pending
            pending = None
            stop, message, lam_next, topo_next, z_next = _segment(eng, topo, z, lam, lam_to, direction, t_init,
                                                                  lam_back, symmetric=False)
        else:
            # ---- seed: locked (exact) or from the time-domain steady state -------
            gscale = _gmax(param, lam)
            if gscale <= 1.0:
                # locked stretch: exact, up to where |g| reaches mu_s N or the range end
                lam_lock = _lock_end(param, lam, lam_to, direction)
                span = max(abs(eng.lam_scale), 1e-300)
                npts = max(2, int(round(opts.locked_points * abs(lam_lock - lam) / span)) + 1)
                for lv in np.linspace(lam, lam_lock, npts):
                    if len(eng.rows) and abs(lv - eng.rows[-1][param.name]) < 1e-15 * max(1, abs(lv)):
                        continue
                    eng.record(Topology(()), [0.0], lv)
                if beyond(lam_lock) or abs(lam_lock - lam_to) <= 1e-14 * max(1, abs(lam_to)):
                    return STOP_END, ""
                eng.note("breakaway", lam_lock, "the holding force reaches mu_s N: the suspension starts to slip")
                lam = lam_lock * (1 + 1e-9 * direction) if lam_lock != 0 else 1e-9 * direction
                continue
            from .steady import steady_state

            ss = steady_state(model, param.track(lam))
            if not ss.success:
                if ss.message.startswith("unbounded"):
                    return STOP_UNBOUNDED, ss.message
                return STOP_CORRECTOR, f"time-domain seed failed at {param.name} = {lam:.6g}: {ss.message}"
            if int(getattr(ss, "period_multiple", 1)) != 1:
                return STOP_TOPOLOGY, (f"the motion from rest at {param.name} = {lam:.6g} settles on a period-"
                                       f"{ss.period_multiple} orbit (not continued)")
            topo, z = hbm.guess_from_steady_state(ss)
            if topo.locked:
                eng.record(topo, z, lam)
                # locked by initial conditions although |g| > 1 cannot happen from rest
                return STOP_TOPOLOGY, f"time domain locked at {param.name} = {lam:.6g} with |g| > 1"
            z, ok = eng.correct_natural(topo, z, lam)
            if not ok:
                return STOP_CORRECTOR, f"HB does not converge from the time-domain seed at {param.name} = {lam:.6g}"
            eng.seeded_next = True
            stop, message, lam_next, topo_next, z_next = _segment(eng, topo, z, lam, lam_to, direction,
                                                                  lam_back=lam_back)
        while stop == "switch":
            # continue in the new topology from the located point (no re-seed needed)
            topo, z, lam = topo_next, z_next, lam_next
            stop, message, lam_next, topo_next, z_next = _segment(eng, topo, z, lam, lam_to, direction,
                                                                  lam_back=lam_back,
                                                                  symmetric=False if eng.branch_switched else None)
        if stop == "reseed":
            if eng.branch_switched:
                # the time domain from rest gives the attractor, not this branch's continuation
                return STOP_TOPOLOGY, (f"the switched branch changes topology at {param.name} = {lam_next:.10g} "
                                       "in a way the continuation does not follow")
            lam = lam_next
            continue
        return stop, message


#: the most branches switched onto in one continuation, all levels (each is followed to its end)
MAX_SWITCHED = 8


def _switch_onto(parent: _Engine, request, lam_lo, lam_hi, direction, index):
    """Follow the branch that bifurcates at a located symmetry-breaking point.

    At the pitchfork ``dR/dz`` is singular with an antisymmetric null vector ``v``
    (the event system is not symmetry-constrained). The first point solves
    ``R(z, lambda) = 0`` on the hyperplane ``v . (z - z_c) = h`` (the bordered corrector
    with the tangent ``(v, 0)``): the symmetric branch has ``v . (z - z_c) = 0`` and
    never meets it. From there the branch is continued like any other, away from the
    pitchfork, until an end of the range."""
    key, lam_c, z_c, topo, sp = request
    eng = _Engine(parent.model, parent.param, parent.opts, parent.lam_scale, parent.progress)
    eng.branch_switched = True
    _, Jz, _ = eng.RJ(topo, z_c, lam_c)
    v = np.linalg.svd(Jz)[2][-1]
    eng.symmetric = True
    return _step_off(eng, topo, z_c, lam_c, v, sp, lam_lo, lam_hi, "asymmetric orbit", "symmetry-breaking point")


def _step_off(eng: _Engine, topo, z_c, lam_c, v, sp, lam_lo, lam_hi, what: str, where: str):
    """Leave a branch point along the null vector ``v`` and follow the new branch.

    The first point solves ``R(z, lambda) = 0`` on the hyperplane ``v . S^2 (z - z_c) = h``
    (the bordered corrector with the tangent ``(v, 0)``), for the first ``h`` of
    ``1e-2 .. 1e-4`` at which it converges to ordered events; the branch point itself is
    recorded first. Returns ``(engine, stop reason, message)``."""
    n = len(z_c)
    S = eng.scale(topo)
    t0 = np.concatenate([v, [0.0]])
    t0 = t0 / np.linalg.norm(t0 * S)
    y_c = np.concatenate([z_c, [lam_c]])
    y1 = None
    for h0 in (1e-2, 3e-3, 1e-3, 3e-4, 1e-4):
        y1, _ = eng.corrector(topo, y_c + h0 * t0, t0)
        if (y1 is not None and np.all(np.isfinite(y1))
                and hbm._ordered(topo, y1[:n], eng._nd_from_P(eng.param.P(y1[n])))):
            break
        y1 = None
    eng.record(topo, z_c, lam_c)
    eng.special.append(sp)
    if y1 is None:
        return eng, STOP_CORRECTOR, f"no {what} found next to the {where} at {lam_c:.10g}"
    t1 = eng.tangent(topo, y1[:n], y1[n], t0)
    d = 1.0 if t1[n] >= 0 else -1.0
    lam_to, lam_back = (lam_hi, lam_lo) if d > 0 else (lam_lo, lam_hi)
    stop, message = _trace(eng, y1[n], lam_to, d, start=(topo, y1[:n], y1[n], t1), lam_back=lam_back)
    return eng, stop, message


def doubled(topo: Topology, z):
    """The period-1 orbit ``(topo, z)`` written as a period-2 one: its events repeated a
    period ``T`` later, in the base-frequency variable ``tau' = (omega/2) t = tau / 2``
    (so the copies are ``tau/2`` and ``tau/2 + pi``); stuck displacements unchanged.

    Returns ``(topology, z2, alternate)`` with ``alternate`` the ``(2n, n)`` matrix whose
    columns (orthonormal) span the perturbations that alternate between the two copies,
    ``(d, -d)``.
    """
    z = np.asarray(z, float)
    n = len(z)
    is_tau = np.ones(n, bool)
    j = 0
    for kind, _ in topo.events:
        if kind == STICK_EVENT:
            is_tau[j + 2] = False
            j += 3
        else:
            j += 1
    half = np.where(is_tau, 0.5 * z, z)
    z2 = np.concatenate([half, half + np.where(is_tau, math.pi, 0.0)])
    alt = np.zeros((2 * n, n))
    w = np.where(is_tau, 0.5, 1.0)  # d tau' / d tau of each unknown
    for i in range(n):
        alt[i, i] = w[i]
        alt[n + i, i] = -w[i]
    alt /= np.linalg.norm(alt, axis=0)[None, :]
    return Topology(tuple(topo.events) * 2), z2, alt


def _switch_onto_period_doubling(parent: _Engine, request, lam_lo, lam_hi):
    """Follow the period-``2k`` branch born at a located period doubling (multiplier
    ``-1``) of a period-``k`` orbit.

    The orbit ``(topo, z_c)`` is written as a period-``2k`` one (:func:`doubled`, the
    balance at the base frequency ``omega / 2k``). Its condensed event system
    ``R_2(z_2, lambda) = 0`` is singular there: the ``-1`` multiplier of the ``k T`` map
    is a ``+1`` of the ``2 k T`` map, with a null vector ``v`` that alternates between the
    two copies of the orbit (``v = A w``, ``A`` the alternating basis; ``w`` the null vector
    of ``dR_2/dz_2 A``). The doubled period-``k`` family keeps ``v . (z_2 - z_c) = 0``; the
    first point of the period-``2k`` branch solves ``R_2 = 0`` on ``v . S^2 (z_2 - z_c) = h``
    (the bordered corrector with the tangent ``(v, 0)``), and from there the branch is
    continued like any other, with the Floquet multipliers of its ``2 k T`` map."""
    key, lam_c, z_c, topo, sp = request
    k2 = 2 * parent.param.period_multiple
    # twice the harmonics: the same content per track period, so that the doubled
    # orbit solves the period-2k balance as exactly as the period-k one (with H kept,
    # the balance at omega / 2k truncates the orbit at half the order, and its own
    # doubling point moves by the truncation error)
    H2 = 2 * parent.opts.harmonics
    if k2 > hbm.MAX_PERIOD_MULTIPLE or H2 > MAX_HARMONICS:
        eng = _Engine(parent.model, parent.param, parent.opts, parent.lam_scale, parent.progress)
        eng.record(topo, z_c, lam_c)
        eng.special.append(sp)
        return eng, STOP_CORRECTOR, (f"the period-{k2} branch at {lam_c:.10g} is not followed: it needs "
                                     f"{H2} harmonics (at most {MAX_HARMONICS}) and a period multiple <= "
                                     f"{hbm.MAX_PERIOD_MULTIPLE}")
    param2 = parent.param.with_period_multiple(k2)
    opts2 = replace(parent.opts, harmonics=H2)
    eng = _Engine(parent.model, param2, opts2, parent.lam_scale, parent.progress)
    eng.branch_switched = True
    topo2, z2, alt = doubled(topo, z_c)
    _, Jz, _ = eng.RJ(topo2, z2, lam_c)
    w = np.linalg.svd(Jz @ alt)[2][-1]
    eng.symmetric = False
    return _step_off(eng, topo2, z2, lam_c, alt @ w, sp, lam_lo, lam_hi, f"period-{k2} orbit", "period doubling")


def _branch_of(eng: _Engine, stop, message, lam_range, t_start, switched=(), extra_meta=None) -> Branch:
    param, opts, model = eng.param, eng.opts, eng.model
    _mark_stability_jumps(eng)
    cols = {k: np.array([r[k] for r in eng.rows], dtype=object if k == "topology" else None) for k in COLUMNS}
    cols["stable"] = np.array([bool(r["stable"]) for r in eng.rows], dtype=bool)
    opt_meta = dict(opts.__dict__)
    from .io import versions

    versions_now = versions()  # before the total time is taken: the total includes it
    meta = {
        "model": model.as_dict(),
        "base_track": param.base.as_list(),
        "options": opt_meta,
        "range": list(lam_range),
        "timing_s": {"total": time.perf_counter() - t_start, "graph_build": eng.build_s,
                     "metrics": eng.metrics_s, "stability": eng.stability_s, "stability_located": eng.locate_s},
        "stability_evaluations": eng.stability_evals,
        # the orbits' period in track periods: event instants and harmonics are in
        # multiples of omega / period_multiple
        "period_multiple": int(param.period_multiple),
    }
    meta.update(extra_meta or {})
    meta["versions"] = versions_now
    if stop == STOP_END:
        eng.note("end", eng.rows[-1][param.name] if eng.rows else lam_range[1], "end of range")
    return Branch(
        parameter=param.name,
        columns=cols,
        event_tau=tuple(r["_events"] for r in eng.rows),
        event_kind=tuple(r["_kinds"] for r in eng.rows),
        u_harmonics=np.array([r["_uh"] for r in eng.rows]) if eng.rows else np.zeros((0, opts.harmonics + 1)),
        special=tuple(eng.special),
        stop_reason=stop,
        message=message or stop,
        meta=meta,
        floquet_multipliers=np.array([r["_mult"] for r in eng.rows], dtype=complex).reshape(len(eng.rows), 2),
        switched=tuple(switched),
    )


def _mark_stability_jumps(eng: _Engine):
    """A change of ``stable`` between consecutive points with no located crossing
    between them happens at a topology change or a re-seed, where the multipliers jump
    (a non-smooth bifurcation): noted at the midpoint, classified by the test function
    that changes sign, else by the critical multiplier of the unstable side."""
    name = eng.param.name
    located = [s.parameter for s in eng.special if s.kind in BIFURCATION_KINDS]
    for i, (r0, r1) in enumerate(zip(eng.rows, eng.rows[1:]), start=1):
        if bool(r0["stable"]) == bool(r1["stable"]) or r0["_floquet"] is None or r1["_floquet"] is None:
            continue
        if i in eng.bif_rows:
            continue
        if r1.get("_seeded"):
            continue  # a re-seed may land on another family: no bifurcation between them
        la, lb = r0[name], r1[name]
        lo, hi = min(la, lb), max(la, lb)
        tol = 1e-9 * max(1.0, abs(la))
        if any(lo - tol <= p <= hi + tol for p in located):
            continue
        keys = _sign_changes(r0["_floquet"], r1["_floquet"])
        bad = r1["_floquet"] if not r1["stable"] else r0["_floquet"]
        key = keys[0] if keys else bad.critical()
        change = "loses stability" if r0["stable"] else "gains stability"
        eng.note(key.value, 0.5 * (la + lb),
                 f"{_WHAT[key]}: stability jumps between {r0['topology']} at {la:.10g} and {r1['topology']} at "
                 f"{lb:.10g} (the branch {change} where the topology changes: the multipliers are not continuous)",
                 bad)


#: branches switched onto from branches that were themselves switched onto (a period
#: doubling on an asymmetric branch, a period-4 branch on a period-2 one), at most
MAX_SWITCH_DEPTH = 3


def _period_doubling_branch(eng: _Engine, req, lo, hi, lam_to, n_pd, budget, depth) -> Branch:
    """The period-``2k`` branch at the located period doubling ``req`` of the branch that
    ``eng`` followed, with the branches switched onto from it in turn."""
    t_child = time.perf_counter()
    child, c_stop, c_msg = _switch_onto_period_doubling(eng, req, lo, hi)
    k2 = child.param.period_multiple
    grand = _switched_from(child, lo, hi, lam_to, budget, depth + 1)
    return _branch_of(child, c_stop, c_msg, [req[1], lam_to], t_child, grand, extra_meta={
        "name": f"period{k2}" if n_pd == 1 else f"period{k2}_{n_pd}",
        "switched_from": {"kind": req[0].value, "parameter": float(req[1]), "A": float(eng.param.A(req[1]))},
    })


def _switched_from(eng: _Engine, lo, hi, lam_to, budget, depth) -> list:
    """The period-doubling branches of a switched branch (``budget``: a one-element list,
    the number of switched branches still allowed in the whole result)."""
    out, n_pd = [], 0
    if depth > MAX_SWITCH_DEPTH:
        return out
    for req in eng.switch_requests:
        if req[0] is not stability.Bifurcation.PERIOD_DOUBLING or budget[0] <= 0:
            continue
        budget[0] -= 1
        n_pd += 1
        out.append(_period_doubling_branch(eng, req, lo, hi, lam_to, n_pd, budget, depth))
    return out


def _run(model, param, lam_from, lam_to, opts, progress=None) -> Branch:
    t_start = time.perf_counter()
    direction = 1.0 if lam_to >= lam_from else -1.0
    eng = _Engine(model, param, opts, lam_to - lam_from, progress)
    stop, message = _trace(eng, lam_from, lam_to, direction)
    lo, hi = min(lam_from, lam_to), max(lam_from, lam_to)
    switched = []
    budget = [MAX_SWITCHED]
    if opts.switch_branches:
        n_pd = n_sb = 0
        for req in eng.switch_requests:
            if budget[0] <= 0:
                break
            budget[0] -= 1
            if req[0] is stability.Bifurcation.PERIOD_DOUBLING:
                n_pd += 1
                switched.append(_period_doubling_branch(eng, req, lo, hi, lam_to, n_pd, budget, 1))
                continue
            n_sb += 1
            t_child = time.perf_counter()
            child, c_stop, c_msg = _switch_onto(eng, req, lo, hi, direction, n_sb - 1)
            name = "asym" if n_sb == 1 else f"asym{n_sb}"
            switched.append(_branch_of(child, c_stop, c_msg, [req[1], lam_to], t_child,
                                       _switched_from(child, lo, hi, lam_to, budget, 2), extra_meta={
                "name": name,
                "switched_from": {"kind": req[0].value, "parameter": float(req[1]), "A": float(param.A(req[1]))},
            }))
            ahead = [r for r in child.rows[1:4] if r["_floquet"] is not None]
            forward = len(child.rows) > 1 and (child.rows[1][param.name] - req[1]) * direction > 0
            if forward and ahead and all(r["stable"] for r in ahead):
                continue
            # a subcritical pitchfork: the asymmetric orbits born there are unstable (or
            # turn back); the branch the system settles on past it is the attractor from
            # rest, continued onwards from just beyond the point
            t_child = time.perf_counter()
            lam_s = req[1] + direction * 1e-3 * abs(hi - lo)
            if (lam_s - lam_to) * direction >= 0:
                continue
            att = _Engine(model, param, opts, lam_to - lam_from, progress)
            a_stop, a_msg = _trace(att, lam_s, lam_to, direction)
            switched.append(_branch_of(att, a_stop, a_msg, [lam_s, lam_to], t_child,
                                       _switched_from(att, lo, hi, lam_to, budget, 2), extra_meta={
                "name": "attractor" if n_sb == 1 else f"attractor{n_sb}",
                "switched_from": {"kind": req[0].value, "parameter": float(req[1]), "A": float(param.A(req[1])),
                                  "seed": "time-domain steady state from rest just beyond the point"},
            }))
    return _branch_of(eng, stop, message, [lam_from, lam_to], t_start, switched)


def _gmax(param, lam):
    tau = np.linspace(0, 2 * math.pi, 4096, endpoint=False)
    P = param.P(lam)
    nd0 = param.nd0
    nd = hbm._NonDim(1.0, 0.0, 0.0, nd0.p, tuple(P[3 + 2 * i] for i in range(len(nd0.p))),
                     tuple(P[4 + 2 * i] for i in range(len(nd0.p))))
    return float(np.max(np.abs(hbm._g(tau, nd))))


def _lock_end(param, lam, lam_to, direction):
    """Where ``max|g|`` reaches 1 going from ``lam`` towards ``lam_to`` (bisection), or ``lam_to``."""
    if _gmax(param, lam_to) <= 1.0:
        return lam_to
    a, b = lam, lam_to
    for _ in range(200):
        m = 0.5 * (a + b)
        if _gmax(param, m) <= 1.0:
            a = m
        else:
            b = m
        if abs(b - a) <= 1e-15 * max(1.0, abs(a)):
            break
    return a


def _slip_vanishes(topo, z) -> bool:
    """Whether a slip phase of the orbit ``(topo, z)`` has negative length (stick
    intervals are watched by the monitors)."""
    if topo.locked:
        return False
    bounds, _, stick, _ = hbm._pieces(topo, [float(v) for v in z], 0.0)
    return any(b1 - b0 < -1e-11 for b0, b1, st in zip(bounds, bounds[1:], stick) if not st)


def _too_big(eng, sol, lam):
    """The stop message when a point's response exceeds the unbounded limit, else ``None``."""
    if sol is None or not math.isfinite(sol.u1_amplitude):
        return None
    if sol.u1_amplitude > eng.opts.unbounded_amplitude * eng.model.lock_zone:
        return (f"|u1| = {sol.u1_amplitude:.3g} m exceeds {eng.opts.unbounded_amplitude:g} lock "
                f"zones at {eng.param.name} = {lam:.6g}")
    return None


def _segment(eng: _Engine, topo, z, lam, lam_to, direction, t_init=None, lam_back=None, symmetric=None):
    """Continue in one topology. Returns ``(stop, message, lam, topo_new, z_new)``;
    ``stop`` is ``"switch"`` (a located topology change), ``"reseed"`` or a stop reason.

    ``t_init`` orients the first tangent (else its ``lambda`` component has the sign of
    ``direction``); ``lam_back`` is a second range end behind the start (a switched
    branch may turn back); ``symmetric`` fixes whether the orbits are treated as
    symmetric (``None``: detected at the first point and kept over the segment).
    """
    opts = eng.opts
    n = len(z)
    y = np.concatenate([z, [lam]])
    eng.symmetric = symmetric
    sol = eng.record(topo, z, lam)
    if not eng.rows[-1]["consistent"]:
        return STOP_TOPOLOGY, ("inconsistent at the start of a segment: "
                               + "; ".join(eng.rows[-1]["_violations"])), lam, None, None
    why = _too_big(eng, sol, lam)
    if why:
        return STOP_UNBOUNDED, why, lam, None, None
    if symmetric is None and eng.rows[-1]["_floquet"] is not None:
        eng.symmetric = bool(eng.rows[-1]["_floquet"].symmetric)
    t = eng.tangent(topo, z, lam, t_init, direction)
    h = opts.step_init
    mon = eng.monitors(topo, z, lam)
    while True:
        if len(eng.rows) >= opts.max_points:
            return STOP_MAX_POINTS, f"{opts.max_points} points", y[n], None, None
        h_cap = opts.max_parameter_step * eng.lam_scale / max(abs(t[n]), 1e-300)
        h = min(h, max(h_cap, opts.step_min))
        y_pred = y + h * t
        y_new, it = eng.corrector(topo, y_pred, t)
        if y_new is None:
            h *= 0.5
            if h < opts.step_min:
                why = _unbounded_ahead(eng, y[n], direction)
                if why:
                    return STOP_UNBOUNDED, why, y[n], None, None
                return STOP_MIN_STEP, f"corrector fails with the minimum step at {eng.param.name} = {y[n]:.6g}", \
                    y[n], None, None
            continue
        lam_new = y_new[n]
        fl_prev = eng.rows[-1]["_floquet"]
        # end of range (or the range end behind a switched branch): land exactly on it
        end = None
        if (lam_new - lam_to) * direction > 0:
            end = lam_to
        elif lam_back is not None and (lam_new - lam_back) * direction < 0:
            end = lam_back
        if end is not None:
            frac = (end - y[n]) / (lam_new - y[n])
            zz, ok = eng.correct_natural(topo, y[:n] + frac * (y_new[:n] - y[:n]), end)
            if ok:
                mon_end = eng.monitors(topo, zz, end)
                if np.all(np.sign(mon_end) == np.sign(mon)):
                    sol = eng.record(topo, zz, end, it, h)
                    if eng.rows[-1]["consistent"]:
                        _check_crossings(eng, topo, y[:n], y[n], fl_prev, zz, end, eng.rows[-1]["_floquet"])
                        why = _too_big(eng, sol, end)
                        if why:
                            return STOP_UNBOUNDED, why, end, None, None
                        return STOP_END, "", end, None, None
                    eng.rows.pop()
            # else fall through to the normal checks with the overshooting point
        if _slip_vanishes(topo, y_new[:n]):
            # a slip phase has shrunk to zero (two events merge): a change the monitors do
            # not continue; located like any other violated assumption, then re-seeded
            lam_ok = eng.rows[-1][eng.param.name]
            lam_x = _bisect_consistency(eng, topo, eng.rows, lam_ok, lam_new, y_new[:n])
            eng.note("topology change", lam_x, f"events of the {topo.label} orbit merge (a slip phase vanishes; "
                     "re-seeded from the time domain)")
            return "reseed", "", lam_x + direction * 1e-6 * max(1.0, abs(lam_x)), None, None
        t_new = eng.tangent(topo, y_new[:n], lam_new, t)
        mon_new = eng.monitors(topo, y_new[:n], lam_new)
        # -- topology change: a monitor changes sign --------------------------
        flip = np.flatnonzero(np.sign(mon_new) != np.sign(mon))
        if flip.size:
            i = int(flip[0])
            lam_c, z_c = _locate_monitor(eng, topo, y, y_new, i)
            if lam_c is not None and not hbm._ordered(topo, z_c, eng._nd_from_P(eng.param.P(lam_c))):
                lam_c = None  # the secant overshot into negative piece lengths: retry a shorter step
            if lam_c is None:
                h *= 0.5
                if h < opts.step_min:
                    return STOP_TOPOLOGY, "topology change could not be located", y[n], None, None
                continue
            eng.record(topo, z_c, lam_c, 0, 0.0)
            _check_crossings(eng, topo, y[:n], y[n], fl_prev, z_c, lam_c, eng.rows[-1]["_floquet"])
            # every event at its threshold here changes together (symmetric orbits)
            m_c = eng.monitors(topo, z_c, lam_c)
            scale_m = max(1.0, float(np.max(np.abs(mon))))
            changing = [j for j in range(len(m_c)) if abs(m_c[j]) <= 1e-7 * scale_m or j == i]
            nd = eng._nd_from_P(eng.param.P(lam_c))
            ev = hbm._Evaluator(opts.harmonics, topo, z_c, nd, opts.tail)
            topo2, z2 = topo, np.array(z_c, float)
            what = []
            for j in sorted(changing, reverse=True):
                kind_j = topo2.events[j][0]
                x_at = None
                if kind_j == REVERSAL:
                    k0 = sum(3 if k == STICK_EVENT else 1 for k, _ in topo2.events[:j])
                    x_at = float(ev(np.array([z2[k0]]), 0)[0])
                topo2, z2 = _switch(topo2, z2, j, x_at)
                what.append("stick vanishes" if kind_j == STICK_EVENT else "a reversal starts to stick")
            eng.note("topology change", lam_c, f"{topo.label} -> {topo2.label} ({', '.join(sorted(set(what)))})")
            # step just past the change in the new formulation
            lam2 = lam_c + direction * 1e-9 * max(1.0, abs(lam_c))
            z2c, ok = eng.correct_natural(topo2, z2, lam2)
            if not ok:
                last = eng.special[-1]
                eng.special[-1] = SpecialPoint(last.kind, last.parameter, last.A,
                                               last.detail + "; the new topology does not converge: re-seeded from "
                                               "the time domain")
                return "reseed", "", lam2, None, None
            return "switch", "", lam2, topo2, z2c
        # -- fold: the tangent's lambda component changes sign ------------------
        fold_here = t_new[n] * t[n] < 0
        if fold_here:
            lam_f, z_f = _locate_fold(eng, topo, y, t, h)
            fl_f = eng.floquet(topo, z_f, lam_f, symmetric=eng.symmetric) if z_f is not None else None
            what = "multiplier +1"
            if fl_f is not None:
                lam1 = fl_f.multipliers[int(np.argmin(np.abs(fl_f.multipliers - 1.0)))]
                if abs(lam1 - 1.0) > 1e-3:
                    # a turning point where the topology ends (a non-smooth fold): no
                    # multiplier passes through +1, they jump with the topology
                    what = f"no multiplier at +1: nearest {lam1.real:.4g}; a non-smooth fold at a topology change"
            eng.note("fold", lam_f, f"turning point of the {topo.label} branch ({what})", fl_f)
            eng.bif_rows.add(len(eng.rows))
        # -- accept ------------------------------------------------------------------
        y_old = y
        y, t, mon = y_new, t_new, mon_new
        sol = eng.record(topo, y[:n], y[n], it, h)
        if not sol.consistent:
            eng.rows.pop()
            lam_bad = y[n]
            # locate the first inconsistent parameter by bisection, then re-seed past it
            lam_ok = eng.rows[-1][eng.param.name]
            lam_x = _bisect_consistency(eng, topo, eng.rows, lam_ok, lam_bad, y[:n])
            eng.note("topology change", lam_x, "; ".join(sol.violations) + " (re-seeded from the time domain)")
            return "reseed", "", lam_x + direction * 1e-6 * max(1.0, abs(lam_x)), None, None
        rejoin = _check_crossings(eng, topo, y_old[:n], y_old[n], fl_prev, y[:n], y[n], eng.rows[-1]["_floquet"],
                                  turning=fold_here)
        if rejoin is not None:
            return STOP_BRANCH_POINT, rejoin, y[n], None, None
        why = _too_big(eng, sol, y[n])
        if why:
            return STOP_UNBOUNDED, why, y[n], None, None
        # the corrector's count includes the evaluation that confirms convergence: 3 is a
        # quadratic Newton from a good predictor (1e-3 -> 1e-6 -> 1e-12)
        if it <= 3:
            h = min(1.5 * h, opts.step_max)
        elif it >= 6:
            h = max(0.5 * h, opts.step_min)


def _test_values(fl):
    """The finite test functions of a Floquet result (none for the neutral locked state)."""
    if fl is None or fl.neutral:
        return {}
    return {k: float(v) for k, v in fl.test_functions().items() if v is not None and math.isfinite(v)}


def _sign_changes(fa, fb):
    """The :class:`~hbfric.stability.Bifurcation` keys whose test function changes sign
    from ``fa`` to ``fb`` (both treated with the same symmetry)."""
    if fa is None or fb is None or fa.symmetric != fb.symmetric:
        return []
    a, b = _test_values(fa), _test_values(fb)
    return [k for k in a if k in b and (a[k] == 0.0 or a[k] * b[k] < 0)]


_WHAT = {
    stability.Bifurcation.FOLD: "multiplier +1",
    stability.Bifurcation.SYMMETRY_BREAKING: "half-period multiplier -1 (multiplier +1, antisymmetric eigenvector)",
    stability.Bifurcation.PERIOD_DOUBLING: "multiplier -1",
    stability.Bifurcation.NEIMARK_SACKER: "a complex pair of multipliers on the unit circle",
}


def _check_crossings(eng, topo, za, lam_a, fa, zb, lam_b, fb, turning=False):
    """Locate and note every crossing of the unit circle between two points of one
    topology. A ``FOLD`` sign change at a turning point is the fold already noted; one
    without a turning point is a branch point: on a switched (asymmetric) branch it is
    where the branch rejoins the symmetric one, and the message to stop with is
    returned (else ``None``)."""
    out = None
    for key in _sign_changes(fa, fb):
        if key is stability.Bifurcation.FOLD and turning:
            continue
        t0 = time.perf_counter()
        lam_c, z_c, fl_c = _locate_crossing(eng, topo, np.asarray(za, float), lam_a, np.asarray(zb, float), lam_b,
                                            key)
        eng.locate_s += time.perf_counter() - t0
        change = ("loses stability" if fa.stable and not fb.stable else
                  "gains stability" if fb.stable and not fa.stable else
                  "stability unchanged (another multiplier is outside the unit circle)")
        if lam_c is None:
            lam_c, fl_c = lam_b, fb
            how = f" (not located closer than the step from {lam_a:.10g})"
        else:
            how = ""
        kind = key.value
        if key is stability.Bifurcation.FOLD:
            detail = f"{_WHAT[key]} without a turning point (a branch point) on the {topo.label} branch"
            if eng.branch_switched:
                k = eng.param.period_multiple
                other = f"the period-{k // 2} orbit" if k > 1 else "the symmetric orbit"
                out = f"branch point at {eng.param.name} = {lam_c:.10g}: the branch rejoins {other}"
        else:
            detail = f"{_WHAT[key]}: the {topo.label} branch {change}"
        eng.note(kind, lam_c, detail + how, fl_c)
        eng.bif_rows.add(len(eng.rows) - 1)
        if key in (stability.Bifurcation.SYMMETRY_BREAKING, stability.Bifurcation.PERIOD_DOUBLING) \
                and z_c is not None:
            eng.switch_requests.append((key, lam_c, np.array(z_c, float), topo, eng.special[-1]))
    return out


def _locate_crossing(eng, topo, za, lam_a, zb, lam_b, key):
    """Zero of the test function ``key`` between two points, by the Illinois secant on
    ``lambda`` with the balance re-solved at each trial (to ``locate_tol`` relative)."""
    def value(z, lam):
        fl = eng.floquet(topo, z, lam, symmetric=eng.symmetric)
        v = _test_values(fl).get(key)
        return v, fl

    fa, _ = value(za, lam_a)
    fb, flb = value(zb, lam_b)
    if fa is None or fb is None:
        return None, None, None
    if fa == 0.0:
        return lam_a, za, eng.floquet(topo, za, lam_a, symmetric=eng.symmetric)
    lam_c, z_c, fl_c = lam_b, zb, flb
    side = 0
    for _ in range(80):
        if abs(lam_b - lam_a) <= eng.opts.locate_tol * max(1.0, abs(lam_a)):
            break
        lam_c = lam_b - fb * (lam_b - lam_a) / (fb - fa) if fb != fa else 0.5 * (lam_a + lam_b)
        lo, hi = min(lam_a, lam_b), max(lam_a, lam_b)
        if not lo < lam_c < hi:
            lam_c = 0.5 * (lam_a + lam_b)
        w = (lam_c - lam_a) / (lam_b - lam_a)
        z_c, ok = eng.correct_natural(topo, za + w * (zb - za), lam_c)
        if not ok:
            return None, None, None
        fc, fl_c = value(z_c, lam_c)
        if fc is None:
            return None, None, None
        if fc == 0.0:
            break
        if fc * fb < 0:
            lam_a, fa, za = lam_b, fb, zb
            side = 0
        else:
            side += 1
            if side >= 2:  # Illinois: halve the retained end's value
                fa *= 0.5
        lam_b, fb, zb = lam_c, fc, z_c
    return lam_c, z_c, fl_c


def _unbounded_ahead(eng, lam, direction):
    """When the branch cannot go on: the exact time domain's verdict just ahead, if it
    finds no finite steady state there (resonance with too little friction)."""
    from .steady import steady_state

    for frac in (1e-6, 1e-4, 1e-3):
        lam2 = lam + direction * frac * max(abs(lam), 1e-12)
        try:
            ss = steady_state(eng.model, eng.param.track(lam2))
        except Exception:  # noqa: BLE001 - a failed probe is no verdict
            continue
        if not ss.success and ss.message.startswith("unbounded"):
            return f"at {eng.param.name} = {lam2:.6g}: {ss.message}"
    return None


def _locate_monitor(eng, topo, y0, y1, i):
    """Secant on lambda for the zero of monitor ``i`` between two branch points."""
    n = len(y0) - 1
    lam_a, lam_b = y0[n], y1[n]
    za, zb = y0[:n], y1[:n]
    ma = eng.monitors(topo, za, lam_a)[i]
    mb = eng.monitors(topo, zb, lam_b)[i]
    for _ in range(60):
        lam_c = lam_b - mb * (lam_b - lam_a) / (mb - ma) if mb != ma else 0.5 * (lam_a + lam_b)
        # keep inside the bracket
        lo, hi = min(lam_a, lam_b), max(lam_a, lam_b)
        if not lo < lam_c < hi:
            lam_c = 0.5 * (lam_a + lam_b)
        w = (lam_c - y0[n]) / (y1[n] - y0[n]) if y1[n] != y0[n] else 0.5
        zc, ok = eng.correct_natural(topo, y0[:n] + w * (y1[:n] - y0[:n]), lam_c)
        if not ok:
            return None, None
        mc = eng.monitors(topo, zc, lam_c)[i]
        if abs(mc) < 1e-13 or abs(lam_b - lam_a) < 1e-14 * max(1.0, abs(lam_c)):
            return lam_c, zc
        if np.sign(mc) == np.sign(ma):
            lam_a, ma, za = lam_c, mc, zc
        else:
            lam_b, mb, zb = lam_c, mc, zc
    return lam_c, zc


def _locate_fold(eng, topo, y, t, h):
    """Bisection in arclength for the point where the tangent's lambda component
    vanishes; returns ``(lambda, z)`` there (``z`` None if no corrector converged)."""
    n = len(y) - 1
    a, b = 0.0, h
    lam, z = float(y[n]), None
    for _ in range(40):
        m = 0.5 * (a + b)
        ym, _ = eng.corrector(topo, y + m * t, t)
        if ym is None:
            break
        tm = eng.tangent(topo, ym[:n], ym[n], t)
        lam, z = float(ym[n]), ym[:n]
        if tm[n] * t[n] > 0:
            a = m
        else:
            b = m
        if b - a < 1e-10 * h:
            break
    return lam, z


def _bisect_consistency(eng, topo, rows, lam_ok, lam_bad, z_bad):
    """First inconsistent parameter value (to 1e-9 of the step) by bisection."""
    nd_p = eng.param
    a, b = lam_ok, lam_bad
    zb = np.array(z_bad)
    for _ in range(40):
        m = 0.5 * (a + b)
        zm, ok = eng.correct_natural(topo, zb, m)
        if not ok:
            b = m
            continue
        track = nd_p.track(m)
        nd = hbm.nondimensional(eng.model, track)
        viol = hbm.check_solution(topo, zm, nd, eng.opts.harmonics, eng.opts.tail)
        if viol:
            b, zb = m, zm
        else:
            a = m
        if abs(b - a) <= 1e-9 * max(1.0, abs(a)):
            break
    return b


# ----------------------------------------------------------------------------------
# public entry points
# ----------------------------------------------------------------------------------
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
    opts = options or ContinuationOptions()
    for name, v in (("A_from", A_from), ("A_to", A_to)):
        if not (isinstance(v, (int, float)) and math.isfinite(v) and v >= 0):
            raise ValidationError(name, v, "must be a finite number >= 0")
    if A_from == A_to:
        raise ValidationError("A_to", A_to, "must differ from A_from")
    base = track or Track.harmonic(model.amplitude_for_ratio(1.0, freq_hz), freq_hz)
    param = _AmplitudeParameter(model, base)
    return _run(model, param, float(A_from), float(A_to), opts, progress)


def continue_frequency(model: Oscillator, amp_m: float, f_from: float, f_to: float,
                       options: ContinuationOptions | None = None, *, track: Track | None = None,
                       progress=None) -> Branch:
    """Response curve versus the excitation frequency (Hz) at track amplitude ``amp_m``.

    Parameters are as :func:`continue_amplitude`; ``f_from``, ``f_to`` > 0 (Hz).
    """
    opts = options or ContinuationOptions()
    for name, v in (("f_from", f_from), ("f_to", f_to)):
        if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
            raise ValidationError(name, v, "must be a finite frequency > 0 Hz")
    if f_from == f_to:
        raise ValidationError("f_to", f_to, "must differ from f_from")
    base = track or Track.harmonic(amp_m, f_from)
    if track is not None and abs(track.primary.freq_hz - f_from) > 1e-12 * f_from:
        base = Track(tuple(Harmonic(c.amp_m, c.freq_hz * f_from / track.primary.freq_hz, c.phase_rad)
                           for c in track.components))
    param = _FrequencyParameter(model, base)
    return _run(model, param, float(f_from), float(f_to), opts, progress)


__all__ = ["ContinuationOptions", "Branch", "SpecialPoint", "continue_amplitude", "continue_frequency", "COLUMNS",
           "SolverError"]
