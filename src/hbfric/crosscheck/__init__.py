"""Cross-check of approximations against the exact time domain, and the stick-slip map.

- :mod:`.compare`: the verdict at one point, :func:`compare` of an approximation's
  :class:`~hbfric.solution.PeriodicSolution` with the exact one (``valid`` /
  ``inaccurate`` / ``invalid``, or the exact side's failure), and the classification of
  the exact attractors;
- :mod:`.exact`: the exact side of a point (the orbit reached from rest, the coexisting
  attractors);
- :mod:`.approximations`: the approximations judged (event HB, slip-only HB, describing
  function), each as a periodic solution;
- :mod:`.branch`: a branch checked point by point (:func:`crosscheck_branch`);
- :mod:`.stick_slip_map`: the map over (frequency, ``A``) with the breakaway and
  no-stick boundaries (:func:`stick_slip_map`, :func:`no_stick_threshold`).
"""

from .approximations import describing_solution, hb_solution, slip_only_solution
from .branch import BRANCH_METHODS, CrossCheck, crosscheck_branch
from .compare import (ATTRACTOR_VALUES, EXACT_FAILED, FLAGS, INACCURATE, INVALID, NO_ATTRACTOR, QUANTITIES,
                      UNBOUNDED, VALID, PointCheck, Tolerances, classify_attractors, compare)
from .exact import exact_attractors
from .stick_slip_map import METHODS, StickSlipMap, computed_no_stick_threshold, no_stick_threshold, stick_slip_map

__all__ = [
    "ATTRACTOR_VALUES", "BRANCH_METHODS", "EXACT_FAILED", "FLAGS", "INACCURATE", "INVALID", "METHODS",
    "NO_ATTRACTOR", "QUANTITIES", "UNBOUNDED", "VALID",
    "CrossCheck", "PointCheck", "StickSlipMap", "Tolerances",
    "classify_attractors", "compare", "computed_no_stick_threshold", "crosscheck_branch", "describing_solution",
    "exact_attractors", "hb_solution", "no_stick_threshold", "slip_only_solution", "stick_slip_map",
]
