"""Analyzers: given a pile and a block to pull, which other blocks fall?

Every analyzer has the same small interface, so planners, the CLI and the experiments can use
any of them: `falls(pile, block) -> frozenset` of the blocks that fall, the pulled one excluded, and
`explain(pile, block)`, the reasoning behind it in lines (`disasm plan --explain`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

from ..errors import pick
from ..relations import Pile
from .qs import LITERAL, PAPER, QSReading, qual_stab
from .qs_plus import QSPlus
from .statics import LP


class Analyzer(Protocol):
    name: str

    def falls(self, pile: Pile, block: str) -> frozenset[str]: ...

    def explain(self, pile: Pile, block: str) -> list[str]: ...


@dataclass(frozen=True)
class QS:
    """The paper's QS (Alg. 1-3) behind the analyzer interface."""

    reading: QSReading = PAPER
    name: str = "qs"

    def falls(self, pile: Pile, block: str) -> frozenset[str]:
        return frozenset(qual_stab(block, pile, self.reading)) - {block}

    def explain(self, pile: Pile, block: str) -> list[str]:
        """One line per decision, with the paper's line numbers."""
        trace: list[str] = []
        qual_stab(block, pile, self.reading, trace)
        return trace


ANALYZERS: dict[str, Analyzer] = {
    "qs": QS(),
    "qs-literal": QS(LITERAL, name="qs-literal"),
    "qs+": QSPlus(),
    "lp": LP(),
    "lp-nominal": LP(name="lp-nominal", robust=False),
}


def get_analyzer(name: str, option: str = "--analyzer") -> Analyzer:
    """The analyzer called `name`, or a clear error listing the known ones."""
    return pick(ANALYZERS, name, "analyzer", option)


__all__ = ["ANALYZERS", "LP", "QS", "Analyzer", "QSReading", "get_analyzer", "qual_stab"]
