"""Harmonic balance of multi-DOF structures, condensed onto the friction contacts.

- :mod:`.dlft` -- the DLFT on the contact coordinates (:func:`solve_structure_dlft`;
  the 1-DOF :class:`~hbfric.harmonic_balance.DLFTOptions`);
- :mod:`.problem` -- the N-DOF DLFT as a problem ``R(z; lambda) = 0`` for continuation
  (:class:`StructureDLFTBalance`; the continuation's problem is
  :class:`hbfric.continuation.mdof.StructureDLFTProblem`).
"""

from .dlft import StructureDLFTDetail, StructureSystem, holding_ratio, solve_structure_dlft
from .problem import StructureDLFTBalance

__all__ = ["StructureDLFTBalance", "StructureDLFTDetail", "StructureSystem", "holding_ratio", "solve_structure_dlft"]
