"""Tests of :mod:`hbfric.structure.model_file` (TOML model files).

The examples in ``examples/models/`` are checked against the presets they document
(matrices to 1e-15), the assembly of rigid bodies with pitch and of wheelsets placed by
position against hand-derived matrices and closed-form natural frequencies, and every
error against the rule "one line naming the file, the table and the key".
"""

from __future__ import annotations

import math
import textwrap
from pathlib import Path

import numpy as np
import pytest

from hbfric import Track, preset
from hbfric.errors import ValidationError
from hbfric.structure import Receptance, Structure, y25_2dof
from hbfric.structure.model_file import load_model, parse_model

EXAMPLES = Path(__file__).resolve().parents[2] / "examples" / "models"


def _write(tmp_path, text, name="m.toml"):
    p = tmp_path / name
    p.write_text(textwrap.dedent(text))
    return p


def _assert_same_structure(a: Structure, b: Structure, tol=1e-15):
    assert a.dofs == b.dofs
    for key in ("M", "K", "C", "stiffness", "damping", "W"):
        x, y = np.asarray(getattr(a, key)), np.asarray(getattr(b, key))
        assert x.shape == y.shape, key
        assert np.max(np.abs(x - y), initial=0.0) <= tol * max(np.max(np.abs(y), initial=0.0), 1.0), key
    assert a.inertial == b.inertial
    assert a.primary_dof == b.primary_dof and a.reference_mass == pytest.approx(b.reference_mass, rel=tol)
    assert len(a.contacts) == len(b.contacts) and len(a.inputs) == len(b.inputs) and len(a.wheels) == len(b.wheels)
    for ca, cb in zip(a.contacts, b.contacts):
        assert vars(ca) == vars(cb)
    for ia, ib in zip(a.inputs, b.inputs):
        assert vars(ia) == vars(ib)
    for wa, wb in zip(a.wheels, b.wheels):
        da, db = vars(wa), vars(wb)
        assert da.pop("static_load_N") == pytest.approx(db.pop("static_load_N"), rel=tol)
        assert da == db


# ----------------------------------------------------------------------------------
# the documented examples against the presets
# ----------------------------------------------------------------------------------
def test_y25_2dof_file_is_the_preset():
    _assert_same_structure(load_model(EXAMPLES / "y25-2dof.toml"), y25_2dof())


def test_y25_empty_matrix_file_is_the_preset_in_relative_coordinates():
    _assert_same_structure(load_model(EXAMPLES / "y25-empty-matrices.toml"),
                           Structure.from_oscillator(preset("y25-empty")), tol=0.0)


def _linear_outputs(s: Structure, f_amp: complex, omega: float, eta_amp: float):
    """At one frequency: with a prescribed contact-force harmonic ``f_amp`` (N), the
    contact motion ``g``, the primary DOF's absolute acceleration and the wheel's dQ
    (complex amplitudes), from the structure's equations (M x'' + C x' + K x = p - W f)."""
    track = Track.harmonic(eta_amp, omega / (2 * math.pi))
    fo = s.forcing(track)
    rec = Receptance(s)
    P, S, E = fo.P[0], fo.S[0], fo.E[0]
    f = np.array([f_amp])
    x = rec.solve(omega, P - s.W @ f)
    g = s.W.T @ x - S
    r = np.zeros(s.n_dofs) if s.inertial is None else np.asarray(s.inertial)
    acc = -omega**2 * (x + r * E)
    wl = s.wheels[0]
    y = fo.Y[0, 0]
    dq = -omega**2 * wl.m * y - (np.asarray(wl.kx) @ x + 1j * omega * np.asarray(wl.cx) @ x
                                 - (wl.k_track + 1j * omega * wl.c_track) * y + np.asarray(wl.friction) @ f)
    return g[0], acc[s.primary_dof], dq


@pytest.mark.parametrize("freq_hz", [0.7, 3.0, 6.0, 9.0, 23.0])
def test_y25_empty_absolute_file_gives_the_presets_physics(freq_hz):
    """Absolute coordinates (z) against the preset's relative ones (u = z - eta): for any
    contact force the contact motion g (= u), the body's absolute acceleration and dQ
    agree (the two forms are one equation after z = u + eta)."""
    absolute = load_model(EXAMPLES / "y25-empty.toml")
    relative = Structure.from_oscillator(preset("y25-empty"))
    assert absolute.reference_mass == relative.reference_mass
    assert absolute.wheels[0].static_load_N == pytest.approx(relative.wheels[0].static_load_N, rel=1e-15)
    w = 2 * math.pi * freq_hz
    for f_amp in (0.0, 1500.0 - 700.0j):
        ga, aa, qa = _linear_outputs(absolute, f_amp, w, 1e-3)
        gr, ar, qr = _linear_outputs(relative, f_amp, w, 1e-3)
        # rounding of k u against k z - k eta near the lock (|z| ~ |eta|): a few ulp of the terms
        for a, b in ((ga, gr), (aa, ar), (qa, qr)):
            assert abs(a - b) <= 1e-12 * max(abs(b), 1e-300), (a, b)
    # the condensed receptance G(w) = 1 / (k - w^2 M + i w c) of both
    assert np.allclose(Receptance(absolute).contact(w), Receptance(relative).contact(w), rtol=1e-15, atol=0)


# ----------------------------------------------------------------------------------
# assembly: bodies with pitch, wheelsets by position, contact signs
# ----------------------------------------------------------------------------------
BOGIE = """
    name = "bogie"
    speed_m_s = 25.0
    [[body]]
    name = "frame"
    m = 2600.0
    J = 1300.0
    [[wheelset]]
    name = "front"
    m = 1200.0
    x_m = 1.0
    [[wheelset]]
    name = "rear"
    m = 1200.0
    x_m = -1.0
    [[spring]]
    between = [{ at = "frame", x = 1.0 }, "front"]
    k = 1.0e6
    [[spring]]
    between = [{ at = "frame", x = -1.0 }, "rear"]
    k = 1.0e6
    [[damper]]
    between = [{ at = "frame", x = -1.0 }, "rear"]
    c = 3.0e3
    [[friction]]
    name = "front damper"
    between = [{ at = "frame", x = 1.0 }, "front"]
    mu_s = 0.2
    mu_k = 0.15
    N = 5000.0
    [[friction]]
    name = "rear damper"
    between = ["rear", { at = "frame", x = -1.0 }]
    mu_s = 0.2
    mu_k = 0.15
    N = 5000.0
"""


def test_rigid_body_with_pitch_on_two_wheelsets(tmp_path):
    s = load_model(_write(tmp_path, BOGIE))
    assert s.dofs == ("frame.bounce", "frame.pitch")
    k, a, m, J = 1.0e6, 1.0, 2600.0, 1300.0
    # points z +- a theta: K = sum k d d^T with d = (1, +-a)
    assert np.array_equal(s.stiffness, [[2 * k, 0.0], [0.0, 2 * k * a * a]])
    assert np.array_equal(s.damping, [[3e3, -3e3], [-3e3, 3e3]])  # at x = -1: d = (1, -1)
    # uncoupled bounce and pitch: sqrt(2k/m), sqrt(2 k a^2 / J)
    f = s.natural_frequencies_hz
    assert 2 * math.pi * f == pytest.approx(sorted([math.sqrt(2 * k / m), math.sqrt(2 * k * a * a / J)]), rel=1e-14)
    # the rear wheelset meets the track (x_front - x_rear) / v = 2 m / 25 m/s later
    assert [w.delay_s for w in s.wheels] == [0.0, 0.08]
    assert [i.delay_s for i in s.inputs] == [0.0, 0.08]
    front, rear = s.contacts
    assert front.w == (1.0, 1.0) and front.track_gain == 1.0 and front.delay_s == 0.0
    # wheelset first: g = eta(t - d) - z_point
    assert rear.w == (-1.0, 1.0) and rear.track_gain == -1.0 and rear.delay_s == 0.08
    assert s.wheels[0].friction == (1.0, 0.0) and s.wheels[1].friction == (0.0, -1.0)
    # spring and damper on the same point and wheelset: one input
    assert [(i.name, i.k, i.c) for i in s.inputs] == [("front", k, 0.0), ("rear", k, 3e3)]
    # symmetric: each wheelset carries its own weight and half the frame's
    for w in s.wheels:
        assert w.static_load_N == pytest.approx((1200.0 + m / 2) * 9.80665, rel=1e-14)
    assert s.reference_mass == m


def test_ground_spring_and_friction(tmp_path):
    s = load_model(_write(tmp_path, """
        [[mass]]
        name = "a"
        m = 2.0
        [[mass]]
        name = "b"
        m = 3.0
        [[spring]]
        between = ["a", "ground"]
        k = 10.0
        [[spring]]
        between = ["a", "b"]
        k = 5.0
        [[friction]]
        between = ["b", "a"]
        mu_s = 0.3
        mu_k = 0.2
        N = 1.0
        [[friction]]
        name = "b-ground"
        between = ["ground", "b"]
        mu_s = 0.3
        mu_k = 0.3
        N = 2.0
    """, "chain.toml"))
    assert s.name == "chain" and s.inputs == () and s.wheels == ()
    assert np.array_equal(s.K, [[15.0, -5.0], [-5.0, 5.0]])
    assert s.contact_names == ("friction1", "b-ground")
    assert s.contacts[0].w == (-1.0, 1.0) and s.contacts[1].w == (0.0, -1.0)
    assert s.contacts[0].track_gain == 0.0


# ----------------------------------------------------------------------------------
# errors: one line naming file, table and key
# ----------------------------------------------------------------------------------
GOOD = """
[[mass]]
name = "body"
m = 100.0
[[wheelset]]
name = "w"
[[spring]]
between = ["body", "w"]
k = 1e5
[[friction]]
between = ["body", "w"]
mu_s = 0.2
mu_k = 0.1
N = 100.0
"""


@pytest.mark.parametrize("text, field, rule", [
    ("foo = 1\n" + GOOD, "foo", "unknown key"),
    (GOOD.replace("m = 100.0", "m = -1.0"), "mass[0].m", "must be > 0"),
    (GOOD.replace("m = 100.0", 'm = "heavy"'), "mass[0].m", "must be a number"),
    (GOOD.replace("k = 1e5", "k = -1e5"), "spring[0].k", "must be >= 0"),
    (GOOD.replace("k = 1e5", "kk = 1e5"), "spring[0].kk", "unknown key"),
    (GOOD.replace('between = ["body", "w"]\nk', 'between = ["body", "wx"]\nk'), "spring[0].between[1]",
     "unknown point"),
    (GOOD.replace("mu_k = 0.1", "mu_k = 0.3"), "friction[0].mu_s", "must be >= mu_k"),
    (GOOD.replace("N = 100.0", ""), "friction[0].N", "is required"),
    (GOOD.replace("k = 1e5", "k = 0.0"), "spring", "free rigid-body mode"),
    (GOOD + '[[spring]]\nbetween = ["w", "ground"]\nk = 1.0\n', "spring[1].between", "connects no DOF"),
    (GOOD + '[[spring]]\nbetween = [{ at = "body", x = 1.0 }, "ground"]\nk = 1.0\n', "spring[1].between[0].at",
     "must name a [[body]]"),
    ('dofs = ["u"]\n' + GOOD, "dofs", "cannot be combined with named elements"),
    ('primary_dof = "frame"\n' + GOOD, "primary_dof", "must name a DOF"),
    (GOOD.replace('name = "w"', 'name = "w"\nx_m = 2.0'), "speed_m_s", "is required"),
    (GOOD + '[[mass]]\nname = "w"\nm = 1.0\n', "wheelset[0].name", "unique"),
    (GOOD + '[[wheelset]]\nname = "spare"\n', "wheelset[1].name", "connected to no"),
    ("dofs = [\"u\"]\nM = [[1.0]]\nK = [[1.0, 2.0]]\n", "K[0]", "must have 1 entries"),
    ("dofs = [\"u\"]\nM = [[1.0]]\nK = [[1.0]]\n", "contact", "at least one"),
    ("dofs = [\"u\"]\nM = [[1.0]]\nK = [[1.0]]\n[[contact]]\nw = [1.0]\nmu_s = 0.1\nmu_k = 0.1\nN = 1\n"
     "[[wheel]]\nname = \"q\"\nstatic_load_N = 1.0\nkx = [1.0, 2.0]\n", "wheel[0].kx", "must have 1 entries"),
    ("dofs = [\"u\"]\nM = [[-1.0]]\nK = [[1.0]]\n[[contact]]\nw = [1.0]\nmu_s = 0.1\nmu_k = 0.1\nN = 1\n",
     "M", "positive definite"),
])
def test_errors_name_file_table_and_key(tmp_path, text, field, rule):
    path = _write(tmp_path, text, "bad.toml")
    with pytest.raises(ValidationError) as e:
        load_model(path)
    msg = str(e.value)
    assert e.value.field == f"{path}: {field}", msg
    assert rule in msg and "\n" not in msg


def test_unreadable_and_invalid_toml(tmp_path):
    with pytest.raises(ValidationError, match="cannot read it"):
        load_model(tmp_path / "missing.toml")
    with pytest.raises(ValidationError, match="is not valid TOML"):
        load_model(_write(tmp_path, "[[mass]\nname = 1\n"))


def test_parse_model_from_data():
    s = parse_model({"mass": [{"name": "z", "m": 1.0}], "wheelset": [{"name": "w"}],
                     "spring": [{"between": ["z", "w"], "k": 4.0}],
                     "friction": [{"between": ["z", "w"], "mu_s": 0.1, "mu_k": 0.1, "N": 1.0}]}, default_name="d")
    assert s.name == "d" and s.natural_frequencies_hz == pytest.approx([1.0 / math.pi], rel=1e-15)


@pytest.mark.parametrize("amp_m", [566e-6, 2e-3])  # stick-slip(2), pure slip
def test_y25_empty_files_solve_to_the_presets_results(amp_m):
    """Both y25-empty files through a multi-DOF solver (the DLFT) give the preset's
    results: the matrix file bit for bit (it is the preset), the absolute-coordinate file
    to 1e-12 (its linear part equals the preset's to rounding, test above)."""
    from hbfric.harmonic_balance import DLFTOptions
    from hbfric.harmonic_balance.mdof.dlft import solve_structure_dlft

    track = Track.harmonic(amp_m, 6.0)
    opts = DLFTOptions(harmonics=15)
    ref = solve_structure_dlft(Structure.from_oscillator(preset("y25-empty")), track, opts)
    mat = solve_structure_dlft(load_model(EXAMPLES / "y25-empty-matrices.toml"), track, opts)
    ab = solve_structure_dlft(load_model(EXAMPLES / "y25-empty.toml"), track, opts)
    assert ref.success and mat.success and ab.success
    assert np.array_equal(mat.u_harmonics, ref.u_harmonics) and mat.rms_acc == ref.rms_acc
    assert ab.topology == ref.topology and ab.stick_fraction == pytest.approx(ref.stick_fraction, abs=1e-12)
    for key in ("rms_acc", "peak_acc", "rms_dq", "peak_dq"):
        assert getattr(ab, key) == pytest.approx(getattr(ref, key), rel=1e-12), key
    # g = z - eta of the absolute file is the preset's u; f is its F
    scale = 0.204 * 9126.0
    assert np.max(np.abs(ab.u_harmonics - ref.u_harmonics)) <= 1e-12 * np.max(np.abs(ref.u_harmonics))
    assert np.max(np.abs(ab.F_harmonics - ref.F_harmonics)) <= 1e-12 * scale
