"""The N-DOF DLFT as a problem ``R(z; track) = 0``: the public interface of continuation.

:class:`StructureDLFTBalance` states the balance of :mod:`.dlft` for one structure, one
set of options and the excitation orders of a base track: ``z`` the contact-major
harmonics of ``g_j / z_l_j`` (``m (2 H + 1)`` of them), ``R`` the balance of every
harmonic of every contact, with its exact Jacobian in ``z`` (casadi), the Newton solve
at a fixed track and the record of a point as a :class:`~hbfric.solution.PeriodicSolution`.
The linear part of each track (:class:`~.dlft.StructureSystem`: the receptances of its
``H`` harmonic frequencies) is built once per track and kept for the last few tracks,
the structure's receptance once per problem: a point costs the same whatever the
number of DOFs, up to the reconstruction of every DOF in :meth:`solution`.
"""

from __future__ import annotations

import time
from collections import OrderedDict

import numpy as np

from ...errors import ValidationError
from ...model import Track
from ...solution import PeriodicSolution, Status
from ...structure import Receptance, Structure
from .. import dlft as _dlft1
from ..dlft import DLFTOptions
from . import dlft as _nd

__all__ = ["StructureDLFTBalance"]

#: linear parts kept per balance (the points and trial points of a continuation step)
SYSTEM_CACHE = 8


class StructureDLFTBalance:
    """The DLFT balance of a structure, ``R(z; track) = 0`` (module docstring).

    Parameters
    ----------
    structure : Structure
    options : DLFTOptions
    base : Track
        Fixes the excitation orders (every track passed later must have the same).
    receptance : Receptance, optional
    """

    def __init__(self, structure: Structure, options: DLFTOptions, base: Track,
                 receptance: Receptance | None = None):
        self.options = _nd._check(structure, base, options)
        self.structure = structure
        self.receptance = receptance or Receptance(structure)
        self.orders = _nd._orders(base)
        if max(self.orders) > self.options.harmonics:
            raise ValidationError("harmonics", self.options.harmonics,
                                  f"must be >= the highest excitation order {max(self.orders)}")
        o = self.options
        self.funs, self.build_time_s = _nd._graph(o.harmonics, o.n_samples, structure.n_contacts, int(o.passes),
                                                     o.formulation == "velocity", bool(o.subsample))
        self._systems: OrderedDict = OrderedDict()

    @property
    def n_unknowns(self) -> int:
        return self.structure.n_contacts * (2 * self.options.harmonics + 1)

    def system(self, track: Track) -> _nd.StructureSystem:
        """The linear part under ``track`` (cached)."""
        key = tuple((c.amp_m, c.freq_hz, c.phase_rad) for c in track.components)
        sy = self._systems.get(key)
        if sy is None:
            if _nd._orders(track) != self.orders:
                raise ValidationError("track", track.as_list(), f"must have the excitation orders {self.orders}")
            sy = _nd.StructureSystem(self.structure, track, self.options.harmonics, self.receptance)
            self._systems[key] = sy
            while len(self._systems) > SYSTEM_CACHE:
                self._systems.popitem(last=False)
        return sy

    def _args(self, track):
        sy = self.system(track)
        return sy, sy.gamma_real(), sy.parameters(self.options.epsilon)

    def residual(self, z, track: Track) -> np.ndarray:
        """``R(z; track)``."""
        _, G, P = self._args(track)
        return np.asarray(self.funs[1](np.asarray(z, float), G, P), float).ravel()

    def residual_and_jacobian(self, z, track: Track):
        """``(R, dR/dz)``, the Jacobian exact (the derivative of the sampled law)."""
        _, G, P = self._args(track)
        r, J = self.funs[0](np.asarray(z, float), G, P)
        return np.asarray(r, float).ravel(), np.asarray(J, float)

    def holding_ratio(self, track: Track) -> float:
        """:meth:`StructureSystem.holding_ratio`: nothing slips while ``<= 1``."""
        return self.system(track).holding_ratio()

    def solve(self, z0, track: Track):
        """The solver of :func:`solve_structure_dlft` from ``z0`` at ``track`` (no ladder):
        ``(z, residual, converged, message, count)``."""
        _, G, P = self._args(track)
        z, res, count, ok, why = _nd._solve_retry(self.funs, np.asarray(z0, float), G, P, self.options.tol,
                                                 self.options.max_iter)
        return z, float(res), bool(ok), why, count

    def solution(self, z, track: Track, *, residual: float = 0.0, iterations: int = 0, converged: bool = True,
                 message: str = "converged", solve_time_s: float = 0.0, stability: bool = True) -> PeriodicSolution:
        """The :class:`PeriodicSolution` of ``z`` under ``track`` (every DOF, contact and
        wheel; status INCONSISTENT when the correction is not periodic), with the Floquet
        multipliers of :func:`~.dlft.floquet_of_structure_dlft` when ``stability``."""
        t0 = time.perf_counter()
        sy, G, P = self._args(track)
        z = np.asarray(z, float)
        lam, alt, frac, stw, mism = [np.asarray(v, dtype=float) for v in self.funs[2](z, G, P)]
        periodic = float(mism.ravel()[0]) <= 1e-9 * max(1.0, float(np.max(np.abs(z))))
        status = Status.CONVERGED if converged else Status.NOT_CONVERGED
        count = _dlft1._Count(int(iterations), int(iterations))
        sol = _nd._finish(sy, self.options, z, lam, alt, frac, stw, residual, count, status, periodic, message,
                          solve_time_s or time.perf_counter() - t0, 0.0)
        return _nd._with_floquet(sol) if stability else sol
