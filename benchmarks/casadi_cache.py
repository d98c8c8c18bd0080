"""Benchmark: build a casadi Function, or load it from the disk cache?

For each structure the time to build the Functions (expression graph, Jacobians,
common-subexpression elimination, as ``harmonic_balance._compiled`` and
``dlft._compiled`` do) against the time to load them from :mod:`hbfric.casadi_cache`
(read, verify the digest, deserialize; for the event balance also derive the Newton
and residual Functions from the full one), medians over ``--repeats`` in one process,
and the size of the entry on disk. The event balance uses the cache; the DLFT does not
(its MX graph serializes to tens of megabytes and loads no faster than it builds).

Usage::

    python benchmarks/casadi_cache.py [--repeats 5] [--H 7 21 25 50]
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time

import casadi as ca

from hbfric import casadi_cache
from hbfric.harmonic_balance import dlft
from hbfric.harmonic_balance import events as hbm


def _median_time(fn, repeats):
    out = []
    for _ in range(repeats):
        t = time.perf_counter()
        fn()
        out.append(time.perf_counter() - t)
    return statistics.median(out)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--H", type=int, nargs="+", default=[7, 21, 25, 50])
    args = ap.parse_args(argv)
    print(f"casadi {ca.__version__}; medians of {args.repeats}")
    print(f"{'structure':<28} {'build/ms':>9} {'load/ms':>8} {'load/build':>10} {'entry/MB':>9}")
    with tempfile.TemporaryDirectory() as folder:
        import os

        os.environ[casadi_cache.ENV_DIR] = folder
        for topo in (hbm.Topology.pure_slip(), hbm.Topology.two_stick()):
            for H in args.H:
                def build():
                    hbm._compiled.cache_clear()
                    os.environ[casadi_cache.ENV_DIR] = ""  # a build, nothing stored
                    hbm._compiled(topo, H, (1,), True)
                    os.environ[casadi_cache.ENV_DIR] = folder

                def load():
                    hbm._compiled.cache_clear()
                    hbm._compiled(topo, H, (1,), True)

                tb = _median_time(build, args.repeats)
                load()  # stores the entry
                tl = _median_time(load, args.repeats)
                size = sum(os.path.getsize(os.path.join(folder, f)) for f in os.listdir(folder)
                           if f.startswith("hb_events_full"))
                for f in os.listdir(folder):
                    os.unlink(os.path.join(folder, f))
                print(f"{'HB ' + topo.label + f', H = {H}':<28} {1e3 * tb:9.1f} {1e3 * tl:8.1f} {tl / tb:10.2f} "
                      f"{size / 2**20:9.2f}")
        for H in args.H:
            N = dlft.default_samples(H)

            def build_d():
                dlft._compiled.cache_clear()
                return dlft._compiled(H, N, 2, True, True)[0]

            funs = build_d()
            tb = _median_time(build_d, args.repeats)
            payload = [f.serialize() for f in funs]

            def load_d():
                return [ca.Function.deserialize(p) for p in payload]

            tl = _median_time(load_d, args.repeats)
            size = sum(len(p) for p in payload)
            print(f"{f'DLFT H = {H}, N = {N}':<28} {1e3 * tb:9.1f} {1e3 * tl:8.1f} {tl / tb:10.2f} "
                  f"{size / 2**20:9.2f}  (deserialize only)")
    hbm._compiled.cache_clear()
    dlft._compiled.cache_clear()


if __name__ == "__main__":
    main()
