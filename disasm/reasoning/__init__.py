"""Analyzers: given a pile and a block to pull, which other blocks fall?

Every analyzer has the same small interface, so planners, the CLI and the experiments can use
any of them: `falls(pile, block) -> frozenset` of the blocks that fall, the pulled one excluded;
`marginal(pile, block)`, whether the verdict sits on a knife edge (statics only; the qualitative
analyzers never are); and `explain(pile, block)`, the reasoning behind it in lines
(`disasm plan --explain`).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Protocol

from ..errors import InputError, Problem, pick
from ..model.relations import Pile
from .blind import Blind
from .mechanism import LP
from .qs import LITERAL, PAPER, QSReading, qual_stab
from .qs_plus import QSPlus
from .statics import MaxSetLP


class Analyzer(Protocol):
    @property
    def name(self) -> str: ...

    def falls(self, pile: Pile, block: str) -> frozenset[str]: ...

    def marginal(self, pile: Pile, block: str) -> bool: ...

    def explain(self, pile: Pile, block: str) -> list[str]: ...


@dataclass(frozen=True)
class QS:
    """The paper's QS (Alg. 1-3) behind the analyzer interface."""

    reading: QSReading = PAPER
    name: str = "qs"

    def falls(self, pile: Pile, block: str) -> frozenset[str]:
        return frozenset(qual_stab(block, pile, self.reading)) - {block}

    def marginal(self, pile: Pile, block: str) -> bool:
        return False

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
    "lp-maxset": MaxSetLP(),
    "lp-maxset-nominal": MaxSetLP(name="lp-maxset-nominal", robust=False),
    "none": Blind(),  # the baseline: no reasoning, everything is safe
}


def get_analyzer(name: str, parameter: str = "analyzer") -> Analyzer:
    """The analyzer called `name`, or a clear error naming `parameter` and the known ones."""
    return pick(ANALYZERS, name, "analyzer", parameter)


def get_analyzers(names: str | Sequence[str], parameter: str = "analyzer") -> tuple[Analyzer, ...]:
    """Several analyzers, each named once: `"qs,lp"` or `["qs", "lp"]`."""
    text = names if isinstance(names, str) else ",".join(names)
    listed = [n.strip() for n in text.split(",")]
    for n in listed:
        if listed.count(n) > 1 or not n:
            raise InputError([Problem(parameter, "", f"'{text}': name each analyzer once")])
    return tuple(get_analyzer(n, parameter) for n in listed)


__all__ = [
    "ANALYZERS", "LP", "QS", "Analyzer", "Blind", "MaxSetLP", "QSPlus", "QSReading", "get_analyzer",
    "get_analyzers", "qual_stab",
]  # fmt: skip
