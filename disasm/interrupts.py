"""Ctrl-C and SIGTERM, even inside a solver (issue 33: `plan` on a 1000-carton pile with lp
ignored SIGTERM for five minutes, HiGHS never handing control back to Python).

Python runs a signal's handler only between bytecodes of the main thread. A C solver that runs
for minutes runs none, unless it calls back into Python: HiGHS does, at its interrupt callbacks
(`reasoning.highs`). A KeyboardInterrupt raised inside such a callback would have to cross
HiGHS's C++, so while a solver runs (`deferred`) the handler only remembers the signal; the
callback tells HiGHS to stop, and the interrupt is raised once the solver has returned
(`raise_pending`). Everywhere else the handler raises KeyboardInterrupt at once, as Python's own
does, and the CLI ends the command with exit 130."""

from __future__ import annotations

import contextlib
from collections.abc import Iterator

_state = {"deferred": 0, "pending": False}


def handler(signum: int, frame: object) -> None:
    """The handler the CLI installs for SIGINT and SIGTERM."""
    if _state["deferred"]:
        _state["pending"] = True
        return
    raise KeyboardInterrupt


def pending() -> bool:
    """Whether a signal arrived while a solver ran (the solver's callback asks)."""
    return bool(_state["pending"])


@contextlib.contextmanager
def deferred() -> Iterator[None]:
    """While a C solver runs: a signal is remembered, and raised when the solver returns."""
    _state["deferred"] += 1
    try:
        yield
    finally:
        _state["deferred"] -= 1
    raise_pending()


def raise_pending() -> None:
    if _state["pending"] and not _state["deferred"]:
        _state["pending"] = False
        raise KeyboardInterrupt
