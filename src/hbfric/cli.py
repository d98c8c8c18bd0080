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

from .errors import HbfricError, SolverError, ValidationError
from .model import Oscillator, Track, preset, preset_names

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


def _add_model_options(p):
    g = p.add_argument_group("model (defaults: the preset)")
    g.add_argument("--preset", default="y25-empty", help=f"built-in model: {', '.join(preset_names())} (default %(default)s)")
    g.add_argument("--M", type=_float("--M"), help="suspended mass (kg)")
    g.add_argument("--m", type=_float("--m"), help="wheel mass (kg)")
    g.add_argument("--k", type=_float("--k"), help="suspension stiffness (N/m)")
    g.add_argument("--c", type=_float("--c"), help="linear damping (N s/m)")
    g.add_argument("--mu-s", dest="mu_s", type=_float("--mu-s"), help="static friction coefficient")
    g.add_argument("--mu-k", dest="mu_k", type=_float("--mu-k"), help="kinetic friction coefficient")
    g.add_argument("--N", type=_float("--N"), help="normal force (N)")
    t = p.add_argument_group("track irregularity (flat without --freq/--amp)")
    t.add_argument("--freq", type=_float("--freq"), help="irregularity frequency (Hz)")
    t.add_argument("--amp", type=_float("--amp"), help="irregularity amplitude eta0 (m)")
    t.add_argument("--dither-freq", dest="dither_freq", type=_float("--dither-freq"), help="dither frequency (Hz)")
    t.add_argument("--dither-amp", dest="dither_amp", type=_float("--dither-amp"), help="dither amplitude (m)")


_CLI_NAMES = {"mu_s": "--mu-s", "mu_k": "--mu-k", "freq_hz": "--freq", "amp_m": "--amp", "A_from": "--A-from",
              "A_to": "--A-to", "f_from": "--freq-from", "f_to": "--freq-to",
              "freq": "--freq", "amp": "--amp", "dither_freq": "--dither-freq", "dither_amp": "--dither-amp"}


def model_from_args(args) -> Oscillator:
    base = preset(args.preset)
    changes = {k: getattr(args, k) for k in ("M", "m", "k", "c", "mu_s", "mu_k", "N") if getattr(args, k) is not None}
    if changes:
        changes["name"] = f"{args.preset}+overrides"
    return base.with_(**changes) if changes else base


def track_from_args(args) -> Track:
    return Track.harmonic(args.amp, args.freq, dither_amp_m=args.dither_amp, dither_freq_hz=args.dither_freq)


def _periodic_track_from_args(args) -> Track:
    """The track of a periodic steady state: a dither must be an integer multiple of --freq."""
    track = track_from_args(args)
    if args.dither_freq is not None and args.freq is not None and args.freq > 0:
        ratio = args.dither_freq / args.freq
        if abs(ratio - round(ratio)) > 1e-9 * ratio:
            raise ValidationError("--dither-freq", args.dither_freq,
                                  f"must be an integer multiple of --freq = {args.freq:g} Hz for a periodic "
                                  "steady state (use 'hbfric simulate' for any dither)")
    return track


def _emit_json(dest, obj):
    from .files import to_json, write_atomic

    if dest == "-":
        sys.stdout.write(to_json(obj))
    else:
        write_atomic(dest, to_json(obj), "--json")


def _check_outputs(args, names):
    """Fail early (before the work) on an unwritable output path."""
    from .files import check_writable

    for n in names:
        v = getattr(args, n, None)
        if v and v != "-":
            check_writable(v, f"--{n}")


# -- simulate -------------------------------------------------------------------
def cmd_simulate(args) -> int:
    from collections import Counter

    from .files import write_csv
    from .timedomain import PHASE_NAMES, simulate

    _check_outputs(args, ("csv", "plot", "json"))
    model, track = model_from_args(args), track_from_args(args)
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
def cmd_steady(args) -> int:
    from .steady import SteadyOptions, steady_state

    _check_outputs(args, ("plot", "json"))
    if args.freq is None or args.amp is None:
        raise ValidationError("--freq/--amp", None, "a steady state needs both --freq (Hz) and --amp (m)")
    model, track = model_from_args(args), _periodic_track_from_args(args)
    ss = steady_state(model, track, SteadyOptions(n_harmonics=args.harmonics))
    out = ss.summary()
    out["model"] = model.as_dict()
    out["track"] = track.as_list()
    if args.plot:
        from .plotting import save, time_history_figure

        save(time_history_figure(ss.trajectory, quantities=("u", "acc", "dq"),
                                 title=f"steady state: {args.freq:g} Hz, η0 = {args.amp * 1e6:.1f} µm, A = {ss.A:.3f}"),
             args.plot, "--plot")
    if args.json:
        _emit_json(args.json, out)
    else:
        for k in ("A", "rms_acc_m_s2", "peak_acc_m_s2", "rms_dq_N", "peak_dq_N", "dq_over_q0",
                  "u1_amplitude_m", "stick_fraction", "stick_intervals_per_period", "converged"):
            print(f"{k:28s} {out[k]}")
    if not ss.converged:
        print(f"hbfric: error: steady state not converged: {ss.message}", file=sys.stderr)
        return EXIT_SOLVE
    return 0


# -- hb -----------------------------------------------------------------------------
def cmd_hb(args) -> int:
    _check_outputs(args, ("plot", "json"))
    if args.freq is None or args.amp is None:
        raise ValidationError("--freq/--amp", None, "harmonic balance needs both --freq (Hz) and --amp (m)")
    model, track = model_from_args(args), _periodic_track_from_args(args)
    if args.method == "events":
        from .harmonic_balance import HBOptions, solve_hb

        sol = solve_hb(model, track, HBOptions(harmonics=args.harmonics, tail=not args.no_tail))
    else:
        from .dlft import DLFTOptions, solve_dlft

        sol = solve_dlft(model, track, DLFTOptions(harmonics=args.harmonics))
    out = sol.summary()
    out["model"] = model.as_dict()
    out["track"] = track.as_list()
    if args.plot and sol.converged and hasattr(sol, "evaluate"):
        from .plotting import hb_period_figure, save
        from .steady import steady_state

        save(hb_period_figure(sol, exact=steady_state(model, track)), args.plot, "--plot")
    if args.json:
        _emit_json(args.json, out)
    else:
        for k in ("A", "topology", "rms_acc_m_s2", "peak_acc_m_s2", "rms_dq_N", "peak_dq_N", "dq_over_q0",
                  "u1_amplitude_m", "stick_fraction", "residual", "iterations", "converged"):
            print(f"{k:28s} {out.get(k)}")
    if not sol.converged:
        why = sol.message[len("not converged: "):] if sol.message.startswith("not converged: ") else sol.message
        print(f"hbfric: error: harmonic balance not converged: {why}", file=sys.stderr)
        return EXIT_SOLVE
    if not out.get("consistent", True):
        print(f"hbfric: warning: the solution violates its topology: {'; '.join(out['violations'])}", file=sys.stderr)
    return 0


# -- continue -------------------------------------------------------------------------
class _Progress:
    """A one-line progress report on a terminal (silent otherwise)."""

    def __init__(self, label, enabled):
        self.label, self.enabled = label, enabled

    def __call__(self, n, lam):
        if self.enabled:
            sys.stderr.write(f"\r  {self.label}: {n} points, parameter {lam:.5g}   ")
            sys.stderr.flush()

    def done(self, br):
        if self.enabled:
            sys.stderr.write(f"\r  {self.label}: {len(br)} points, {br.stop_reason}            \n")


def _study_from_args(args):
    from .continuation import ContinuationOptions
    from .study import BranchSpec, Study, default_study, load_study

    branch_flags = [args.amp_from, args.amp_to, args.A_from, args.A_to, args.freq_from, args.freq_to]
    if args.study:
        if any(v is not None for v in branch_flags):
            raise ValidationError("--study", args.study, "cannot be combined with branch flags (--amp-from ...)")
        return load_study(args.study), None
    model = model_from_args(args)
    opts = ContinuationOptions(harmonics=args.harmonics, tail=not args.no_tail)
    if all(v is None for v in branch_flags):
        st = default_study(args.out)
        return Study(model, st.branches, opts, args.out, st.plot), None
    if args.freq_from is not None or args.freq_to is not None:
        if args.amp is None or args.freq_from is None or args.freq_to is None:
            raise ValidationError("--freq-from/--freq-to", None, "a frequency branch needs --amp, --freq-from and --freq-to")
        spec = BranchSpec("frequency", amp_m=args.amp, freq_from_hz=args.freq_from, freq_to_hz=args.freq_to)
    else:
        if args.freq is None:
            raise ValidationError("--freq", None, "an amplitude branch needs --freq (Hz)")
        if args.amp_from is not None or args.amp_to is not None:
            if args.amp_from is None or args.amp_to is None:
                raise ValidationError("--amp-from/--amp-to", None, "give both (m)")
            for name, v in (("--amp-from", args.amp_from), ("--amp-to", args.amp_to)):
                if v < 0:
                    raise ValidationError(name, v, "must be >= 0 m")
            a0 = model.amplitude_ratio(args.amp_from, args.freq)
            a1 = model.amplitude_ratio(args.amp_to, args.freq)
        else:
            if args.A_from is None or args.A_to is None:
                raise ValidationError("--A-from/--A-to", None, "give both")
            a0, a1 = args.A_from, args.A_to
        spec = BranchSpec("amplitude", freq_hz=args.freq, A_from=a0, A_to=a1)
    return Study(model, (spec,), opts, args.out, ""), spec


def cmd_continue(args) -> int:
    from pathlib import Path

    from .files import ensure_dir
    from .study import branch_file_stem, run_branch

    study, single = _study_from_args(args)
    _check_outputs(args, ("csv", "plot"))
    interactive = sys.stderr.isatty()
    branches, labels, paths = [], [], []
    out = None
    for spec in study.branches:
        if single is not None and args.csv:
            csv_path = Path(args.csv)
        else:
            out = out or ensure_dir(study.out_dir, "--out")
            csv_path = Path(out) / f"{branch_file_stem(spec)}.csv"
        prog = _Progress(spec.label, interactive)
        br = run_branch(study, spec, progress=prog)
        prog.done(br)
        br.save(csv_path)
        branches.append(br)
        labels.append(spec.label)
        paths.append(csv_path)
        print(f"{spec.label}: {len(br)} points, stop: {br.stop_reason}; {csv_path} (+ .json)")
        for sp in br.special:
            if sp.kind != "end":
                where = f"A = {sp.A:.10g}" if br.parameter == "A" else f"{sp.parameter:.10g} Hz (A = {sp.A:.6g})"
                print(f"    {sp.kind} at {where}: {sp.detail}")
        for child in br.switched:  # written beside the branch by Branch.save
            name = child.meta.get("name", "switched")
            print(f"    switched onto {csv_path.stem}_{name}.csv: {len(child)} points, stop: {child.stop_reason}")
    plot = args.plot if single is not None else (args.plot or (str(Path(study.out_dir) / study.plot) if study.plot else None))
    if plot:
        from .plotting import response_figure, save

        title = f"{study.model.name}: response curves (H = {study.options.harmonics}" \
                f"{', tailed' if study.options.tail else ', truncated'} harmonic balance)"
        groups = {}
        for b, lab in zip(branches, labels):
            groups.setdefault(b.parameter, []).append((b, lab))
            for child in b.switched:  # the branches switched onto at bifurcations
                groups[b.parameter].append((child, f"{lab} ({child.meta.get('name', 'switched')})"))
        for param, items in groups.items():
            # one figure per kind of branch (over A, over frequency): a shared x axis
            # would draw an amplitude branch as a vertical line
            path = Path(plot)
            if len(groups) > 1:
                path = path.with_name(f"{path.stem}_{'amplitude' if param == 'A' else 'frequency'}{path.suffix}")
            save(response_figure([b for b, _ in items], [lab for _, lab in items], x=param, title=title),
                 path, "--plot")
            print(f"figure: {path}")
    bad = [b for b in branches if b.stop_reason != "end of range"]
    if bad:
        for b in bad:
            print(f"hbfric: error: branch stopped early ({b.stop_reason}): {b.message}", file=sys.stderr)
        return EXIT_SOLVE
    return 0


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

    return Tolerances(rel=args.rtol, phase_rad=args.phase_tol, stick_fraction=args.stick_tol)


def cmd_crosscheck(args) -> int:
    from pathlib import Path

    from .continuation import Branch
    from .crosscheck import crosscheck_branch

    _check_outputs(args, ("csv", "plot"))
    if args.branch:
        br = Branch.load(args.branch)
        model = Oscillator(**br.meta["model"]) if "model" in br.meta else model_from_args(args)
    else:
        study, single = _study_from_args(args)
        if single is None:  # no branch flags: the default 6 Hz branch of Fig. 8
            single = study.branches[0]
        from .study import run_branch

        br = run_branch(study, single)
        model = study.model
    methods = ("hb", "slip-only", "describing") if args.method == "all" else (args.method,)
    ex = _executor(args)
    interactive = sys.stderr.isatty()
    checks = []
    for meth in methods:
        prog = (lambda d, n, m=meth: sys.stderr.write(f"\r  {m}: {d}/{n} points   ")) if interactive else None
        cc = crosscheck_branch(br, model, method=meth, tolerances=_tolerances(args), executor=ex,
                               workers=args.workers, progress=prog, attractors=args.attractors)
        if interactive:
            sys.stderr.write("\n")
        checks.append(cc)
        out = Path(args.csv) if args.csv else Path("hbfric-out") / "crosscheck.csv"
        if len(methods) > 1:
            out = out.with_name(f"{out.stem}_{meth}{out.suffix}")
        if not args.csv:
            from .files import ensure_dir

            ensure_dir(out.parent, "--csv")
        cc.save(out)
        fl = cc.flags
        print(f"{meth}: {len(fl)} points: {int((fl == 'valid').sum())} valid, "
              f"{int((fl == 'inaccurate').sum())} inaccurate, {int((fl == 'invalid').sum())} invalid; {out}")
    if args.plot:
        from .plotting import crosscheck_figure, save

        save(crosscheck_figure(checks), args.plot, "--plot")
        print(f"figure: {args.plot}")
    return 0


def cmd_map(args) -> int:
    import numpy as np

    from .crosscheck import METHODS, stick_slip_map

    _check_outputs(args, ("csv", "plot"))
    model = model_from_args(args)
    for name in ("n_freq", "n_A"):
        if getattr(args, name) < 1:
            raise ValidationError("--" + name.replace("_", "-"), getattr(args, name), "must be >= 1")
    methods = tuple(args.methods.split(",")) if args.methods else METHODS
    fs = np.linspace(args.freq_from, args.freq_to, args.n_freq)
    As = np.linspace(args.A_from, args.A_to, args.n_A)
    interactive = sys.stderr.isatty()
    prog = (lambda d, n: sys.stderr.write(f"\r  map: {d}/{n} points   ")) if interactive else None
    sm = stick_slip_map(model, fs, As, methods=methods, harmonics=args.harmonics, tolerances=_tolerances(args),
                        executor=_executor(args), workers=args.workers, progress=prog, attractors=args.attractors)
    if interactive:
        sys.stderr.write("\n")
    sm.save(args.csv)
    print(f"map: {len(fs)} x {len(As)} points; {args.csv} (+ .json)")
    if args.plot:
        from .plotting import map_figure, save

        save(map_figure(sm, title=f"{model.name}: stick-slip map and validity of the approximations"),
             args.plot, "--plot")
        print(f"figure: {args.plot}")
    return 0


# -- paper ------------------------------------------------------------------------
def cmd_paper(args) -> int:
    from .paper import make_figures

    model = model_from_args(args)
    paths = make_figures(args.out, model, fmt=args.format, progress=lambda n: print(f"  {n} done", file=sys.stderr))
    for name, p in paths.items():
        print(f"{name}: {p}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    p = _Parser(prog="hbfric", description="Stick-slip oscillators with dry friction: exact time domain and harmonic balance.")
    from . import __version__

    p.add_argument("--version", action="version", version=f"hbfric {__version__}")
    sub = p.add_subparsers(dest="command", parser_class=_Parser, metavar="COMMAND")
    sub.required = True

    s = sub.add_parser("simulate", help="exact time history (event-driven switching solver)")
    _add_model_options(s)
    s.add_argument("--duration", type=_float("--duration"), required=True, help="time span (s)")
    s.add_argument("--u0", type=_float("--u0"), default=None, help="initial deflection (m); default 0")
    s.add_argument("--v0", type=_float("--v0"), default=0.0, help="initial rate (m/s); default 0")
    s.add_argument("--dt", type=_float("--dt"), default=None, help="CSV sample step (s)")
    s.add_argument("--csv", help="write the dense time history as CSV")
    s.add_argument("--plot", help="write a figure (.png/.pdf)")
    s.add_argument("--json", help="write the summary as JSON (PATH, or - for stdout)")
    s.set_defaults(func=cmd_simulate)

    st = sub.add_parser("steady", help="exact periodic steady state (shooting)")
    _add_model_options(st)
    st.add_argument("--harmonics", type=int, default=25, help="harmonics reported (default %(default)s)")
    st.add_argument("--json", help="write the result as JSON (PATH, or - for stdout)")
    st.add_argument("--plot", help="write a figure of one period (.png/.pdf)")
    st.set_defaults(func=cmd_steady)

    hb = sub.add_parser("hb", help="periodic steady state by multi-harmonic balance")
    _add_model_options(hb)
    hb.add_argument("--harmonics", type=int, default=25, help="highest harmonic H (default %(default)s)")
    hb.add_argument("--method", choices=("events", "dlft"), default="events",
                    help="events: exact friction harmonics + event conditions (default); dlft: AFT with the "
                         "dynamic Lagrangian")
    hb.add_argument("--no-tail", dest="no_tail", action="store_true",
                    help="classical truncated balance (no closed-form harmonics above H)")
    hb.add_argument("--json", help="write the result as JSON (PATH, or - for stdout)")
    hb.add_argument("--plot", help="write a figure of one period, HB over the exact motion (.png/.pdf)")
    hb.set_defaults(func=cmd_hb)

    co = sub.add_parser("continue", help="response curves by continuation (default: the paper's Fig. 8 study)")
    _add_model_options(co)
    co.add_argument("--amp-from", dest="amp_from", type=_float("--amp-from"), help="amplitude range start (m)")
    co.add_argument("--amp-to", dest="amp_to", type=_float("--amp-to"), help="amplitude range end (m)")
    co.add_argument("--A-from", dest="A_from", type=_float("--A-from"), help="non-dimensional amplitude start")
    co.add_argument("--A-to", dest="A_to", type=_float("--A-to"), help="non-dimensional amplitude end")
    co.add_argument("--freq-from", dest="freq_from", type=_float("--freq-from"), help="frequency range start (Hz)")
    co.add_argument("--freq-to", dest="freq_to", type=_float("--freq-to"), help="frequency range end (Hz)")
    co.add_argument("--harmonics", type=int, default=25, help="highest harmonic H (default %(default)s)")
    co.add_argument("--no-tail", dest="no_tail", action="store_true", help="classical truncated balance")
    co.add_argument("--study", help="a TOML study file (see hbfric.study)")
    co.add_argument("--csv", help="CSV of the branch (a JSON sidecar is written beside it)")
    co.add_argument("--plot", help="figure of the response curves (.png/.pdf)")
    co.add_argument("--out", default="hbfric-out", help="output folder of a study (default %(default)s)")
    co.set_defaults(func=cmd_continue)

    cc = sub.add_parser("crosscheck", help="check a branch against the exact time domain, point by point")
    _add_model_options(cc)
    cc.add_argument("--branch", help="a branch CSV written by 'hbfric continue' (else computed from the flags)")
    for a, d, h in (("--amp-from", "amp_from", "amplitude range start (m)"), ("--amp-to", "amp_to", "(m)"),
                    ("--A-from", "A_from", "non-dimensional start"), ("--A-to", "A_to", "non-dimensional end"),
                    ("--freq-from", "freq_from", "(Hz)"), ("--freq-to", "freq_to", "(Hz)")):
        cc.add_argument(a, dest=d, type=_float(a), help=h)
    cc.add_argument("--harmonics", type=int, default=25, help="H of the branch's HB (default %(default)s)")
    cc.add_argument("--no-tail", dest="no_tail", action="store_true", help="truncated HB branch")
    cc.add_argument("--study", help=argparse.SUPPRESS)
    cc.add_argument("--out", default="hbfric-out", help=argparse.SUPPRESS)
    cc.add_argument("--method", choices=("hb", "slip-only", "describing", "all"), default="hb",
                    help="approximation to check (default %(default)s)")
    cc.add_argument("--rtol", type=_float("--rtol"), default=1e-3, help="relative tolerance (default %(default)s)")
    cc.add_argument("--phase-tol", dest="phase_tol", type=_float("--phase-tol"), default=1e-3,
                    help="phase/instant tolerance, rad (default %(default)s)")
    cc.add_argument("--stick-tol", dest="stick_tol", type=_float("--stick-tol"), default=1e-3,
                    help="stick-fraction tolerance (default %(default)s)")
    cc.add_argument("--workers", type=int, default=None, help="local worker processes (default: all cores)")
    cc.add_argument("--scheduler", help="address of a Dask distributed scheduler to run the points on")
    cc.add_argument("--attractors", action="store_true",
                    help="also search coexisting attractors from 4 further initial states (default: from rest)")
    cc.add_argument("--csv", help="output CSV (default hbfric-out/crosscheck.csv)")
    cc.add_argument("--plot", help="figure (.png/.pdf)")
    cc.set_defaults(func=cmd_crosscheck)

    mp = sub.add_parser("map", help="stick-slip map over frequency and A, with each approximation's validity")
    _add_model_options(mp)
    mp.add_argument("--freq-from", dest="freq_from", type=_float("--freq-from"), default=4.0, help="(Hz)")
    mp.add_argument("--freq-to", dest="freq_to", type=_float("--freq-to"), default=12.0, help="(Hz)")
    mp.add_argument("--n-freq", dest="n_freq", type=int, default=17, help="frequencies (default %(default)s)")
    mp.add_argument("--A-from", dest="A_from", type=_float("--A-from"), default=0.5, help="lowest A")
    mp.add_argument("--A-to", dest="A_to", type=_float("--A-to"), default=3.0, help="highest A")
    mp.add_argument("--n-A", dest="n_A", type=int, default=21, help="amplitudes (default %(default)s)")
    mp.add_argument("--methods", help="comma-separated among hb,hb-truncated,slip-only,describing (default all)")
    mp.add_argument("--harmonics", type=int, default=25, help="H (default %(default)s)")
    mp.add_argument("--rtol", type=_float("--rtol"), default=1e-3, help="relative tolerance")
    mp.add_argument("--phase-tol", dest="phase_tol", type=_float("--phase-tol"), default=1e-3, help="rad")
    mp.add_argument("--stick-tol", dest="stick_tol", type=_float("--stick-tol"), default=1e-3, help="")
    mp.add_argument("--workers", type=int, default=None, help="local worker processes (default: all cores)")
    mp.add_argument("--scheduler", help="address of a Dask distributed scheduler")
    mp.add_argument("--attractors", action="store_true",
                    help="also search coexisting attractors from 4 further initial states per cell "
                         "('several attractors'; up to 5x the exact cost)")
    mp.add_argument("--csv", default="hbfric-out/map.csv", help="output CSV (default %(default)s)")
    mp.add_argument("--plot", default="hbfric-out/map.png", help="figure (default %(default)s)")
    mp.set_defaults(func=cmd_map)

    pp = sub.add_parser("paper", help="reproduce the seed paper's figures")
    _add_model_options(pp)
    pp.add_argument("--out", default="hbfric-out", help="output folder (default %(default)s)")
    pp.add_argument("--format", default="png", choices=("png", "pdf"), help="figure format")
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
    except KeyboardInterrupt:
        print("hbfric: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
