"""Unloading a whole pile: an order of pulls, each one safe, that leaves nothing standing.

Greed is not enough: on C2, pulling the highest block `lp` calls safe gets stuck with six
blocks left. So the order is searched for over *states* (the blocks that remain; how they were
reached does not matter), depth-first, with the states from which no complete order exists
memoised as dead, as `optimal` memoises its dead sets.

Tie-break, at every state: the candidates (blocks the analyzer calls safe) are tried highest
first (the top of the block, then its bottom), then in scene order, as a person unloading a
pile would: from the top. The first complete order found in that order is returned.

When there is none, the answer is the longest safe prefix found (the first one reached, in the
same order) and, for each block left there, what the analyzer predicts would fall with it: the
pile cannot be emptied without a fall, and this is the step that blocks it.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

from ..provenance import SCHEMA_VERSION
from ..reasoning import Analyzer
from ..relations import Pile
from .plan import BudgetExhausted, Counted

State = frozenset[str]  # the blocks that remain


@dataclass(frozen=True)
class UnloadPlan:
    """A complete safe unload order, or the longest safe start and what blocks it."""

    order: tuple[str, ...]  # the pulls, in order; the whole pile when `complete`
    complete: bool
    left: tuple[str, ...]  # what remains after `order` (scene order); () when complete
    blocked_by: Mapping[str, tuple[str, ...]]  # each block left -> what would fall with it
    analyzer_calls: int
    exhausted: bool = False  # the call budget ran out: `order` is the best found by then

    def to_json(self) -> dict[str, Any]:
        return {"schema_version": SCHEMA_VERSION, "order": list(self.order),
                "complete": self.complete, "left": list(self.left),
                "blocked_by": {b: list(f) for b, f in self.blocked_by.items()},
                "analyzer_calls": self.analyzer_calls, "exhausted": self.exhausted}  # fmt: skip


def unload_order(pile: Pile, analyzer: Analyzer, max_calls: int | None = None) -> UnloadPlan:
    """Search for an order that pulls every block of `pile` safely (module docstring)."""
    search = _Search(pile, Counted(analyzer, max_calls))
    exhausted = False
    try:
        found = search.complete(pile.present, ())
    except BudgetExhausted:
        found, exhausted = None, True
    calls = search.counted.calls
    if found is not None:
        return UnloadPlan(found, True, (), {}, calls)
    order = search.longest
    left = pile.present - set(order)
    blocked = {b: tuple(pile.ordered(search.falls(left, b, budgeted=False)))
               for b in pile.ordered(left)}  # fmt: skip
    return UnloadPlan(order, False, tuple(pile.ordered(left)), blocked, calls, exhausted)


def highest_first(pile: Pile, blocks: State) -> list[str]:
    """The tie-break: the highest top first, then the highest bottom, then scene order."""
    rel = pile.relations
    return sorted(blocks, key=lambda b: (-rel.height[b][1], -rel.height[b][0], rel.order[b]))


@dataclass
class _Search:
    pile: Pile
    counted: Counted
    longest: tuple[str, ...] = ()
    dead: set[State] = field(default_factory=set)
    memo: dict[tuple[State, str], frozenset[str]] = field(default_factory=dict)

    def falls(self, state: State, block: str, budgeted: bool = True) -> frozenset[str]:
        key = (state, block)
        if key not in self.memo:
            kept = self.pile.without(self.pile.present - state)
            ask = self.counted.falls if budgeted else self.counted.analyzer.falls
            self.memo[key] = ask(kept, block)
        return self.memo[key]

    def complete(self, state: State, prefix: tuple[str, ...]) -> tuple[str, ...] | None:
        if len(prefix) > len(self.longest):
            self.longest = prefix
        if not state:
            return prefix
        if state in self.dead:
            return None
        for b in highest_first(self.pile, state):
            if not self.falls(state, b):
                found = self.complete(state - {b}, (*prefix, b))
                if found is not None:
                    return found
        self.dead.add(state)
        return None
