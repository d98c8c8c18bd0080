"""The energy balance of a simulated multi-DOF motion.

Dotting the equation of motion ``M x'' + C x' + K x = p(t) - W f`` with ``x'`` and
using ``w_j^T x' = g_j' + s_j'`` (``s_j`` the contact's track input)::

    d/dt (1/2 x'^T M x' + 1/2 x^T K x)
        = [x'^T p - sum_j s_j' f_j]  -  sum_j g_j' f_j  -  x'^T C x'
        =   input power of the track  -  friction loss  -  viscous loss

with the assembled ``K`` and ``C`` (the input springs and dampers included, so their
track terms are in ``p``). Over ``[t0, t1]``::

    Delta E = W_in - D_friction - D_damping

``D_friction`` is ``sum_j int g_j' f_j dt >= 0`` (``f_j = mu_k N sign(g_j')`` in slip, and
``g_j' = 0`` in stick); ``sum_j s_j' f_j`` is the work the contact force does on a
moving track (a stuck contact on the track transmits power without loss).

``Delta E`` comes from the exact states at the ends; the three integrals from a
composite Gauss-Legendre rule on each segment's closed form (the integrands are smooth
inside a segment; the friction force jumps only at segment ends): ``nodes`` nodes per
sub-interval of at most ``1/8`` of the shortest period ``2 pi / w_max`` of the segment's
mode and of the track (the integrands are products, so they hold frequencies up to
``2 w_max``). The accuracy is measured in the tests (halving the sub-intervals changes
the integrals by less than ``1e-13`` of the input work).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ...errors import ValidationError
from .switching import StructureTrajectory

__all__ = ["EnergyBalance", "energy_balance"]


@dataclass(frozen=True)
class EnergyBalance:
    """Energies of a motion over ``[t0, t1]`` (J), module docstring.

    Attributes
    ----------
    t0, t1 : float
    input_work : float
        ``W_in = int (x'^T p - sum_j s_j' f_j) dt``.
    friction_loss : ndarray (m,)
        ``int g_j' f_j dt`` per contact.
    damping_loss : float
        ``int x'^T C x' dt``.
    delta_energy : float
        ``E(t1) - E(t0)``, ``E = 1/2 x'^T M x' + 1/2 x^T K x``.
    """

    t0: float
    t1: float
    input_work: float
    friction_loss: np.ndarray
    damping_loss: float
    delta_energy: float

    @property
    def residual(self) -> float:
        """``Delta E - (W_in - D_friction - D_damping)`` (J): zero up to rounding."""
        return self.delta_energy - (self.input_work - float(np.sum(self.friction_loss)) - self.damping_loss)


def _energy(structure, x, v) -> float:
    return 0.5 * float(v @ structure.M @ v) + 0.5 * float(x @ structure.stiffness @ x)


def energy_balance(traj: StructureTrajectory, t0: float | None = None, t1: float | None = None,
                   nodes: int = 16, subintervals_per_period: int = 8) -> EnergyBalance:
    """The energy balance of ``traj`` over ``[t0, t1]`` (default: its whole span).

    Parameters
    ----------
    nodes : int
        Gauss-Legendre nodes per sub-interval, >= 2.
    subintervals_per_period : int
        Sub-intervals per shortest period ``2 pi / w_max``, >= 1.
    """
    if not isinstance(traj, StructureTrajectory):
        raise ValidationError("traj", traj, "must be a StructureTrajectory")
    for name, val in (("nodes", nodes), ("subintervals_per_period", subintervals_per_period)):
        if isinstance(val, bool) or int(val) != val or val < (2 if name == "nodes" else 1):
            raise ValidationError(name, val, f"must be an integer >= {2 if name == 'nodes' else 1}")
    a = traj.t0 if t0 is None else float(t0)
    b = traj.t_end if t1 is None else float(t1)
    if not traj.t0 <= a <= b <= traj.t_end:
        raise ValidationError("t0, t1", (a, b), f"must satisfy {traj.t0} <= t0 <= t1 <= {traj.t_end} (s)")
    st, fo = traj.structure, traj.forcing
    C = np.asarray(st.damping)
    om = np.asarray(fo.omegas)
    xg, wg = np.polynomial.legendre.leggauss(int(nodes))
    w_in = 0.0
    d_c = 0.0
    d_f = np.zeros(st.n_contacts)
    for seg in traj.segments:
        lo, hi = max(seg.t0, a), min(seg.t1, b)
        if not hi > lo:
            continue
        w = max([seg.flow.system.w_max] + [float(x) for x in om])
        n_sub = max(1, int(math.ceil((hi - lo) * w / (2.0 * math.pi) * subintervals_per_period)))
        edges = np.linspace(lo, hi, n_sub + 1)
        half = 0.5 * np.diff(edges)
        t = (0.5 * (edges[:-1] + edges[1:]))[:, None] + half[:, None] * xg[None, :]
        wt = (half[:, None] * wg[None, :]).ravel()
        t = t.ravel()
        fl = seg.flow
        _, v = fl.state(t)
        gd = fl.contact_velocity(t)
        f = fl.contact_force(t)
        if om.size:
            e = np.exp(1j * np.multiply.outer(t, om))
            p = (e @ fo.P).real
            sd = ((e * (1j * om)) @ fo.S).real
        else:
            p = np.zeros_like(v)
            sd = np.zeros_like(gd)
        w_in += float(wt @ (np.einsum("ij,ij->i", v, p) - np.einsum("ij,ij->i", sd, f)))
        d_c += float(wt @ np.einsum("ij,jk,ik->i", v, C, v))
        d_f += wt @ (gd * f)
    ea = traj.evaluate(np.array([a, b]))
    dE = _energy(st, ea["x"][1], ea["v"][1]) - _energy(st, ea["x"][0], ea["v"][0])
    return EnergyBalance(a, b, w_in, d_f, d_c, dE)
