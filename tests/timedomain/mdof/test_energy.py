"""The energy balance of multi-DOF motions (:mod:`hbfric.timedomain.mdof.energy`):
``Delta E = W_in - D_friction - D_damping`` per period, from the exact end states and
the quadrature of the closed forms. The balance is an identity of the equations of
motion, so it tests the consistency of the closed-form displacement, velocity,
constraint forces and loads, not a value the code produced itself.
"""

from __future__ import annotations

import numpy as np
import pytest

from hbfric.errors import ValidationError
from hbfric.model import Track, preset
from hbfric.structure import structure_preset
from hbfric.timedomain.mdof import energy_balance, simulate_structure

from .systems import chain3, two_track


def _cases():
    osc = preset("y25-empty")
    st1 = structure_preset("y25-empty")
    st2 = structure_preset("y25-2dof")
    return {
        "y25-empty": (st1, Track.harmonic(osc.amplitude_for_ratio(1.6, 2.0), 2.0), 0.5),
        "y25-2dof": (st2, Track.harmonic(st2.amplitude_for_ratio(2.0, 3.0), 3.0), 1.0 / 3.0),
        "chain3": (chain3(), two_track(), 1.0 / 2.1),
        "chain3-undamped": (chain3(damped=False), two_track(), 1.0 / 2.1),
    }


@pytest.mark.parametrize("name", list(_cases()))
def test_energy_balance_per_period(name):
    st, tr, T = _cases()[name]
    traj = simulate_structure(st, tr, 12 * T)
    assert traj.n_events > 0
    for k in (0, 5, 11):
        eb = energy_balance(traj, k * T, (k + 1) * T)
        scale = abs(eb.input_work)
        assert scale > 0
        # measured: |residual| <= 1.1e-14 of the input work (rounding of the sums)
        assert abs(eb.residual) <= 1e-9 * scale
        assert np.all(eb.friction_loss >= -1e-12 * scale)  # friction only dissipates
        assert eb.damping_loss >= 0.0


@pytest.mark.parametrize("name", ["y25-2dof", "chain3"])
def test_quadrature_is_converged(name):
    """Halving the sub-intervals (and more nodes) changes the integrals by < 1e-12 of
    the input work (measured: a few 1e-15)."""
    st, tr, T = _cases()[name]
    traj = simulate_structure(st, tr, 3 * T)
    a = energy_balance(traj, T, 2 * T)
    b = energy_balance(traj, T, 2 * T, nodes=24, subintervals_per_period=16)
    scale = abs(a.input_work)
    assert abs(a.input_work - b.input_work) <= 1e-12 * scale
    assert abs(a.damping_loss - b.damping_loss) <= 1e-12 * scale
    np.testing.assert_allclose(a.friction_loss, b.friction_loss, rtol=0, atol=1e-12 * scale)


def test_energy_options_are_validated():
    st, tr, T = _cases()["y25-2dof"]
    traj = simulate_structure(st, tr, T)
    with pytest.raises(ValidationError, match="nodes"):
        energy_balance(traj, nodes=1)
    with pytest.raises(ValidationError, match="t0, t1"):
        energy_balance(traj, 0.0, 2 * T)
