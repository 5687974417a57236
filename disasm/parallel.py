"""Independent, deterministic tasks run in worker processes; results come back in task order.

Processes are spawned, not forked: the calling process may hold an EGL context (perception)
that a forked child must not inherit. A failure or Ctrl-C cancels what has not started.
"""

from __future__ import annotations

import multiprocessing
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from typing import Any, TypeVar

T = TypeVar("T")


def parallel_map(
    fn: Callable[[T], Any],
    items: Sequence[T],
    workers: int,
    on_done: Callable[[T], None] | None = None,
    weight: Callable[[T], float] | None = None,
) -> list[Any]:
    """fn(item) for every item, in the order of `items`, whatever order they finish in.

    `fn` must be picklable (a module-level function or a partial of one). Heavier items, by
    `weight`, start first, so a long task does not finish alone at the end.
    """
    results: list[Any] = [None] * len(items)
    if workers <= 1 or len(items) <= 1:
        for i, item in enumerate(items):
            results[i] = fn(item)
            if on_done:
                on_done(item)
        return results
    order = sorted(range(len(items)), key=lambda i: -weight(items[i]) if weight else 0)
    ctx = multiprocessing.get_context("spawn")
    with ProcessPoolExecutor(max_workers=workers, mp_context=ctx) as pool:
        futures = {pool.submit(fn, items[i]): i for i in order}
        try:
            for future in as_completed(futures):
                results[futures[future]] = future.result()
                if on_done:
                    on_done(items[futures[future]])
        except BaseException:
            for future in futures:
                future.cancel()
            raise
    return results
