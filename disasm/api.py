"""The public functions of the reasoning path: plan a target, survey a pile.

One argument order everywhere: `(pile, block, ...)`. Analyzers and planners are given by name
(`"qs"`, `"pd"`) or as objects; errors name the parameter that was wrong, as the CLI names its
options.
"""

from __future__ import annotations

from typing import Any

from .errors import unknown_block
from .planning import Plan, get_planner
from .planning import survey as _survey
from .reasoning import Analyzer, get_analyzer
from .relations import Pile


def _analyzer(analyzer: str | Analyzer) -> Analyzer:
    return get_analyzer(analyzer, "analyzer") if isinstance(analyzer, str) else analyzer


def plan(
    pile: Pile, target: str, analyzer: str | Analyzer = "qs", planner: str = "pd", *,
    all_solutions: bool = False, **budgets: Any,
) -> Plan:  # fmt: skip
    """A shortest safe sequence of pulls that ends with `target` (the paper's PD, Alg. 4).

    Args:
        pile: the pile, e.g. `Pile.of(relations_of(load_scene("c2")))`.
        target: the block to pull out.
        analyzer: `"qs"` (the paper's QS), `"qs-literal"`, `"qs+"`, `"lp"`, `"lp-nominal"`, or
            an analyzer object.
        planner: `"pd"` (the paper's brute force over orderings) or `"optimal"` (a search over
            sets: the same answer, far fewer calls).
        all_solutions: also collect every other shortest sequence (`Plan.solutions`).
        **budgets: `max_calls`, `max_seconds` (both planners); `max_sequences` (PD only).

    Returns:
        The plan: `sequence` (None when no safe sequence exists or a budget ran out; see
        `exhausted`), `falls` (what pulling the target now would drop), `failed`, `analyzer_calls`.

    Raises:
        InputError: an unknown target, analyzer or planner.
    """
    if target not in pile.present:
        raise unknown_block("target", target, pile.ordered(pile.present), "the pile")
    search = get_planner(planner, "planner")
    return search(target, pile, _analyzer(analyzer), all_solutions, **budgets)


def survey(pile: Pile, analyzer: str | Analyzer = "qs") -> dict[str, tuple[str, ...]]:
    """For every block of the pile, what falls if it is pulled now (empty: safe).

    Args:
        pile: the pile.
        analyzer: a name (as for `plan`) or an analyzer object.

    Returns:
        Block name -> the blocks that would fall, both in scene order.

    Raises:
        InputError: an unknown analyzer.
    """
    return _survey(pile, _analyzer(analyzer))
