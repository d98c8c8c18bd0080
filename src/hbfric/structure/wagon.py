"""The whole empty four-axle wagon on two Y25 bogies, vertical plane: ``y25-wagon``.

Six DOFs, absolute vertical coordinates from the static equilibrium (m, rad; ``z`` up,
pitch ``theta`` nose up, ``xi`` the longitudinal coordinate, forward positive, from
the carbody centre)::

    x = (z_c, theta_c, z_1, theta_1, z_2, theta_2)      carbody, bogie frame 1 (leading), 2

Geometry: bogie centres at ``xi = +a`` (bogie 1) and ``-a``; the axles of a bogie at
``+-b`` from its centre, so axle ``i`` is at ``xi_i = (a + b, a - b, -a + b, -a - b)``,
a distance ``x_i = (a + b) - xi_i = (0, 2b, 2a, 2a + 2b)`` behind the leading axle.
Running at speed ``V`` over the track ``eta`` seen by the leading axle, axle ``i`` sees
``eta(t - x_i / V)``.

Elements (defaults: the issue's empty Y25 wagon):

==================  ===============================================  ==================
carbody             mass ``Mc``, pitch inertia ``Jc``                15000 kg, 3.5e5 kg m^2
bogie frames        mass ``Mf``, pitch inertia ``Jf`` (each)         1600 kg, 1200 kg m^2
geometry            bogie centre distance ``2a``, wheelbase ``2b``   9.0 m, 1.8 m
centre pivot        spring ``kp`` and damper ``cp`` per bogie        2.0e7 N/m, 1e4 N s/m
                    between ``z_c +- a theta_c`` and ``z_j``
Lenoir suspension   per axle ``units`` dampers in parallel, each     2 x 830e3 N/m,
                    ``k`` and friction ``mu N`` (``N`` constant)     2 x mu x 9126 N,
                    between the frame at the axle and the wheelset   mu_s 0.204, mu_k 0.17
wheelsets           mass ``m`` (each), follow the track              1300 kg
==================  ===============================================  ==================

So per axle ``i`` on bogie ``j`` at ``beta_i = +-b``: the deflection of the suspension
(positive extended) is ``g_i = z_j + beta_i theta_j - eta(t - x_i / V)``; a spring
``units k`` and a friction contact with ``N_i = units N``, ``mu_s``, ``mu_k`` act on
it (:class:`~hbfric.structure.system.TrackInput` and
:class:`~hbfric.structure.system.Contact` with ``track_gain = 1``, both delayed
``x_i / V``). The wheel load of axle ``i``
(:class:`~hbfric.structure.system.WheelLoad`) is
``dQ_i = m eta''(t - x_i/V) - units k g_i - f_i`` (wheelset inertia minus the suspension
force it carries), and ``Q0_i`` the static load: the wheelset's weight plus the static
spring force of the suspension, from :meth:`Y25Wagon.static_state` (equilibrium
under gravity with every friction force zero: the Lenoir friction can hold
any deflection within its lock zone ``+- mu_s N / k`` of that state, which the model's
coordinates take as their origin). With the symmetric defaults
``Q0_i = (Mc/4 + Mf/2 + m) g``. Assumptions: rigid bodies, small angles, the normal
force of each Lenoir damper constant at its static value, no viscous damping in the
suspension, the wheels always on the rail (``dQ / Q0 < 1``).

Relation to the 1/8 model (``y25-empty``). With all four axles in phase (the same
input at every axle, e.g. a sinusoid of wavelength ``2b / j`` dividing ``2b`` and
``2a``) and equal friction forces, the pitch DOFs are not excited (the structure is
symmetric front/rear and about each bogie centre) and every axle carries the same
motion: the wagon is then exactly four copies, side by side, of the two-mass model
``y25-2dof`` with the per-axle shares ``Mc/4``, ``Mf/2``, ``kp/2``, ``cp/2``,
``units k``, ``units N`` (a copy of it per wheel with ``Mc/8``, ``Mf/4``, ``kp/4``,
``cp/4``, ``k``, ``N``). With stiff pivots (``kp -> oo``) that tends to the seed's
one-mass model with ``M = Mc/8 + Mf/4`` per wheel: 2275 kg with the issue's masses, not
the seed's 2325 kg (8 x 2325 = 18600 kg against Mc + 2 Mf = 18200 kg), so ``f0`` is
``sqrt(2325/2275) = 1.011`` times the seed's; ``Q0`` per wheel ``(M + m/2) g`` with
``m/2 = 650 kg``, the seed's wheel mass. The tests check this limit for the linear part
(receptances, contact motion, wheel loads) and for single phases of the friction
(all dampers stuck, all slipping the same way); at the real ``kp`` the per-axle pivot mode
(``Mc/4`` on ``kp/2``, 8.2 Hz with a locked suspension) sits in the frequency range of
the seed's study, where the 1/8 model does not apply.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

import numpy as np

from ..errors import ValidationError
from ..model import G_STANDARD, finite_real
from .system import Contact, Structure, TrackInput, WheelLoad

__all__ = ["Y25Wagon", "WagonStatics", "y25_wagon", "natural_frequencies_hz", "DOFS", "DEFAULT_SPEED_KMH"]

#: DOF names of ``y25-wagon`` (bounce in m, pitch in rad).
DOFS = ("carbody", "carbody_pitch", "frame1", "frame1_pitch", "frame2", "frame2_pitch")
#: The speed of the registered preset ``y25-wagon`` (km/h).
DEFAULT_SPEED_KMH = 80.0


@dataclass(frozen=True)
class WagonStatics:
    """The static equilibrium of the springs under gravity (friction forces zero).

    Attributes
    ----------
    displacement : ndarray (6,)
        ``x`` at equilibrium from the unloaded springs (m, rad), in :data:`DOFS` order.
    pivot_compression_m : ndarray (2,)
        Static compression of the centre pivots of bogies 1, 2 (m).
    suspension_compression_m : ndarray (4,)
        Static compression of the suspension of axles 1..4 (m).
    wheel_loads_N : ndarray (4,)
        ``Q0_i``: wheelset weight plus the static suspension force (N).
    """

    displacement: np.ndarray
    pivot_compression_m: np.ndarray
    suspension_compression_m: np.ndarray
    wheel_loads_N: np.ndarray


@dataclass(frozen=True)
class Y25Wagon:
    """The parameters of the four-axle wagon (module docstring; SI units), validated.

    ``a``, ``b``: half the bogie centre distance and half the wheelbase (m); ``k``, ``N``:
    stiffness (N/m) and normal force (N) of one Lenoir damper, ``units`` of them per axle.
    """

    Mc: float = 15000.0
    Jc: float = 3.5e5
    Mf: float = 1600.0
    Jf: float = 1200.0
    a: float = 4.5
    b: float = 0.9
    kp: float = 2.0e7
    cp: float = 1.0e4
    k: float = 830e3
    mu_s: float = 0.204
    mu_k: float = 0.17
    N: float = 9126.0
    units: int = 2
    m_wheelset: float = 1300.0
    g: float = G_STANDARD

    def __post_init__(self):
        for f in fields(self):
            if f.name == "units":
                continue
            x = finite_real(f.name, getattr(self, f.name))
            if x < 0.0 or (x == 0.0 and f.name != "cp"):
                raise ValidationError(f.name, x, "must be > 0" if f.name != "cp" else "must be >= 0")
            object.__setattr__(self, f.name, x)
        u = self.units
        if isinstance(u, bool) or not isinstance(u, int) or u < 1:
            raise ValidationError("units", u, "must be a positive integer (Lenoir dampers per axle)")
        if self.b >= self.a:
            raise ValidationError("b", self.b, f"must be < a = {self.a!r} (the bogies must not overlap)")
        if self.mu_s < self.mu_k:
            raise ValidationError("mu_s", self.mu_s, f"must be >= mu_k = {self.mu_k!r}")

    # -- geometry ---------------------------------------------------------------------
    @property
    def axle_positions_m(self) -> tuple:
        """``x_i``: distance of axle ``i`` behind the leading axle (m), ``(0, 2b, 2a, 2a + 2b)``."""
        a, b = self.a, self.b
        return (0.0, 2.0 * b, 2.0 * a, 2.0 * a + 2.0 * b)

    def axle_delays_s(self, speed_m_s: float) -> tuple:
        """``x_i / V`` (s)."""
        V = finite_real("speed_m_s", speed_m_s)
        if V <= 0.0:
            raise ValidationError("speed_m_s", V, "must be > 0")
        return tuple(x / V for x in self.axle_positions_m)

    def _suspension_vectors(self) -> list:
        """``w_i``: ``g_i = w_i^T x - eta_i`` (frame bounce + beta_i x frame pitch)."""
        b = self.b
        out = []
        for frame, beta in ((2, b), (2, -b), (4, b), (4, -b)):
            w = np.zeros(6)
            w[frame], w[frame + 1] = 1.0, beta
            out.append(w)
        return out

    def _pivot_vectors(self) -> list:
        """``u_j``: ``u_j^T x`` = frame centre minus the carbody above it, the compression
        of pivot ``j``."""
        a = self.a
        out = []
        for frame, xi in ((2, a), (4, -a)):
            u = np.zeros(6)
            u[0], u[1], u[frame] = -1.0, -xi, 1.0
            out.append(u)
        return out

    @property
    def mass_matrix(self) -> np.ndarray:
        """``diag(Mc, Jc, Mf, Jf, Mf, Jf)`` (kg, kg m^2)."""
        return np.diag([self.Mc, self.Jc, self.Mf, self.Jf, self.Mf, self.Jf])

    @property
    def suspension_stiffness(self) -> float:
        """``units k`` (N/m), per axle."""
        return self.units * self.k

    @property
    def normal_force(self) -> float:
        """``units N`` (N), per axle: the friction force of an axle is ``mu N_axle``."""
        return self.units * self.N

    @property
    def axle_mass_share(self) -> float:
        """``Mc/4 + Mf/2`` (kg): the suspended mass per axle (the reference mass of ``A``)."""
        return self.Mc / 4.0 + self.Mf / 2.0

    # -- statics ----------------------------------------------------------------------
    def static_state(self) -> WagonStatics:
        """The static equilibrium under gravity, every friction force zero.

        The structure is statically determinate, so the forces come from equilibrium
        alone (exact, whatever the stiffnesses): the carbody's weight on its pivots at
        ``+-a`` (``P_j = Mc g / 2``), each frame's load ``P_j + Mf g`` at its centre on
        its axles at ``+-b`` (half each); then the compressions are the forces over the
        stiffnesses, the frame's bounce and pitch follow from its two axle compressions
        and the carbody's from the two pivot points, and ``Q0_i = m g + R_i`` (``R_i``
        the static suspension force of axle ``i``).
        """
        g, a, b = self.g, self.a, self.b
        pivot_force = np.array([0.5, 0.5]) * self.Mc * g
        axle_force = np.repeat(0.5 * (pivot_force + self.Mf * g), 2)  # axles 1, 2 on frame 1; 3, 4 on 2
        susp = axle_force / self.suspension_stiffness
        pivot = pivot_force / self.kp
        x = np.zeros(6)
        for j, frame in enumerate((2, 4)):
            front, rear = susp[2 * j], susp[2 * j + 1]
            x[frame] = -0.5 * (front + rear)
            x[frame + 1] = -(front - rear) / (2.0 * b)
        top = [x[2] - pivot[0], x[4] - pivot[1]]  # carbody at xi = +a and -a
        x[0], x[1] = 0.5 * (top[0] + top[1]), (top[0] - top[1]) / (2.0 * a)
        Q0 = self.m_wheelset * g + axle_force
        for arr in (x, pivot, susp, Q0):
            arr.setflags(write=False)
        return WagonStatics(x, pivot, susp, Q0)

    # -- the structure -----------------------------------------------------------------
    def structure(self, speed_m_s: float, *, name: str = "y25-wagon") -> Structure:
        """The wagon at speed ``speed_m_s`` (m/s) as a :class:`Structure` (the speed sets
        the axle delays ``x_i / V``)."""
        delays = self.axle_delays_s(speed_m_s)
        ks, Na = self.suspension_stiffness, self.normal_force
        K = np.zeros((6, 6))
        C = np.zeros((6, 6))
        for u in self._pivot_vectors():
            K += self.kp * np.outer(u, u)
            C += self.cp * np.outer(u, u)
        Q0 = self.static_state().wheel_loads_N
        contacts, inputs, wheels = [], [], []
        for i, (w, d) in enumerate(zip(self._suspension_vectors(), delays)):
            w = tuple(float(v) for v in w)
            contacts.append(Contact(f"lenoir{i + 1}", w, self.mu_s, self.mu_k, Na, track_gain=1.0, delay_s=d))
            inputs.append(TrackInput(f"axle{i + 1}", w, ks, 0.0, delay_s=d))
            unit = tuple(1.0 if j == i else 0.0 for j in range(4))
            wheels.append(WheelLoad(f"axle{i + 1}", self.m_wheelset, float(Q0[i]), kx=tuple(ks * v for v in w),
                                    cx=(0.0,) * 6, friction=unit, k_track=ks, delay_s=d))
        return Structure(
            dofs=DOFS, M=self.mass_matrix, K=K, C=C, contacts=tuple(contacts), inputs=tuple(inputs),
            wheels=tuple(wheels), name=name, reference_mass=self.axle_mass_share, primary_dof=0, g=self.g,
        )


def y25_wagon(speed_m_s: float, **parameters) -> Structure:
    """The four-axle wagon ``y25-wagon`` at speed ``speed_m_s`` (m/s); keyword arguments
    change a parameter of :class:`Y25Wagon` (module docstring)."""
    known = {f.name for f in fields(Y25Wagon)}
    for key in parameters:
        if key not in known:
            raise ValidationError(key, parameters[key], f"is not a wagon parameter; known: {', '.join(sorted(known))}")
    return Y25Wagon(**parameters).structure(speed_m_s)


def natural_frequencies_hz(structure: Structure, stuck=None) -> np.ndarray:
    """Undamped natural frequencies (Hz, ascending) of a structure with the contacts
    ``stuck`` held (``g_j`` fixed: ``w_j^T x = 0`` with the track at rest) and the others
    slipping freely (their friction force constant, so no stiffness): the eigenvalues of
    ``(T^T K T, T^T M T)``, ``T`` an orthonormal basis of the null space of the stuck
    contacts' ``w_j^T``. ``stuck``: a sequence of bools, one per contact (default: all
    free).
    """
    m = structure.n_contacts
    mask = np.zeros(m, bool) if stuck is None else np.asarray(stuck, dtype=bool).reshape(-1)
    if mask.size != m:
        raise ValidationError("stuck", list(mask), f"must have {m} entries (one per contact)")
    M, K = np.asarray(structure.M), np.asarray(structure.stiffness)
    n = structure.n_dofs
    T = np.eye(n)
    if mask.any():
        Wst = np.asarray(structure.W)[:, mask]
        _, sv, Vt = np.linalg.svd(Wst.T)
        rank = int(np.sum(sv > 1e-12 * sv[0]))
        T = Vt[rank:].T
    if T.shape[1] == 0:
        return np.zeros(0)
    Mr, Kr = T.T @ M @ T, T.T @ K @ T
    Li = np.linalg.inv(np.linalg.cholesky(Mr))
    lam = np.linalg.eigvalsh(Li @ Kr @ Li.T)
    return np.sqrt(np.maximum(lam, 0.0)) / (2.0 * math.pi)
