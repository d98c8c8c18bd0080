"""Options of a continuation: the path-following controls, with the options of the
harmonic balance nested (:class:`hbfric.harmonic_balance.HBOptions`), not copied."""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields, replace

from ..errors import ValidationError
from ..harmonic_balance import HBOptions
from ..validation import check_fields
from .algorithm import StepControl

__all__ = ["ContinuationOptions", "DEFAULT_HB"]

#: the balance of a branch point: H = 25 with the tail, corrector tolerance 1e-11 (the
#: max-norm of the non-dimensional residual; 1e-12 is at the rounding floor in stick-slip
#: near resonance, where the floor is scaled by ``rounding_scale``)
DEFAULT_HB = HBOptions(harmonics=25, tail=True, tol=1e-11)

#: the fields of :class:`HBOptions` a study file or the CLI sets through the flat keys
_HB_FLAT = ("harmonics", "tail", "tol", "jit")


@dataclass(frozen=True)
class ContinuationOptions:
    """Options of the continuation.

    Parameters
    ----------
    hb : HBOptions
        The harmonic balance solved at every point (``harmonics``, ``tail``, ``jit``;
        ``tol`` is also the corrector tolerance: max-norm of the non-dimensional
        residual). ``period_multiple`` is set by the continuation (1 on a primary
        branch, ``2k`` on a period-doubled one).
    step_init, step_min, step_max : float
        Arclength steps in the scaled unknowns (``lambda`` scaled by its range).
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
    switch_branches : bool
        At a located symmetry-breaking point of a symmetric orbit, also follow the
        asymmetric branch that bifurcates there, and at a located period doubling the
        period-2 branch born there (sub-branches of the result); default on.
    locate_tol : float
        Relative tolerance on the parameter of a located loss or gain of stability.

    The flat keys of a study file's ``[options]`` table (and the CLI's ``--harmonics``,
    ``--no-tail``) map onto these with :meth:`from_flat`; :meth:`flat` is the inverse.
    """

    hb: HBOptions = field(default=DEFAULT_HB)
    step_init: float = 0.02
    step_min: float = 1e-7
    step_max: float = 0.25
    max_corrector: int = 8
    max_points: int = 4000
    locked_points: int = 21
    unbounded_amplitude: float = 1e3
    max_parameter_step: float = 0.025
    switch_branches: bool = True
    locate_tol: float = 1e-10

    def __post_init__(self):
        if not isinstance(self.hb, HBOptions):
            raise ValidationError("hb", self.hb, "must be an HBOptions")
        check_fields(self, ints=("max_corrector", "max_points", "locked_points"))
        if not isinstance(self.switch_branches, bool):
            raise ValidationError("switch_branches", self.switch_branches, "must be true or false")
        if isinstance(self.locate_tol, bool) or not (isinstance(self.locate_tol, (int, float))
                                                     and 0 < self.locate_tol <= 1e-6):
            raise ValidationError("locate_tol", self.locate_tol, "must be a number in (0, 1e-6]")
        for k in ("step_init", "step_min", "step_max", "unbounded_amplitude", "max_parameter_step"):
            v = getattr(self, k)
            if isinstance(v, bool) or not (isinstance(v, (int, float)) and v > 0 and math.isfinite(v)):
                raise ValidationError(k, v, "must be a positive finite number")
        if not self.step_min <= self.step_init <= self.step_max:
            raise ValidationError("step_init", self.step_init, "must lie in [step_min, step_max]")

    # ------------------------------------------------------------- flat keys
    @classmethod
    def flat_keys(cls) -> dict:
        """The flat option names and their types (a study file's ``[options]`` keys)."""
        d = cls()
        out = {k: type(getattr(d.hb, k)) for k in _HB_FLAT}
        out.update({f.name: type(getattr(d, f.name)) for f in fields(cls) if f.name != "hb"})
        return out

    @classmethod
    def from_flat(cls, **kw) -> "ContinuationOptions":
        """Options from flat keys (:meth:`flat_keys`): the HB ones go into ``hb``."""
        unknown = sorted(set(kw) - set(cls.flat_keys()))
        if unknown:
            raise ValidationError(unknown[0], kw[unknown[0]], f"is not an option (one of {', '.join(cls.flat_keys())})")
        hb = {k: kw.pop(k) for k in _HB_FLAT if k in kw}
        return cls(hb=replace(DEFAULT_HB, **hb), **kw)

    def flat(self) -> dict:
        """The options as flat keys (the inverse of :meth:`from_flat`; the sidecar's
        ``"options"``)."""
        out = {k: getattr(self.hb, k) for k in _HB_FLAT}
        out.update({f.name: getattr(self, f.name) for f in fields(self) if f.name != "hb"})
        return out

    def step_control(self) -> StepControl:
        """The arclength step rule of the generic algorithm from these options."""
        return StepControl(self.step_init, self.step_min, self.step_max)

    def hb_options(self, period_multiple: int = 1, harmonics: int | None = None) -> HBOptions:
        """The balance of a point on a branch of period-``k T`` orbits."""
        return replace(self.hb, period_multiple=period_multiple,
                       harmonics=self.hb.harmonics if harmonics is None else harmonics)
