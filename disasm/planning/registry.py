"""The planners behind one name each: `pd` (the paper's Alg. 4) and `optimal` (sets)."""

from __future__ import annotations

from collections.abc import Callable

from ..errors import pick
from .optimal import optimal
from .pd import pile_dec
from .plan import Plan

Planner = Callable[..., Plan]

PLANNERS: dict[str, Planner] = {"pd": pile_dec, "optimal": optimal}


def get_planner(name: str, parameter: str = "planner") -> Planner:
    """The planner called `name`, or a clear error naming `parameter` and the known ones."""
    return pick(PLANNERS, name, "planner", parameter)
