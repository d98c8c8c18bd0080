"""Continuation: response curves as problem / algorithm / result.

Pseudo-arclength continuation of periodic solutions over a parameter ``lambda`` of the
track (the non-dimensional amplitude ``A = M omega^2 eta0 / (mu_s N)`` at a fixed
frequency, or the frequency in Hz at a fixed track amplitude), with topology changes,
stability and branch switching along the branch.

The parts, each a module:

- :mod:`~.problem`: the continuation-problem protocol (residual, Jacobians in the
  unknowns and the parameter, monitors, Floquet analysis, record as a
  :class:`~hbfric.solution.PeriodicSolution`) and the event-based harmonic balance of
  one topology (:class:`~.problem.EventHBProblem`); :mod:`~.shooting` the exact
  time-domain problem (shooting on the period map) and its branch;
- :mod:`~.lenses`: ``lambda -> Track`` and the track's rates (amplitude, frequency);
- :mod:`~.algorithm`: a generic predictor-corrector with step control and folds;
- :mod:`~.events`: topology events located, and the switch to the new topology;
- :mod:`~.bifurcations`: the stability test functions, crossings located and classified;
- :mod:`~.switching`: branch switching (symmetry breaking, period doubling, the
  attractor past a subcritical pitchfork);
- :mod:`~.tracing`: one branch through its topologies (locked stretches, segments,
  re-seeds from the exact steady state);
- :mod:`~.branch`: :class:`Branch` and :class:`SpecialPoint` (data);
  :mod:`~.branch_io`: a branch as CSV + JSON sidecar (:func:`save_branch`,
  :func:`load_branch`);
- :mod:`~.options`: :class:`ContinuationOptions` (the HB options nested).

The locked state (``A <= A_lock``, the suspension riding rigidly) is exact and needs no
solve. Every point carries the Floquet multipliers of its orbit (the exact monodromy at
the balance's events); the located special points are folds, topology changes,
breakaway, symmetry-breaking, period-doubling and Neimark-Sacker points.

Stop reasons: ``"end of range"``, ``"minimum step"``, ``"corrector failure"``,
``"unbounded"`` (the response grows without bound: at resonance with
``mu_k N < pi/4`` of the forcing), ``"topology change"`` (one that cannot be
continued), ``"max points"``, ``"branch point"`` (a switched branch rejoins the
symmetric one, or a period-2k branch the period-k one).
"""

from ..errors import SolverError
from .branch import BIFURCATION_KINDS, COLUMNS, Branch, SpecialPoint
from .branch_io import load_branch, save_branch
from .lenses import AmplitudeLens, FrequencyLens, ParameterLens
from .options import ContinuationOptions
from .problem import ContinuationProblem, EventHBProblem
from .response import continue_amplitude, continue_frequency, continue_lens
from .shooting import ShootingProblem, continue_shooting
from .switching import doubled

__all__ = ["AmplitudeLens", "BIFURCATION_KINDS", "Branch", "COLUMNS", "ContinuationOptions", "ContinuationProblem",
           "EventHBProblem", "FrequencyLens", "ParameterLens", "ShootingProblem", "SolverError", "SpecialPoint",
           "continue_amplitude", "continue_frequency", "continue_lens", "continue_shooting", "doubled", "load_branch",
           "save_branch"]
