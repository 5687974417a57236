"""The planners behind one name each: `pd` (the paper's Alg. 4) and `optimal` (sets)."""

from __future__ import annotations

from collections.abc import Callable

from .errors import pick
from .optimal import optimal
from .planning import Plan, pile_dec
from .reasoning import Analyzer
from .relations import Pile

Planner = Callable[..., Plan]

PLANNERS: dict[str, Planner] = {"pd": pile_dec, "optimal": optimal}


def get_planner(name: str, option: str = "--planner") -> Planner:
    """The planner called `name`, or a clear error listing the known ones."""
    return pick(PLANNERS, name, "planner", option)


def plan(
    planner: str, b: str, pile: Pile, analyzer: Analyzer, all_solutions: bool = False,
    max_calls: int | None = None, max_seconds: float | None = None,
) -> Plan:  # fmt: skip
    """A shortest safe sequence for b by the named planner, within the budgets given."""
    return get_planner(planner)(
        b, pile, analyzer, all_solutions, max_calls=max_calls, max_seconds=max_seconds
    )
