"""Benchmark: hbfric against the peer ``harmonicbalance`` 0.2.0 on the same branch.

The branch: the ``y25-empty`` preset at 6 Hz, track amplitude 1 to 5 mm (pure sliding:
above the exact no-stick threshold of 820.8 um there is no stick), H = 21 harmonics.

The peer (``pip install harmonicbalance==0.2.0``; skipped with one line when it is not
installed) is an alternating frequency-time (AFT) balance on ``Fourier`` objects,
solved by ``scipy.optimize.root``. It is given the same equation, non-dimensional
(``x = u / z_l``, ``tau = omega t``, ``z_l = mu_s N / k``)::

    Omega^2 x'' + 2 zeta Omega x' + x + (mu_k / mu_s) sign(x') = A sin(tau)

(slip-only Coulomb friction: exact on this branch, which never sticks). Settings, each
stated in the output:

* the friction term is ``X.dt().sign()``, the sign of the sampled velocity. Not
  ``np.sign(X.dt())``: numpy's sign of the object compares the series' amplitude with
  zero and returns the number 1, so the balance is silently frictionless;
* oversampling ``--osr`` (default 16: ``16 H + 1`` samples per period). The peer's
  default of 4 quantises the switching instants to a coarse grid, so its answer jumps
  with the amplitude; the sweep below shows the error at 4, 16 and 64. The peer reads
  the oversampling only as a default argument, which this script sets (and restores);
* ``fouriersolve`` (``root(method="hybr")``); its Jacobian option ``--peer-jac``
  ``auto`` (default) takes whichever of the peer's central differences
  (``use_jac=True``, its default) and hybr's own forward differences (``use_jac=False``)
  is faster on this branch;
* a branch is the peer's fixed-parameter solve at each amplitude of hbfric's branch,
  started from the previous solution (the first from the frictionless linear
  response): the peer's predictor-corrector continues over frequency only. Its
  ``@timer`` print goes to a buffer, inside the timing.

What is printed:

1. **In process, warm** (one untimed run of each first): the time of the whole branch
   by ``hbfric.continue_amplitude`` (every point with its metrics, consistency check
   and Floquet multipliers) and by the peer at the same amplitudes, ``--repeats``
   interleaved rounds (the order alternates), per point, and the ratio hbfric / peer
   per round (median, min, max): machines are noisy, a ratio in one round is not.
2. **Error** at every point of the branch against the exact time-domain steady state
   (:func:`hbfric.steady_state`): relative error of the first-harmonic amplitude of
   ``u`` and of the rms of ``z''`` (the peer's from its truncated series), median and
   worst; the peer's at oversampling 4, 16 and 64.
3. **Whole process** (``--runs`` interleaved pairs of subprocesses, the order
   alternating): ``python -m hbfric.cli continue --freq 6 --amp-from 1e-3 --amp-to
   5e-3 --harmonics 21 --csv ...`` against a peer script (numpy + harmonicbalance only)
   that solves the same amplitudes and writes a CSV of them. Bytecode is cached for
   every module, as for installed packages (``PYTHONDONTWRITEBYTECODE`` unset,
   ``PYTHONPYCACHEPREFIX`` a fresh folder), and hbfric's disk cache of compiled casadi
   functions is a fresh folder (``HBFRIC_CACHE_DIR``): the first run of each (both
   caches cold) is reported on its own, the interleaved runs use the warm caches.
   Median times and the median of the per-pair ratios. Target: hbfric at most half
   the peer.

Usage::

    python benchmarks/peers.py                         # 7 in-process rounds, 7 process pairs
    python benchmarks/peers.py --repeats 3 --runs 3    # quicker
    python benchmarks/peers.py --osr 64 --json out.json
"""

from __future__ import annotations

# Only the standard library at module level: the peer's subprocess runs this file too
# and must pay for numpy and harmonicbalance only.
import argparse
import contextlib
import io
import json
import math
import os
import statistics
import subprocess
import sys
import tempfile
import time

PEER = "harmonicbalance"
PEER_VERSION = "0.2.0"
FREQ_HZ = 6.0
AMP_FROM_M, AMP_TO_M = 1e-3, 5e-3
PRESET = "y25-empty"


def peer_version() -> str | None:
    """The installed version of the peer, or ``None``."""
    from importlib import metadata

    try:
        return metadata.version(PEER)
    except metadata.PackageNotFoundError:
        return None


# -- the peer's branch (its public API: Fourier, fouriersolve) ----------------------
@contextlib.contextmanager
def _oversampling(Fourier, osr: int):
    """Set the peer's oversampling (read only as ``Fourier._to_time_domain``'s default
    argument) for the duration of the block."""
    fn = Fourier._to_time_domain
    saved = fn.__defaults__
    fn.__defaults__ = (int(osr),)
    try:
        yield
    finally:
        fn.__defaults__ = saved


def peer_branch(spec: dict) -> tuple[list, float]:
    """Solve the peer's balance at every ``spec["A"]`` in turn, each from the previous
    solution. Returns ``(coefficient lists [x0, a1..aH, b1..bH], seconds)``."""
    import numpy as np
    from harmonicbalance.fourier import Fourier
    from harmonicbalance.solvers import fouriersolve

    H, Om, zeta, ratio = int(spec["H"]), float(spec["Omega"]), float(spec["zeta"]), float(spec["ratio"])
    use_jac = bool(spec["use_jac"])
    out = []
    t0 = time.perf_counter()
    with _oversampling(Fourier, spec["osr"]), contextlib.redirect_stdout(io.StringIO()):
        X = Fourier(omega=1.0, n=H)
        X.coeffs_sin[0] = spec["A"][0] / (1.0 - Om * Om)  # frictionless linear response
        for A in spec["A"]:
            forcing = Fourier(omega=1.0, n=H)
            forcing.coeffs_sin[0] = A

            def residual(Y, forcing=forcing):
                V = Y.dt()
                return (Om * Om) * V.dt() + (2.0 * zeta * Om) * V + Y + ratio * V.sign() - forcing

            X, _ = fouriersolve(residual, X, use_jac=use_jac)
            out.append(np.asarray(X.coeffs(), dtype=float).tolist())
    return out, time.perf_counter() - t0


def _peer_process(spec_path: str) -> int:
    """The peer's whole-process run: read the spec, solve the branch, write a CSV."""
    with open(spec_path) as fh:
        spec = json.load(fh)
    coeffs, _ = peer_branch(spec)
    H, zl = int(spec["H"]), float(spec["z_l"])
    with open(spec["csv"], "w") as fh:
        fh.write("A,u1_amplitude_m\n")
        for A, c in zip(spec["A"], coeffs):
            fh.write(f"{A!r},{zl * math.hypot(c[1], c[1 + H])!r}\n")
    return 0


# -- the comparison -----------------------------------------------------------------
def _peer_metrics(coeffs, spec, amp_m, omega):
    """First-harmonic amplitude of u (m) and rms of z'' (m/s^2) from the peer's series:
    ``z'' / omega^2 = z_l x'' - eta0 sin(tau)``, rms by Parseval."""
    H, zl = int(spec["H"]), float(spec["z_l"])
    a, b = coeffs[1:1 + H], coeffs[1 + H:1 + 2 * H]
    u1 = zl * math.hypot(a[0], b[0])
    s = 0.0
    for n in range(1, H + 1):
        ca = zl * n * n * a[n - 1]
        cb = zl * n * n * b[n - 1] + (amp_m if n == 1 else 0.0)
        s += 0.5 * (ca * ca + cb * cb)
    return u1, omega * omega * math.sqrt(s)


def _rel(x, ref):
    return abs(x - ref) / abs(ref)


def _summary(values):
    return {"median": statistics.median(values), "min": min(values), "max": max(values)}


def run_in_process(args, spec_base):
    import numpy as np

    import hbfric
    from hbfric.continuation import ContinuationOptions, continue_amplitude
    from hbfric.harmonic_balance import HBOptions

    model = hbfric.preset(PRESET)
    A0, A1 = model.amplitude_ratio(AMP_FROM_M, FREQ_HZ), model.amplitude_ratio(AMP_TO_M, FREQ_HZ)
    opts = ContinuationOptions(hb=HBOptions(harmonics=args.H))

    def hb_run():
        t = time.perf_counter()
        br = continue_amplitude(model, FREQ_HZ, A0, A1, opts)
        return br, time.perf_counter() - t

    branch, t_cold = hb_run()  # untimed warm-up (graph build, first evaluations)
    A = [float(a) for a in np.asarray(branch["A"], dtype=float)]
    n = len(A)
    spec = dict(spec_base, A=A)

    # the peer's Jacobian option: the faster of its two on this branch (warm)
    jac_times = {}
    for use_jac in (True, False):
        peer_branch(dict(spec, use_jac=use_jac))
        jac_times[use_jac] = min(peer_branch(dict(spec, use_jac=use_jac))[1] for _ in range(2))
    if args.peer_jac == "auto":
        use_jac = min(jac_times, key=jac_times.get)
    else:
        use_jac = args.peer_jac == "central"
    spec["use_jac"] = use_jac
    peer_branch(spec)  # warm-up

    hb_t, peer_t, ratios = [], [], []
    for r in range(args.repeats):
        if r % 2 == 0:
            _, th = hb_run()
            coeffs, tp = peer_branch(spec)
        else:
            coeffs, tp = peer_branch(spec)
            _, th = hb_run()
        hb_t.append(th / n)
        peer_t.append(tp / n)
        ratios.append(th / tp)

    # errors against the exact steady state at the same points
    omega = 2.0 * math.pi * FREQ_HZ
    amps = np.asarray(branch["amp_m"], dtype=float)
    exact = [hbfric.steady_state(model, hbfric.Track.harmonic(float(a), FREQ_HZ)) for a in amps]
    if not all(bool(getattr(e, "converged", getattr(e, "success", True))) for e in exact):
        raise SystemExit("peers.py: an exact steady state did not converge; no error can be stated")
    ex_u1 = [float(e.u1_amplitude) for e in exact]
    ex_rms = [float(e.rms_acc) for e in exact]
    hb_u1 = np.asarray(branch["u1_amplitude_m"], dtype=float)
    hb_rms = np.asarray(branch["rms_acc_m_s2"], dtype=float)
    err = {"hbfric": {"u1": [_rel(h, e) for h, e in zip(hb_u1, ex_u1)],
                      "rms_acc": [_rel(h, e) for h, e in zip(hb_rms, ex_rms)]}}
    for osr in sorted({4, 16, 64, args.osr}):
        c, t = peer_branch(dict(spec, osr=osr))
        m = [_peer_metrics(ci, spec, a, omega) for ci, a in zip(c, amps)]
        err[f"peer osr {osr}"] = {"u1": [_rel(u, e) for (u, _), e in zip(m, ex_u1)],
                                  "rms_acc": [_rel(q, e) for (_, q), e in zip(m, ex_rms)],
                                  "ms_per_point": 1e3 * t / n}
    return {
        "points": n, "A_range": [A0, A1], "hbfric_first_run_s": t_cold,
        "peer_use_jac": use_jac, "peer_jac_branch_s": {"central (use_jac=True)": jac_times[True],
                                                      "hybr forward (use_jac=False)": jac_times[False]},
        "hbfric_ms_per_point": [1e3 * t for t in hb_t], "peer_ms_per_point": [1e3 * t for t in peer_t],
        "ratio_hbfric_over_peer": ratios, "errors": err, "A": A, "spec": spec,
    }


def run_processes(args, spec, workdir):
    """Interleaved whole-process runs; returns the times (s) and the per-pair ratios."""
    env = dict(os.environ)
    env["HBFRIC_CACHE_DIR"] = os.path.join(workdir, "cache")
    env.setdefault("MPLBACKEND", "Agg")
    # bytecode cached for every module, as for installed packages (pip compiles them);
    # PYTHONDONTWRITEBYTECODE would make hbfric compile its sources in every run
    env.pop("PYTHONDONTWRITEBYTECODE", None)
    env["PYTHONPYCACHEPREFIX"] = os.path.join(workdir, "pycache")
    hb_csv = os.path.join(workdir, "hbfric.csv")
    hb_cmd = [sys.executable, "-m", "hbfric.cli", "continue", "--freq", repr(FREQ_HZ),
              "--amp-from", repr(AMP_FROM_M), "--amp-to", repr(AMP_TO_M), "--harmonics", str(args.H),
              "--csv", hb_csv]
    spec_path = os.path.join(workdir, "peer_spec.json")
    with open(spec_path, "w") as fh:
        json.dump(dict(spec, csv=os.path.join(workdir, "peer.csv")), fh)
    peer_cmd = [sys.executable, os.path.abspath(__file__), "--peer-process", spec_path]

    def timed(cmd):
        t = time.perf_counter()
        proc = subprocess.run(cmd, env=env, capture_output=True, text=True)
        dt = time.perf_counter() - t
        if proc.returncode != 0:
            raise SystemExit(f"peers.py: {' '.join(cmd[:4])} ... failed ({proc.returncode}): {proc.stderr.strip()}")
        return dt

    cold = timed(hb_cmd)  # fills the fresh casadi cache and the bytecode cache
    peer_first = timed(peer_cmd)
    hb_t, peer_t, ratios = [], [], []
    for r in range(args.runs):
        if r % 2 == 0:
            th, tp = timed(hb_cmd), timed(peer_cmd)
        else:
            tp, th = timed(peer_cmd), timed(hb_cmd)
        hb_t.append(th)
        peer_t.append(tp)
        ratios.append(th / tp)
    with open(hb_csv + ".json") as fh:
        recorded = json.load(fh).get("timing_s", {})
    return {"hbfric_cold_cache_s": cold, "peer_first_s": peer_first, "hbfric_s": hb_t, "peer_s": peer_t, "ratio": ratios,
            "hbfric_command": " ".join(hb_cmd[1:]), "peer_command": " ".join(peer_cmd[1:]),
            "hbfric_recorded_timing_s": recorded}


def _fmt_err(values):
    return f"median {statistics.median(values):.1e}, worst {max(values):.1e}"


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--H", type=int, default=21, help="harmonics (both)")
    ap.add_argument("--osr", type=int, default=16, help="the peer's oversampling (its default: 4)")
    ap.add_argument("--peer-jac", choices=("auto", "central", "hybr"), default="auto",
                    help="the peer's Jacobian: its central differences, hybr's own, or the faster")
    ap.add_argument("--repeats", type=int, default=7, help="interleaved in-process rounds")
    ap.add_argument("--runs", type=int, default=7, help="interleaved whole-process pairs")
    ap.add_argument("--no-process", action="store_true", help="skip the whole-process comparison")
    ap.add_argument("--json", help="write the raw numbers here")
    ap.add_argument("--peer-process", metavar="SPEC", help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.peer_process:
        return _peer_process(args.peer_process)
    version = peer_version()
    if version is None:
        print(f"peers.py: skipped: the peer {PEER} is not installed (pip install {PEER}=={PEER_VERSION})")
        return 0
    if args.H < 1 or args.osr < 2 or args.repeats < 1 or args.runs < 1:
        ap.error("--H >= 1, --osr >= 2, --repeats >= 1, --runs >= 1")

    import hbfric

    model = hbfric.preset(PRESET)
    omega = 2.0 * math.pi * FREQ_HZ
    spec_base = {"H": args.H, "osr": args.osr, "Omega": omega / model.omega0,
                 "zeta": model.c / (2.0 * math.sqrt(model.k * model.M)), "ratio": model.mu_k / model.mu_s,
                 "z_l": model.mu_s * model.N / model.k}
    print(f"hbfric {hbfric.__version__} vs {PEER} {version}"
          f"{'' if version == PEER_VERSION else f' (the comparison is defined for {PEER_VERSION})'}; "
          f"{PRESET} at {FREQ_HZ:g} Hz, {AMP_FROM_M * 1e3:g}-{AMP_TO_M * 1e3:g} mm, H = {args.H}")
    res = run_in_process(args, spec_base)
    jac = "central differences (use_jac=True)" if res["peer_use_jac"] else "hybr's forward differences (use_jac=False)"
    print(f"peer settings: friction X.dt().sign(), oversampling {args.osr} ({args.osr * args.H + 1} samples), "
          f"root(method='hybr'), Jacobian: {jac} "
          f"[branch s: central {res['peer_jac_branch_s']['central (use_jac=True)']:.3f}, "
          f"hybr {res['peer_jac_branch_s']['hybr forward (use_jac=False)']:.3f}]")
    print(f"\n1. in process, warm, {res['points']} points (A = {res['A_range'][0]:.4f}..{res['A_range'][1]:.4f}), "
          f"{args.repeats} interleaved rounds")
    hb, pe, ra = (_summary(res[k]) for k in ("hbfric_ms_per_point", "peer_ms_per_point", "ratio_hbfric_over_peer"))
    print(f"   hbfric  per point: median {hb['median']:.2f} ms (min {hb['min']:.2f}, max {hb['max']:.2f})")
    print(f"   peer    per point: median {pe['median']:.2f} ms (min {pe['min']:.2f}, max {pe['max']:.2f})")
    print(f"   ratio hbfric / peer per round: median {ra['median']:.3f} (min {ra['min']:.3f}, max {ra['max']:.3f}); "
          f"peer / hbfric {1 / ra['median']:.2f}x")
    print("\n2. relative error against the exact time-domain steady state at the same points")
    for name, e in res["errors"].items():
        extra = f"  ({e['ms_per_point']:.2f} ms/point)" if "ms_per_point" in e else ""
        print(f"   {name:<13} u1: {_fmt_err(e['u1'])};  rms z'': {_fmt_err(e['rms_acc'])}{extra}")
    if not args.no_process:
        with tempfile.TemporaryDirectory(prefix="hbfric-peers-") as wd:
            pr = run_processes(args, res["spec"], wd)
        res["process"] = pr
        h, p, r = (statistics.median(pr[k]) for k in ("hbfric_s", "peer_s", "ratio"))
        print(f"\n3. whole process, {args.runs} interleaved pairs after one run of each (bytecode cached, "
              "PYTHONPYCACHEPREFIX in a fresh folder; hbfric's casadi cache in a fresh HBFRIC_CACHE_DIR)")
        print(f"   hbfric: {pr['hbfric_command']}")
        print(f"   peer:   {pr['peer_command']}")
        print(f"   hbfric median {h:.3f} s (min {min(pr['hbfric_s']):.3f}, max {max(pr['hbfric_s']):.3f}); "
              f"first run (empty casadi and bytecode caches) {pr['hbfric_cold_cache_s']:.3f} s")
        print(f"   peer   median {p:.3f} s (min {min(pr['peer_s']):.3f}, max {max(pr['peer_s']):.3f}); "
              f"first run {pr['peer_first_s']:.3f} s")
        print(f"   ratio hbfric / peer per pair: median {r:.3f} (min {min(pr['ratio']):.3f}, max {max(pr['ratio']):.3f})"
              f"; target <= 0.5: {'met' if r <= 0.5 else 'NOT met'}")
        rec = pr["hbfric_recorded_timing_s"]
        if rec:
            print(f"   hbfric's sidecar records the continuation at {rec.get('total', float('nan')):.3f} s "
                  f"(graph build {rec.get('graph_build', float('nan')):.3f} s)")
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(res, fh, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
