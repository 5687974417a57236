"""HiGHS, quiet and direct: the mechanism LPs are small and solved thousands of times, so they
go to highspy's core without scipy's wrapper, each model built once and re-bounded per query."""

from __future__ import annotations

import os
import sys
import time
from typing import Any

import numpy as np

from .. import interrupts

_INF = float("inf")
_CORE: list[Any] = []  # highspy's core module, once imported quietly


def highs() -> Any:
    """A fresh, silent HiGHS instance. HiGHS prints a banner to the C stdout when a process
    makes its first one, which would corrupt `--json` output: that one is made with fd 1 on
    /dev/null."""
    if not _CORE:
        from highspy import _core

        sys.stdout.flush()
        saved, null = os.dup(1), os.open(os.devnull, os.O_WRONLY)
        try:
            os.dup2(null, 1)
            _core._Highs()
        finally:
            os.dup2(saved, 1)
            os.close(saved)
            os.close(null)
        _CORE.append(_core)
    core = _CORE[0]
    h = core._Highs()
    h.setOptionValue("output_flag", False)
    # one thread for every instance (HiGHS's task pool is the process's, set up by the first
    # run with the threads it is asked for; a later instance asking for others fails): the LPs
    # are serial anyway, and lp-robust's mixed-integer program stays deterministic
    h.setOptionValue("threads", 1)
    h.setOptionValue("presolve", "off")  # a few hundred rows: presolve costs more than it saves
    # a signal during a long solve stops it (`interrupts`): HiGHS asks at these callbacks
    h.setCallback(_interrupt_callback, None)
    kinds = core.cb.HighsCallbackType
    for kind in (kinds.kCallbackSimplexInterrupt, kinds.kCallbackIpmInterrupt,
                 kinds.kCallbackMipInterrupt):  # fmt: skip
        h.startCallback(kind)
    return h


def _interrupt_callback(kind: Any, message: str, data_out: Any, data_in: Any, user: Any) -> None:
    if data_in is not None and interrupts.pending():
        data_in.user_interrupt = True


def model(cost: np.ndarray, upper: np.ndarray, a: Any) -> Any:
    """A HiGHS instance holding min cost.x, -upper <= x <= upper, a x <= 0 (bounds change per
    query)."""
    rows = a.shape[0]
    return general(cost, -upper, upper, a, np.full(rows, -_INF), np.zeros(rows))


def general(cost: np.ndarray, lower: np.ndarray, upper: np.ndarray, a: Any,
            row_lower: np.ndarray, row_upper: np.ndarray) -> Any:  # fmt: skip
    """A HiGHS instance holding min cost.x, lower <= x <= upper, row_lower <= a x <= row_upper."""
    h = highs()
    core = _CORE[0]
    from scipy.sparse import csc_array

    lp = core.HighsLp()
    lp.num_col_, lp.num_row_ = a.shape[1], a.shape[0]
    lp.col_cost_, lp.col_lower_, lp.col_upper_ = cost, lower, upper
    lp.row_lower_, lp.row_upper_ = row_lower, row_upper
    columns = csc_array(a)
    lp.a_matrix_.format_ = core.MatrixFormat.kColwise
    lp.a_matrix_.start_ = columns.indptr.astype(np.int32)
    lp.a_matrix_.index_ = columns.indices.astype(np.int32)
    lp.a_matrix_.value_ = columns.data
    h.passModel(lp)
    return h


def run(h: Any, what: str) -> float:
    """Solve `h`; the seconds inside HiGHS's run() (make bench: a call's limit), or a
    RuntimeError naming `what` when it found no optimum (the zero motion, or no force beyond
    the weights, is always feasible, so that is a bug)."""
    start = time.perf_counter()
    with interrupts.deferred():  # Ctrl-C or SIGTERM stops the solve, then is raised
        h.run()
    if h.getModelStatus() != _CORE[0].HighsModelStatus.kOptimal:
        # a warm start can end in HiGHS's status "Unknown" (seen from the intact pile's basis
        # on a 2D pile, tests/planning/test_pd.py's example): the same LP, solved afresh
        h.clearSolver()
        with interrupts.deferred():
            h.run()
    seconds = time.perf_counter() - start
    if h.getModelStatus() != _CORE[0].HighsModelStatus.kOptimal:
        raise RuntimeError(f"{what} failed: {h.modelStatusToString(h.getModelStatus())}")
    return seconds
