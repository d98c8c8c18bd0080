"""Executors: one function maps work over points, in this process, a local process
pool, any :class:`concurrent.futures.Executor` or a Dask ``distributed.Client``.

The cross-check of a branch and the stick-slip map run their points through
:func:`parallel_map`. A point is a picklable job; results keep the order of the jobs.
Ctrl-C in the caller cancels the pending points and stops the pool's own workers at
once (they ignore SIGINT themselves, so only the caller reports the interrupt).
"""

from __future__ import annotations

import concurrent.futures as cf
import os
import signal

from .validation import integer

__all__ = ["parallel_map"]


def _is_dask_client(ex) -> bool:
    """A ``distributed.Client`` (told by its module, so Dask need not be imported)."""
    return type(ex).__module__.startswith("distributed") and hasattr(ex, "gather")


def _ignore_sigint():
    """Worker initializer: Ctrl-C goes to the parent, which cancels the work; a worker
    that also received it would print its own traceback."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def parallel_map(fn, items, executor=None, workers: int | None = None, progress=None) -> list:
    """``[fn(x) for x in items]`` in parallel.

    Parameters
    ----------
    fn : callable
        A picklable function of one job (a module-level function).
    items : iterable
        The jobs.
    executor : None, concurrent.futures.Executor or distributed.Client
        ``None``: a local process pool of ``workers`` processes (``workers = 1``, or a
        single job, runs in this process); an executor: its ``submit``; a Dask client:
        ``client.map`` and ``distributed.as_completed``.
    workers : int, optional
        Processes of the local pool (default: one per core).
    progress : callable, optional
        ``progress(done, total)`` as results arrive.

    Returns
    -------
    list
        The results in the order of ``items``.

    Notes
    -----
    An exception in the caller's process (Ctrl-C: ``KeyboardInterrupt``) or in a job
    cancels the pending jobs; the own pool's workers are terminated at once, so an
    interrupted map ends within a second instead of finishing its queue.
    """
    if workers is not None:
        workers = integer("workers", workers, lo=1)
    items = list(items)
    n = len(items)
    if executor is None and (workers == 1 or n <= 1):
        out = []
        for i, x in enumerate(items):
            out.append(fn(x))
            if progress:
                progress(i + 1, n)
        return out
    if executor is not None and _is_dask_client(executor):
        return _dask_map(executor, fn, items, progress)
    own = executor is None
    ex = executor or cf.ProcessPoolExecutor(max_workers=workers or None, initializer=_ignore_sigint)
    # a bounded window of jobs in flight: a long map holds a few futures at a time, so an
    # interrupt cancels a handful instead of a queue of thousands (which the pool's
    # manager would still be draining at exit)
    window = 4 * (workers or os.cpu_count() or 1)
    index = {}
    try:
        out = [None] * n
        done = 0
        nxt = 0
        while nxt < n and len(index) < window:
            index[ex.submit(fn, items[nxt])] = nxt
            nxt += 1
        while index:
            finished, _ = cf.wait(list(index), return_when=cf.FIRST_COMPLETED)
            for f in finished:
                out[index.pop(f)] = f.result()
                done += 1
                if progress:
                    progress(done, n)
                if nxt < n:
                    index[ex.submit(fn, items[nxt])] = nxt
                    nxt += 1
    except BaseException:
        for f in index:
            f.cancel()
        if own:
            procs = list(getattr(ex, "_processes", {}).values())  # the pool's own workers
            ex.shutdown(wait=False, cancel_futures=True)
            for proc in procs:
                proc.terminate()
            for proc in procs:
                proc.join(timeout=1.0)
        raise
    if own:
        ex.shutdown()
    return out


def _dask_map(client, fn, items, progress):
    """:func:`parallel_map` on a Dask client; its futures are cancelled on any error."""
    # distributed is an optional extra (and slow to import): only a caller that passed
    # a Client has it, and only that caller pays for the import
    import distributed

    n = len(items)
    futs = client.map(fn, items, pure=False)
    try:
        out = [None] * n
        index = {f.key: i for i, f in enumerate(futs)}
        done = 0
        for f in distributed.as_completed(futs):
            out[index[f.key]] = f.result()
            done += 1
            if progress:
                progress(done, n)
        return out
    except BaseException:
        client.cancel(futs)
        raise
