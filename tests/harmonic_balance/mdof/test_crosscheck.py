"""The N-DOF DLFT on ``y25-2dof`` against the exact time domain (and its stability
against the exact monodromy on the time domain's orbit).

The reference is the attractor from rest (:func:`reference.exact_steady`: run until one
period repeats the last to 1e-8 of the motion, four orders below the bounds; the closed-form time domain when the
package has it, else the independent ``solve_ivp`` path). Bounds are the measured errors
of ``benchmarks/mdof_hb.py`` (H = 25, default samples and epsilon) with a margin of
about 1.5x:

=============  ======  =========  ========  ==========  =========
point          e|g1|   e rms z''  e pk dQ   e stick fr  e max|l|
=============  ======  =========  ========  ==========  =========
4 mm, 6 Hz     1.5e-3  6.7e-3     2.3e-3    0           1.3e-4
566 um, 6 Hz   2.6e-2  4.7e-3     2.1e-3    0.020       3.0e-2
=============  ======  =========  ========  ==========  =========

(the DLFT's classical ~1/H in pure sliding: 5.4e-3 at H = 7, 5.8e-4 at H = 50; in
stick-slip its error is set by the smeared transitions, as in 1-DOF.)
"""

from __future__ import annotations

import numpy as np
import pytest

import hbfric
from hbfric.harmonic_balance import DLFTOptions, solve_structure_dlft
from hbfric.structure import structure_preset

from .reference import exact_steady, time_domain

NAME, SIMULATE = time_domain()
pytestmark = [pytest.mark.slow, pytest.mark.skipif(SIMULATE is None, reason="no N-DOF time domain installed")]

Y2 = structure_preset("y25-2dof")

#: (amp, freq) -> bounds (e_g1, e_rms_acc, e_peak_dq, e_stick_fraction, e_max_abs_multiplier)
BOUNDS = {
    (4e-3, 6.0): (2.5e-3, 1e-2, 3.5e-3, 1e-3, 2e-4),
    (566e-6, 6.0): (4e-2, 7e-3, 3.2e-3, 0.03, 4.5e-2),
}


@pytest.fixture(scope="module")
def references():
    # 1e-8 of the motion: four orders below the smallest DLFT error bounded here
    return {k: exact_steady(Y2, hbfric.Track.harmonic(*k), SIMULATE, tol=1e-8) for k in BOUNDS}


@pytest.mark.parametrize("point", list(BOUNDS))
def test_dlft_against_the_time_domain(point, references):
    ref = references[point]
    assert ref["change"] <= 1e-8
    sol = solve_structure_dlft(Y2, hbfric.Track.harmonic(*point), DLFTOptions(harmonics=25))
    assert sol.success, sol.message
    b_g1, b_rms, b_dq, b_sf, b_mult = BOUNDS[point]
    g1 = ref["g_h"][1, 0]
    assert abs(sol.u_harmonics[1] - g1) / abs(g1) < b_g1
    assert abs(sol.rms_acc - ref["rms_acc"]) / ref["rms_acc"] < b_rms
    assert abs(sol.peak_dq - ref["peak_dq"]) / ref["peak_dq"] < b_dq
    assert abs(sol.stick_fraction - ref["stick_fraction"][0]) < b_sf
    assert (sol.topology.label == "slip") == (ref["stick_fraction"][0] == 0.0)
    if "max_abs_multiplier" in ref and sol.floquet is not None:
        assert abs(sol.max_abs_multiplier - ref["max_abs_multiplier"]) < b_mult
        assert sol.stable


def test_dlft_converges_in_H_in_pure_slip(references):
    ref = references[(4e-3, 6.0)]
    g1 = ref["g_h"][1, 0]
    err = {H: abs(solve_structure_dlft(Y2, hbfric.Track.harmonic(4e-3, 6.0), DLFTOptions(harmonics=H),
                                       stability=False).u_harmonics[1] - g1) / abs(g1) for H in (7, 25, 50)}
    # measured 5.4e-3, 1.5e-3, 5.8e-4: about 1/H
    assert err[50] < err[25] < err[7]
    assert err[50] < err[7] / 5
