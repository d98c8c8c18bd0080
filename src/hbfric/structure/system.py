"""The multi-DOF structure with friction contacts: the validated, immutable inputs of
every N-DOF computation, and the excitation they receive from a track.

The system (SI units; ``x`` in R^n the generalized coordinates, ``m`` contacts)::

    M x'' + C x' + K x = p(t) - W f                       W = [w_1 ... w_m]  (n x m)
    p(t) = sum_i b_i (k_i eta(t - d_i) + c_i eta'(t - d_i))   track inputs (springs, dampers)
           - M r eta''(t)                                     inertial form (relative coordinates)
    g_j  = w_j^T x - e_j eta(t - d_j)                          slip coordinate of contact j (m)
    slip  (g_j' != 0):  f_j = mu_k_j N_j(t) sign(g_j')
    stick (g_j' == 0):  f_j is the constraint force, valid while |f_j| <= mu_s_j N_j(t)
    N_j(t) = N_j + n_j^T x + nu_j eta(t - dN_j)              normal force (N), >= 0

The normal force is constant (``n_j = 0``, ``nu_j = 0``) unless a contact carries a
load-proportional law (:func:`lenoir_normal_force`: a Lenoir link of angle ``alpha``
presses the friction faces with ``tan(alpha)`` times the load of the suspension spring).

The input springs ``k_i b_i b_i^T`` and dampers ``c_i b_i b_i^T`` are part of the
assembled matrices :attr:`Structure.stiffness` and :attr:`Structure.damping`; the
user's ``K`` and ``C`` hold the structure's own elements. Supported: ``M`` symmetric
positive definite, ``C`` symmetric positive semi-definite, the assembled stiffness
symmetric positive definite (the structure is held by its springs: no free rigid-body
mode, so every phase of the motion has a unique equilibrium).

Outputs are named: each DOF (its absolute acceleration ``x_i'' + r_i eta''``), each
contact (``g_j``, ``f_j``), each wheel (:class:`WheelLoad`, the dynamic wheel-rail force
``dQ``). :meth:`Structure.from_oscillator` is the seed's one-mass model through this
general form (inertial form: ``x = u``, ``r = 1``, ``g = u``).

A track (:class:`hbfric.model.Track`, a sum of sinusoids ``a sin(w t + phi)``) enters as
:class:`Forcing`: per track component one frequency and the complex amplitudes of
``p(t)``, of the contact inputs ``e_j eta(t - d_j)`` and of every wheel's
``eta(t - d)``, in the one convention ``x(t) = Re sum_k X_k exp(i w_k t)``.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

from ..errors import ValidationError
from ..model import G_STANDARD, Oscillator, Track, finite_real
from ..validation import real

__all__ = ["Contact", "TrackInput", "WheelLoad", "Structure", "Forcing", "lenoir_normal_force"]


def _name(where: str, value) -> str:
    if not isinstance(value, str) or not value.strip():
        raise ValidationError(where, value, "must be a non-empty name")
    return value


def _vector(where: str, value, n: int | None) -> tuple:
    try:
        arr = np.asarray(value, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        raise ValidationError(where, value, "must be a vector of real numbers") from None
    if n is not None and arr.size != n:
        raise ValidationError(where, list(arr), f"must have {n} entries (one per DOF)")
    if not np.all(np.isfinite(arr)):
        raise ValidationError(where, list(arr), "must be finite")
    return tuple(float(v) for v in arr)


def _matrix(where: str, value, n: int) -> np.ndarray:
    try:
        arr = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise ValidationError(where, value, "must be a matrix of real numbers") from None
    if arr.shape != (n, n):
        raise ValidationError(where, f"shape {arr.shape}", f"must be {n} x {n}")
    if not np.all(np.isfinite(arr)):
        raise ValidationError(where, "(matrix)", "must be finite")
    scale = max(float(np.max(np.abs(arr))), 1e-300)
    if np.max(np.abs(arr - arr.T)) > 1e-12 * scale:
        raise ValidationError(where, "(matrix)", "must be symmetric")
    arr = 0.5 * (arr + arr.T)
    arr.setflags(write=False)
    return arr


def _nonneg(where: str, value) -> float:
    return real(where, value, lo=0.0)


def _pos(where: str, value) -> float:
    return real(where, value, lo=0.0, lo_open=True)


@dataclass(frozen=True)
class Contact:
    """Friction contact ``j``: slip coordinate ``g_j = w^T x - track_gain eta(t - delay_s)``.

    Parameters
    ----------
    name : str
    w : sequence of float, length n
        Direction of the contact in the DOFs (``g = w^T x``; the friction force acts on
        the structure as ``-w f``).
    mu_s, mu_k : float
        Static and kinetic friction coefficients, ``0 < mu_k <= mu_s``.
    N : float
        Normal force (N), > 0.
    track_gain : float, optional
        ``e``: the contact rubs against the track input ``e eta(t - delay_s)`` (``0``:
        between parts of the structure or against the ground).
    delay_s : float, optional
        Delay of its track input (s), >= 0.
    normal_gain : sequence of float, length n, optional
        ``n``: the normal force's dependence on the DOFs (N/m), ``N(t) = N + n^T x +
        nu eta(t - normal_delay_s)``; empty (the default) is ``n = 0``.
    normal_track_gain : float, optional
        ``nu`` (N/m): its dependence on the track input.
    normal_delay_s : float, optional
        Delay of that track input (s), >= 0.

    The law must keep ``N(t) >= 0``: the solvers stop with a
    :class:`~hbfric.errors.SolverError` naming the contact and the time where it would
    become negative (the contact lifts off; the model no longer applies).
    """

    name: str
    w: tuple
    mu_s: float
    mu_k: float
    N: float
    track_gain: float = 0.0
    delay_s: float = 0.0
    normal_gain: tuple = ()
    normal_track_gain: float = 0.0
    normal_delay_s: float = 0.0

    def __post_init__(self):
        set_ = object.__setattr__
        _name("contact name", self.name)
        where = f"contact {self.name!r}"
        set_(self, "w", _vector(f"{where} w", self.w, None))
        if not any(self.w):
            raise ValidationError(f"{where} w", list(self.w), "must not be all zeros")
        for key in ("mu_s", "mu_k", "N"):
            set_(self, key, _pos(f"{where} {key}", getattr(self, key)))
        if self.mu_s < self.mu_k:
            raise ValidationError(f"{where} mu_s", self.mu_s, f"must be >= mu_k = {self.mu_k!r}")
        set_(self, "track_gain", finite_real(f"{where} track_gain", self.track_gain))
        set_(self, "delay_s", _nonneg(f"{where} delay_s", self.delay_s))
        gain = _vector(f"{where} normal_gain", self.normal_gain, None) if len(self.normal_gain) else ()
        set_(self, "normal_gain", gain if any(gain) else ())
        set_(self, "normal_track_gain", finite_real(f"{where} normal_track_gain", self.normal_track_gain))
        set_(self, "normal_delay_s", _nonneg(f"{where} normal_delay_s", self.normal_delay_s))

    @property
    def state_dependent_normal_force(self) -> bool:
        """Whether ``N(t)`` varies (``n != 0`` or ``nu != 0``)."""
        return bool(self.normal_gain) or self.normal_track_gain != 0.0

    @property
    def static_friction(self) -> float:
        """``mu_s N`` (N)."""
        return self.mu_s * self.N

    @property
    def kinetic_friction(self) -> float:
        """``mu_k N`` (N)."""
        return self.mu_k * self.N


@dataclass(frozen=True)
class TrackInput:
    """A point that follows the track, ``eta(t - delay_s)``, and acts on the structure
    through a spring ``k`` and a damper ``c`` along the DOF vector ``b``: it adds
    ``k b b^T`` to the stiffness, ``c b b^T`` to the damping and
    ``b (k eta(t - d) + c eta'(t - d))`` to the load.
    """

    name: str
    b: tuple
    k: float
    c: float = 0.0
    delay_s: float = 0.0

    def __post_init__(self):
        set_ = object.__setattr__
        _name("input name", self.name)
        where = f"input {self.name!r}"
        set_(self, "b", _vector(f"{where} b", self.b, None))
        set_(self, "k", _nonneg(f"{where} k", self.k))
        set_(self, "c", _nonneg(f"{where} c", self.c))
        set_(self, "delay_s", _nonneg(f"{where} delay_s", self.delay_s))


@dataclass(frozen=True)
class WheelLoad:
    """The dynamic wheel-rail contact force of one wheel(set) that follows the track::

        dQ(t) = m eta''(t - d) - [kx^T x + cx^T x' - k_track eta(t - d) - c_track eta'(t - d)
                                  + sum_j friction_j f_j]

    i.e. the wheel's inertia minus the suspension force it carries (positive when the
    suspension is extended), as in the seed's ``dQ = m eta'' - k u - c u' - F``.
    ``static_load_N`` is ``Q0`` (for ``dQ/Q0``).
    """

    name: str
    m: float
    static_load_N: float
    kx: tuple
    cx: tuple
    friction: tuple
    k_track: float = 0.0
    c_track: float = 0.0
    delay_s: float = 0.0

    def __post_init__(self):
        set_ = object.__setattr__
        _name("wheel name", self.name)
        where = f"wheel {self.name!r}"
        set_(self, "m", _nonneg(f"{where} m", self.m))
        set_(self, "static_load_N", _pos(f"{where} static_load_N", self.static_load_N))
        for key in ("kx", "cx", "friction"):
            set_(self, key, _vector(f"{where} {key}", getattr(self, key), None))
        for key in ("k_track", "c_track"):
            set_(self, key, finite_real(f"{where} {key}", getattr(self, key)))
        set_(self, "delay_s", _nonneg(f"{where} delay_s", self.delay_s))


@dataclass(frozen=True)
class Structure:
    """A linear structure with dry-friction contacts, excited by the track.

    Parameters
    ----------
    dofs : tuple of str
        DOF names (``n`` of them), e.g. ``("carbody", "frame")``.
    M, K : array (n, n)
        Mass (kg) and stiffness (N/m) matrices of the structure's own elements;
        ``M`` symmetric positive definite.
    contacts : tuple of Contact
        At least one.
    C : array (n, n), optional
        Viscous damping (N s/m), symmetric positive semi-definite.
    inputs : tuple of TrackInput, optional
    inertial : sequence of float, optional
        ``r``: the inertial load ``-M r eta''(t)`` of relative coordinates.
    wheels : tuple of WheelLoad, optional
    name : str, optional
    reference_mass : float, optional
        The mass (kg) in the non-dimensional amplitude ``A = m_ref omega^2 eta0 /
        (mu_s N)`` of the first contact; default ``r^T M r`` with ``r`` the inertial
        vector, else the sum of ``M``'s entries over the DOFs the inputs' ``b`` reach.
    primary_dof : int, optional
        The DOF whose absolute acceleration is the solution's ``acc`` (the body the
        engineer watches); the first contact and the first wheel are the primary ones.
    """

    dofs: tuple
    M: np.ndarray
    K: np.ndarray
    contacts: tuple
    C: np.ndarray | None = None
    inputs: tuple = ()
    inertial: tuple | None = None
    wheels: tuple = ()
    name: str = "custom"
    reference_mass: float | None = None
    primary_dof: int = 0
    g: float = G_STANDARD

    def __post_init__(self):
        set_ = object.__setattr__
        try:
            dofs = tuple(self.dofs)
        except TypeError:
            raise ValidationError("dofs", self.dofs, "must be a sequence of DOF names") from None
        if not dofs:
            raise ValidationError("dofs", dofs, "must name at least one DOF")
        for d in dofs:
            _name("dof name", d)
        if len(set(dofs)) != len(dofs):
            raise ValidationError("dofs", list(dofs), "names must be unique")
        set_(self, "dofs", dofs)
        n = len(dofs)
        set_(self, "M", _matrix("M", self.M, n))
        set_(self, "K", _matrix("K", self.K, n))
        set_(self, "C", _matrix("C", np.zeros((n, n)) if self.C is None else self.C, n))
        for key, kind in (("contacts", Contact), ("inputs", TrackInput), ("wheels", WheelLoad)):
            items = tuple(getattr(self, key))
            for i, it in enumerate(items):
                if not isinstance(it, kind):
                    raise ValidationError(f"{key}[{i}]", it, f"must be a {kind.__name__}")
            names = [it.name for it in items]
            if len(set(names)) != len(names):
                raise ValidationError(key, names, "names must be unique")
            set_(self, key, items)
        if not self.contacts:
            raise ValidationError("contacts", (), "must hold at least one friction contact")
        for c in self.contacts:
            if len(c.w) != n:
                raise ValidationError(f"contact {c.name!r} w", list(c.w), f"must have {n} entries (one per DOF)")
        for c in self.contacts:
            if c.normal_gain and len(c.normal_gain) != n:
                raise ValidationError(f"contact {c.name!r} normal_gain", list(c.normal_gain),
                                      f"must have {n} entries (one per DOF)")
        for it in self.inputs:
            if len(it.b) != n:
                raise ValidationError(f"input {it.name!r} b", list(it.b), f"must have {n} entries (one per DOF)")
        m = len(self.contacts)
        for wl in self.wheels:
            for key, size in (("kx", n), ("cx", n), ("friction", m)):
                if len(getattr(wl, key)) != size:
                    raise ValidationError(f"wheel {wl.name!r} {key}", list(getattr(wl, key)),
                                          f"must have {size} entries")
        if self.inertial is not None:
            set_(self, "inertial", _vector("inertial", self.inertial, n))
        if not isinstance(self.name, str):
            raise ValidationError("name", self.name, "must be a string")
        if isinstance(self.primary_dof, bool) or not isinstance(self.primary_dof, int) or not 0 <= self.primary_dof < n:
            raise ValidationError("primary_dof", self.primary_dof, f"must be a DOF index in 0..{n - 1}")
        set_(self, "g", _pos("g", self.g))
        # definiteness of the assembled matrices
        ev_m = np.linalg.eigvalsh(self.M)
        if ev_m[0] <= 1e-12 * max(ev_m[-1], 1e-300):
            raise ValidationError("M", "(matrix)", "must be positive definite")
        ev_c = np.linalg.eigvalsh(self.damping)
        if ev_c[0] < -1e-10 * max(abs(ev_c[-1]), 1e-300):
            raise ValidationError("C", "(matrix)", "must be positive semi-definite (with the input dampers)")
        ev_k = np.linalg.eigvalsh(self.stiffness)
        if ev_k[0] <= 1e-10 * max(ev_k[-1], 1e-300):
            raise ValidationError("K", "(matrix)", "with the input springs must be positive definite: the "
                                  "structure must be held by its springs (no free rigid-body mode)")
        if self.reference_mass is None:
            if self.inertial is not None and any(self.inertial):
                r = np.asarray(self.inertial)
                ref = float(r @ self.M @ r)
            else:
                reach = np.zeros(n, bool)
                for it in self.inputs:
                    reach |= np.asarray(it.b) != 0.0
                reach = ~reach if not reach.any() else np.ones(n, bool)
                ref = float(self.M[np.ix_(reach, reach)].sum())
            set_(self, "reference_mass", ref)
        set_(self, "reference_mass", _pos("reference_mass", self.reference_mass))

    # ---------------------------------------------------------------- sizes
    @property
    def n_dofs(self) -> int:
        return len(self.dofs)

    @property
    def n_contacts(self) -> int:
        return len(self.contacts)

    @property
    def contact_names(self) -> tuple:
        return tuple(c.name for c in self.contacts)

    # ------------------------------------------------------------ assembled
    @functools.cached_property
    def stiffness(self) -> np.ndarray:
        """Assembled stiffness ``K + sum_i k_i b_i b_i^T`` (N/m)."""
        K = np.array(self.K)
        for it in self.inputs:
            b = np.asarray(it.b)
            K += it.k * np.outer(b, b)
        K.setflags(write=False)
        return K

    @functools.cached_property
    def damping(self) -> np.ndarray:
        """Assembled damping ``C + sum_i c_i b_i b_i^T`` (N s/m)."""
        C = np.array(self.C)
        for it in self.inputs:
            b = np.asarray(it.b)
            C += it.c * np.outer(b, b)
        C.setflags(write=False)
        return C

    @functools.cached_property
    def W(self) -> np.ndarray:
        """Contact directions as columns, shape (n, m)."""
        W = np.array([c.w for c in self.contacts], dtype=float).T
        W.setflags(write=False)
        return W

    @property
    def mu_s(self) -> np.ndarray:
        return np.array([c.mu_s for c in self.contacts])

    @property
    def mu_k(self) -> np.ndarray:
        return np.array([c.mu_k for c in self.contacts])

    @property
    def normal_force(self) -> np.ndarray:
        """``N_j`` (N)."""
        return np.array([c.N for c in self.contacts])

    @property
    def state_dependent_normal_force(self) -> bool:
        """Whether any contact's normal force varies with the state or the track
        (``n_j != 0`` or ``nu_j != 0``); the harmonic balances refuse such models."""
        return any(c.state_dependent_normal_force for c in self.contacts)

    @functools.cached_property
    def normal_gains(self) -> np.ndarray:
        """``[n_1 ... n_m]`` as columns, shape (n, m) (N/m; zeros for constant ``N``)."""
        G = np.zeros((self.n_dofs, self.n_contacts))
        for j, c in enumerate(self.contacts):
            if c.normal_gain:
                G[:, j] = c.normal_gain
        G.setflags(write=False)
        return G

    @property
    def normal_track_gains(self) -> np.ndarray:
        """``nu_j`` (N/m)."""
        return np.array([c.normal_track_gain for c in self.contacts])

    @property
    def static_friction(self) -> np.ndarray:
        """``mu_s_j N_j`` (N)."""
        return np.array([c.static_friction for c in self.contacts])

    @property
    def kinetic_friction(self) -> np.ndarray:
        """``mu_k_j N_j`` (N)."""
        return np.array([c.kinetic_friction for c in self.contacts])

    # ---------------------------------------------------------- excitation
    def forcing(self, track: Track) -> "Forcing":
        """The excitation of this structure by ``track`` (see :class:`Forcing`)."""
        if not isinstance(track, Track):
            raise ValidationError("track", track, "must be a hbfric.Track")
        return Forcing.of(self, track)

    def amplitude_ratio(self, amp_m: float, freq_hz: float) -> float:
        """``A = m_ref omega^2 eta0 / (mu_s N)`` of the first contact (the seed's ``A``)."""
        w = 2.0 * math.pi * _pos("freq_hz", freq_hz)
        return self.reference_mass * w * w * _nonneg("amp_m", amp_m) / self.contacts[0].static_friction

    def amplitude_for_ratio(self, A: float, freq_hz: float) -> float:
        """Track amplitude ``eta0`` (m) giving ratio ``A``."""
        w = 2.0 * math.pi * _pos("freq_hz", freq_hz)
        return _nonneg("A", A) * self.contacts[0].static_friction / (self.reference_mass * w * w)

    @functools.cached_property
    def lock_zone(self) -> float:
        """The first contact's lock zone (m): ``mu_s N`` times its static compliance
        ``w^T K^-1 w`` (the seed's ``mu_s N / k``), the length scale of its motion."""
        w = np.asarray(self.contacts[0].w)
        return float(self.contacts[0].static_friction * (w @ np.linalg.solve(self.stiffness, w)))

    @property
    def Q0(self) -> float:
        """Static load of the first wheel (N); NaN without wheels."""
        return self.wheels[0].static_load_N if self.wheels else math.nan

    @property
    def omega0(self) -> float:
        """Lowest undamped natural angular frequency with every contact free (rad/s)."""
        return float(2.0 * math.pi * self.natural_frequencies_hz[0])

    @property
    def f0(self) -> float:
        """Lowest undamped natural frequency with every contact free (Hz)."""
        return float(self.natural_frequencies_hz[0])

    @functools.cached_property
    def natural_frequencies_hz(self) -> np.ndarray:
        """Undamped natural frequencies (Hz) with every contact slipping freely
        (the eigenvalues of ``(K, M)``), ascending."""
        L = np.linalg.cholesky(self.M)
        Li = np.linalg.inv(L)
        lam = np.linalg.eigvalsh(Li @ self.stiffness @ Li.T)
        return np.sqrt(np.maximum(lam, 0.0)) / (2.0 * math.pi)

    # -------------------------------------------------------------- builders
    @classmethod
    def from_oscillator(cls, osc: Oscillator) -> "Structure":
        """The seed's one-mass model in the general form (inertial form, ``x = u``)::

            M u'' + c u' + k u = -M eta'' - f,   g = u,   dQ = m eta'' - k u - c u' - f.
        """
        return cls(
            dofs=("u",),
            M=[[osc.M]],
            K=[[osc.k]],
            C=[[osc.c]],
            contacts=(Contact("suspension", (1.0,), osc.mu_s, osc.mu_k, osc.N),),
            inertial=(1.0,),
            wheels=(WheelLoad("wheel", osc.m, osc.Q0, kx=(osc.k,), cx=(osc.c,), friction=(1.0,)),),
            name=osc.name,
            reference_mass=osc.M,
            g=osc.g,
        )

    def as_dict(self) -> dict:
        """The model as plain data (for result sidecars)."""
        return {
            "name": self.name,
            "dofs": list(self.dofs),
            "M": self.M.tolist(),
            "K": self.K.tolist(),
            "C": self.C.tolist(),
            "inertial": None if self.inertial is None else list(self.inertial),
            "contacts": [vars(c) | {"w": list(c.w)} for c in self.contacts],
            "inputs": [vars(i) | {"b": list(i.b)} for i in self.inputs],
            "wheels": [vars(w) | {"kx": list(w.kx), "cx": list(w.cx), "friction": list(w.friction)}
                       for w in self.wheels],
            "reference_mass": self.reference_mass,
            "primary_dof": self.primary_dof,
        }


def lenoir_normal_force(structure: Structure, contact: int, alpha_rad: float, spring_x, *,
                        static_load_N: float | None = None, spring_track: float = 0.0,
                        spring_delay_s: float = 0.0, dynamic: bool = True) -> Structure:
    """``structure`` with contact ``contact`` pressed by a Lenoir link of angle ``alpha``::

        N(t) = tan(alpha) (Q_s + F_spring(t)),   F_spring = k_x^T x + k_e eta(t - d)

    (``Q_s`` the static load the suspension carries, N; ``F_spring`` the dynamic force of
    the suspension spring, positive when it adds to the load: for the seed's ``u``, which
    :class:`WheelLoad` counts as an extension (``dQ = m eta'' - k u - ...``), that is
    ``F_spring = -k u``, i.e. ``spring_x = (-k,)``). With ``dynamic=False`` the
    dynamic part is left out and ``N = tan(alpha) Q_s`` is constant (the seed's
    ``N = M g tan(alpha)``).

    Parameters
    ----------
    contact : int
        Index of the contact.
    alpha_rad : float
        Link angle (rad), ``0 < alpha < pi/2``.
    spring_x : sequence of float (n,)
        ``k_x`` (N/m): the spring force's dependence on the DOFs.
    static_load_N : float, optional
        ``Q_s`` (N); default the value that keeps the contact's present ``N``,
        ``N / tan(alpha)``.
    spring_track, spring_delay_s : float, optional
        ``k_e`` (N/m) and ``d`` (s): a spring to the track.
    """
    import dataclasses

    if isinstance(contact, bool) or not isinstance(contact, int) or not 0 <= contact < structure.n_contacts:
        raise ValidationError("contact", contact, f"must be a contact index in 0..{structure.n_contacts - 1}")
    alpha = finite_real("alpha_rad", alpha_rad)
    if not 0.0 < alpha < 0.5 * math.pi:
        raise ValidationError("alpha_rad", alpha, "must be in (0, pi/2)")
    ta = math.tan(alpha)
    c = structure.contacts[contact]
    Qs = c.N / ta if static_load_N is None else _pos("static_load_N", static_load_N)
    kx = _vector("spring_x", spring_x, structure.n_dofs)
    ke = finite_real("spring_track", spring_track)
    new = dataclasses.replace(
        c, N=ta * Qs,
        normal_gain=tuple(ta * v for v in kx) if dynamic else (),
        normal_track_gain=ta * ke if dynamic else 0.0,
        normal_delay_s=_nonneg("spring_delay_s", spring_delay_s))
    contacts = list(structure.contacts)
    contacts[contact] = new
    return dataclasses.replace(structure, contacts=tuple(contacts))


@dataclass(frozen=True)
class Forcing:
    """The excitation of a :class:`Structure` by a :class:`~hbfric.model.Track`.

    Track component ``k``, ``a_k sin(w_k t + phi_k)``, is ``Re(E_k exp(i w_k t))`` with
    ``E_k = -i a_k exp(i phi_k)``; delayed by ``d`` it is ``E_k exp(-i w_k d)``. Then::

        p(t)   = Re sum_k P[k] exp(i w_k t),
        P[k]   = sum_i b_i (k_i + i w_k c_i) E_k exp(-i w_k d_i) + w_k^2 M r E_k
        s_j(t) = e_j eta(t - d_j) = Re sum_k S[k, j] exp(i w_k t)
        eta(t - d_wheel) = Re sum_k Y[k, l] exp(i w_k t)      (wheel l)

    Attributes
    ----------
    omegas : ndarray (K,)
        ``w_k`` (rad/s), one per track component (the track's order).
    P : ndarray complex (K, n)
    S : ndarray complex (K, m)
    Y : ndarray complex (K, n_wheels)
    E : ndarray complex (K,)
        The undelayed track, ``eta(t) = Re sum_k E_k exp(i w_k t)``.
    """

    omegas: np.ndarray
    P: np.ndarray
    S: np.ndarray
    Y: np.ndarray
    E: np.ndarray

    @classmethod
    def of(cls, structure: Structure, track: Track) -> "Forcing":
        comps = track.components
        n, m, nw = structure.n_dofs, structure.n_contacts, len(structure.wheels)
        K = len(comps)
        om = np.array([c.omega for c in comps], dtype=float)
        E = np.array([-1j * c.amp_m * np.exp(1j * c.phase_rad) for c in comps], dtype=complex)
        P = np.zeros((K, n), complex)
        S = np.zeros((K, m), complex)
        Y = np.zeros((K, nw), complex)
        r = None if structure.inertial is None else np.asarray(structure.inertial)
        for k in range(K):
            w, e = om[k], E[k]
            for it in structure.inputs:
                P[k] += np.asarray(it.b) * (it.k + 1j * w * it.c) * e * np.exp(-1j * w * it.delay_s)
            if r is not None:
                P[k] += w * w * (structure.M @ r) * e
            for j, c in enumerate(structure.contacts):
                S[k, j] = c.track_gain * e * np.exp(-1j * w * c.delay_s)
            for l, wl in enumerate(structure.wheels):
                Y[k, l] = e * np.exp(-1j * w * wl.delay_s)
        for a in (om, E, P, S, Y):
            a.setflags(write=False)
        return cls(om, P, S, Y, E)

    @staticmethod
    def signal(omegas: np.ndarray, amplitudes: np.ndarray, t, derivative: int = 0) -> np.ndarray:
        """``d^n/dt^n Re sum_k X_k exp(i w_k t)`` at times ``t``; ``amplitudes`` has the
        components on its first axis, the result has ``t``'s shape then the rest."""
        t = np.asarray(t, dtype=float)
        ph = np.exp(1j * np.multiply.outer(t, omegas)) * (1j * omegas) ** derivative
        return np.real(np.tensordot(ph, amplitudes, axes=(-1, 0)))
