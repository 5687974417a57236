"""Planners: the shortest safe sequence of pulls that ends with a target.

`pd` is the paper's PD (Alg. 4), a brute force over orderings; `optimal` searches over sets
and gives the same answer with far fewer analyzer calls. Both return a `Plan` (plan.py);
`registry` names them for the CLI and the API.
"""

from .optimal import optimal
from .pd import DEFAULT_MAX_SEQUENCES, paper_worst_case_calls, pile_dec, worst_case_calls
from .plan import BudgetExhausted, Counted, Plan, Survey, survey
from .registry import PLANNERS, Planner, get_planner

__all__ = [
    "DEFAULT_MAX_SEQUENCES",
    "PLANNERS",
    "BudgetExhausted",
    "Counted",
    "Plan",
    "Planner",
    "Survey",
    "get_planner",
    "optimal",
    "paper_worst_case_calls",
    "pile_dec",
    "survey",
    "worst_case_calls",
]
