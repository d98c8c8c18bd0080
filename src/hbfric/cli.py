"""The ``hbfric`` command line.

This module owns the translation between command-line words and the Python API:
shared model and track options, one subcommand per main job, output files, and the
rule that a user mistake prints one clear line on stderr and exits with status 2
(a failed solve exits with 3), never a traceback.

Subcommands: ``simulate`` (exact time history), ``steady`` (exact periodic steady
state), ``hb`` (multi-harmonic balance), ``continue`` (response curves by
continuation; without options the paper's Fig. 8 study), ``crosscheck`` (a branch
against the exact time domain), ``map`` (the stick-slip map), ``paper`` (the seed
paper's figures).
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from collections import Counter
from pathlib import Path

import numpy as np

from . import __version__
from .errors import HbfricError, SolverError, ValidationError
from .io import (check_figure_path, check_path_text, check_writable, ensure_dir, save_result, to_json, write_atomic,
                 write_csv)
from .model import (LOCK_ZONE_RANGE, MAX_A, MAX_FRICTION_COEFFICIENT, OMEGA0_RANGE, OMEGA_RANGE, PARAMETER_RANGE,
                    Oscillator, Track, preset, preset_names)
from .structure.presets import structure_preset_names
from .validation import DLFT_MAX_HARMONICS, MAX_HARMONICS

# Each command imports the solvers, the study files and the figures it uses inside its
# own function: importing this module (every command, --help, a usage error) then
# loads neither scipy, casadi nor matplotlib, and a command pays only for what it runs.

EXIT_USAGE = 2
EXIT_SOLVE = 3


class _Parser(argparse.ArgumentParser):
    """argparse that reports a usage mistake in one line."""

    def error(self, message):  # noqa: D401 - argparse API
        self.exit(EXIT_USAGE, f"hbfric: error: {message} (see '{self.prog} --help')\n")


def _float(name):
    def conv(text):
        try:
            x = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{name} = {text!r}: must be a number") from None
        if not math.isfinite(x):
            raise argparse.ArgumentTypeError(f"{name} = {text!r}: must be finite")
        return x

    conv.__name__ = name
    return conv


def _int(name, lo=None, hi=None):
    def conv(text):
        try:
            n = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{name} = {text!r}: must be an integer") from None
        if lo is not None and n < lo:
            raise argparse.ArgumentTypeError(f"{name} = {n}: must be >= {lo}")
        if hi is not None and n > hi:
            raise argparse.ArgumentTypeError(f"{name} = {n}: must be <= {hi}")
        return n

    conv.__name__ = name
    return conv


def _path(name, allow_stdout=False):
    def conv(text):

        try:
            return check_path_text(text, name, allow_stdout=allow_stdout)
        except ValidationError as exc:
            raise argparse.ArgumentTypeError(str(exc)) from None

    conv.__name__ = name
    return conv


_MODEL_FLAGS = {"M": "--M", "m": "--m", "k": "--k", "c": "--c", "mu_s": "--mu-s", "mu_k": "--mu-k", "N": "--N"}
_TRACK_FLAGS = {"freq": "--freq", "amp": "--amp", "dither_freq": "--dither-freq", "dither_amp": "--dither-amp"}


def _preset_help() -> str:
    m = preset("y25-empty")
    return (f"y25-empty: M = {m.M:g} kg, m = {m.m:g} kg, k = {m.k:g} N/m, c = {m.c:g} N s/m, "
            f"mu_s = {m.mu_s:g}, mu_k = {m.mu_k:g}, N = {m.N:g} N (f0 = {m.f0:.4g} Hz, "
            f"z_l = {m.lock_zone * 1e3:.4g} mm)")


def _add_model_options(p, track=True):

    lo, hi = PARAMETER_RANGE
    g = p.add_argument_group(
        "model (defaults: the preset)",
        f"{_preset_help()}. M, m, k, N lie in [{lo:g}, {hi:g}], 0 < mu_k <= mu_s <= "
        f"{MAX_FRICTION_COEFFICIENT:g}, 0 <= c < 2 sqrt(k M); omega0 = sqrt(k/M) in "
        f"[{OMEGA0_RANGE[0]:g}, {OMEGA0_RANGE[1]:g}] rad/s, z_l = mu_s N/k in "
        f"[{LOCK_ZONE_RANGE[0]:g}, {LOCK_ZONE_RANGE[1]:g}] m.")
    g.add_argument("--preset", default=None, metavar="NAME",
                   help=f"built-in model: {', '.join(preset_names())} (one mass; the default y25-empty), or the "
                        f"multi-DOF {', '.join(n for n in structure_preset_names() if n not in preset_names())}")
    g.add_argument("--model", type=_path("--model"), default=None, metavar="FILE.toml",
                   help="a multi-DOF structure from a TOML model file (named masses, bodies, springs, dampers, "
                        "friction contacts, wheelsets; see the README, 'Your own structure: model files')")
    g.add_argument("--M", type=_float("--M"), metavar="KG", help="suspended mass (kg)")
    g.add_argument("--m", type=_float("--m"), metavar="KG_WHEEL", help="wheel (unsprung) mass (kg)")
    g.add_argument("--k", type=_float("--k"), metavar="N_PER_M", help="suspension stiffness (N/m)")
    g.add_argument("--c", type=_float("--c"), metavar="N_S_PER_M", help="linear viscous damping (N s/m)")
    g.add_argument("--mu-s", dest="mu_s", type=_float("--mu-s"), metavar="MU", help="static friction coefficient")
    g.add_argument("--mu-k", dest="mu_k", type=_float("--mu-k"), metavar="MU", help="kinetic friction coefficient")
    g.add_argument("--N", type=_float("--N"), metavar="NEWTON", help="normal force on the friction surfaces (N)")
    if not track:
        return

    t = p.add_argument_group(
        "track irregularity (flat without --freq/--amp)",
        f"eta = eta0 sin(2 pi f t) (+ a dither). A periodic steady state is solved for Omega = 2 pi f/omega0 in "
        f"[{OMEGA_RANGE[0]:g}, {OMEGA_RANGE[1]:g}] and A = M omega^2 eta0/(mu_s N) <= {MAX_A:g}.")
    t.add_argument("--freq", type=_float("--freq"), metavar="HZ", help="irregularity frequency (Hz)")
    t.add_argument("--amp", type=_float("--amp"), metavar="METRES", help="irregularity amplitude eta0 (m)")
    t.add_argument("--dither-freq", dest="dither_freq", type=_float("--dither-freq"), metavar="HZ",
                   help="dither frequency (Hz)")
    t.add_argument("--dither-amp", dest="dither_amp", type=_float("--dither-amp"), metavar="METRES",
                   help="dither amplitude (m)")


_CLI_NAMES = {"mu_s": "--mu-s", "mu_k": "--mu-k", "freq_hz": "--freq", "amp_m": "--amp", "A_from": "--A-from",
              "A_to": "--A-to", "f_from": "--freq-from", "f_to": "--freq-to",
              "freq": "--freq", "amp": "--amp", "dither_freq": "--dither-freq", "dither_amp": "--dither-amp",
              "M": "--M", "m": "--m", "k": "--k", "c": "--c", "N": "--N", "harmonics": "--harmonics",
              "workers": "--workers", "duration": "--duration", "u0": "--u0", "v0": "--v0", "dt": "--dt"}


def structure_from_args(args):
    """The multi-DOF :class:`~hbfric.structure.Structure` named by ``--model FILE.toml`` or
    by a multi-DOF ``--preset`` (``y25-2dof``); ``None`` for the one-mass model (the
    one-mass presets, ``y25-empty`` by default, keep the one-mass solvers)."""
    path = getattr(args, "model", None)
    name = getattr(args, "preset", None)
    if path is None and (name is None or name in preset_names()):
        return None
    if path is not None:
        if name is not None:
            raise ValidationError("--preset", name, "cannot be combined with --model (the file is the model)")
        from .structure.model_file import load_model

        try:
            s = load_model(path)
        except ValidationError as exc:
            if exc.field == "model file":
                raise ValidationError("--model", exc.value, exc.rule) from None
            raise ValidationError(f"--model {exc.field}", exc.value, exc.rule) from None
        given = f"--model {path}"
    else:
        if name not in structure_preset_names():
            raise ValidationError("--preset", name, f"unknown preset; known: "
                                  f"{', '.join(sorted(set(preset_names()) | set(structure_preset_names())))}")
        from .structure import structure_preset

        s = structure_preset(name)
        given = f"--preset {name}"
    _refuse(args, _MODEL_FLAGS, f"sets a parameter of the one-mass model; {given} is a multi-DOF structure "
                                "(change it in a model file)")
    return s


def model_from_args(args) -> Oscillator:
    if getattr(args, "model", None) is not None:
        raise ValidationError("--model", args.model, "is not available for this command")
    base = preset(args.preset or "y25-empty")
    changes = {k: getattr(args, k) for k in _MODEL_FLAGS if getattr(args, k, None) is not None}
    if "mu_k" in changes and "mu_s" not in changes and changes["mu_k"] > base.mu_s:
        raise ValidationError("--mu-k", changes["mu_k"], f"must be <= mu_s = {base.mu_s:g} (the preset's static "
                                                        "coefficient; give --mu-s too)")
    if "mu_s" in changes and "mu_k" not in changes and changes["mu_s"] < base.mu_k:
        raise ValidationError("--mu-s", changes["mu_s"], f"must be >= mu_k = {base.mu_k:g} (the preset's kinetic "
                                                        "coefficient; give --mu-k too)")
    if not changes:
        return base
    changes["name"] = f"{args.preset or 'y25-empty'}+overrides ({', '.join(f'{_MODEL_FLAGS[k][2:]}={v:g}' for k, v in changes.items())})"
    try:
        return base.with_(**changes)
    except ValidationError as exc:
        raise ValidationError(_MODEL_FLAGS.get(exc.field, exc.field), exc.value, exc.rule) from None


def track_from_args(args) -> Track:
    return Track.harmonic(args.amp, args.freq, dither_amp_m=args.dither_amp, dither_freq_hz=args.dither_freq)


def _periodic_track_from_args(args, model=None) -> Track:
    """The track of a periodic steady state: a dither must be an integer multiple of
    --freq, and the excitation must lie in the solved range (Omega, A)."""
    track = track_from_args(args)
    if args.dither_freq is not None and args.freq is not None and args.freq > 0:
        ratio = args.dither_freq / args.freq
        if abs(ratio - round(ratio)) > 1e-9 * ratio:
            raise ValidationError("--dither-freq", args.dither_freq,
                                  f"must be an integer multiple of --freq = {args.freq:g} Hz for a periodic "
                                  "steady state (use 'hbfric simulate' for any dither)")
    if model is not None and args.freq is not None:
        model.check_excitation(args.freq, amp_m=args.amp, freq_name="--freq", amp_name="--amp")
    return track


def _refuse(args, flags, why):
    """Refuse flags that the command would ignore (one line naming the first)."""
    for dest, flag in flags.items():
        v = getattr(args, dest, None)
        if v is not None and v is not False:
            raise ValidationError(flag, v, why)


def _finite_summary(out, keys, what):
    """Exit 3 (SolverError) unless every reported number is finite."""
    bad = [k for k in keys if isinstance(out.get(k), float) and not math.isfinite(out[k])]
    if bad:
        raise SolverError("not_finite", f"the {what} has non-finite results ({', '.join(f'{k} = {out[k]}' for k in bad)}): "
                          "the inputs lie outside the range double precision represents; nothing was written")


def _wheel_unloading(out) -> None:
    """Add ``wheel_unloading`` (dQ/Q0 >= 1) to a summary and warn on stderr (for a
    converged result only: a failed solve's values are not a motion)."""
    q = out.get("dq_over_q0")
    flag = bool(q is not None and math.isfinite(q) and q >= 1.0)
    out["wheel_unloading"] = flag
    solved = out.get("success") or out.get("status") == "inconsistent"
    if flag and solved:
        print(f"hbfric: warning: dQ/Q0 = {q:.3g} >= 1: the wheel unloads completely, where the model's "
              "permanent wheel-rail contact no longer holds (check --amp is in metres)", file=sys.stderr)


def _emit_json(dest, obj):

    if dest == "-":
        sys.stdout.write(to_json(obj))
    else:
        write_atomic(dest, to_json(obj), "--json")


def _check_outputs(args, names):
    """Fail early (before the work) on an unwritable output path or a figure path
    without a figure suffix."""

    for n in names:
        v = getattr(args, n, None)
        if v and v != "-":
            (check_figure_path if n.startswith("plot") else check_writable)(v, f"--{n.replace('_', '-')}")


class _Progress:
    """A one-line progress report on a terminal (silent otherwise), with the elapsed
    time and an estimate of the time left."""

    def __init__(self, label, enabled):

        self.label, self.enabled, self.t0 = label, enabled, time.monotonic()

    def __call__(self, done, total):
        if not self.enabled:
            return

        el = time.monotonic() - self.t0
        eta = el / done * (total - done) if done else math.nan
        sys.stderr.write(f"\r  {self.label}: {done}/{total} points, {el:.0f} s elapsed, "
                         f"{'?' if not math.isfinite(eta) else f'{eta:.0f} s'} left   ")
        sys.stderr.flush()

    def end(self):
        if self.enabled:
            sys.stderr.write("\n")


# -- multi-DOF structures ----------------------------------------------------------
#: The N-DOF solver of each command: (module, function). A command whose solver is not
#: part of this installation says so in one line and exits 2.
_MDOF_SOLVERS = {
    "simulate": ("hbfric.timedomain.mdof.switching", "simulate_structure"),
    "steady": ("hbfric.timedomain.mdof.shooting", "steady_state_structure"),
    "hb": ("hbfric.harmonic_balance.mdof.events", "solve_structure_hb"),
    "dlft": ("hbfric.harmonic_balance.mdof.dlft", "solve_structure_dlft"),
}
#: What a solver runs on besides its own module (shooting simulates periods).
_MDOF_NEEDS = {"steady": ("simulate",)}


def _mdof_solver(command: str, given: str):
    """The N-DOF solver of ``command``, or a ValidationError (exit 2) saying it is not
    available for multi-DOF models."""
    import importlib

    def find(cmd):
        module, attr = _MDOF_SOLVERS.get(cmd, (None, None))
        if module is None:
            return None
        try:
            return getattr(importlib.import_module(module), attr, None)
        except ImportError:
            return None

    fn = find(command)
    if fn is not None and not all(find(dep) is not None for dep in _MDOF_NEEDS.get(command, ())):
        fn = None
    if fn is None:
        raise ValidationError(_model_flag(given), given.split(" ", 1)[1],
                              f"'{command}' is not available for multi-DOF models in this version")
    return fn


def _model_flag(given: str) -> str:
    return given.split(" ", 1)[0]


def _given(args) -> str:
    """How the user named the structure: ``--model PATH`` or ``--preset NAME``."""
    return f"--model {args.model}" if getattr(args, "model", None) is not None else f"--preset {args.preset}"


def _check_structure_excitation(s, freq_hz, amp_m=None, freq_name="--freq", amp_name="--amp"):
    """A periodic steady state of structure ``s`` is solved for ``f / f1`` in
    :data:`OMEGA_RANGE` (``f1`` its lowest natural frequency with every contact slipping
    freely) and ``A <= MAX_A`` (``A`` of its first contact)."""
    if not freq_hz > 0:
        raise ValidationError(freq_name, freq_hz, "must be > 0 Hz")
    f1 = float(s.natural_frequencies_hz[0])
    lo, hi = OMEGA_RANGE
    if not lo <= freq_hz / f1 <= hi:
        raise ValidationError(freq_name, freq_hz, f"gives f/f1 = {freq_hz / f1:.3g} (f1 = {f1:.4g} Hz, the lowest "
                              f"natural frequency); a periodic steady state is solved for f/f1 in [{lo:g}, {hi:g}], "
                              f"i.e. {lo * f1:.4g} to {hi * f1:.4g} Hz")
    if amp_m is not None:
        if not amp_m >= 0:
            raise ValidationError(amp_name, amp_m, "must be >= 0 m")
        a = s.amplitude_ratio(amp_m, freq_hz)
        if a > MAX_A:
            raise ValidationError(amp_name, amp_m, f"gives A = {a:.4g}; A must be <= {MAX_A:g} "
                                  f"(eta0 <= {s.amplitude_for_ratio(MAX_A, freq_hz):.4g} m at {freq_hz:g} Hz)")


def _structure_unloading(sol, out) -> None:
    """``wheel_unloading`` of the primary wheel in ``out``, and a warning for every wheel
    of a balanced solution whose ``dQ/Q0 >= 1``."""
    _wheel_unloading(out)
    if sol.response is None or not (out.get("success") or out.get("status") == "inconsistent"):
        return
    for w in sol.response.wheels[1:]:
        if math.isfinite(w.dq_over_q0) and w.dq_over_q0 >= 1.0:
            print(f"hbfric: warning: wheel {w.name!r}: dQ/Q0 = {w.dq_over_q0:.3g} >= 1: the wheel unloads "
                  "completely, where the model's permanent wheel-rail contact no longer holds", file=sys.stderr)


def _print_structure_solution(sol, out, keys):
    for k in keys:
        print(f"{k:28s} {out.get(k)}")
    if sol.response is not None:
        for k, v in sol.response.row().items():
            print(f"{k:28s} {v}")


def _structure_period_plot(args, s, sol, track):
    """One period of ``sol``; a harmonic balance over the exact steady state (shooting)
    when this version has it and it converges (as the one-mass ``hb --plot``)."""
    from .plotting import save, structure_period_figure
    from .solution import Method

    exact = None
    if sol.method is not Method.SHOOTING:
        try:
            steady = _mdof_solver("steady", _given(args))
        except ValidationError:
            steady = None
        if steady is not None:
            from .timedomain.mdof.shooting import StructureSteadyOptions

            ref = steady(s, track, StructureSteadyOptions(n_harmonics=sol.n_harmonics))
            exact = ref if ref.success and ref.period_multiple == sol.period_multiple else None
    save(structure_period_figure(sol, exact=exact, title=f"{s.name}: {args.freq:g} Hz, η0 = {args.amp * 1e6:.1f} µm, "
                                            f"A = {sol.A:.3f} ({sol.method})"), args.plot, "--plot")


def _simulate_structure(args, s) -> int:
    """``simulate`` of a multi-DOF structure, from rest."""
    simulate_structure = _mdof_solver("simulate", _given(args))
    _check_outputs(args, ("csv", "plot", "json"))
    track = track_from_args(args)
    if args.u0 or args.v0:
        raise ValidationError("--u0" if args.u0 else "--v0", args.u0 or args.v0,
                              "is the one-mass model's initial state; a multi-DOF structure starts at rest")
    if args.dt is not None and not args.csv:
        raise ValidationError("--dt", args.dt, "sets the step of the --csv time history: give --csv too")
    if args.dt is not None and not args.dt > 0:
        raise ValidationError("--dt", args.dt, "must be > 0 s")
    if not args.duration > 0:
        raise ValidationError("--duration", args.duration, "must be > 0 s")
    f_max = max([float(s.natural_frequencies_hz[-1])] + [c.freq_hz for c in track.components])
    if args.duration * f_max > MAX_CYCLES:
        raise ValidationError("--duration", args.duration,
                              f"spans {args.duration * f_max:.3g} cycles of the fastest motion ({f_max:.4g} Hz); at "
                              f"most {MAX_CYCLES:g}")
    n_samples = (args.duration / args.dt + 1) if args.dt else max(2001, args.duration * 2000 + 1)
    if args.csv and n_samples > MAX_SAMPLES:
        raise ValidationError("--dt" if args.dt else "--duration", args.dt or args.duration,
                              f"the --csv time history would have {n_samples:.3g} samples; at most {MAX_SAMPLES:.0e}")
    traj = simulate_structure(s, track, args.duration)
    by_contact = {c: Counter() for c in s.contact_names}
    for ev in traj.events:
        by_contact[s.contact_names[int(ev.contact)]][str(ev.kind)] += 1
    x_end, v_end = np.asarray(traj.final_x, float), np.asarray(traj.final_v, float)
    from .timedomain import PHASE_NAMES

    summary = {
        "n_events": len(traj.events),
        "events_by_contact": {c: dict(k) for c, k in by_contact.items()},
        "final_state": {d: {"x_m": float(x_end[i]), "v_m_s": float(v_end[i])} for i, d in enumerate(s.dofs)},
        "final_phase": {c: PHASE_NAMES[int(p)] for c, p in zip(s.contact_names, traj.final_mode)},
        "duration_s": args.duration,
        "model": s.as_dict(),
        "track": track.as_list(),
    }
    _finite_summary({f"x_m[{d}]": float(x_end[i]) for i, d in enumerate(s.dofs)}, [f"x_m[{d}]" for d in s.dofs],
                    "time history")
    if args.csv or args.plot:
        n = int(n_samples) if args.csv else 4001
        t = np.arange(n) * args.dt if args.dt else np.linspace(0.0, args.duration, n)
        cols = _structure_columns(s, track, t, traj.evaluate(t))
        if args.csv:
            write_csv(args.csv, cols)
        if args.plot:
            from .plotting import save, structure_time_history_figure

            save(structure_time_history_figure(s, cols, title=f"hbfric simulate: {s.name}"), args.plot, "--plot")
    if args.json:
        _emit_json(args.json, summary)
    else:
        print(f"{summary['n_events']} events; " + "; ".join(
            f"{d}: x(t_end) = {v['x_m']:.6e} m" for d, v in summary["final_state"].items()))
    return 0


def _structure_columns(s, track, t, ev) -> dict:
    """The named CSV columns of a structure's time history: ``t_s``, per DOF
    ``x_m[dof]``, ``v_m_s[dof]``, ``acc_m_s2[dof]`` (absolute; ``rad`` for a rotation), per
    contact ``g_m[c]``, ``f_N[c]``, ``phase[c]`` (``stick``, ``slip+``, ``slip-`` as the
    one-mass history), per wheel ``dQ_N[wheel]``, and ``eta_m``."""
    from .structure.signals import absolute_acceleration, as_samples, wheel_loads
    from .timedomain import PHASE_NAMES

    nt, n, m = t.size, s.n_dofs, s.n_contacts
    x = as_samples(ev["x"], nt, n, "x")
    v = as_samples(ev["v"], nt, n, "v")
    acc = absolute_acceleration(s, track, t, ev["a"])
    g = as_samples(ev["g"], nt, m, "g")
    f = as_samples(ev["f"], nt, m, "f")
    mode = np.asarray(ev["mode"]).reshape(nt, m) if np.asarray(ev["mode"]).size == nt * m else None
    from .structure.signals import dof_unit

    unit = {d: dof_unit(d) for d in s.dofs}
    cols = {"t_s": t, "eta_m": track.displacement(t)}
    for i, d in enumerate(s.dofs):
        cols[f"x_{unit[d]}[{d}]"] = x[:, i]
        cols[f"v_{unit[d]}_s[{d}]"] = v[:, i]
        cols[f"acc_{unit[d]}_s2[{d}]"] = acc[:, i]
    for j, c in enumerate(s.contact_names):
        cols[f"g_m[{c}]"] = g[:, j]
        cols[f"f_N[{c}]"] = f[:, j]
        if mode is not None:
            cols[f"phase[{c}]"] = [PHASE_NAMES[int(p)] for p in mode[:, j]]
    if s.wheels:
        dq = wheel_loads(s, track, t, x, v, f)
        for l, w in enumerate(s.wheels):
            cols[f"dQ_N[{w.name}]"] = dq[:, l]
    return cols


def _steady_structure(args, s) -> int:
    steady_state_structure = _mdof_solver("steady", _given(args))
    _check_outputs(args, ("plot", "json"))
    if args.freq is None or args.amp is None:
        raise ValidationError("--freq/--amp", None, "a steady state needs both --freq (Hz) and --amp (m)")
    if args.starts > 1:
        raise ValidationError("--starts", args.starts, "the attractor search is not available for multi-DOF models "
                                                       "in this version (the steady state from rest is)")
    track = _periodic_track_from_args(args)
    _check_structure_excitation(s, args.freq, args.amp)
    from .timedomain.mdof.shooting import StructureSteadyOptions

    sol = steady_state_structure(s, track, StructureSteadyOptions(n_harmonics=args.harmonics))
    return _report_structure_solution(args, s, sol, track, "steady state")


def _hb_structure(args, s) -> int:
    _check_outputs(args, ("plot", "json"))
    if args.freq is None or args.amp is None:
        raise ValidationError("--freq/--amp", None, "harmonic balance needs both --freq (Hz) and --amp (m)")
    if args.method == "dlft" and args.harmonics > DLFT_MAX_HARMONICS:
        raise ValidationError("--harmonics", args.harmonics, f"must be <= {DLFT_MAX_HARMONICS} with --method dlft")
    if args.method == "dlft" and args.no_tail:
        raise ValidationError("--no-tail", True, "is an option of the event balance (--method events)")
    solver = _mdof_solver("hb" if args.method == "events" else "dlft", _given(args))
    track = _periodic_track_from_args(args)
    _check_structure_excitation(s, args.freq, args.amp)
    if args.method == "events":
        from .harmonic_balance.mdof.events import StructureEventsOptions

        try:
            sol = solver(s, track, StructureEventsOptions(harmonics=args.harmonics, tail=not args.no_tail))
        except ValidationError as exc:
            if exc.field != "guess" and not exc.field.startswith("events["):
                raise
            # the balance's own guess (read off the time domain) is not a user input: a
            # failed solve, e.g. where every contact is locked and there is no event to balance
            raise SolverError("no_guess", f"the event balance found no starting topology ({exc}); "
                                          "try --method dlft") from None
    else:
        from .harmonic_balance import DLFTOptions

        sol = solver(s, track, DLFTOptions(harmonics=args.harmonics))
    return _report_structure_solution(args, s, sol, track, "harmonic balance")


def _report_structure_solution(args, s, sol, track, what) -> int:
    from .solution import Status

    out = sol.summary()
    out["model"] = s.as_dict()
    out["track"] = track.as_list()
    balanced = sol.status in (Status.CONVERGED, Status.INCONSISTENT)
    if balanced:
        _finite_summary(out, _RESULT_KEYS, what)
    _structure_unloading(sol, out)
    if args.plot and balanced:
        _structure_period_plot(args, s, sol, track)
    if args.json:
        _emit_json(args.json, out)
    else:
        _print_structure_solution(sol, out, ("A", "topology", "period_multiple", "max_abs_multiplier", "stable",
                                             "residual", "iterations", "status"))
    if not balanced:
        why = sol.message[len("not converged: "):] if sol.message.startswith("not converged: ") else sol.message
        print(f"hbfric: error: {what} not converged: {why}", file=sys.stderr)
        return EXIT_SOLVE
    if not sol.consistent:
        print(f"hbfric: warning: the solution violates its topology: {'; '.join(sol.violations)}", file=sys.stderr)
    if out.get("stable") is False:
        print(f"hbfric: warning: this periodic orbit is unstable (max |Floquet multiplier| "
              f"{out.get('max_abs_multiplier'):.4g} > 1): the motion does not settle on it", file=sys.stderr)
    return 0


def _continue_structure(args, s) -> int:
    """``continue`` of a multi-DOF structure: one branch over A (or the amplitude in m)
    at --freq, or over the frequency at --amp, by the N-DOF DLFT continuation."""
    given = _given(args)
    try:
        from .continuation.mdof import continue_structure_amplitude, continue_structure_frequency
    except ImportError:
        _unavailable_for_structure(args, "continue")
    from .continuation import ContinuationOptions, save_branch
    from .harmonic_balance import DLFTOptions
    from .io.study import BranchSpec, branch_file_stem

    _refuse(args, {"dither_freq": "--dither-freq", "dither_amp": "--dither-amp"},
            "a response curve is computed for a single-harmonic track (use 'hbfric steady' for a dither)")
    if args.study:
        raise ValidationError(_model_flag(given), given.split(" ", 1)[1],
                              "cannot be combined with --study (a study file holds a one-mass model)")
    if args.no_tail:
        raise ValidationError("--no-tail", True, "the multi-DOF continuation follows the DLFT, which has no tail")
    H = 25 if args.harmonics is None else args.harmonics
    if H > DLFT_MAX_HARMONICS:
        raise ValidationError("--harmonics", H, f"must be <= {DLFT_MAX_HARMONICS} (the multi-DOF continuation "
                                                "follows the DLFT)")
    given_range = {d: getattr(args, d) for d in _BRANCH_FLAGS if getattr(args, d) is not None}
    if not given_range:
        raise ValidationError("--A-from/--A-to", None, f"a multi-DOF model ({given}) needs a branch range "
                              "(--freq with --A-from/--A-to or --amp-from/--amp-to, or --amp with "
                              "--freq-from/--freq-to); the default study is the one-mass model's")
    if args.out is not None and args.csv:
        raise ValidationError("--out", args.out, "is not used with --csv (a single branch is written to --csv)")
    freq_flags = {k for k in given_range if k.startswith("freq")}
    if freq_flags and set(given_range) - freq_flags:
        k = sorted(set(given_range) - freq_flags)[0]
        raise ValidationError(_BRANCH_FLAGS[k], given_range[k], "cannot be combined with --freq-from/--freq-to "
                                                                "(a branch runs over one parameter)")
    if freq_flags:
        if args.freq is not None:
            raise ValidationError("--freq", args.freq, "cannot be combined with --freq-from/--freq-to")
        if args.amp is None or args.freq_from is None or args.freq_to is None:
            raise ValidationError("--freq-from/--freq-to", None, "a frequency branch needs --amp, --freq-from and "
                                                                 "--freq-to")
        for flag, f in (("--freq-from", args.freq_from), ("--freq-to", args.freq_to)):
            _check_structure_excitation(s, f, args.amp, freq_name=flag)
        if not args.amp > 0:
            raise ValidationError("--amp", args.amp, "must be > 0 m")
        spec = BranchSpec("frequency", amp_m=args.amp, freq_from_hz=args.freq_from, freq_to_hz=args.freq_to)
    else:
        if args.freq is None:
            raise ValidationError("--freq", None, "an amplitude branch needs --freq (Hz)")
        if args.amp is not None:
            raise ValidationError("--amp", args.amp, "cannot be combined with an amplitude range")
        _check_structure_excitation(s, args.freq)
        in_m = {"amp_from", "amp_to"} & set(given_range)
        if in_m and {"A_from", "A_to"} & set(given_range):
            k = sorted(in_m)[0]
            raise ValidationError(_BRANCH_FLAGS[k], given_range[k], "cannot be combined with --A-from/--A-to")
        if in_m:
            if args.amp_from is None or args.amp_to is None:
                raise ValidationError("--amp-from/--amp-to", None, "give both (m)")
            for flag, v in (("--amp-from", args.amp_from), ("--amp-to", args.amp_to)):
                _check_structure_excitation(s, args.freq, v, amp_name=flag)
            a0, a1 = s.amplitude_ratio(args.amp_from, args.freq), s.amplitude_ratio(args.amp_to, args.freq)
            flags = ("--amp-from", "--amp-to")
        else:
            if args.A_from is None or args.A_to is None:
                raise ValidationError("--A-from/--A-to", None, "give both")
            a0, a1 = args.A_from, args.A_to
            flags = ("--A-from", "--A-to")
        for flag, v in zip(flags, (a0, a1)):
            if not 0 < v <= MAX_A:
                raise ValidationError(flag, v, f"gives A = {v:.4g}; the multi-DOF continuation needs 0 < A <= "
                                               f"{MAX_A:g}")
        if a0 == a1:
            raise ValidationError(flags[1], a1, "must differ from the start of the range")
        spec = BranchSpec("amplitude", freq_hz=args.freq, A_from=a0, A_to=a1)
    csv_path = Path(args.csv) if args.csv else Path(ensure_dir(args.out or "hbfric-out", "--out")) / \
        f"{branch_file_stem(spec)}.csv"
    _check_outputs(type("A", (), {"csv": str(csv_path), "plot": args.plot})(), ("csv", "plot"))
    if args.plot_multipliers:
        raise ValidationError("--plot-multipliers", args.plot_multipliers, "the multi-DOF DLFT continuation "
                                                                             "computes no Floquet multipliers")
    opts = ContinuationOptions.from_flat(harmonics=H)
    dlft = DLFTOptions(harmonics=H)
    prog = _BranchProgress(spec.label, sys.stderr.isatty())
    if spec.kind == "amplitude":
        br = continue_structure_amplitude(s, spec.freq_hz, spec.A_from, spec.A_to, opts, dlft=dlft, progress=prog)
    else:
        br = continue_structure_frequency(s, spec.amp_m, spec.freq_from_hz, spec.freq_to_hz, opts, dlft=dlft,
                                          progress=prog)
    prog.done(br)
    _check_branch_finite(br, spec.label)
    save_branch(br, csv_path)
    print(f"{spec.label}: {len(br)} points, stop: {br.stop_reason}; {csv_path} (+ .json)")
    for sp in br.special:
        if sp.kind != "end":
            where = f"A = {sp.A:.10g}" if br.parameter == "A" else f"{sp.parameter:.10g} Hz (A = {sp.A:.6g})"
            print(f"    {sp.kind} at {where}: {sp.detail}")
    _warn_branch_unloading(br, spec.label)
    if args.plot:
        from .plotting import save, structure_response_figure

        save(structure_response_figure([br], [spec.label], x=br.parameter,
                                       title=f"{s.name}: response curve (DLFT, H = {H})"), args.plot, "--plot")
        print(f"figure: {args.plot}")
    if br.stop_reason != "end of range":
        print(f"hbfric: error: branch stopped early ({br.stop_reason}): {br.message}", file=sys.stderr)
        return EXIT_SOLVE
    return 0


def _unavailable_for_structure(args, command) -> None:
    """Raise the one-line refusal of a command that has no multi-DOF form."""
    given = _given(args)
    raise ValidationError(_model_flag(given), given.split(" ", 1)[1],
                          f"'{command}' is not available for multi-DOF models in this version")


# -- simulate -------------------------------------------------------------------
#: Largest CSV time history ``simulate`` writes (samples; ~200 bytes each as text).
MAX_SAMPLES = 10_000_000
#: Longest ``simulate`` run, in cycles of the fastest motion (the natural frequency or
#: the fastest track component): up to about four events per cycle at ~0.25 ms each.
MAX_CYCLES = 25_000
#: Largest initial deflection of ``simulate``, in lock zones (its rate: times omega0).
MAX_INITIAL = 1e6


def cmd_simulate(args) -> int:
    s = structure_from_args(args)
    if s is not None:
        return _simulate_structure(args, s)
    from .timedomain import PHASE_NAMES, simulate

    _check_outputs(args, ("csv", "plot", "json"))
    model, track = model_from_args(args), track_from_args(args)
    if args.dt is not None and not args.csv:
        raise ValidationError("--dt", args.dt, "sets the step of the --csv time history: give --csv too")
    if args.dt is not None and not args.dt > 0:
        raise ValidationError("--dt", args.dt, "must be > 0 s")
    if not args.duration > 0:
        raise ValidationError("--duration", args.duration, "must be > 0 s")
    f_max = max([model.f0] + [c.freq_hz for c in track.components])
    if args.duration * f_max > MAX_CYCLES:
        raise ValidationError("--duration", args.duration,
                              f"spans {args.duration * f_max:.3g} cycles of the fastest motion ({f_max:.4g} Hz); at "
                              f"most {MAX_CYCLES:g} (about {4 * MAX_CYCLES:.0e} events, a minute of computing)")
    zl, w0 = model.lock_zone, model.omega0
    for flag, v, bound, unit in (("--u0", args.u0, MAX_INITIAL * zl, "m"), ("--v0", args.v0, MAX_INITIAL * zl * w0, "m/s")):
        if abs(v) > bound:
            raise ValidationError(flag, v, f"must lie within +-{bound:.4g} {unit} ({MAX_INITIAL:g} lock zones"
                                           f"{' times omega0' if flag == '--v0' else ''})")
    if args.csv:
        n_samples = args.duration / args.dt + 1 if args.dt else max(2001, args.duration * 2000 + 1)
        if n_samples > MAX_SAMPLES:
            raise ValidationError("--dt" if args.dt else "--duration", args.dt or args.duration,
                                  f"the --csv time history would have {n_samples:.3g} samples (about "
                                  f"{n_samples * 200 / 2**30:.3g} GiB); at most {MAX_SAMPLES:.0e}: raise --dt "
                                  "or shorten --duration")
    traj = simulate(model, track, args.duration, u0=args.u0, v0=args.v0)
    summary = {
        "stopped": bool(traj.stopped),
        "stop_time_s": traj.stop_time,
        "final_u_m": traj.final_u,
        "final_v_m_s": traj.final_v,
        "n_events": traj.n_events,
        "events_by_kind": dict(Counter(traj.events.kind)),
        "duration_s": args.duration,
        "lock_zone_m": model.lock_zone,
        "model": model.as_dict(),
        "track": track.as_list(),
    }
    _finite_summary(summary, ("final_u_m", "final_v_m_s"), "time history")
    if args.csv:
        st = traj.sample(dt=args.dt) if args.dt else traj.sample(n=max(2001, int(args.duration * 2000) + 1))
        write_csv(args.csv, {
            "t_s": st.t, "u_m": st.u, "v_m_s": st.v, "a_m_s2": st.a, "z_acc_m_s2": st.z_acc,
            "F_N": st.F, "dQ_N": st.dQ, "eta_m": st.eta, "phase": [PHASE_NAMES[int(p)] for p in st.phase],
        })
    if args.plot:
        from .plotting import save, time_history_figure

        qty = ("u", "acc", "dq") if not track.is_flat and track.primary.freq_hz < 50 else ("u",)
        save(time_history_figure(traj, quantities=qty, title=f"hbfric simulate: {model.name}"), args.plot, "--plot")
    if args.json:
        _emit_json(args.json, summary)
    else:
        stop = f"stops at t = {traj.stop_time:.6g} s" if traj.stopped else "does not come to rest"
        print(f"{traj.n_events} events; the motion {stop}; u(t_end) = {traj.final_u:.6e} m")
    return 0


# -- steady -----------------------------------------------------------------------
_RESULT_KEYS = ("A", "rms_acc_m_s2", "peak_acc_m_s2", "rms_dq_N", "peak_dq_N", "dq_over_q0", "u1_amplitude_m",
                "stick_fraction")


def cmd_steady(args) -> int:
    s = structure_from_args(args)
    if s is not None:
        return _steady_structure(args, s)
    from .timedomain import SteadyOptions, steady_state

    _check_outputs(args, ("plot", "json"))
    if args.freq is None or args.amp is None:
        raise ValidationError("--freq/--amp", None, "a steady state needs both --freq (Hz) and --amp (m)")
    model = model_from_args(args)
    track = _periodic_track_from_args(args, model)
    opts = SteadyOptions(n_harmonics=args.harmonics)
    ss = steady_state(model, track, opts)
    out = ss.summary()
    out["model"] = model.as_dict()
    out["track"] = track.as_list()
    if ss.success:
        _finite_summary(out, _RESULT_KEYS, "steady state")
    _wheel_unloading(out)
    if args.starts > 1:
        from .timedomain import find_attractors, mirror_of

        found = [a for a in find_attractors(model, track, options=opts, n_starts=args.starts) if a.success]
        out["attractors"] = []
        for i, a in enumerate(found):
            d = a.summary()
            d["mirror_of"] = next((j + 1 for j in range(i) if mirror_of(a, found[j])), None)
            out["attractors"].append(d)
    if args.plot and ss.success:
        from .plotting import save, time_history_figure

        save(time_history_figure(ss.detail.trajectory, quantities=("u", "acc", "dq"),
                                 title=f"steady state: {args.freq:g} Hz, η0 = {args.amp * 1e6:.1f} µm, A = {ss.A:.3f}"),
             args.plot, "--plot")
    if args.json:
        _emit_json(args.json, out)
    else:
        for k in ("A", "rms_acc_m_s2", "peak_acc_m_s2", "rms_dq_N", "peak_dq_N", "dq_over_q0", "wheel_unloading",
                  "u1_amplitude_m", "stick_fraction", "stick_intervals_per_period", "period_multiple",
                  "max_abs_multiplier", "stable", "success"):
            print(f"{k:28s} {out[k]}")
        for i, a in enumerate(out.get("attractors", [])):
            print(f"attractor {i + 1}: {'locked' if a['locked'] else str(a['stick_intervals_per_period']) + ' stick(s)'}"
                  f", period {a['period_multiple']} T, u1 = {a['u1_amplitude_m']:.6g} m, "
                  f"max |multiplier| = {a['max_abs_multiplier']:.4g}"
                  + (f" (the mirror image -u(t + T/2) of attractor {a['mirror_of']})" if a["mirror_of"] else ""))
    if not ss.success:
        print(f"hbfric: error: steady state not converged: {ss.message}", file=sys.stderr)
        return EXIT_SOLVE
    return 0


# -- hb -----------------------------------------------------------------------------
def cmd_hb(args) -> int:
    s = structure_from_args(args)
    if s is not None:
        return _hb_structure(args, s)
    _check_outputs(args, ("plot", "json"))
    if args.freq is None or args.amp is None:
        raise ValidationError("--freq/--amp", None, "harmonic balance needs both --freq (Hz) and --amp (m)")
    model = model_from_args(args)
    track = _periodic_track_from_args(args, model)
    if args.method == "dlft" and args.harmonics > DLFT_MAX_HARMONICS:
        raise ValidationError("--harmonics", args.harmonics, f"must be <= {DLFT_MAX_HARMONICS} with --method dlft")
    if args.method == "events":
        from .harmonic_balance import HBOptions, solve_hb

        sol = solve_hb(model, track, HBOptions(harmonics=args.harmonics, tail=not args.no_tail))
    else:
        from .harmonic_balance import DLFTOptions, solve_dlft

        sol = solve_dlft(model, track, DLFTOptions(harmonics=args.harmonics))
    from .solution import Status

    out = sol.summary()
    out["model"] = model.as_dict()
    out["track"] = track.as_list()
    balanced = sol.status in (Status.CONVERGED, Status.INCONSISTENT)
    if balanced:
        _finite_summary(out, _RESULT_KEYS, "harmonic balance")
    _wheel_unloading(out)
    if args.plot and balanced:
        from .plotting import hb_period_figure, save
        from .timedomain import steady_state

        save(hb_period_figure(sol, exact=steady_state(model, track)), args.plot, "--plot")
    if args.json:
        _emit_json(args.json, out)
    else:
        for k in ("A", "topology", "rms_acc_m_s2", "peak_acc_m_s2", "rms_dq_N", "peak_dq_N", "dq_over_q0",
                  "wheel_unloading", "u1_amplitude_m", "stick_fraction", "period_multiple", "max_abs_multiplier",
                  "stable", "residual", "iterations", "status"):
            print(f"{k:28s} {out.get(k)}")
    if not balanced:
        why = sol.message[len("not converged: "):] if sol.message.startswith("not converged: ") else sol.message
        print(f"hbfric: error: harmonic balance not converged: {why}", file=sys.stderr)
        return EXIT_SOLVE
    if not sol.consistent:
        print(f"hbfric: warning: the solution violates its topology: {'; '.join(sol.violations)}", file=sys.stderr)
    if out.get("stable") is False:
        print(f"hbfric: warning: this periodic orbit is unstable (max |Floquet multiplier| "
              f"{out.get('max_abs_multiplier'):.4g} > 1): the motion does not settle on it", file=sys.stderr)
    return 0


# -- continue -------------------------------------------------------------------------
class _BranchProgress:
    """A one-line progress report of a continuation on a terminal (silent otherwise)."""

    def __init__(self, label, enabled):
        self.label, self.enabled = label, enabled

    def __call__(self, n, lam):
        if self.enabled:
            sys.stderr.write(f"\r  {self.label}: {n} points, parameter {lam:.5g}   ")
            sys.stderr.flush()

    def done(self, br):
        if self.enabled:
            sys.stderr.write(f"\r  {self.label}: {len(br)} points, {br.stop_reason}            \n")


_BRANCH_FLAGS = {"amp_from": "--amp-from", "amp_to": "--amp-to", "A_from": "--A-from", "A_to": "--A-to",
                 "freq_from": "--freq-from", "freq_to": "--freq-to"}


def _check_spec_range(model, spec):
    """The branch's whole range must lie in the solved range (Omega, A)."""

    if spec.kind == "amplitude":
        for flag, v in (("--A-from", spec.A_from), ("--A-to", spec.A_to)):
            if not v >= 0:
                raise ValidationError(flag, v, "must be >= 0")
            if v > MAX_A:
                raise ValidationError(flag, v, f"must be <= {MAX_A:g} (A beyond it is far past wheel unloading)")
        model.check_excitation(spec.freq_hz, freq_name="--freq")
    else:
        if not spec.amp_m > 0:
            raise ValidationError("--amp", spec.amp_m, "must be > 0 m")
        for flag, f in (("--freq-from", spec.freq_from_hz), ("--freq-to", spec.freq_to_hz)):
            model.check_excitation(f, amp_m=spec.amp_m, freq_name=flag, amp_name="--amp")


def _study_from_args(args):
    from .continuation import ContinuationOptions
    from .io.study import BranchSpec, Study, default_study, load_study

    _refuse(args, {"dither_freq": "--dither-freq", "dither_amp": "--dither-amp"},
            "a response curve is computed for a single-harmonic track (use 'hbfric steady' for a dither)")
    given = {d: getattr(args, d) for d in _BRANCH_FLAGS if getattr(args, d) is not None}
    if args.study:
        if given:
            raise ValidationError(_BRANCH_FLAGS[next(iter(given))], next(iter(given.values())),
                                  "cannot be combined with --study (the study file holds the branches)")
        _refuse(args, {**_MODEL_FLAGS, "freq": "--freq", "amp": "--amp", "csv": "--csv", "out": "--out"},
                "cannot be combined with --study (put it in the study file)")
        if args.preset is not None:
            raise ValidationError("--preset", args.preset, "cannot be combined with --study (put it in [model])")
        if args.model is not None:
            raise ValidationError("--model", args.model, "cannot be combined with --study (a study file holds a "
                                                         "one-mass model)")
        if args.harmonics is not None or args.no_tail:
            raise ValidationError("--harmonics" if args.harmonics is not None else "--no-tail",
                                  args.harmonics if args.harmonics is not None else True,
                                  "cannot be combined with --study (put it in [options])")
        return load_study(args.study), None
    model = model_from_args(args)
    opts = ContinuationOptions.from_flat(harmonics=25 if args.harmonics is None else args.harmonics, tail=not args.no_tail)
    out_dir = args.out or "hbfric-out"
    if not given:
        _refuse(args, {"freq": "--freq", "amp": "--amp"},
                "needs a branch range (--A-from/--A-to or --amp-from/--amp-to with --freq, or --freq-from/--freq-to "
                "with --amp); without one the default study (6 and 9 Hz) runs")
        _refuse(args, {"csv": "--csv"}, "needs a branch range (e.g. --freq 6 --A-from 0 --A-to 5); the default "
                                        "study writes one CSV per branch into --out")
        st = default_study(out_dir)
        return Study(model, st.branches, opts, out_dir, st.plot), None
    if args.out is not None and args.csv:
        raise ValidationError("--out", args.out, "is not used with --csv (a single branch is written to --csv)")
    freq_flags = {k for k in given if k.startswith("freq")}
    amp_flags = set(given) - freq_flags
    if freq_flags and amp_flags:
        raise ValidationError(_BRANCH_FLAGS[sorted(amp_flags)[0]], given[sorted(amp_flags)[0]],
                              "cannot be combined with --freq-from/--freq-to (a branch runs over one parameter)")
    if freq_flags:
        if args.freq is not None:
            raise ValidationError("--freq", args.freq, "cannot be combined with --freq-from/--freq-to "
                                                       "(a frequency branch runs over the range)")
        if args.amp is None or args.freq_from is None or args.freq_to is None:
            raise ValidationError("--freq-from/--freq-to", None, "a frequency branch needs --amp, --freq-from and --freq-to")
        spec = BranchSpec("frequency", amp_m=args.amp, freq_from_hz=args.freq_from, freq_to_hz=args.freq_to)
    else:
        if args.freq is None:
            raise ValidationError("--freq", None, "an amplitude branch needs --freq (Hz)")
        if args.amp is not None:
            raise ValidationError("--amp", args.amp, "cannot be combined with an amplitude range "
                                                     "(--A-from/--A-to or --amp-from/--amp-to)")
        in_m = {"amp_from", "amp_to"} & set(given)
        in_A = {"A_from", "A_to"} & set(given)
        if in_m and in_A:
            raise ValidationError(_BRANCH_FLAGS[sorted(in_m)[0]], given[sorted(in_m)[0]],
                                  "cannot be combined with --A-from/--A-to (give the range one way)")
        model.check_excitation(args.freq, freq_name="--freq")
        if in_m:
            if args.amp_from is None or args.amp_to is None:
                raise ValidationError("--amp-from/--amp-to", None, "give both (m)")
            for name, v in (("--amp-from", args.amp_from), ("--amp-to", args.amp_to)):
                if v < 0:
                    raise ValidationError(name, v, "must be >= 0 m")
                model.check_excitation(args.freq, amp_m=v, freq_name="--freq", amp_name=name)
            a0 = model.amplitude_ratio(args.amp_from, args.freq)
            a1 = model.amplitude_ratio(args.amp_to, args.freq)
        else:
            if args.A_from is None or args.A_to is None:
                raise ValidationError("--A-from/--A-to", None, "give both")
            a0, a1 = args.A_from, args.A_to
        spec = BranchSpec("amplitude", freq_hz=args.freq, A_from=a0, A_to=a1)
    _check_spec_range(model, spec)
    return Study(model, (spec,), opts, out_dir, ""), spec


def _branch_title(study):
    return (f"{study.model.name}: response curves (H = {study.options.hb.harmonics}"
            f"{', tailed' if study.options.hb.tail else ', truncated'} harmonic balance)")


def cmd_continue(args) -> int:
    s = structure_from_args(args)
    if s is not None:
        return _continue_structure(args, s)
    from .continuation import save_branch
    from .io.study import branch_file_stem, run_branch

    study, single = _study_from_args(args)
    _check_outputs(args, ("csv", "plot", "plot_multipliers"))
    if single is None and study.plot and not args.plot:

        check_path_text(study.plot, "output.plot" if args.study else "plot")
    interactive = sys.stderr.isatty()
    out = None
    targets = []
    for spec in study.branches:
        if single is not None and args.csv:
            targets.append(Path(args.csv))
        else:
            out = out or ensure_dir(study.out_dir, "--out" if not args.study else "output.dir")
            targets.append(Path(out) / f"{branch_file_stem(spec)}.csv")
    for t in targets:
        _check_outputs(type("A", (), {"csv": str(t)})(), ("csv",))
    plot = args.plot if single is not None else (args.plot or (str(Path(study.out_dir) / study.plot) if study.plot else None))
    if plot:
        _check_outputs(type("A", (), {"plot": plot})(), ("plot",))
    branches, labels, paths = [], [], []
    for spec, csv_path in zip(study.branches, targets):
        prog = _BranchProgress(spec.label, interactive)
        br = run_branch(study, spec, progress=prog)
        prog.done(br)
        _check_branch_finite(br, spec.label)
        save_branch(br, csv_path)
        branches.append(br)
        labels.append(spec.label)
        paths.append(csv_path)
        print(f"{spec.label}: {len(br)} points, stop: {br.stop_reason}; {csv_path} (+ .json)")
        for sp in br.special:
            if sp.kind != "end":
                where = f"A = {sp.A:.10g}" if br.parameter == "A" else f"{sp.parameter:.10g} Hz (A = {sp.A:.6g})"
                print(f"    {sp.kind} at {where}: {sp.detail}")
        for stem, child, depth in _switched_files(br, csv_path.stem):  # written beside it by save_branch
            src = child.meta.get("switched_from", {})
            k = int(child.meta.get("period_multiple", 1))
            what = f"period-{k} orbits (period {k} T)" if k > 1 else "period-1 orbits"
            at = f" at the {src['kind']} point" if "kind" in src else ""
            where = f" ({src['parameter']:.10g})" if "parameter" in src else ""
            print(f"    {'  ' * depth}switched{at}{where} onto {stem}.csv ({what}): {len(child)} points, "
                  f"stop: {child.stop_reason}")
        _warn_branch_unloading(br, spec.label)
    if plot:
        from .plotting import response_figure, save

        title = _branch_title(study)
        groups = {}
        for b, lab in zip(branches, labels):
            groups.setdefault(b.parameter, []).append((b, lab))
            for stem, child, _ in _switched_files(b, ""):  # the branches switched onto at bifurcations
                groups[b.parameter].append((child, f"{lab} ({stem.lstrip('_')})"))
        for param, items in groups.items():
            # one figure per kind of branch (over A, over frequency): a shared x axis
            # would draw an amplitude branch as a vertical line
            path = Path(plot)
            if len(groups) > 1:
                path = path.with_name(f"{path.stem}_{'amplitude' if param == 'A' else 'frequency'}{path.suffix}")
            save(response_figure([b for b, _ in items], [lab for _, lab in items], x=param, title=title),
                 path, "--plot")
            print(f"figure: {path}")
    if args.plot_multipliers:
        from .plotting import multiplier_figure, save

        for b, lab, csv_path in zip(branches, labels, paths):
            path = Path(args.plot_multipliers)
            if len(branches) > 1:
                path = path.with_name(f"{path.stem}_{csv_path.stem}{path.suffix}")
            save(multiplier_figure(b, title=f"{_branch_title(study)}: {lab}, Floquet multipliers"), path,
                 "--plot-multipliers")
            print(f"figure: {path}")
    bad = [b for b in branches if b.stop_reason != "end of range"]
    if bad:
        for b in bad:
            print(f"hbfric: error: branch stopped early ({b.stop_reason}): {b.message}", file=sys.stderr)
        return EXIT_SOLVE
    return 0


def _switched_files(branch, stem: str, depth: int = 0):
    """``(file stem, branch, depth)`` of every branch switched onto from ``branch``, depth
    first, with the stems :func:`hbfric.continuation.save_branch` writes them under (``<stem>_<name>``)."""
    out = []
    for child in branch.switched:
        s = f"{stem}_{child.meta.get('name', 'switched')}"
        out.append((s, child, depth))
        out += _switched_files(child, s, depth + 1)
    return out


def _check_branch_finite(br, label):

    for k in ("A", "rms_acc_m_s2", "peak_acc_m_s2", "rms_dq_N", "peak_dq_N", "u1_amplitude_m"):
        v = np.asarray(br[k], dtype=float)
        if v.size and not np.all(np.isfinite(v)):
            i = int(np.flatnonzero(~np.isfinite(v))[0])
            raise SolverError("not_finite", f"branch {label}: {k} = {v[i]} at point {i}: the inputs lie outside "
                              "the range double precision represents; nothing was written")


def _warn_branch_unloading(br, label):

    q = np.asarray(br["dq_over_q0"], dtype=float)
    if q.size and np.nanmax(q) >= 1.0:
        i = int(np.flatnonzero(q >= 1.0)[0])
        print(f"hbfric: warning: {label}: dQ/Q0 >= 1 from A = {br['A'][i]:.4g} (column wheel_unloading): the wheel "
              "unloads completely there, where the model's permanent contact no longer holds", file=sys.stderr)


# -- crosscheck, map -----------------------------------------------------------------
def _executor(args):
    """A Dask client for ``--scheduler ADDRESS``, else ``None`` (local process pool)."""
    if not getattr(args, "scheduler", None):
        return None
    try:
        from distributed import Client
    except ImportError:
        raise ValidationError("--scheduler", args.scheduler,
                              "needs the 'distributed' package (pip install distributed)") from None
    try:
        return Client(args.scheduler, timeout=10)
    except Exception as exc:  # noqa: BLE001 - distributed raises OSError, ValueError, TimeoutError...
        raise ValidationError("--scheduler", args.scheduler, f"cannot connect: {type(exc).__name__}: {exc}") from None


def _tolerances(args):
    from .crosscheck import Tolerances

    for flag, v in (("--rtol", args.rtol), ("--phase-tol", args.phase_tol), ("--stick-tol", args.stick_tol)):
        if not v > 0:
            raise ValidationError(flag, v, "must be > 0")
    return Tolerances(rel=args.rtol, phase_rad=args.phase_tol, stick_fraction=args.stick_tol)


def _default_output(value, default, flag):
    """``value``, or ``default`` inside a created ``hbfric-out`` folder."""


    if value:
        return value
    ensure_dir(Path(default).parent, flag)
    return default


def _flag_counts(flags):
    from .crosscheck import FLAGS

    out = (f"{int((flags == 'valid').sum())} valid, {int((flags == 'inaccurate').sum())} inaccurate, "
           f"{int((flags == 'invalid').sum())} invalid")
    # the verdicts where the exact side has no steady state, when they occur
    extra = [f"{int((flags == f).sum())} {f}" for f in FLAGS[3:] if (flags == f).any()]
    return ", ".join([out] + extra)


def _model_from_branch(br, path):
    m = br.meta.get("model")
    if m is None:
        raise ValidationError("--branch", path, "sidecar has no model: not written by 'hbfric continue'")
    if not isinstance(m, dict):
        raise ValidationError("--branch", path, "sidecar 'model' must be a table of the model's parameters")
    if "dofs" in m:
        raise ValidationError("--branch", path, f"is a branch of the multi-DOF structure {m.get('name')!r}: "
                                                "'crosscheck' is not available for multi-DOF models in this version")
    try:
        return Oscillator(**m)
    except TypeError as exc:
        raise ValidationError("--branch", path, f"sidecar 'model' is not an hbfric model ({exc})") from None
    except ValidationError as exc:
        raise ValidationError("--branch", path, f"sidecar model: {exc}") from None


def cmd_crosscheck(args) -> int:
    s = structure_from_args(args)
    if s is not None:
        return _crosscheck_structure(args, s)
    from .continuation import load_branch
    from .crosscheck import crosscheck_branch

    _check_outputs(args, ("csv", "plot"))
    if args.branch:
        _refuse(args, {**_MODEL_FLAGS, **_TRACK_FLAGS, **_BRANCH_FLAGS},
                "cannot be combined with --branch (the branch file holds its model and range)")
        if args.harmonics is not None or args.no_tail:
            raise ValidationError("--harmonics" if args.harmonics is not None else "--no-tail",
                                  args.harmonics if args.harmonics is not None else True,
                                  "cannot be combined with --branch (the branch file records its H)")
        br = load_branch(args.branch)
        model = _model_from_branch(br, args.branch)
        if len(br) == 0:
            raise ValidationError("--branch", args.branch, "has no points")
    else:
        study, single = _study_from_args(args)
        if single is None:  # no branch flags: the default 6 Hz branch of Fig. 8
            single = study.branches[0]
        from .io.study import run_branch

        br = run_branch(study, single)
        model = study.model
    methods = ("hb", "slip-only", "describing") if args.method == "all" else (args.method,)
    base = Path(_default_output(args.csv, "hbfric-out/crosscheck.csv", "--csv"))
    outs = [base if len(methods) == 1 else base.with_name(f"{base.stem}_{m}{base.suffix}") for m in methods]
    for o in outs:
        _check_outputs(type("A", (), {"csv": str(o)})(), ("csv",))
    ex = _executor(args)
    interactive = sys.stderr.isatty()
    checks = []
    for meth, out in zip(methods, outs):
        prog = _Progress(f"crosscheck {meth}", interactive)
        cc = crosscheck_branch(br, model, method=meth, tolerances=_tolerances(args), executor=ex,
                               workers=args.workers, progress=prog, attractors=args.attractors)
        prog.end()
        if not cc.points:
            raise ValidationError("--branch" if args.branch else "--A-to", args.branch or args.A_to,
                                  "has no point with a track amplitude > 0 to check")
        checks.append(cc)
        save_result(cc, out)
        print(f"{meth}: {len(cc.flags)} points: {_flag_counts(cc.flags)}; {out}")
    if args.plot:
        from .plotting import crosscheck_figure, save

        save(crosscheck_figure(checks), args.plot, "--plot")
        print(f"figure: {args.plot}")
    return 0


#: Largest map grid (points): at ~20 ms per point and worker (4 methods) it is a run of
#: hours, and the CSV about 100 MiB.
MAX_MAP_POINTS = 1_000_000


def _structure_methods(text, flag):
    from .crosscheck.structure import STRUCTURE_METHODS

    methods = tuple(m.strip() for m in text.split(",")) if text else STRUCTURE_METHODS
    for m in methods:
        if m not in STRUCTURE_METHODS:
            raise ValidationError(flag, text, f"'{m}' is not among {','.join(STRUCTURE_METHODS)} (a structure's "
                                  "approximations)")
    return methods


def _crosscheck_structure(args, s) -> int:
    """``crosscheck`` of a structure: points along A at one frequency (``--freq-from`` =
    ``--freq-to`` or the default 6 Hz), each approximation against the exact steady state."""
    from .crosscheck.structure import structure_map

    _refuse(args, {"branch": "--branch", "no_tail": "--no-tail", "study": "--study", "attractors": "--attractors",
                   "amp_from": "--amp-from", "amp_to": "--amp-to"},
            f"is not supported for the multi-DOF structure {_given(args)} (its cross-check runs along A at one "
            "frequency: --freq-from, --A-from, --A-to)")
    if args.freq_to is not None and args.freq_to != args.freq_from:
        raise ValidationError("--freq-to", args.freq_to, "a structure's cross-check runs at one frequency: give "
                              "--freq-from only (or equal to --freq-to)")
    f = 6.0 if args.freq_from is None else args.freq_from
    _check_structure_excitation(s, f, freq_name="--freq-from")
    a0 = 0.5 if args.A_from is None else args.A_from
    a1 = 3.0 if args.A_to is None else args.A_to
    for flag, v in (("--A-from", a0), ("--A-to", a1)):
        if not 0 < v <= MAX_A:
            raise ValidationError(flag, v, f"must lie in (0, {MAX_A:g}]")
    if a1 < a0:
        raise ValidationError("--A-to", a1, f"must be >= --A-from = {a0:g}")
    methods = ("events", "dlft") if args.method == "all" else ("events",) if args.method == "hb" else None
    if methods is None:
        raise ValidationError("--method", args.method, "a structure's approximations are hb (the event balance) "
                              "and all (with the DLFT)")
    _check_outputs(args, ("csv", "plot"))
    csv_path = _default_output(args.csv, "hbfric-out/crosscheck.csv", "--csv")
    prog = _Progress("crosscheck", sys.stderr.isatty())
    sm = structure_map(s, [f], np.linspace(a0, a1, 11), methods=methods,
                       harmonics=args.harmonics if args.harmonics is not None else 25,
                       tolerances=_tolerances(args), executor=_executor(args), workers=args.workers, progress=prog)
    prog.end()
    save_result(sm, csv_path)
    print(f"crosscheck {s.name} at {f:g} Hz: {len(sm.rows)} points; {csv_path} (+ .json)")
    for m in methods:
        print(f"  {m}: {_flag_counts(np.array([r[f'flag_{m}'] for r in sm.rows], dtype=object))}")
    if args.plot:
        from .plotting import save, structure_map_figure

        save(structure_map_figure(sm, title=f"{s.name}: cross-check at {f:g} Hz"), args.plot, "--plot")
        print(f"figure: {args.plot}")
    return 0


def _check_map_grid(args, check_freq) -> None:
    """The rules of a map's grid flags (``check_freq(value, flag)`` the model's frequency rule)."""
    n = args.n_freq * args.n_A
    if n > MAX_MAP_POINTS:
        raise ValidationError("--n-freq" if args.n_freq >= args.n_A else "--n-A",
                              args.n_freq if args.n_freq >= args.n_A else args.n_A,
                              f"a {args.n_freq} x {args.n_A} map has {n:.3g} points (about {n * 0.02 / 3600:.3g} "
                              f"h of one worker, a {n * 100 / 2**20:.3g} MiB CSV); at most {MAX_MAP_POINTS:.0e}")
    for flag, v in (("--freq-from", args.freq_from), ("--freq-to", args.freq_to)):
        check_freq(v, flag)
    if args.freq_to < args.freq_from:
        raise ValidationError("--freq-to", args.freq_to, f"must be >= --freq-from = {args.freq_from:g}")
    for flag, v in (("--A-from", args.A_from), ("--A-to", args.A_to)):
        if not 0 < v <= MAX_A:
            raise ValidationError(flag, v, f"must lie in (0, {MAX_A:g}]")
    if args.A_to < args.A_from:
        raise ValidationError("--A-to", args.A_to, f"must be >= --A-from = {args.A_from:g}")


def _map_structure(args, s) -> int:
    """``map`` of a structure: every contact's regime and the approximations' verdicts."""
    from .crosscheck.structure import structure_map

    _refuse(args, {"attractors": "--attractors"}, f"is not supported for the multi-DOF structure {_given(args)} "
            "(its exact side is the motion from rest)")
    _check_outputs(args, ("csv", "plot"))
    _check_map_grid(args, lambda v, flag: _check_structure_excitation(s, v, freq_name=flag))
    methods = _structure_methods(args.methods, "--methods")
    csv_path = _default_output(args.csv, "hbfric-out/map.csv", "--csv")
    plot = args.plot if args.plot is not None else _default_output(None, "hbfric-out/map.png", "--plot")
    _check_outputs(type("A", (), {"csv": csv_path, "plot": plot})(), ("csv", "plot"))
    prog = _Progress("map", sys.stderr.isatty())
    sm = structure_map(s, np.linspace(args.freq_from, args.freq_to, args.n_freq),
                       np.linspace(args.A_from, args.A_to, args.n_A), methods=methods, harmonics=args.harmonics,
                       tolerances=_tolerances(args), executor=_executor(args), workers=args.workers, progress=prog)
    prog.end()
    save_result(sm, csv_path)
    print(f"map {s.name}: {args.n_freq} x {args.n_A} points; {csv_path} (+ .json)")
    for c in s.contact_names:
        cats = [str(r[f"regime[{c}]"]) for r in sm.rows]
        print(f"  contact {c}: " + ", ".join(f"{cats.count(k)} {k}" for k in sorted(set(cats))))
    for m in methods:
        print(f"  {m}: {_flag_counts(np.array([r[f'flag_{m}'] for r in sm.rows], dtype=object))}")
    if plot:
        from .plotting import save, structure_map_figure

        save(structure_map_figure(sm, title=f"{s.name}: regime of each contact and validity of the balances"),
             plot, "--plot")
        print(f"figure: {plot}")
    return 0


def cmd_map(args) -> int:
    s = structure_from_args(args)
    if s is not None:
        return _map_structure(args, s)
    from .crosscheck import METHODS, stick_slip_map

    _refuse(args, _TRACK_FLAGS, "is not used by 'map' (it runs over --freq-from..--freq-to and --A-from..--A-to)")
    _check_outputs(args, ("csv", "plot"))
    model = model_from_args(args)
    _check_map_grid(args, lambda v, flag: model.check_excitation(v, freq_name=flag))
    methods = tuple(m.strip() for m in args.methods.split(",")) if args.methods else METHODS
    for m in methods:
        if m not in METHODS:
            raise ValidationError("--methods", args.methods, f"'{m}' is not among {','.join(METHODS)}")
    csv_path = _default_output(args.csv, "hbfric-out/map.csv", "--csv")
    plot = args.plot if args.plot is not None else _default_output(None, "hbfric-out/map.png", "--plot")
    _check_outputs(type("A", (), {"csv": csv_path, "plot": plot})(), ("csv", "plot"))
    fs = np.linspace(args.freq_from, args.freq_to, args.n_freq)
    As = np.linspace(args.A_from, args.A_to, args.n_A)
    prog = _Progress("map", sys.stderr.isatty())
    sm = stick_slip_map(model, fs, As, methods=methods, harmonics=args.harmonics, tolerances=_tolerances(args),
                        executor=_executor(args), workers=args.workers, progress=prog, attractors=args.attractors)
    prog.end()
    save_result(sm, csv_path)
    print(f"map: {len(fs)} x {len(As)} points; {csv_path} (+ .json)")
    topo = np.asarray(sm.td_topology, dtype=object).ravel()
    kinds = {}
    for t in topo:
        key = "stick-slip" if str(t).startswith("stick-slip") else str(t)
        kinds[key] = kinds.get(key, 0) + 1
    print("  exact motion: " + ", ".join(f"{v} {k}" for k, v in sorted(kinds.items())))
    print("  from rest: " + ", ".join(f"{v} {k}" for k, v in sorted(sm.attractor_counts().items())))
    for m in methods:
        print(f"  {m}: {_flag_counts(np.asarray(sm.flags[m], dtype=object).ravel())}")
    if plot:
        from .plotting import map_figure, save

        save(map_figure(sm, title=f"{model.name}: stick-slip map and validity of the approximations"),
             plot, "--plot")
        print(f"figure: {plot}")
    return 0


# -- paper ------------------------------------------------------------------------
def cmd_paper(args) -> int:
    if structure_from_args(args) is not None:
        _unavailable_for_structure(args, "paper")  # the seed paper's figures are of its one-mass model
    from .paper import make_figures

    _refuse(args, _TRACK_FLAGS, "is not used by 'paper' (the figures use the paper's own tracks)")
    model = model_from_args(args)
    paths = make_figures(args.out, model, fmt=args.format, progress=lambda n: print(f"  {n} done", file=sys.stderr))
    for name, p in paths.items():
        print(f"{name}: {p}")
    return 0


_EXAMPLES = {
    "simulate": "hbfric simulate --u0 0.0314 --duration 2 --plot free.png --json -",
    "steady": "hbfric steady --freq 6 --amp 566e-6 --json -",
    "hb": "hbfric hb --freq 6 --amp 566e-6 --harmonics 25 --plot hb.png",
    "continue": "hbfric continue --freq 6 --A-from 0 --A-to 5 --csv b6.csv --plot b6.png",
    "crosscheck": "hbfric crosscheck --branch hbfric-out/branch_6Hz.csv --method all --plot cc.png",
    "map": "hbfric map --n-freq 17 --n-A 21 --workers 2",
    "paper": "hbfric paper --out figs",
}


def _sub(sub, name, help_, description):
    return sub.add_parser(name, help=help_, description=description, epilog=f"example: {_EXAMPLES[name]}",
                          formatter_class=argparse.RawDescriptionHelpFormatter)


def _add_tolerance_options(p):
    """The cross-check tolerances, shared by ``crosscheck`` and ``map``."""
    p.add_argument("--rtol", type=_float("--rtol"), default=1e-3, help="relative tolerance, > 0 (default %(default)s)")
    p.add_argument("--phase-tol", dest="phase_tol", type=_float("--phase-tol"), default=1e-3, metavar="RAD",
                   help="phase/instant tolerance, rad, > 0 (default %(default)s)")
    p.add_argument("--stick-tol", dest="stick_tol", type=_float("--stick-tol"), default=1e-3,
                   help="absolute tolerance on the stick fraction, > 0 (default %(default)s)")


def build_parser() -> argparse.ArgumentParser:
    p = _Parser(prog="hbfric", description="Stick-slip oscillators with dry friction: exact time domain and harmonic balance.",
                epilog="A user mistake prints one line and exits 2; a failed solve says why and exits 3.")

    p.add_argument("--version", action="version", version=f"hbfric {__version__}")
    sub = p.add_subparsers(dest="command", parser_class=_Parser, metavar="COMMAND")
    sub.required = True
    H = f"highest harmonic H, 1..{MAX_HARMONICS}"

    s = _sub(sub, "simulate", "exact time history (event-driven switching solver)",
             "Integrate the motion exactly from (--u0, --v0) over --duration seconds (closed-form slip phases, "
             "certified event search). Prints the events and whether the motion comes to rest.")
    _add_model_options(s)
    s.add_argument("--duration", type=_float("--duration"), required=True, metavar="S", help="time span (s), > 0")
    s.add_argument("--u0", type=_float("--u0"), default=None, metavar="M", help="initial deflection (m); default 0")
    s.add_argument("--v0", type=_float("--v0"), default=0.0, metavar="M_PER_S", help="initial rate (m/s); default 0")
    s.add_argument("--dt", type=_float("--dt"), default=None, metavar="S",
                   help=f"CSV sample step (s), > 0 (default: 2000 samples per second, at most {MAX_SAMPLES:.0e})")
    s.add_argument("--csv", type=_path("--csv"), help="write the dense time history as CSV")
    s.add_argument("--plot", type=_path("--plot"), help="write a figure (.png/.pdf/.svg)")
    s.add_argument("--json", type=_path("--json", True), help="write the summary as JSON (PATH, or - for stdout)")
    s.set_defaults(func=cmd_simulate)

    st = _sub(sub, "steady", "exact periodic steady state (shooting)",
              "The exact periodic steady state the motion settles on from rest under eta0 sin(2 pi f t) (Newton "
              "shooting on the slip-end event map, period T or a period-k subharmonic): rms and peak of z'' and dQ, "
              "dQ/Q0, stick fraction, harmonics of u, Floquet multipliers and stability. Exit 3 when no periodic "
              "attractor is found (e.g. an unbounded response at resonance).")
    _add_model_options(st)
    st.add_argument("--harmonics", type=_int("--harmonics", 1, MAX_HARMONICS), default=25,
                    help=f"harmonics of u reported, 1..{MAX_HARMONICS} (default %(default)s)")
    st.add_argument("--starts", type=_int("--starts", 1, 64), default=1,
                    help="initial states to start from (1..64, default %(default)s: rest); with more, the distinct "
                         "coexisting attractors are reported (JSON key 'attractors')")
    st.add_argument("--json", type=_path("--json", True), help="write the result as JSON (PATH, or - for stdout)")
    st.add_argument("--plot", type=_path("--plot"), help="write a figure of one period (.png/.pdf/.svg)")
    st.set_defaults(func=cmd_steady)

    hb = _sub(sub, "hb", "periodic steady state by multi-harmonic balance",
              "The periodic steady state by the event-based harmonic balance (exact friction harmonics and the "
              "closed-form tail above H), or by AFT with the dynamic Lagrangian (--method dlft). Reports whether "
              "the solution is consistent with its topology.")
    _add_model_options(hb)
    hb.add_argument("--harmonics", type=_int("--harmonics", 1, MAX_HARMONICS), default=25,
                    help=f"{H} ({DLFT_MAX_HARMONICS} with dlft; default %(default)s)")
    hb.add_argument("--method", choices=("events", "dlft"), default="events",
                    help="events: exact friction harmonics + event conditions (default); dlft: AFT with the "
                         "dynamic Lagrangian")
    hb.add_argument("--no-tail", dest="no_tail", action="store_true",
                    help="classical truncated balance (no closed-form harmonics above H)")
    hb.add_argument("--json", type=_path("--json", True), help="write the result as JSON (PATH, or - for stdout)")
    hb.add_argument("--plot", type=_path("--plot"), help="write a figure of one period, HB over the exact motion (.png/.pdf/.svg)")
    hb.set_defaults(func=cmd_hb)

    co = _sub(sub, "continue", "response curves by continuation (default: the paper's Fig. 8 study)",
              "Response curves by pseudo-arclength continuation of the harmonic balance: over A (--freq with "
              "--A-from/--A-to, or --amp-from/--amp-to in m) or over the frequency (--amp with --freq-from/--freq-to), "
              "or every branch of a --study file. Without a range: the seed paper's Fig. 8 study (6 and 9 Hz, "
              "A = 0..5) into --out.")
    _add_model_options(co)
    co.add_argument("--amp-from", dest="amp_from", type=_float("--amp-from"), metavar="M", help="amplitude range start (m)")
    co.add_argument("--amp-to", dest="amp_to", type=_float("--amp-to"), metavar="M", help="amplitude range end (m)")
    co.add_argument("--A-from", dest="A_from", type=_float("--A-from"), metavar="A", help="non-dimensional amplitude start, >= 0")
    co.add_argument("--A-to", dest="A_to", type=_float("--A-to"), metavar="A", help="non-dimensional amplitude end, <= 1000")
    co.add_argument("--freq-from", dest="freq_from", type=_float("--freq-from"), metavar="HZ", help="frequency range start (Hz)")
    co.add_argument("--freq-to", dest="freq_to", type=_float("--freq-to"), metavar="HZ", help="frequency range end (Hz)")
    co.add_argument("--harmonics", type=_int("--harmonics", 1, MAX_HARMONICS), default=None, help=f"{H} (default 25)")
    co.add_argument("--no-tail", dest="no_tail", action="store_true", help="classical truncated balance")
    co.add_argument("--study", help="a TOML study file (see src/hbfric/io/study.py); holds the model, branches and outputs")
    co.add_argument("--csv", type=_path("--csv"), help="CSV of a single branch (a JSON sidecar is written beside it)")
    co.add_argument("--plot", type=_path("--plot"), help="figure of the response curves (.png/.pdf/.svg)")
    co.add_argument("--plot-multipliers", type=_path("--plot-multipliers"), metavar="PATH",
                    help="figure of the Floquet multipliers along each branch (.png/.pdf/.svg; with several "
                         "branches one file each, named after the branch)")
    co.add_argument("--out", type=_path("--out"), default=None, help="output folder of a study (default hbfric-out)")
    co.set_defaults(func=cmd_continue)

    cc = _sub(sub, "crosscheck", "check a branch against the exact time domain, point by point",
              "Compare every point of a branch (a --branch file written by 'hbfric continue', or one computed from "
              "the range flags; default the 6 Hz branch of Fig. 8) with the exact time-domain steady state: "
              "valid / inaccurate / invalid per point, for the branch's HB, the slip-only HB or the describing "
              "function.")
    _add_model_options(cc)
    cc.add_argument("--branch", help="a branch CSV written by 'hbfric continue' (else computed from the flags)")
    for a, d, h in (("--amp-from", "amp_from", "amplitude range start (m)"), ("--amp-to", "amp_to", "amplitude range end (m)"),
                    ("--A-from", "A_from", "non-dimensional start"), ("--A-to", "A_to", "non-dimensional end"),
                    ("--freq-from", "freq_from", "frequency range start (Hz)"), ("--freq-to", "freq_to", "frequency range end (Hz)")):
        cc.add_argument(a, dest=d, type=_float(a), help=h)
    cc.add_argument("--harmonics", type=_int("--harmonics", 1, MAX_HARMONICS), default=None,
                    help=f"H of the computed branch's HB, 1..{MAX_HARMONICS} (default 25)")
    cc.add_argument("--no-tail", dest="no_tail", action="store_true", help="truncated HB branch")
    cc.add_argument("--study", help=argparse.SUPPRESS)
    cc.add_argument("--out", default=None, help=argparse.SUPPRESS)
    cc.add_argument("--method", choices=("hb", "slip-only", "describing", "all"), default="hb",
                    help="approximation to check (default %(default)s)")
    _add_tolerance_options(cc)
    cc.add_argument("--workers", type=_int("--workers", 1), default=None, help="local worker processes, >= 1 (default: all cores)")
    cc.add_argument("--scheduler", help="address of a Dask distributed scheduler to run the points on")
    cc.add_argument("--attractors", action="store_true",
                    help="also search coexisting attractors from 4 further initial states (default: from rest)")
    cc.add_argument("--csv", type=_path("--csv"), help="output CSV (default hbfric-out/crosscheck.csv)")
    cc.add_argument("--plot", type=_path("--plot"), help="figure (.png/.pdf/.svg)")
    cc.set_defaults(func=cmd_crosscheck)

    mp = _sub(sub, "map", "stick-slip map over frequency and A, with each approximation's validity",
              "Classify a grid of (frequency, A) points by the exact motion (locked / stick-slip / slip) and by the "
              "verdict of each approximation against it; draws the breakaway and no-stick boundaries. Ends with a "
              "summary of the verdicts. Ctrl-C stops it.")
    _add_model_options(mp)
    mp.add_argument("--freq-from", dest="freq_from", type=_float("--freq-from"), default=4.0, metavar="HZ",
                    help="lowest frequency (Hz; default %(default)s)")
    mp.add_argument("--freq-to", dest="freq_to", type=_float("--freq-to"), default=12.0, metavar="HZ",
                    help="highest frequency (Hz; default %(default)s)")
    mp.add_argument("--n-freq", dest="n_freq", type=_int("--n-freq", 1), default=17, help="frequencies, >= 1 (default %(default)s)")
    mp.add_argument("--A-from", dest="A_from", type=_float("--A-from"), default=0.5, metavar="A",
                    help="lowest A, > 0 (default %(default)s)")
    mp.add_argument("--A-to", dest="A_to", type=_float("--A-to"), default=3.0, metavar="A",
                    help="highest A, <= 1000 (default %(default)s)")
    mp.add_argument("--n-A", dest="n_A", type=_int("--n-A", 1), default=21, help="amplitudes, >= 1 (default %(default)s)")
    mp.add_argument("--methods", help="comma-separated among hb,hb-truncated,slip-only,describing (default all)")
    mp.add_argument("--harmonics", type=_int("--harmonics", 1, MAX_HARMONICS), default=25, help=f"{H} (default %(default)s)")
    _add_tolerance_options(mp)
    mp.add_argument("--workers", type=_int("--workers", 1), default=None, help="local worker processes, >= 1 (default: all cores)")
    mp.add_argument("--scheduler", help="address of a Dask distributed scheduler")
    mp.add_argument("--attractors", action="store_true",
                    help="also search coexisting attractors from 4 further initial states per cell "
                         "('several attractors'; up to 5x the exact cost)")
    mp.add_argument("--csv", type=_path("--csv"), default=None, help="output CSV (default hbfric-out/map.csv)")
    mp.add_argument("--plot", type=_path("--plot"), default=None, help="figure (default hbfric-out/map.png)")
    mp.set_defaults(func=cmd_map)

    pp = _sub(sub, "paper", "reproduce the seed paper's figures",
              "The seed paper's Figs. 3-8 (free decay, dither, stick-slip at 6 Hz, response curves) for the model "
              "(default the Y25 preset), into --out.")
    _add_model_options(pp)
    pp.add_argument("--out", type=_path("--out"), default="hbfric-out", help="output folder (default %(default)s)")
    pp.add_argument("--format", default="png", choices=("png", "pdf"), help="figure format (default %(default)s)")
    pp.set_defaults(func=cmd_paper)
    return p


def _join_negative_numbers(argv):
    """``--amp -1e-3`` -> ``--amp=-1e-3``: argparse would take ``-1e-3`` for an option."""
    out = []
    i = 0
    while i < len(argv):
        tok = argv[i]
        nxt = argv[i + 1] if i + 1 < len(argv) else None
        if tok.startswith("--") and "=" not in tok and nxt is not None and nxt.startswith("-"):
            try:
                float(nxt)
            except ValueError:
                pass
            else:
                out.append(f"{tok}={nxt}")
                i += 2
                continue
        out.append(tok)
        i += 1
    return out


def main(argv=None) -> int:
    parser = build_parser()
    argv = sys.argv[1:] if argv is None else list(argv)
    seen = set()
    for tok in argv:
        if tok == "--":
            break
        name = tok.split("=", 1)[0]
        if name.startswith("--") and name not in ("--help", "--version"):
            if name in seen:
                print(f"hbfric: error: {name} is given twice (the last would silently replace the first)",
                      file=sys.stderr)
                return EXIT_USAGE
            seen.add(name)
    try:
        args = parser.parse_args(_join_negative_numbers(argv))
    except SystemExit as exc:  # usage mistakes: argparse already printed one line
        return int(exc.code or 0)
    try:
        if getattr(args, "u0", "absent") is None:
            args.u0 = 0.0
        return int(args.func(args) or 0)
    except ValidationError as exc:
        msg = str(exc)
        for py, cli in _CLI_NAMES.items():
            if msg.startswith(py + " ="):
                msg = cli + msg[len(py):]
                break
        print(f"hbfric: error: {msg}", file=sys.stderr)
        return EXIT_USAGE
    except SolverError as exc:
        print(f"hbfric: error: {exc}", file=sys.stderr)
        return EXIT_SOLVE
    except HbfricError as exc:
        print(f"hbfric: error: {exc}", file=sys.stderr)
        return EXIT_USAGE
    except OSError as exc:
        print(f"hbfric: error: {exc.filename or ''}: {exc.strerror or exc}", file=sys.stderr)
        return EXIT_USAGE
    except MemoryError:
        print("hbfric: error: out of memory: the problem is larger than this machine holds", file=sys.stderr)
        return EXIT_SOLVE
    except KeyboardInterrupt:
        print("hbfric: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
