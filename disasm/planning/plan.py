"""What every planner returns (`Plan`), and what every planner counts (`Counted`: the analyzer
calls, within budgets)."""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any

from ..model.relations import Pile
from ..provenance import SCHEMA_VERSION
from ..reasoning import Analyzer

Sequence_ = tuple[str, ...]


@dataclass(frozen=True)
class Plan:
    """What a planner found for one target."""

    target: str
    falls: tuple[str, ...]  # fall(b, B) \ {b} in scene order: what pulling b now would drop
    sequence: Sequence_ | None  # blocks to take off, the target last; None: no safe sequence
    failed: tuple[Sequence_, ...]  # sequences found to collapse the pile, in the order found
    analyzer_calls: int
    solutions: tuple[Sequence_, ...] = ()  # every shortest sequence, when asked for
    exhausted: bool = False  # the call budget ran out before an answer: sequence None, unknown
    note: str = ""  # what the planner wants said (which budget ran out)
    in_front: tuple[str, ...] = ()  # in a pile in depth: what the arm must take out first

    @property
    def safe(self) -> bool:
        return not self.falls

    def to_json(self, scene: str, analyzer: str, planner: str, all_solutions: bool = False
                ) -> dict[str, Any]:  # fmt: skip
        """The object `disasm plan --target --json` prints."""
        doc: dict[str, Any] = {
            "schema_version": SCHEMA_VERSION, "scene": scene, "analyzer": analyzer,
            "planner": planner, "target": self.target, "safe": self.safe,
            "falls": list(self.falls),
            "sequence": list(self.sequence) if self.sequence is not None else None,
            "failed": [list(s) for s in self.failed], "analyzer_calls": self.analyzer_calls,
            "exhausted": self.exhausted,
        }  # fmt: skip
        if all_solutions:
            doc["solutions"] = [list(s) for s in self.solutions]
        if self.in_front:
            doc["in_front"] = list(self.in_front)
        return doc


class BudgetExhausted(Exception):
    """A planner used up its analyzer calls."""


class Counted:
    """The analyzer calls a planner makes (the paper counts QS calls), within its budgets:
    calls, sequences looked at, and seconds."""

    def __init__(
        self, analyzer: Analyzer, max_calls: int | None = None,
        max_sequences: int | None = None, max_seconds: float | None = None,
    ):  # fmt: skip
        self.analyzer = analyzer
        self.calls = 0
        self.max_calls = max_calls
        self.max_sequences = max_sequences
        self.deadline = None if max_seconds is None else time.perf_counter() + max_seconds
        self.sequences = 0

    def look_at(self) -> None:
        """One more sequence examined (line 7)."""
        self.sequences += 1
        if self.max_sequences is not None and self.sequences > self.max_sequences:
            raise BudgetExhausted(f"{self.max_sequences} sequences")
        if self.sequences % 256 == 0:
            self.check_time()

    def check_time(self) -> None:
        if self.deadline is not None and time.perf_counter() > self.deadline:
            raise BudgetExhausted("the time budget")

    def falls(self, pile: Pile, block: str) -> frozenset[str]:
        if self.max_calls is not None and self.calls >= self.max_calls:
            raise BudgetExhausted(f"{self.calls} analyzer calls")
        self.check_time()
        self.calls += 1
        return self.analyzer.falls(pile, block)


def survey(pile: Pile, analyzer: Analyzer) -> dict[str, tuple[str, ...]]:
    """For every block of the pile: what falls if it is pulled now (scene order)."""
    return {b: tuple(pile.ordered(analyzer.falls(pile, b))) for b in pile.ordered(pile.present)}


@dataclass(frozen=True)
class Survey:
    """Every block's fall set, and the blocks whose verdict is marginal (a knife edge)."""

    falls: dict[str, tuple[str, ...]]
    marginal: frozenset[str]

    @classmethod
    def of(cls, pile: Pile, analyzer: Analyzer) -> Survey:
        falls = survey(pile, analyzer)
        return cls(falls, frozenset(b for b in falls if analyzer.marginal(pile, b)))

    @property
    def safe(self) -> tuple[str, ...]:
        return tuple(b for b, f in self.falls.items() if not f)

    def to_json(self, scene: str, analyzer: str) -> dict[str, Any]:
        """The object `disasm plan --json` prints."""
        blocks = {b: {"safe": not f, "falls": list(f), **({"marginal": True} if b in self.marginal
                  else {})} for b, f in self.falls.items()}  # fmt: skip
        return {"schema_version": SCHEMA_VERSION, "scene": scene, "analyzer": analyzer,
                "blocks": blocks}  # fmt: skip
