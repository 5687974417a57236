"""Which block to pull next, from what the camera saw: the episode's reasoning, free of MuJoCo.

Without a target the goal is an empty pile: the order comes from `planning.unload_order` (a
search over what remains) and is followed while the pile does what was expected; a surprise
makes it search again from what is seen. With a target the planner's sequence is asked for
after every pull, and followed one block at a time; a step counts as replanned when a surprise
came before it or the sequence came out other than the rest of the last one.

When nothing is safe, the episode stops and names the blocks left, each with what would fall;
with `accept_risk` it pulls the block with the smallest predicted fall set instead (ties: the
highest, as `unload_order` breaks them).
"""

from __future__ import annotations

from dataclasses import dataclass, field

from ..model.relations import Pile
from ..planning import Planner
from ..planning.unload import UnloadPlan, highest_first, unload_order
from ..reasoning import Analyzer


@dataclass(frozen=True)
class Decision:
    block: str | None  # None: stop
    predicted: tuple[str, ...]  # what the analyzer says falls with it (empty: a safe pull)
    replanned: bool
    risk: bool = False  # taken with --accept-risk, although something is predicted to fall
    blocked_by: dict[str, tuple[str, ...]] = field(default_factory=dict)  # when stopping


@dataclass
class Decider:
    analyzer: Analyzer
    planner: Planner
    target: str | None = None
    accept_risk: bool = False
    max_calls: int | None = None
    _order: tuple[str, ...] | None = None  # the rest of the order being followed
    _stuck: UnloadPlan | None = None  # where that order ends, when it cannot empty the pile
    _sequence: tuple[str, ...] | None = None  # the target's sequence planned last
    _decided: int = 0
    exhausted: bool = False  # a search ran out of its call budget: "no safe block" may be wrong

    def next(self, pile: Pile, surprised: bool) -> Decision:
        """The next pull from `pile` (what was seen); `surprised`: it is not what was expected."""
        self._decided += 1
        if self.target is not None:
            return self._towards_target(pile, surprised)
        replan = surprised or self._order is None
        if replan:
            plan = unload_order(pile, self.analyzer, self.max_calls)
            self._order, self._stuck = plan.order, None if plan.complete else plan
            self.exhausted |= plan.exhausted
        replanned = replan and self._decided > 1
        order = self._order or ()
        if order:
            self._order = order[1:]
            return Decision(order[0], (), replanned)
        blocked = dict(self._stuck.blocked_by) if self._stuck else {}
        return self._no_safe_block(pile, blocked, replanned)

    def _towards_target(self, pile: Pile, surprised: bool) -> Decision:
        target = self.target
        assert target is not None
        plan = self.planner(target, pile, self.analyzer, max_calls=self.max_calls)
        self.exhausted |= plan.exhausted
        if plan.sequence is None:
            return self._no_safe_block(pile, {target: plan.falls}, False, only=target)
        expected = self._sequence[1:] if self._sequence else None
        replanned = surprised or (expected is not None and plan.sequence != expected)
        self._sequence = plan.sequence
        return Decision(plan.sequence[0], (), replanned)

    def _no_safe_block(self, pile: Pile, blocked: dict[str, tuple[str, ...]], replanned: bool,
                       only: str | None = None) -> Decision:  # fmt: skip
        if not self.accept_risk or not pile.present:
            return Decision(None, (), replanned, blocked_by=blocked)
        candidates = [only] if only else highest_first(pile, pile.present)
        falls = {b: tuple(pile.ordered(self.analyzer.falls(pile, b))) for b in candidates}
        block = min(candidates, key=lambda b: len(falls[b]))  # min keeps the first of a tie
        self._order = None  # after a risky pull the old order means nothing
        return Decision(block, falls[block], replanned, risk=True)
