"""Closed-form kernels of hbfric: the friction force's Fourier coefficients, the tails
above H, the describing functions.

Every closed form is derived with sympy in ``derivations/`` and printed into
``hbfric._generated`` (generated code only, never edited by hand); the modules here are
the hand-written, documented API over it: argument validation, the choice of the math
namespace (numpy arrays or casadi symbols, :mod:`~hbfric.kernels.namespace`), and the
assembly of the generated pieces.

- :mod:`~hbfric.kernels.fourier` -- Fourier coefficients of the piecewise friction force
  and their exact derivatives (derivations/fourier.md)
- :mod:`~hbfric.kernels.tails` -- response of the linear part to the harmonics above H,
  the exact periodic response to a piecewise force (derivations/tails.md)
- :mod:`~hbfric.kernels.describing` -- first-harmonic describing functions, pure slip and
  stick-slip (derivations/describing_functions.md)
- :mod:`~hbfric.kernels.namespace` -- the numpy and casadi math namespaces
"""

from . import describing, fourier, namespace, tails  # noqa: F401

__all__ = ["fourier", "tails", "describing", "namespace"]
