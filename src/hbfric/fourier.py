"""The one Fourier convention of hbfric, and converters from the others.

Every harmonic array in a result (``u_harmonics``, ``F_harmonics``, ...) and every
Fourier coefficient exchanged between modules follows this convention. A real periodic
signal of base angular frequency ``omega`` (rad/s) and absolute time ``t`` (s, the
track's time origin) is stored as the complex one-sided coefficients ``X_0..X_H``::

    x(t) = Re sum_{n=0}^{H} X_n e^{i n omega t},
    X_0 = (1/T) int_T x dt,     X_n = (2/T) int_T x(t) e^{-i n omega t} dt   (n >= 1),

so ``|X_n|`` is the amplitude of harmonic ``n`` and its phase is ``arg X_n``:
harmonic ``n`` is ``|X_n| cos(n omega t + arg X_n)``. For a period-``k`` orbit the base
frequency is ``omega / k`` and the excitation frequency is harmonic ``k``.

Other layouts met in the field (and inside solvers) convert here, never ad hoc:

- real layout ``[X_0, a_1, b_1, a_2, b_2, ...]`` with ``x = X_0 + sum a_n cos + b_n sin``
  (:func:`to_real`, :func:`from_real`): ``a_n = Re X_n``, ``b_n = -Im X_n``;
- cosine/sine coefficients ``x = c_0 + sum c_n cos + s_n sin`` (:func:`from_cos_sin`);
- amplitude and phase lag ``x = a cos(n omega t - phi)`` (:func:`from_amplitude_lag`):
  ``X_n = a e^{-i phi}``.
"""

from __future__ import annotations

import numpy as np

__all__ = [
    "amplitude_phase",
    "evaluate",
    "from_amplitude_lag",
    "from_cos_sin",
    "from_real",
    "to_real",
]


def to_real(X) -> np.ndarray:
    """``[X_0, a_1, b_1, ..., a_H, b_H]`` (real layout) from ``X_0..X_H``.

    ``a_n = Re X_n``, ``b_n = -Im X_n``; ``X_0`` must be real (its imaginary part is
    dropped).
    """
    X = np.asarray(X, dtype=complex)
    out = np.empty(2 * len(X) - 1)
    out[0] = X[0].real
    out[1::2] = X[1:].real
    out[2::2] = -X[1:].imag
    return out


def from_real(v) -> np.ndarray:
    """``X_0..X_H`` from the real layout ``[X_0, a_1, b_1, ...]`` (inverse of :func:`to_real`)."""
    v = np.asarray(v, dtype=float)
    if v.ndim != 1 or len(v) % 2 != 1:
        raise ValueError("the real layout has odd length 2 H + 1")
    X = np.empty((len(v) + 1) // 2, dtype=complex)
    X[0] = v[0]
    X[1:] = v[1::2] - 1j * v[2::2]
    return X


def from_cos_sin(c0: float, c, s) -> np.ndarray:
    """``X_0..X_H`` of ``x = c_0 + sum_{n>=1} (c_n cos n omega t + s_n sin n omega t)``."""
    c = np.asarray(c, dtype=float)
    s = np.asarray(s, dtype=float)
    return np.concatenate(([complex(c0)], c - 1j * s))


def from_amplitude_lag(a, phi) -> np.ndarray:
    """``X_n = a e^{-i phi}`` of ``a cos(n omega t - phi)`` (phase lag ``phi`` in rad)."""
    return np.asarray(a, dtype=float) * np.exp(-1j * np.asarray(phi, dtype=float))


def amplitude_phase(X):
    """Amplitude ``|X_n|`` and phase ``arg X_n`` (rad): harmonic ``n`` is
    ``|X_n| cos(n omega t + arg X_n)``."""
    X = np.asarray(X)
    return np.abs(X), np.angle(X)


def evaluate(X, omega: float, t, derivative: int = 0) -> np.ndarray:
    """``d^m/dt^m Re sum_n X_n e^{i n omega t}`` at times ``t`` (s), ``m = derivative``."""
    X = np.asarray(X, dtype=complex)
    n = np.arange(len(X))
    w = (1j * n * omega) ** derivative
    t = np.asarray(t, dtype=float)
    return (np.exp(1j * np.multiply.outer(t, n * omega)) @ (w * X)).real
