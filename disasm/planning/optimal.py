"""`optimal`: PD's question answered by searching over *sets* of removed blocks.

What remains of the pile after some safe removals does not depend on the order they were made
in, and neither does anything that can follow. So the states are sets. The search goes length
by length, as PD does (breadth-first in the length: the first length with a solution is the
shortest, PD's whenever PD finishes, since both take their candidates from fall(b, B) \\ {b},
Prop. 1 and Alg. 4 line 7), and depth-first within a length, in PD's order. Two memos make it
a search over sets rather than orderings: the analyzer's answer per (set removed, block), and
the (set removed, steps left) pairs from which no goal was found. Every ordering of a dead set
is pruned at once, where PD would try each of them.

The sequence returned is PD's own: the first in PD's enumeration order (lexicographic in scene
order), and every call it needs PD needs too, so `analyzer_calls` is never more than PD's.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass, field

from ..model.relations import Pile
from ..reasoning import Analyzer
from .plan import BudgetExhausted, Counted, Plan

State = frozenset[str]


@dataclass
class _Oracle:
    """The analyzer memoised per (set removed, block), counted and budgeted as PD's is."""

    pile: Pile
    counted: Counted
    memo: dict[tuple[State, str], bool] = field(default_factory=dict)

    @property
    def calls(self) -> int:
        return self.counted.calls

    def safe(self, removed: State, block: str) -> bool:
        """Can `block` come out of the pile minus `removed` with nothing falling?"""
        key = (removed, block)
        if key not in self.memo:
            self.memo[key] = not self.counted.falls(self.pile.without(removed), block)
        return self.memo[key]


def optimal(
    b: str, pile: Pile, analyzer: Analyzer, all_solutions: bool = False,
    max_calls: int | None = None, max_seconds: float | None = None,
) -> Plan:  # fmt: skip
    """A shortest safe sequence ending in b (PD's, when there are several), or None."""
    oracle = _Oracle(pile, Counted(analyzer, max_calls, max_seconds=max_seconds))
    fall = tuple(pile.ordered(analyzer.falls(pile, b)))
    oracle.counted.calls += 1
    oracle.memo[(frozenset(), b)] = not fall
    if not fall:
        return Plan(b, fall, (b,), (), oracle.calls, ((b,),))
    search = _Search(b, fall, oracle)
    try:
        for length in range(len(fall) + 1):
            found = search.sequences(frozenset(), (), length)
            first = next(found, None)
            if first is not None:
                solutions = (first, *found) if all_solutions else (first,)
                return Plan(b, fall, first, (), oracle.calls, solutions)
    except BudgetExhausted as exc:
        return Plan(b, fall, None, (), oracle.calls, exhausted=True, note=f"budget: {exc}")
    return Plan(b, fall, None, (), oracle.calls)


@dataclass
class _Search:
    """Sequences of one length, depth-first in PD's order, over memoised sets."""

    b: str
    fall: tuple[str, ...]
    oracle: _Oracle

    def __post_init__(self) -> None:
        self.dead: set[tuple[State, int]] = set()  # (removed, steps left): no goal that way

    def sequences(
        self, state: State, prefix: tuple[str, ...], left: int
    ) -> Iterator[tuple[str, ...]]:
        if left == 0:
            if self.oracle.safe(state, self.b):
                yield (*prefix, self.b)
            return
        if (state, left) in self.dead:
            return
        found = False
        for x in self.fall:
            if x not in state and self.oracle.safe(state, x):
                for sequence in self.sequences(state | {x}, (*prefix, x), left - 1):
                    found = True
                    yield sequence
        if not found:  # reached only when the search below was exhausted
            self.dead.add((state, left))
