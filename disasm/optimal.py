"""`optimal`: PD's question answered by searching over *sets* of removed blocks.

What remains of the pile after some safe removals does not depend on the order they were made
in, and neither does anything that can follow. So the states are sets: breadth-first from the
intact pile, one safe removal per step, until the target can be pulled cleanly. Level k holds
every state k safe removals can reach; the first level with a goal state gives the shortest
length, which is PD's whenever PD finishes, since both take their candidates from
fall(b, B) \\ {b} (Prop. 1, the paper's Alg. 4 line 7).

The sequence returned is PD's own: among shortest sequences, the first in PD's enumeration
order (lexicographic in scene order), built greedily from the levels: at each step the first
candidate that is safe and still leads to a goal in the remaining steps. Analyzer answers are
memoised per (state, block); `analyzer_calls` counts the calls actually made.
"""

from __future__ import annotations

import time
from collections.abc import Iterator
from dataclasses import dataclass

from .planning import BudgetExhausted, Plan
from .reasoning import Analyzer
from .relations import Pile

State = frozenset[str]


@dataclass
class _Oracle:
    """The analyzer, memoised and counted, with the budgets."""

    pile: Pile
    analyzer: Analyzer
    max_calls: int | None
    deadline: float | None
    calls: int = 0

    def __post_init__(self) -> None:
        self.memo: dict[tuple[State, str], bool] = {}

    def safe(self, removed: State, block: str) -> bool:
        """Can `block` come out of the pile minus `removed` with nothing falling?"""
        key = (removed, block)
        if key not in self.memo:
            if self.max_calls is not None and self.calls >= self.max_calls:
                raise BudgetExhausted(f"{self.calls} analyzer calls")
            if self.deadline is not None and time.perf_counter() > self.deadline:
                raise BudgetExhausted("the time budget")
            self.calls += 1
            self.memo[key] = not self.analyzer.falls(self.pile.without(removed), block)
        return self.memo[key]


def optimal(
    b: str, pile: Pile, analyzer: Analyzer, all_solutions: bool = False,
    max_calls: int | None = None, max_seconds: float | None = None,
) -> Plan:  # fmt: skip
    """A shortest safe sequence ending in b (PD's, when there are several), or None."""
    deadline = None if max_seconds is None else time.perf_counter() + max_seconds
    oracle = _Oracle(pile, analyzer, max_calls, deadline)
    fall = tuple(pile.ordered(analyzer.falls(pile, b)))
    oracle.calls += 1
    oracle.memo[(frozenset(), b)] = not fall
    if not fall:
        return Plan(b, fall, (b,), (), oracle.calls, ((b,),))
    try:
        found = _search(b, fall, oracle)
    except BudgetExhausted as exc:
        return Plan(b, fall, None, (), oracle.calls, exhausted=True, note=f"budget: {exc}")
    if found is None:
        return Plan(b, fall, None, (), oracle.calls)
    good, children = found
    sequences = _sequences(b, frozenset(), good, children, ())
    first = next(sequences)
    solutions = (first, *sequences) if all_solutions else (first,)
    return Plan(b, fall, first, (), oracle.calls, solutions)


Children = dict[State, list[tuple[str, State]]]


def _search(b: str, fall: tuple[str, ...], oracle: _Oracle) -> tuple[set[State], Children] | None:
    """Breadth-first to the first level with a goal. Returns the states that lie on a
    shortest path (goals included) and each expanded state's safe moves; None: no goal."""
    level: list[State] = [frozenset()]
    seen: set[State] = {frozenset()}
    children: Children = {}
    while level:
        goals = {s for s in level if oracle.safe(s, b)}
        if goals:
            return _on_shortest_paths(goals, children), children
        nxt: list[State] = []
        for state in level:
            moves = children.setdefault(state, [])
            for x in fall:
                if x not in state and oracle.safe(state, x):
                    new = state | {x}
                    moves.append((x, new))
                    if new not in seen:
                        seen.add(new)
                        nxt.append(new)
        level = nxt
    return None


def _on_shortest_paths(goals: set[State], children: Children) -> set[State]:
    """Goals and every state from which a goal is reached in the remaining levels (a state's
    depth is its size: one removal per level)."""
    good = set(goals)
    for state in sorted(children, key=len, reverse=True):  # deepest first
        if any(child in good for _, child in children[state]):
            good.add(state)
    return good


def _sequences(
    b: str, state: State, good: set[State], children: Children, prefix: tuple[str, ...]
) -> Iterator[tuple[str, ...]]:
    """Shortest sequences from `state`, in PD's order (candidates in scene order)."""
    moves = [(x, c) for x, c in children.get(state, []) if c in good]
    if not moves:  # a goal
        yield (*prefix, b)
        return
    for x, child in moves:
        yield from _sequences(b, child, good, children, (*prefix, x))
