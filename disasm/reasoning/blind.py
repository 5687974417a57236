"""`none`: the baseline that does not reason. Every block is called safe, so a planner pulls the
target at once and an unload goes highest block first: what a robot without a stability check
would do, and the yardstick the analyzers have to beat."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any


@dataclass(frozen=True)
class Blind:
    name: str = "none"

    def falls(self, pile: Any, block: str) -> frozenset[str]:
        return frozenset()

    def marginal(self, pile: Any, block: str) -> bool:
        return False

    def explain(self, pile: Any, block: str) -> list[str]:
        return [f"{self.name}: no reasoning; every block, {block} too, is called safe"]
