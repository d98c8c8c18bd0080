"""The linear part of a structure in the frequency domain: receptances, and their
condensation onto the contact coordinates.

This module owns ``H(w) = (K - w^2 M + i w C)^{-1}`` (assembled matrices of
:class:`~hbfric.structure.system.Structure`) and the two products every N-DOF harmonic
balance needs at each harmonic frequency ``w = n omega``::

    G(w)     = W^T H(w) W              contact receptance (m/N), m x m
    g_lin(w) = W^T H(w) P - S          contact motion of the structure without friction (m)

so that ``g_n = g_lin(n omega) - G(n omega) f_n`` on the contact coordinates and
``x_n = H(n omega) (P_n - W f_n)`` reconstructs every DOF. For more than
:data:`MODAL_FROM_DOFS` DOFs they come from the complex modes of the first-order system
(one eigen-decomposition per structure, then ``O(n m^2)`` per frequency)::

    A = [[0, I], [-M^-1 K, -M^-1 C]] = V diag(lambda) V^-1,
    H(w) = X diag(1 / (i w - lambda)) Y,   X = [I 0] V,  Y = V^-1 [0; M^-1],

else (or when ``V`` is ill-conditioned, a nearly defective system) by a direct solve.
"""

from __future__ import annotations

import functools

import numpy as np

from .system import Structure

__all__ = ["Receptance", "MODAL_FROM_DOFS"]

#: DOF count from which the receptances are evaluated modally.
MODAL_FROM_DOFS = 12
#: Largest condition number of the eigenvector matrix accepted for the modal form.
MAX_MODAL_CONDITION = 1e8


class Receptance:
    """Receptances of one structure (built once, evaluated at any frequency)."""

    def __init__(self, structure: Structure):
        self.structure = structure
        self._M = np.asarray(structure.M)
        self._K = np.asarray(structure.stiffness)
        self._C = np.asarray(structure.damping)
        self._W = np.asarray(structure.W)
        n = structure.n_dofs
        self.modal = False
        if n >= MODAL_FROM_DOFS:
            Minv = np.linalg.inv(self._M)
            A = np.block([[np.zeros((n, n)), np.eye(n)], [-Minv @ self._K, -Minv @ self._C]])
            lam, V = np.linalg.eig(A)
            if np.linalg.cond(V) < MAX_MODAL_CONDITION:
                Vi = np.linalg.inv(V)
                self.modal = True
                self._lam = lam
                self._X = V[:n]
                self._Y = Vi[:, n:] @ Minv
                self._WX = self._W.T @ self._X
                self._YW = self._Y @ self._W

    def dynamic_stiffness(self, omega: float) -> np.ndarray:
        """``K - w^2 M + i w C`` (N/m) at ``omega`` (rad/s)."""
        return self._K - omega * omega * self._M + 1j * omega * self._C

    def solve(self, omega: float, load: np.ndarray) -> np.ndarray:
        """``H(omega) load``: complex DOF amplitudes (m) of a complex load (N); ``load``
        of shape (n,) or (n, k)."""
        load = np.asarray(load, dtype=complex)
        if self.modal:
            d = 1.0 / (1j * omega - self._lam)
            return self._X @ (d * (self._Y @ load).T).T
        return np.linalg.solve(self.dynamic_stiffness(omega), load)

    def contact(self, omega: float) -> np.ndarray:
        """``G(omega) = W^T H(omega) W`` (m/N), shape (m, m)."""
        if self.modal:
            d = 1.0 / (1j * omega - self._lam)
            return (self._WX * d) @ self._YW
        return self._W.T @ np.linalg.solve(self.dynamic_stiffness(omega), self._W.astype(complex))

    def contact_linear(self, omega: float, P: np.ndarray, S: np.ndarray) -> np.ndarray:
        """``g_lin = W^T H(omega) P - S`` (m): the contact motion without friction of a
        load ``P`` (N, shape (n,)) and contact inputs ``S`` (m, shape (m,))."""
        return self._W.T @ self.solve(omega, P) - np.asarray(S, dtype=complex)

    @functools.cached_property
    def static_contact(self) -> np.ndarray:
        """``G(0) = W^T K^-1 W`` (m/N)."""
        return self._W.T @ np.linalg.solve(self._K, self._W)
