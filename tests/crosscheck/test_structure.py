"""The cross-check of multi-DOF structures against the exact time domain: the one-mass
model through the general path reproduces the one-mass map, decoupled contacts are
judged one by one, and the event balance is valid where the exact motion slides."""

import math

import numpy as np
import pytest

from hbfric import Track, ValidationError, preset
from hbfric.crosscheck import stick_slip_map
from hbfric.crosscheck.structure import check_structure_point, structure_map
from hbfric.structure import structure_preset, y25_2dof
from hbfric.timedomain import steady_state
from harmonic_balance.mdof.systems import decoupled_copies


def test_general_path_map_has_the_one_mass_regimes():
    """y25-empty through the general path: each cell's regime is the 1-DOF map's exact
    topology (locked / stick-slip / slip) at the same (f, A)."""
    fs, As = [4.0, 6.0], [0.8, 1.6, 20.0]
    sm = structure_map(structure_preset("y25-empty"), fs, As, methods=("events",))
    ref = stick_slip_map(preset("y25-empty"), fs, As, methods=("hb",))
    got = sm.grid("regime[suspension]")
    want = np.vectorize(lambda t: "stick-slip" if t.startswith("stick-slip") else t, otypes=[object])(
        ref.td_topology)
    assert got.tolist() == want.tolist()
    np.testing.assert_allclose(sm.grid("stick_fraction[suspension]").astype(float), ref.td_stick_fraction,
                               rtol=0, atol=1e-9)
    # the event balance of the general path is judged as the 1-DOF tailed HB is
    assert sm.grid("flag_events").tolist() == ref.flags["hb"].tolist()


def test_each_contact_has_its_own_regime():
    """Two decoupled seed copies, one with ten times the friction: each contact's regime
    and stick fraction are those of its own one-mass model (the 1-DOF exact steady
    state), here stick-slip beside locked."""
    a = preset("y25-empty")
    b = a.with_(N=10 * a.N)
    s = decoupled_copies(a, b)
    track = Track.harmonic(a.amplitude_for_ratio(1.2, 6.0), 6.0)
    sm = structure_map(s, [6.0], [1.2], methods=("events",))
    for name, osc, want in zip(s.contact_names, (a, b), ("stick-slip", "locked")):
        ss = steady_state(osc, track)
        label = "locked" if ss.locked else ("slip" if ss.topology.n_stick == 0 else "stick-slip")
        assert label == want
        assert sm.rows[0][f"regime[{name}]"] == label
        assert sm.rows[0][f"stick_fraction[{name}]"] == pytest.approx(ss.stick_fraction, abs=1e-9)


def test_event_balance_is_valid_in_slip_on_the_two_mass_model():
    """Pure sliding at 6 Hz, A = 20: the event balance (every harmonic through the modal
    tail) agrees with the exact orbit within the default 1e-3 tolerances."""
    s = y25_2dof()
    track = Track.harmonic(s.amplitude_for_ratio(20.0, 6.0), 6.0)
    pc = check_structure_point(s, track, "events")
    assert pc.flag == "valid", pc.reasons
    assert pc.topology == pc.td_topology == "slip"
    assert all(math.isfinite(v) and v <= 1e-3 for k, v in pc.diffs.items() if "[" in k)


def test_unknown_method_names_the_field():
    with pytest.raises(ValidationError, match="method"):
        check_structure_point(y25_2dof(), Track.harmonic(1e-3, 6.0), "describing")
