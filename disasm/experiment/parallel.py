"""Independent, deterministic tasks run in worker processes, here or on a Dask cluster;
results come back in task order.

Local processes are spawned, not forked: the calling process may hold an EGL context
(perception) that a forked child must not inherit. A failure or Ctrl-C cancels what has not
started, and Ctrl-C (or SIGTERM) also ends the workers at once. On a cluster
(`cluster="tcp://host:8786"`, the `cluster` extra) every task may be retried: tasks are
deterministic, so a task whose worker was lost is simply run again.
"""

from __future__ import annotations

import contextlib
import multiprocessing
import os
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from typing import Any, TypeVar

from ..errors import EnvironmentProblem

T = TypeVar("T")


def usable_cores() -> int:
    """The cores this process may use."""
    if hasattr(os, "sched_getaffinity"):
        return max(1, len(os.sched_getaffinity(0)))
    return os.cpu_count() or 1


def parallel_map(
    fn: Callable[[T], Any],
    items: Sequence[T],
    workers: int,
    on_done: Callable[[T], None] | None = None,
    weight: Callable[[T], float] | None = None,
    cluster: str | None = None,
    on_result: Callable[[T, Any], None] | None = None,
    pool: ProcessPoolExecutor | None = None,
) -> list[Any]:
    """fn(item) for every item, in the order of `items`, whatever order they finish in.

    `fn` must be picklable (a module-level function or a partial of one). Heavier items, by
    `weight`, start first, so a long task does not finish alone at the end. `on_done(item)`
    and `on_result(item, result)` are called here as each task finishes (for progress, and
    for streaming results out before the last task is done). With `pool` (`worker_pool`), the
    tasks run on its processes, which stay up for the next call.
    """

    def finished(item: T, result: Any) -> None:
        if on_result:
            on_result(item, result)
        if on_done:
            on_done(item)

    if cluster is not None:
        return _on_cluster(fn, items, cluster, finished, weight)
    # more processes than cores only slow the runs down (and `--workers 1000` started 20)
    workers = min(workers, usable_cores())
    results: list[Any] = [None] * len(items)
    if workers <= 1 or len(items) <= 1:
        for i, item in enumerate(items):
            results[i] = fn(item)
            finished(item, results[i])
        return results
    order = sorted(range(len(items)), key=lambda i: -weight(items[i]) if weight else 0)
    with contextlib.ExitStack() as stack:
        if pool is None:
            pool = stack.enter_context(worker_pool(workers))
        # a few tasks per worker in flight, not all of them: memory stays bounded however many
        # items there are (a million piles used to fill 8 GB before the first one ran)
        queued = iter(order)
        futures: dict[Future[Any], int] = {}
        try:
            while _top_up(pool, fn, items, queued, futures, IN_FLIGHT * workers):
                done, _ = wait(futures, return_when=FIRST_COMPLETED)
                for future in done:
                    i = futures.pop(future)
                    results[i] = future.result()
                    finished(items[i], results[i])
        except KeyboardInterrupt:  # stop now, not after the tasks running
            _stop_workers(pool)
            raise
        except BaseException:
            for future in futures:
                future.cancel()
            raise
    return results


IN_FLIGHT = 4  # tasks per worker submitted ahead


def _top_up(pool: ProcessPoolExecutor, fn: Callable[[T], Any], items: Sequence[T],
            queued: Iterator[int], futures: dict[Future[Any], int], most: int) -> bool:  # fmt: skip
    """Submit queued items until `most` are in flight; whether any is."""
    while len(futures) < most:
        i = next(queued, None)
        if i is None:
            break
        futures[pool.submit(fn, items[i])] = i
    return bool(futures)


def _stop_workers(pool: ProcessPoolExecutor) -> None:
    """End the pool's processes at once (they are ours, and their work is being thrown away);
    ProcessPoolExecutor has no public way before Python 3.14."""
    processes = getattr(pool, "_processes", None) or {}
    for process in list(processes.values()):
        with contextlib.suppress(Exception):
            process.terminate()
    # not cancel_futures: Python 3.11's pool then trips over its own cancelled futures when it
    # finds its workers gone (InvalidStateError from its manager thread)
    pool.shutdown(wait=False)


def worker_pool(workers: int) -> ProcessPoolExecutor:
    """Spawned worker processes (at most one per core) for several `parallel_map` calls: a
    process starts once, and its imports (MuJoCo, SciPy, the GL driver) are made once."""
    ctx = multiprocessing.get_context("spawn")
    return ProcessPoolExecutor(max_workers=min(workers, usable_cores()), mp_context=ctx,
                               initializer=_die_with, initargs=(os.getpid(),))  # fmt: skip


def _die_with(parent: int) -> None:
    """In each worker: end when the parent is gone (killed, even by SIGKILL, which leaves it no
    chance to stop its workers), instead of simulating on for nobody."""
    import threading
    import time

    def watch() -> None:
        while os.getppid() == parent:
            time.sleep(0.5)
        os._exit(1)

    threading.Thread(target=watch, daemon=True, name="disasm-parent-watch").start()


# a task that raised is tried again this many times; one whose worker died is rescheduled by
# the scheduler itself (its `allowed-failures`, 3 by default)
RETRIES = 3


def _on_cluster(
    fn: Callable[[T], Any], items: Sequence[T], address: str,
    finished: Callable[[T, Any], None], weight: Callable[[T], float] | None,
) -> list[Any]:  # fmt: skip
    try:
        from distributed import Client, as_completed
    except ImportError:
        raise EnvironmentProblem(
            "--cluster needs Dask distributed: pip install 'disasm[cluster]'"
        ) from None
    try:
        client = Client(address, timeout="10s")
    except (OSError, TimeoutError, ValueError) as exc:
        raise EnvironmentProblem(
            f"--cluster {address}: cannot reach the scheduler ({exc})"
        ) from None
    with client:
        futures = [
            client.submit(fn, item, pure=False, retries=RETRIES,
                          priority=int(weight(item)) if weight else 0)
            for item in items
        ]  # fmt: skip
        index = {f.key: i for i, f in enumerate(futures)}
        results: list[Any] = [None] * len(items)
        try:
            for future in as_completed(futures):
                i = index[future.key]
                results[i] = future.result()
                finished(items[i], results[i])
        except BaseException:
            client.cancel(futures)
            raise
    return results
