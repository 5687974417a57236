"""Unloading a whole pile: an order of pulls, each one safe, that leaves nothing standing.

Greed is not enough: on C2, pulling the highest block `lp` calls safe gets stuck with six
blocks left. So the order is searched for over *states* (the blocks that remain; how they were
reached does not matter), depth-first, every state's answer memoised (as `optimal` memoises
its dead sets). A state whose blocks form separate piles (nothing lies on or leans against
anything of another) is solved pile by pile: every analyzer here reads contacts only, so a pull
in one cannot change a verdict in another, and an order exists for the state exactly when one
exists for each part.

Tie-break, at every state: the candidates (blocks the analyzer calls safe) are tried highest
first (the top of the block, then its bottom), then in scene order, as a person unloading a
pile would: from the top. The first complete order found in that order is returned; where
the pile falls apart, the parts' orders are merged, the highest next block first.

When there is none, the answer is the longest safe start found (the first of that length, in
the same order; for separate piles, the parts' longest starts merged) and, for
each block left there, what the analyzer predicts would fall with it: the pile cannot be
emptied without a fall, and this is the step that blocks it.
"""

from __future__ import annotations

import heapq
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

from ..model.relations import Pile
from ..provenance import SCHEMA_VERSION
from ..reasoning import Analyzer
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
        order, complete = search.solve(pile.present, stands=False)
    except BudgetExhausted:
        (order, complete), exhausted = search.best, True
    calls = search.counted.calls
    if complete:
        return UnloadPlan(order, True, (), {}, calls)
    left = pile.present - set(order)
    blocked = {b: tuple(pile.ordered(search.falls(left, b, budgeted=False)))
               for b in pile.ordered(left)}  # fmt: skip
    return UnloadPlan(order, False, tuple(pile.ordered(left)), blocked, calls, exhausted)


def highest_first(pile: Pile, blocks: State) -> list[str]:
    """The tie-break: the highest top first, then the highest bottom, then scene order."""
    rel = pile.flat
    return sorted(blocks, key=lambda b: (-rel.height[b][1], -rel.height[b][0], rel.order[b]))


def components(pile: Pile, state: State) -> list[State]:
    """The separate piles `state` falls into: blocks joined by lies_on or a side contact."""
    rel = pile.flat
    touching: dict[str, set[str]] = {b: set() for b in state}
    for b in state:
        for a in rel.lies_on[b]:
            if a in state:
                touching[a].add(b)
                touching[b].add(a)
    for left, right in rel.beside:
        if left in state and right in state:
            touching[left].add(right)
            touching[right].add(left)
    out, seen = [], set()
    for b in highest_first(pile, state):
        if b not in seen:
            part, todo = {b}, [b]
            while todo:
                for c in touching[todo.pop()] - part:
                    part.add(c)
                    todo.append(c)
            seen |= part
            out.append(frozenset(part))
    return out


Found = tuple[tuple[str, ...], bool]  # an order from a state, and whether it empties it


@dataclass
class _Search:
    """Depth-first over states, highest first. Separate piles that stand do not feel each
    other's pulls (no analyzer sees past a contact), so a state that falls apart is solved part
    by part, and a part's answer is shared by every state that holds it."""

    pile: Pile
    counted: Counted
    best: Found = ((), False)  # the longest order found so far (for a budget that runs out)
    memo: dict[State, Found] = field(default_factory=dict)
    verdicts: dict[tuple[State, str], frozenset[str]] = field(default_factory=dict)

    def falls(self, state: State, block: str, budgeted: bool = True) -> frozenset[str]:
        key = (state, block)
        if key not in self.verdicts:
            kept = self.pile.without(self.pile.present - state)
            ask = self.counted.falls if budgeted else self.counted.analyzer.falls
            self.verdicts[key] = ask(kept, block)
        return self.verdicts[key]

    def solve(self, state: State, stands: bool = True) -> Found:
        """`stands`: `state` was reached by a safe pull, so nothing in it falls by itself (the
        intact pile, as the analyzer reads it, need not: a part that falls at rest makes every
        pull anywhere unsafe, and only the whole pile sees that)."""
        if state not in self.memo:
            parts = components(self.pile, state) if stands else [state]
            found = self._one(state) if len(parts) == 1 else self._parts(parts)
            self.memo[state] = found
            if len(found[0]) > len(self.best[0]):
                self.best = found
        return self.memo[state]

    def _parts(self, parts: list[State]) -> Found:
        """The parts' orders merged, highest next block first: any interleaving keeps each
        part's own order, and this one keeps the tie-break across the pile."""
        found = [self.solve(p) for p in parts]
        rank = {b: i for i, b in enumerate(highest_first(self.pile, frozenset().union(*parts)))}
        merged = list(heapq.merge(*(order for order, _ in found), key=rank.__getitem__))
        return tuple(merged), all(ok for _, ok in found)

    def _one(self, part: State) -> Found:
        best: Found = ((), False)
        for b in highest_first(self.pile, part):
            if not self.falls(part, b):
                order, complete = self.solve(part - {b})
                if complete:
                    return (b, *order), True
                if len(order) + 1 > len(best[0]):
                    best = ((b, *order), False)
        return best
