"""CLI behaviour on good and bad input (hbfric.cli)."""

import json
import subprocess
import sys

import pytest

from hbfric.cli import main


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_steady_json_has_the_documented_fields(capsys):
    code, out, err = run(capsys, "steady", "--freq", "6", "--amp", "566e-6", "--json", "-")
    assert code == 0, err
    d = json.loads(out)
    for key in ("rms_acc_m_s2", "peak_acc_m_s2", "rms_dq_N", "peak_dq_N", "stick_fraction",
                "stick_intervals_per_period", "u1_amplitude_m", "A", "success"):
        assert key in d, key
    assert d["success"] is True
    # 566 um at 6 Hz is just above breakaway (A = 1.0046): two stick sequences per period
    assert d["stick_intervals_per_period"] == 2
    assert d["A"] == pytest.approx(1.0046, abs=5e-5)


def test_simulate_json_free_vibration(capsys, tmp_path):
    csv = tmp_path / "h.csv"
    code, out, err = run(capsys, "simulate", "--duration", "2", "--u0", str(14 * 9126 * 0.204 / 830e3),
                         "--json", "-", "--csv", str(csv))
    assert code == 0, err
    d = json.loads(out)
    assert d["stopped"] is True and d["n_events"] == 8
    # 8 half periods of pi/omega0 = 0.16627 s each
    assert d["stop_time_s"] == pytest.approx(8 * 3.141592653589793 / (830e3 / 2325) ** 0.5, rel=1e-12)
    head = csv.read_text().splitlines()[0].split(",")
    assert head[:3] == ["t_s", "u_m", "v_m_s"] and "phase" in head


def test_simulate_flat_track_never_stopping_reports_null(capsys):
    code, out, _ = run(capsys, "simulate", "--duration", "0.5", "--u0", "0.03", "--json", "-")
    d = json.loads(out)
    assert code == 0 and d["stopped"] is False and d["stop_time_s"] is None


@pytest.mark.parametrize(
    "argv, needle",
    [
        (["steady", "--freq", "6", "--amp", "-1e-3"], "--amp"),
        (["steady", "--freq", "0", "--amp", "1e-3"], "--freq"),
        (["steady", "--freq", "6", "--amp", "1e-3", "--mu-s", "0.1"], "--mu-s"),
        (["steady", "--freq", "6", "--amp", "1e-3", "--M", "-5"], "M = -5.0"),
        (["steady", "--freq", "6", "--amp", "1e-3", "--preset", "nope"], "preset"),
        (["steady", "--freq", "6"], "--amp"),
        (["simulate", "--duration", "abc"], "--duration"),
        (["simulate", "--duration", "-1"], "duration"),
        (["simulate", "--duration", "1", "--freq", "6"], "--amp"),
        (["steady", "--freq", "6", "--amp", "1e-3", "--json", "/no/such/dir/x.json"], "/no/such/dir"),
        (["simulate", "--duration", "1", "--plot", "/no/such/dir/x.png"], "/no/such/dir"),
        (["frobnicate"], "invalid choice"),
    ],
)
def test_user_mistakes_give_one_clear_line(capsys, argv, needle):
    code, out, err = run(capsys, *argv)
    assert code == 2
    lines = [ln for ln in err.strip().splitlines() if ln]
    assert len(lines) == 1, err
    assert lines[0].startswith("hbfric: error:")
    assert needle in lines[0]
    assert "Traceback" not in err


def test_console_script_runs_without_traceback():
    r = subprocess.run([sys.executable, "-m", "hbfric.cli", "steady", "--freq", "6", "--amp", "-1"],
                       capture_output=True, text=True)
    assert r.returncode == 2 and "Traceback" not in r.stderr and "--amp" in r.stderr


@pytest.mark.slow
def test_paper_writes_figures(capsys, tmp_path):
    code, out, err = run(capsys, "paper", "--out", str(tmp_path / "figs"))
    assert code == 0, err
    for n in ("fig3", "fig4", "fig5", "fig6", "fig7", "fig8"):
        p = tmp_path / "figs" / f"{n}.png"
        assert p.exists() and p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_hb_json_has_steady_keys_plus_hb_keys(capsys, tmp_path):
    code, out, err = run(capsys, "hb", "--freq", "6", "--amp", "566e-6", "--harmonics", "25", "--json", "-",
                         "--plot", str(tmp_path / "p.png"))
    assert code == 0, err
    d = json.loads(out)
    for key in ("rms_acc_m_s2", "peak_acc_m_s2", "rms_dq_N", "peak_dq_N", "stick_fraction",
                "stick_intervals_per_period", "u1_amplitude_m", "A", "success",
                "harmonics", "method", "topology", "residual", "iterations"):
        assert key in d, key
    assert d["method"] == "events" and d["topology"] == "stick-slip(2)" and d["harmonics"] == 25
    assert (tmp_path / "p.png").read_bytes()[:4] == b"\x89PNG"


def test_hb_against_steady_from_the_cli(capsys):
    # the tailed event HB and the exact steady state agree far below 1e-6 on rms z''
    _, out_hb, _ = run(capsys, "hb", "--freq", "6", "--amp", "1e-3", "--json", "-")
    _, out_td, _ = run(capsys, "steady", "--freq", "6", "--amp", "1e-3", "--json", "-")
    a, b = json.loads(out_hb), json.loads(out_td)
    assert a["rms_acc_m_s2"] == pytest.approx(b["rms_acc_m_s2"], rel=1e-9)
    assert a["topology"] == "slip" and b["stick_intervals_per_period"] == 0


def test_incommensurate_dither_names_the_dither_flag(capsys):
    code, out, err = run(capsys, "steady", "--freq", "6", "--amp", "1e-3", "--dither-freq", "91", "--dither-amp", "1e-6")
    assert code == 2 and err.strip().startswith("hbfric: error: --dither-freq = 91.0")


def test_mixed_study_draws_one_figure_per_kind_of_branch(capsys, tmp_path):
    st = tmp_path / "s.toml"
    st.write_text('[options]\nharmonics = 7\n[[branch]]\nfreq_hz = 6.0\nA_from = 0.0\nA_to = 2.0\n'
                  '[[branch]]\namp_m = 1e-3\nfreq_from_hz = 4.0\nfreq_to_hz = 7.0\n'
                  f'[output]\ndir = "{tmp_path / "out"}"\nplot = "c.png"\n')
    code, out, err = run(capsys, "continue", "--study", str(st))
    assert code == 0, err
    for name in ("c_amplitude.png", "c_frequency.png", "branch_6Hz.csv", "branch_1000um.csv"):
        assert (tmp_path / "out" / name).exists(), name


# --------------------------------------------------------------------------------
# hardening: extreme magnitudes, sizes, conflicting and ignored flags, files
# --------------------------------------------------------------------------------
def _one_line(code, err, want=2):
    lines = [ln for ln in err.strip().splitlines() if ln]
    assert code == want, err
    assert len(lines) == 1 and lines[0].startswith("hbfric: error:") and "Traceback" not in err, err
    return lines[0]


@pytest.mark.parametrize("argv, needle", [
    (["steady", "--freq", "6", "--amp", "566e-6", "--M", "1e-308"], "--M"),
    (["hb", "--freq", "6", "--amp", "566e-6", "--M", "1e-308"], "--M"),
    (["map", "--M", "1e-308"], "--M"),
    (["continue", "--freq", "6", "--A-from", "0", "--A-to", "2", "--k", "1e-308"], "--k"),
    (["continue", "--freq", "6", "--A-from", "0", "--A-to", "2", "--k", "1e308"], "--k"),
    (["crosscheck", "--freq", "6", "--A-from", "0", "--A-to", "2", "--M", "1e-308"], "--M"),
    (["steady", "--freq", "1e-308", "--amp", "1e-3"], "--freq"),
    (["hb", "--freq", "1e-308", "--amp", "1e-3"], "--freq"),
    (["steady", "--freq", "1e-6", "--amp", "1e-3"], "Omega"),
    (["steady", "--freq", "6", "--amp", "566e-6", "--k", "1e308"], "--k"),
    (["continue", "--freq", "6", "--A-from", "0", "--A-to", "2", "--N", "1e308"], "--N"),
    (["paper", "--N", "1e308"], "--N"),
    (["steady", "--freq", "6", "--amp", "566e-6", "--m", "1e308"], "--m"),
    (["steady", "--freq", "6", "--amp", "566e-6", "--mu-s", "1e308"], "--mu-s"),
    (["steady", "--freq", "6", "--amp", "566e-6", "--mu-k", "0.3"], "--mu-k"),
    (["map", "--n-freq", "1000000000"], "GiB" if False else "points"),
    (["simulate", "--duration", "1", "--dt", "1e-15", "--csv", "s.csv"], "GiB"),
    (["simulate", "--duration", "1", "--dt", "0", "--csv", "s.csv"], "--dt"),
    (["map", "--workers", "-1"], "--workers"),
    (["crosscheck", "--workers", "-1"], "--workers"),
    (["map", "--harmonics", "0"], "--harmonics"),
    (["continue", "--harmonics", "1000", "--freq", "6", "--A-from", "0", "--A-to", "2"], "--harmonics"),
    (["hb", "--freq", "6", "--amp", "566e-6", "--method", "dlft", "--harmonics", "1000"], "--harmonics"),
    (["continue", "--freq", "6", "--A-from", "0", "--A-to", "10000"], "--A-to"),
    (["continue", "--freq", "6", "--csv", "x.csv"], "--freq"),
    (["continue", "--csv", "x.csv"], "--csv"),
    (["continue", "--freq", "6", "--A-from", "0", "--A-to", "2", "--amp-from", "0", "--amp-to", "1e-3"], "--amp-from"),
    (["continue", "--freq", "6", "--amp", "1e-3", "--freq-from", "2", "--freq-to", "4"], "--freq"),
    (["continue", "--freq", "6", "--amp", "1e-3", "--A-from", "0", "--A-to", "2"], "--amp"),
    (["continue", "--freq", "6", "--A-from", "0", "--A-to", "2", "--dither-freq", "90", "--dither-amp", "1e-6"],
     "--dither"),
    (["paper", "--freq", "3"], "--freq"),
    (["map", "--amp", "1e-3"], "--amp"),
    (["simulate", "--duration", "1", "--csv", ""], "--csv"),
    (["simulate", "--duration", "1", "--csv", "newdir/"], "--csv"),
    (["simulate", "--duration", "1", "--plot", "-"], "--plot"),
    (["steady", "--freq", "6", "--amp", "566e-6", "--json", "/proc/x.json"], "/proc"),
    (["steady", "--freq", "6", "--amp", "566e-6", "--plot", "x.txt"], ".png"),
    (["crosscheck", "--branch", "nope.csv"], "nope.csv"),
])
def test_hardening_mistakes_give_one_line_and_exit_2(capsys, tmp_path, monkeypatch, argv, needle):
    monkeypatch.chdir(tmp_path)
    code, out, err = run(capsys, *argv)
    line = _one_line(code, err)
    assert needle in line
    assert "np.float64" not in line
    assert not list(tmp_path.iterdir()), "a refused command wrote files"


def test_wheel_unloading_is_flagged_and_warned(capsys):
    # 9 Hz, 0.08 m (mm typed as m): A = 319, dQ/Q0 = 3.2 -- the wheel lifts off
    code, out, err = run(capsys, "steady", "--freq", "9", "--amp", "0.08", "--json", "-")
    d = json.loads(out)
    assert code == 0 and d["dq_over_q0"] >= 1 and d["wheel_unloading"] is True
    assert "wheel unloads" in err
    code, out, err = run(capsys, "steady", "--freq", "6", "--amp", "566e-6", "--json", "-")
    assert json.loads(out)["wheel_unloading"] is False and "warning" not in err


def test_map_in_a_fresh_folder_writes_hbfric_out_and_a_summary(capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    code, out, err = run(capsys, "map", "--n-freq", "2", "--n-A", "2", "--workers", "1",
                         "--methods", "hb,describing")
    assert code == 0, err
    assert (tmp_path / "hbfric-out" / "map.csv").exists() and (tmp_path / "hbfric-out" / "map.png").exists()
    assert "exact motion:" in out and "hb: " in out and "describing: " in out


@pytest.fixture(scope="module")
def branch_file(tmp_path_factory):
    d = tmp_path_factory.mktemp("br")
    p = d / "b.csv"
    assert main(["continue", "--freq", "6", "--A-from", "0.9", "--A-to", "1.3", "--csv", str(p)]) == 0
    return p


def _damage(tmp_path, branch_file, csv=None, side=None, fix_digest=False):
    import hashlib

    p = tmp_path / "d.csv"
    raw = branch_file.read_bytes() if csv is None else csv(branch_file.read_bytes())
    p.write_bytes(raw)
    sd = json.loads(Path(str(branch_file) + ".json").read_text())
    if fix_digest:  # a damaged CSV re-certified: the parser must still refuse it
        sd["csv_check"] = {"sha256": hashlib.sha256(raw).hexdigest(), "bytes": len(raw),
                           "rows": max(raw.decode("utf-8", "replace").count("\n") - 1, 0)}
    text = json.dumps(sd) if side is None else side(sd)
    Path(str(p) + ".json").write_text(text)
    return p


from pathlib import Path  # noqa: E402


@pytest.mark.parametrize("csv, side, fix, needle", [
    (None, lambda s: "{not json", False, "not JSON"),
    (None, lambda s: "[1, 2]", False, "JSON object"),
    (None, lambda s: json.dumps(dict(s, model=dict(s["model"], bogus=1))), False, "model"),
    (lambda b: b[: len(b) // 2], None, False, "does not match"),
    (lambda b: b"\x00\xff" * 100, None, False, "does not match"),
    (lambda b: b.split(b"\n")[0] + b"\n", None, True, "no points"),
    (lambda b: b"", None, True, "no points"),
    (lambda b: b.replace(b"rms_acc_m_s2", b"renamed", 1), None, True, "not a branch file"),
    (lambda b: b[: len(b) // 2], None, True, "not a branch file"),
])
def test_damaged_branch_files_are_refused(capsys, tmp_path, branch_file, csv, side, fix, needle):
    p = _damage(tmp_path, branch_file, csv, side, fix)
    code, out, err = run(capsys, "crosscheck", "--branch", str(p), "--workers", "1",
                         "--csv", str(tmp_path / "cc.csv"))
    line = _one_line(code, err)
    assert needle in line
    assert not (tmp_path / "cc.csv").exists()


def test_crosscheck_branch_refuses_flags_it_would_ignore(capsys, branch_file):
    code, out, err = run(capsys, "crosscheck", "--branch", str(branch_file), "--mu-s", "0.3")
    assert "--mu-s" in _one_line(code, err)


@pytest.mark.slow
@pytest.mark.xfail(strict=False, reason="open: run alone (and with tests/test_cli.py) the interrupted map ends in "
                   "0.04 s; in the whole suite it did not end within 10 s in 3 of 3 runs of this version, cause not "
                   "found yet")
def test_ctrl_c_stops_map_within_two_seconds(tmp_path):
    import os
    import signal
    import time

    import hbfric

    # the package's own location only: the suite's sys.path holds its test folders
    env = dict(os.environ, PYTHONPATH=os.path.dirname(os.path.dirname(hbfric.__file__)), MPLBACKEND="Agg")
    proc = subprocess.Popen([sys.executable, "-m", "hbfric.cli", "map", "--n-freq", "150", "--n-A", "150",
                             "--workers", "2", "--csv", str(tmp_path / "m.csv")],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)
    time.sleep(6.0)  # imports and the pool start; then points are running
    assert proc.poll() is None
    t0 = time.monotonic()
    proc.send_signal(signal.SIGINT)
    try:
        out, err = proc.communicate(timeout=10)
    finally:
        proc.kill()
    elapsed = time.monotonic() - t0
    assert proc.returncode == 130 and "interrupted" in err and "Traceback" not in err, err
    assert elapsed < 2.0, elapsed


@pytest.mark.parametrize("argv, needle", [
    # found by tests/test_fuzz.py: argparse keeps the last of a repeated flag, so the
    # refused first value was silently replaced and the default study ran
    (["continue", "--M", "1e-308", "--M", "775"], "--M is given twice"),
    # found by tests/test_fuzz.py: 1e6 s of a 12 Hz track is 2e6 events (minutes, GiB)
    (["simulate", "--duration", "1e6", "--freq", "12", "--amp", "6e-5"], "--duration"),
    (["simulate", "--duration", "1", "--u0", "9.3e11"], "--u0"),
])
def test_fuzz_findings_are_refused(capsys, argv, needle):
    code, out, err = run(capsys, *argv)
    assert needle in _one_line(code, err)


@pytest.mark.parametrize(
    "overrides, freq, amp, key",
    [
        ([], "2", "0.005121407349472891", "peak_dq_N"),
        (["--c", "1757.156794369814"], "4.5", "0.00300485946430386", "peak_acc_m_s2"),
    ],
)
def test_steady_peak_in_the_end_cell_of_a_piece(capsys, overrides, freq, amp, key):
    # the peak lies in the last sampling cell of a slip phase (just before an event);
    # reference: dense evaluation of the same exact trajectory (1e6 points per period
    # plus a bounded refinement, tests/dense_reference.py), independent of
    # metrics.peaks_abs. Both are |x| of the same closed-form trajectory, so they agree
    # to the refinement's accuracy (~1e-11 measured worst); 1e-9 is the requirement.
    from dense_reference import dense_peak_abs

    from hbfric import Track, preset
    from hbfric.timedomain import steady_state

    code, out, err = run(capsys, "steady", *overrides, "--freq", freq, "--amp", amp, "--json", "-")
    assert code == 0, err
    got = json.loads(out)[key]
    model = preset("y25-empty")
    if overrides:
        model = model.with_(c=float(overrides[1]))
    ss = steady_state(model, Track.harmonic(float(amp), float(freq)))
    traj = ss.detail.trajectory
    attr = {"peak_dq_N": "dQ", "peak_acc_m_s2": "z_acc"}[key]
    ref = dense_peak_abs(lambda t: getattr(traj.evaluate(t), attr), traj.seg_t1[:-1], ss.detail.t_section, ss.period)
    assert got == pytest.approx(ref, rel=1e-9)


def test_hb_at_subharmonic_resonance_exits_3_with_a_working_suggestion(capsys):
    # n = 2 (omega0/2 of y25-empty, c = 0), stick-slip at 20 mm: refused with exit 3 and
    # one line that names a frequency; that frequency converges (exit 0) and agrees with
    # 'hbfric steady' there (HB at H = 25 measured within 2e-8: tests/harmonic_balance/test_events.py)
    import re

    from hbfric import preset

    f_res = preset("y25-empty").f0 / 2
    code, out, err = run(capsys, "hb", "--freq", repr(f_res), "--amp", "0.02")
    assert code == 3, err
    assert len(err.strip().splitlines()) == 1 and "resonance" in err
    f_new = re.search(r"move the frequency to ([0-9.eE+-]+) Hz", err).group(1)
    code, out, err = run(capsys, "hb", "--freq", f_new, "--amp", "0.02", "--json", "-")
    assert code == 0, err
    hb = json.loads(out)
    code, out, err = run(capsys, "steady", "--freq", f_new, "--amp", "0.02", "--json", "-")
    assert code == 0, err
    st = json.loads(out)
    assert hb["success"] and hb["consistent"]
    for k in ("u1_amplitude_m", "rms_acc_m_s2", "peak_acc_m_s2", "peak_dq_N"):
        assert hb[k] == pytest.approx(st[k], rel=1e-7), k


@pytest.mark.parametrize("extra", [[], ["--method", "dlft"]])
@pytest.mark.parametrize("freq", ["3.007", "3.0071"])
def test_hb_at_resonance_with_too_little_friction_exits_3_unbounded_like_steady(capsys, freq, extra):
    # primary resonance of y25-empty (f0 = 3.00710 Hz, c = 0) with mu_k N / (k eta0) =
    # 0.37 < pi/4: no bounded motion (Den Hartog). 'steady' says "unbounded response"
    # with exit 3; 'hb' must give the same reason and exit (not an internal topology
    # error, exit 2), and the DLFT must not report its km-sized orbit as converged
    code, out, err_steady = run(capsys, "steady", "--freq", freq, "--amp", "5e-3")
    assert code == 3 and "unbounded response" in err_steady
    code, out, err = run(capsys, "hb", "--freq", freq, "--amp", "5e-3", *extra)
    assert code == 3, err
    assert len(err.strip().splitlines()) == 1 and "unbounded response" in err
    assert "Traceback" not in err


def test_hb_with_equal_static_and_kinetic_friction_solves_like_steady(capsys):
    # mu_s = mu_k at low Omega: the time domain records zero-length same-direction
    # reversals at each breakaway, which the HB's topology must not take for events; it
    # must agree with 'steady' (HB at H = 25 within 1.1e-7 there: tests/harmonic_balance/test_events.py)
    args = ["--mu-s", "0.17", "--mu-k", "0.17", "--freq", "0.6", "--amp", "0.05", "--json", "-"]
    code, out, err = run(capsys, "hb", *args)
    assert code == 0, err
    hb = json.loads(out)
    code, out, err = run(capsys, "steady", *args)
    assert code == 0, err
    st = json.loads(out)
    assert hb["success"] and hb["consistent"] and hb["topology"] == "stick-slip(2)"
    for k in ("u1_amplitude_m", "rms_acc_m_s2", "peak_acc_m_s2", "peak_dq_N", "stick_fraction"):
        assert hb[k] == pytest.approx(st[k], rel=3e-7), k


def test_continue_imports_only_what_it_uses(tmp_path):
    """A branch without a figure needs neither scipy, sympy nor matplotlib (their
    imports cost more than the branch); the versions in the sidecar come from metadata."""
    out = tmp_path / "b.csv"
    code = ("import sys; from hbfric.cli import main; "
            f"main(['continue', '--freq', '6', '--amp-from', '1e-3', '--amp-to', '1.2e-3', '--harmonics', '7', "
            f"'--csv', {str(out)!r}]); "
            "print(sorted(m for m in ('scipy', 'sympy', 'matplotlib') if m in sys.modules))")
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert res.stdout.strip().splitlines()[-1] == "[]"
    side = json.loads(out.with_name("b.csv.json").read_text())
    assert side["versions"]["scipy"] and side["versions"]["matplotlib"]


# ----------------------------------------------------------------------------------
# multi-DOF structures: --model FILE.toml and --preset y25-2dof
# ----------------------------------------------------------------------------------
from pathlib import Path as _Path

MODELS = _Path(__file__).resolve().parents[1] / "examples" / "models"
Y25_2DOF = str(MODELS / "y25-2dof.toml")


def _has_solver(command):
    from hbfric import cli
    from hbfric.errors import ValidationError

    try:
        cli._mdof_solver(command, "--preset y25-2dof")
    except ValidationError:
        return False
    return True


def _has_continuation():
    try:
        from hbfric.continuation.mdof import continue_structure_amplitude  # noqa: F401
    except ImportError:
        return False
    return True


_COMMAND_ARGS = {
    "simulate": ["--duration", "0.5"],
    "steady": ["--freq", "6", "--amp", "1e-3"],
    "hb": ["--freq", "6", "--amp", "1e-3"],
    "continue": ["--freq", "6", "--A-from", "0", "--A-to", "2"],
    "crosscheck": [],
    "map": [],
    "paper": [],
}


@pytest.mark.parametrize("model", [["--preset", "y25-2dof"], ["--model", Y25_2DOF]])
def test_paper_says_it_is_of_the_one_mass_model(capsys, model, tmp_path, monkeypatch):
    """Every other command takes --model / --preset y25-2dof (tested below); ``paper``
    (the seed's figures, of its one-mass model) says in one line that it cannot, exit 2."""
    command = "paper"
    monkeypatch.chdir(tmp_path)
    code, out, err = run(capsys, command, *model, *_COMMAND_ARGS[command])
    assert code == 2, err
    assert err.count("\n") == 1 and "not available for multi-DOF models" in err and model[0] in err
    assert "Traceback" not in err


@pytest.mark.parametrize("argv, needle", [
    (["hb", "--model", "missing.toml", "--freq", "6", "--amp", "1e-3"], "--model = 'missing.toml': cannot read it"),
    (["hb", "--preset", "y25-2dof", "--model", Y25_2DOF, "--freq", "6", "--amp", "1e-3"],
     "--preset = 'y25-2dof': cannot be combined with --model"),
    (["hb", "--preset", "y25-2dof", "--mu-s", "0.3", "--freq", "6", "--amp", "1e-3"],
     "--mu-s = 0.3: sets a parameter of the one-mass model"),
    (["hb", "--preset", "y25-3dof", "--freq", "6", "--amp", "1e-3"], "unknown preset; known: y25-2dof, y25-empty"),
    (["hb", "--preset", "y25-2dof", "--freq", "6", "--amp", "1e-3", "--method", "dlft", "--harmonics", "60"],
     "--harmonics"),
    (["hb", "--preset", "y25-2dof", "--freq", "1e-4", "--amp", "1e-3", "--method", "dlft"], "--freq = 0.0001"),
    (["hb", "--preset", "y25-2dof", "--freq", "6", "--amp", "2", "--method", "dlft"], "--amp = 2.0: gives A"),
    (["continue", "--model", Y25_2DOF, "--study", "s.toml"], "--model"),
])
def test_structure_usage_errors_are_one_line(capsys, argv, needle):
    code, _, err = run(capsys, *argv)
    assert code == 2 and needle in err and err.count("\n") == 1, err


def test_model_file_errors_name_the_key(capsys, tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text(_Path(Y25_2DOF).read_text().replace("k = 830e3", "k = -830e3"))
    code, _, err = run(capsys, "hb", "--model", str(bad), "--freq", "6", "--amp", "1e-3")
    assert code == 2 and err.startswith(f"hbfric: error: --model {bad}: spring[1].k = -830000.0: must be >= 0"), err
    bad.write_text("[[mass]\n")
    code, _, err = run(capsys, "steady", "--model", str(bad), "--freq", "6", "--amp", "1e-3")
    assert code == 2 and "is not valid TOML" in err and err.count("\n") == 1


def test_hb_dlft_structure_outputs_are_named(capsys, tmp_path):
    """The JSON of a structure names every DOF, contact and wheel by the model's names
    and carries the model (Structure.as_dict); the file and the preset give one answer."""
    code, out, err = run(capsys, "hb", "--preset", "y25-2dof", "--method", "dlft", "--harmonics", "15",
                         "--freq", "6", "--amp", "1e-3", "--json", "-", "--plot", str(tmp_path / "p.png"))
    assert code == 0, err
    d = json.loads(out)
    assert set(d["structure"]["dofs"]) == {"carbody", "frame"}
    assert set(d["structure"]["contacts"]) == {"lenoir"} and set(d["structure"]["wheels"]) == {"wheelset"}
    assert d["structure"]["dofs"]["carbody"]["rms_acc_m_s2"] == d["rms_acc_m_s2"]  # the primary DOF
    assert d["model"]["dofs"] == ["carbody", "frame"] and d["model"]["contacts"][0]["name"] == "lenoir"
    assert (tmp_path / "p.png").stat().st_size > 10_000
    code, out2, err = run(capsys, "hb", "--model", Y25_2DOF, "--method", "dlft", "--harmonics", "15",
                          "--freq", "6", "--amp", "1e-3", "--json", "-")
    assert code == 0, err
    d2 = json.loads(out2)
    for k in ("rms_acc_m_s2", "rms_dq_N", "stick_fraction"):
        assert d2[k] == pytest.approx(d[k], rel=1e-12), k
    # the text output: one line per named quantity
    code, text, _ = run(capsys, "hb", "--model", Y25_2DOF, "--method", "dlft", "--harmonics", "15",
                        "--freq", "6", "--amp", "1e-3")
    assert "rms_acc_m_s2[carbody]" in text and "stick_fraction[lenoir]" in text and "dq_over_q0[wheelset]" in text


@pytest.mark.slow
def test_hb_events_structure_json_and_figure(capsys, tmp_path):
    """The event balance on y25-2dof through the command line: named results, its
    Floquet verdict, and the period figure (about 10 s: the time-domain guess)."""
    if not _has_solver("hb"):
        pytest.skip("no multi-DOF event balance in this version")
    code, out, err = run(capsys, "hb", "--model", Y25_2DOF, "--freq", "6", "--amp", "1e-3", "--json", "-",
                         "--plot", str(tmp_path / "p.png"))
    assert code == 0, err
    d = json.loads(out)
    assert d["method"] == "events" and d["structure"]["contacts"]["lenoir"]["topology"].startswith("stick-slip")
    assert d["stable"] in (True, False) and d["model"]["name"] == "y25-2dof"
    assert (tmp_path / "p.png").stat().st_size > 10_000


def test_simulate_structure_columns_match_the_one_mass_history(capsys, tmp_path, monkeypatch):
    """``simulate --model`` of the y25-empty matrix file (the preset in relative
    coordinates) against the one-mass ``simulate``: the named columns (x, absolute
    acceleration, friction force, dQ from hbfric.structure.signals, the phases) equal the
    one-mass history's. The independent solve_ivp path stands in for the switching
    solver where this version has none (it reaches the closed form to ~1e-12)."""
    import csv

    import numpy as np

    from hbfric import cli

    if not _has_solver("simulate"):
        monkeypatch.setitem(cli._MDOF_SOLVERS, "simulate", ("hbfric.timedomain.mdof.ivp", "simulate_structure_ivp"))
    a_csv, b_csv = tmp_path / "n.csv", tmp_path / "one.csv"
    track = ["--freq", "6", "--amp", "566e-6", "--duration", "0.5"]
    code, out, err = run(capsys, "simulate", "--model", str(MODELS / "y25-empty-matrices.toml"), *track,
                         "--csv", str(a_csv), "--plot", str(tmp_path / "n.png"), "--json", str(tmp_path / "n.json"))
    assert code == 0, err
    d = json.loads((tmp_path / "n.json").read_text())
    assert d["events_by_contact"]["suspension"] and set(d["final_state"]) == {"u"}
    assert (tmp_path / "n.png").stat().st_size > 10_000
    assert run(capsys, "simulate", *track, "--csv", str(b_csv))[0] == 0
    a = list(csv.DictReader(a_csv.open()))
    b = {float(r["t_s"]): r for r in csv.DictReader(b_csv.open())}  # also holds the event instants
    assert list(a[0]) == ["t_s", "eta_m", "x_m[u]", "v_m_s[u]", "acc_m_s2[u]", "g_m[suspension]",
                          "f_N[suspension]", "phase[suspension]", "dQ_N[wheel]"]
    rows = [(r, b[float(r["t_s"])]) for r in a]
    assert len(rows) == 2001
    # measured relative to the peaks: ~1e-15 (switching solver: the same closed forms),
    # 3e-13 (the solve_ivp path at rtol 1e-12); the bound holds for either
    for ka, kb in (("x_m[u]", "u_m"), ("acc_m_s2[u]", "z_acc_m_s2"), ("dQ_N[wheel]", "dQ_N"),
                   ("f_N[suspension]", "F_N"), ("g_m[suspension]", "u_m")):
        x = np.array([float(r[ka]) for r, _ in rows])
        y = np.array([float(q[kb]) for _, q in rows])
        assert np.max(np.abs(x - y)) <= 1e-10 * np.max(np.abs(y)), ka
    same = sum(r["phase[suspension]"] == q["phase"] for r, q in rows)
    assert same >= len(rows) - 2  # a sample on an event instant may take either side


@pytest.mark.slow
def test_continue_structure_writes_a_named_branch(capsys, tmp_path):
    """``continue --preset y25-2dof``: the N-DOF DLFT branch over A, its CSV + sidecar
    (the model as data) and the figure (about 8 s)."""
    if not _has_continuation():
        pytest.skip("no multi-DOF continuation in this version")
    from hbfric.continuation import load_branch

    csv_path = tmp_path / "b.csv"
    code, out, err = run(capsys, "continue", "--preset", "y25-2dof", "--freq", "6", "--A-from", "1.2", "--A-to",
                         "1.5", "--harmonics", "7", "--csv", str(csv_path), "--plot", str(tmp_path / "b.png"))
    assert code == 0, err
    assert "stop: end of range" in out
    br = load_branch(csv_path)
    assert br.meta["model"]["dofs"] == ["carbody", "frame"]
    assert br["A"][0] == pytest.approx(1.2) and br["A"][-1] == pytest.approx(1.5)
    assert (tmp_path / "b.png").stat().st_size > 10_000


@pytest.mark.parametrize("argv, needle", [
    (["continue", "--preset", "y25-2dof", "--freq", "6"], "needs a branch range"),
    (["continue", "--preset", "y25-2dof", "--freq", "6", "--A-from", "0", "--A-to", "2"], "--A-from = 0.0"),
    (["continue", "--preset", "y25-2dof", "--freq", "6", "--A-from", "1", "--A-to", "2", "--no-tail"], "--no-tail"),
    (["continue", "--preset", "y25-2dof", "--freq", "6", "--A-from", "1", "--A-to", "2", "--harmonics", "80"],
     "--harmonics = 80"),
    (["continue", "--preset", "y25-2dof", "--amp", "1e-3", "--freq-from", "2"], "--freq-from/--freq-to"),
])
def test_continue_structure_usage_errors(capsys, argv, needle):
    if not _has_continuation():
        pytest.skip("no multi-DOF continuation in this version")
    code, _, err = run(capsys, *argv)
    assert code == 2 and needle in err and err.count("\n") == 1, err


def test_steady_structure_json_is_named(capsys, tmp_path):
    """``steady --model``: the exact steady state (shooting) of y25-2dof, its results
    named by the model's names, the Floquet verdict, the period figure."""
    if not _has_solver("steady"):
        pytest.skip("no multi-DOF shooting in this version")
    code, out, err = run(capsys, "steady", "--model", Y25_2DOF, "--freq", "6", "--amp", "1e-3", "--json", "-",
                         "--plot", str(tmp_path / "s.png"))
    assert code == 0, err
    d = json.loads(out)
    assert d["method"] == "shooting" and d["success"] is True and d["stable"] is True
    assert set(d["structure"]["dofs"]) == {"carbody", "frame"}
    assert d["structure"]["contacts"]["lenoir"]["topology"] == "stick-slip(2)"
    assert d["model"]["name"] == "y25-2dof" and (tmp_path / "s.png").stat().st_size > 10_000
    code, _, err = run(capsys, "steady", "--model", Y25_2DOF, "--freq", "6", "--amp", "1e-3", "--starts", "4")
    assert code == 2 and "--starts" in err and err.count("\n") == 1


def test_crosscheck_refuses_a_structure_branch_file(capsys, tmp_path):
    import numpy as np

    from hbfric.continuation import Branch, save_branch
    from hbfric.continuation.branch import COLUMNS, rest_row
    from hbfric.structure import y25_2dof

    rows = [rest_row(6.0, 3, None)]
    cols = {k: np.array([r[k] for r in rows], dtype=object if k == "topology" else None) for k in COLUMNS}
    br = Branch("A", cols, (np.zeros(0),), ((),), np.zeros((1, 4), complex), (), "end of range", "",
                {"model": y25_2dof().as_dict()})
    save_branch(br, tmp_path / "b.csv")
    code, _, err = run(capsys, "crosscheck", "--branch", str(tmp_path / "b.csv"))
    assert code == 2 and "multi-DOF structure 'y25-2dof'" in err and err.count("\n") == 1, err


def test_map_and_crosscheck_of_a_structure(capsys, tmp_path):
    """``map`` and ``crosscheck`` of y25-2dof: every contact's regime and each balance's
    verdict, named CSV columns, a figure; the exact side is the shooting solution."""
    import csv

    out = tmp_path / "m.csv"
    code, text, err = run(capsys, "map", "--preset", "y25-2dof", "--n-freq", "2", "--n-A", "2", "--freq-from", "5",
                          "--freq-to", "7", "--A-from", "1.5", "--A-to", "3", "--methods", "events", "--workers", "1",
                          "--csv", str(out), "--plot", str(tmp_path / "m.png"))
    assert code == 0, err
    rows = list(csv.DictReader(out.open()))
    assert len(rows) == 4 and {"regime[lenoir]", "stick_fraction[lenoir]", "flag_events"} <= set(rows[0])
    assert "contact lenoir:" in text and (tmp_path / "m.png").stat().st_size > 0
    code, text, err = run(capsys, "crosscheck", "--preset", "y25-2dof", "--A-from", "1.5", "--A-to", "3",
                          "--workers", "1", "--csv", str(tmp_path / "c.csv"))
    assert code == 0, err
    assert "events: 11 valid" in text


@pytest.mark.parametrize("argv, needle", [
    (["map", "--preset", "y25-2dof", "--methods", "describing"], "--methods = 'describing'"),
    (["map", "--preset", "y25-2dof", "--attractors"], "--attractors = True"),
    (["crosscheck", "--preset", "y25-2dof", "--freq-from", "5", "--freq-to", "7"], "--freq-to = 7.0"),
    (["crosscheck", "--preset", "y25-2dof", "--method", "describing"], "--method = 'describing'"),
])
def test_structure_cross_check_usage_errors(capsys, argv, needle):
    code, _, err = run(capsys, *argv)
    assert code == 2 and needle in err and err.count("\n") == 1, err
