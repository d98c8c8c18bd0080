"""Math namespaces for the generated closed forms: numpy arrays or casadi symbols.

The functions in ``hbfric._generated`` do all their mathematics through a namespace
``xp`` passed as their last argument (``xp.sin``, ``xp.sqrt``, ``xp.pi``, ...), so the
same printed expression evaluates numpy arrays or builds casadi ``SX``/``MX``
expressions. Every public kernel in ``hbfric.kernels`` takes ``xp=None``: ``None``
(see :func:`select`) picks :data:`CASADI` when any argument is a casadi
``SX``/``MX``/``DM`` (or a list/tuple holding one) and :data:`NUMPY` otherwise;
``"numpy"``/``"casadi"`` or a :class:`Namespace` force one.

Harmonic orders ``n`` and excitation orders ``p`` are always plain numbers (they fix
the structure of the expression, never an unknown): :func:`orders` validates them and
``xp.num`` turns numeric arrays into the namespace's array type (a numpy array, or a
casadi ``DM`` column), so that an expression vectorised over ``n`` is a numpy array of
the shape of ``n`` or a casadi column of ``len(n)`` rows. ``xp.over(n, x)`` is the
same for a sum over ``n`` at points ``x``: a numpy array with a new leading axis that
broadcasts against ``x`` (reduced by ``xp.total``), or a casadi column.
"""

from __future__ import annotations

import numpy as _np

from ..errors import ValidationError


class Namespace:
    """The handful of operations the generated code uses."""

    def __init__(self, name, **ops):
        self.name = name
        self.__dict__.update(ops)

    def __repr__(self):
        return f"<hbfric math namespace {self.name}>"


#: the elementary functions the printer maps to ``xp.<name>``, the same name in numpy and casadi
_ELEMENTARY = ("sin", "cos", "tan", "exp", "expm1", "sqrt", "floor")

NUMPY = Namespace(
    "numpy",
    **{f: getattr(_np, f) for f in _ELEMENTARY},
    atan2=_np.arctan2,
    sinc=lambda x: _np.sinc(_np.asarray(x) / _np.pi),
    pi=_np.pi,
    num=lambda a: _np.asarray(a, dtype=float),
    over=lambda a, *like: _np.asarray(a, dtype=float).reshape((-1,) + (1,) * max([_np.ndim(x) for x in like] + [0])),
    total=lambda x: _np.sum(x, axis=0),
)


def _casadi_namespace():
    import casadi as ca

    def num(a):
        a = _np.asarray(a, dtype=float)
        return ca.DM(a.reshape(-1, 1)) if a.ndim else ca.DM(float(a))

    def sinc(x):
        small = ca.fabs(x) < 1e-4
        x2 = x * x
        return ca.if_else(small, 1 - x2 / 6 + x2 * x2 / 120, ca.sin(x) / ca.if_else(small, 1, x))

    return Namespace(
        "casadi",
        **{f: getattr(ca, f) for f in _ELEMENTARY},
        atan2=ca.atan2,
        sinc=sinc,
        pi=_np.pi,
        num=num,
        over=lambda a, *like: num(_np.asarray(a, dtype=float).ravel()),
        total=ca.sum1,
    )


_CASADI = None


def casadi_namespace() -> Namespace:
    """The casadi namespace (casadi is imported on first use)."""
    global _CASADI
    if _CASADI is None:
        _CASADI = _casadi_namespace()
    return _CASADI


def __getattr__(name):
    if name == "CASADI":
        return casadi_namespace()
    raise AttributeError(name)


def _is_casadi(x) -> bool:
    if isinstance(x, (list, tuple)):
        return any(_is_casadi(y) for y in x)
    return type(x).__module__.startswith("casadi")


def select(xp, *args) -> Namespace:
    """The namespace to use: ``xp`` if given, else casadi if any argument is casadi."""
    if xp is None:
        return casadi_namespace() if any(_is_casadi(a) for a in args) else NUMPY
    if isinstance(xp, Namespace):
        return xp
    name = getattr(xp, "__name__", xp)
    if name == "numpy":
        return NUMPY
    if name == "casadi":
        return casadi_namespace()
    raise ValidationError("xp", xp, "must be None, 'numpy', 'casadi' or a Namespace")


def orders(n, name="n", minimum=1):
    """Validated harmonic orders: a float array of integers >= ``minimum``."""
    a = _np.asarray(n, dtype=float)
    if a.size and (not _np.all(_np.isfinite(a)) or _np.any(a != _np.round(a)) or _np.any(a < minimum)):
        raise ValidationError(name, n, f"must be integers >= {minimum}")
    return a


def order(p, name="p", minimum=1) -> float:
    """One validated order (a Python float holding an integer >= ``minimum``)."""
    a = orders(p, name, minimum)
    if a.ndim:
        raise ValidationError(name, p, "must be a single integer")
    return float(a)
