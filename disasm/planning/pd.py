"""Planners: the shortest sequence of blocks to take off before a target can be pulled safely.

`pile_dec` is the paper's PD (Alg. 4), line by line. Its enumeration order (line 7 leaves it
open) is fixed and documented: for each length i, `itertools.permutations` of fall(b, B) \\ {b}
listed in scene order, i.e. lexicographic in scene order. The answer can depend on that order
(the paper's C3/b11 case); `all_solutions=True` finishes the shortest length and returns every
shortest sequence, whatever the order.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import replace

from ..model.relations import Pile
from ..reasoning import Analyzer
from .plan import BudgetExhausted, Counted, Plan, Sequence_

# PD keeps every failed sequence (line 9/12, and for line 8's test): about 200 bytes each, so a
# million is 200 MB. Without a bound a 20-block tower grew to 24 GB; pass None to lift it.
DEFAULT_MAX_SEQUENCES = 1_000_000


def pile_dec(
    b: str, pile: Pile, analyzer: Analyzer, all_solutions: bool = False,
    max_calls: int | None = None, max_sequences: int | None = DEFAULT_MAX_SEQUENCES,
    keep_failed: bool = True, max_seconds: float | None = None,
) -> Plan:  # fmt: skip
    """Alg. 4 PILEDEC(b): a shortest safe sequence ending in b, or None when there is none.

    Budgets (not in the paper, whose PD always runs to the end): `max_calls` bounds the
    analyzer calls, `max_sequences` the sequences looked at (line 7; most are pruned at line 8
    without a call, but there are |fall|! of them; by default DEFAULT_MAX_SEQUENCES, which
    bounds the memory the failed list takes). When either runs out the plan says
    `exhausted`, with no sequence unless one of the length being searched was already found
    (then it is a shortest one, and `solutions` may be incomplete). `keep_failed=False` leaves
    the failed list out of the plan: it can hold millions of sequences.
    """
    qs = Counted(analyzer, max_calls, max_sequences, max_seconds)
    fall = tuple(pile.ordered(analyzer.falls(pile, b)))  # 1: fall <- QUALSTAB(b, B) \ {b}
    qs.calls += 1
    failed: list[Sequence_] = []
    found: list[Sequence_] = []
    try:
        plan = _search(b, pile, qs, fall, all_solutions, failed, found)
    except BudgetExhausted as exc:  # a sequence found at this length is still a shortest one
        first = found[0] if found else None
        plan = Plan(b, fall, first, tuple(failed), qs.calls, tuple(found), exhausted=True,
                    note=f"budget: {exc}")  # fmt: skip
    return plan if keep_failed else replace(plan, failed=())


def _search(
    b: str, pile: Pile, qs: Counted, fall: tuple[str, ...], all_solutions: bool,
    failed: list[Sequence_], found: list[Sequence_],
) -> Plan:  # fmt: skip
    """PILEDEC lines 2-21."""
    if not fall:  # 2
        return Plan(b, fall, (b,), (), qs.calls, ((b,),))  # 3: b may be pulled straight away
    # 5: `failed` is the caller's list, so a run cut short by the budget keeps what it found
    failed_set: set[Sequence_] = set()
    for i in range(1, len(fall) + 1):  # 6
        for s in itertools.permutations(fall, i):  # 7: lexicographic in scene order
            qs.look_at()
            if s[:-1] in failed_set:  # 8: s without its last element already failed
                failed.append(s)  # 9
                failed_set.add(s)
            elif qs.falls(pile.without(s[:-1]), s[-1]):  # 11: taking off s[i] drops something
                failed.append(s)  # 12
                failed_set.add(s)
            elif not qs.falls(pile.without(s), b):  # 14: then b comes out cleanly
                found.append((*s, b))  # 15: return s^b
                if not all_solutions:
                    return Plan(b, fall, found[0], tuple(failed), qs.calls, tuple(found))
        if found:
            return Plan(b, fall, found[0], tuple(failed), qs.calls, tuple(found))
    return Plan(b, fall, None, tuple(failed), qs.calls)  # 21: return ∅


def paper_worst_case_calls(n: int) -> int:
    """The paper's bound on QS calls for |fall| = n: 1 + 2 Σ_{i=1}^{n-1} n!/(n-i)!."""
    return 1 + 2 * sum(math.perm(n, i) for i in range(1, n))


def worst_case_calls(n: int) -> int:
    """What this implementation can make at most: the paper's sum taken up to i = n."""
    return 1 + 2 * sum(math.perm(n, i) for i in range(1, n + 1))
