"""Analyzers: given a pile and a block to pull, which other blocks fall?

Every analyzer has the same small interface, so planners, the CLI and the experiments can use
any of them: `falls(pile, block) -> frozenset` of the blocks that fall, the pulled one excluded;
`marginal(pile, block)`, whether the verdict sits on a knife edge (statics only; the qualitative
analyzers never are); and `explain(pile, block)`, the reasoning behind it in lines
(`disasm plan --explain`).
"""

from __future__ import annotations

import dataclasses
import functools
import warnings
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Protocol

from ..errors import Deprecated, InputError, Problem, pick
from ..model.relations import Pile, Relations, relations_of_front
from ..model.scene import Scene
from .blind import Blind
from .mechanism import LP
from .qs import LITERAL, PAPER, QSReading, qual_stab
from .qs_plus import QSPlus
from .robust import RobustLP, nominal
from .sampled import SampledLP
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


@dataclass(frozen=True)
class QSFront:
    """What the paper's robot concludes from its front view (issue 25): QS on the pile as its
    front camera shows it, the nearest face winning at each point. On a 2D pile it is QS. On a
    pile in depth it measures what the 2D assumption costs: the view is redrawn from the blocks
    still there (a pull reveals what stood behind), and a block the view does not show is one
    it knows nothing of, so it says nothing falls with it."""

    name: str = "qs-front"

    def falls(self, pile: Pile, block: str) -> frozenset[str]:
        front = front_view(pile)
        if block not in front.present:
            return frozenset()
        return frozenset(qual_stab(block, front, PAPER)) - {block}

    def marginal(self, pile: Pile, block: str) -> bool:
        return False

    def explain(self, pile: Pile, block: str) -> list[str]:
        front = front_view(pile)
        if block not in front.present:
            return [f"qs-front: {block} is hidden from the front view"]
        trace: list[str] = []
        qual_stab(block, front, PAPER, trace)
        return trace


def front_view(pile: Pile) -> Pile:
    """The pile as its front view shows it (a 2D pile: itself)."""
    if isinstance(pile.relations, Relations):
        return pile
    return _front_of(pile.relations.scene, pile.present)


@functools.lru_cache(maxsize=256)
def _front_of(scene: Scene, present: frozenset[str]) -> Pile:
    here = dataclasses.replace(scene, blocks=tuple(b for b in scene.blocks if b.name in present))
    rel = relations_of_front(here)
    return Pile(rel, frozenset(rel.names))


@dataclass(frozen=True)
class Elsewhere:
    """An analyzer that lives outside the pure core (`sim` runs MuJoCo): its module is
    loaded, and the analyzer made, on its first question in a process."""

    name: str
    module: str
    attribute: str

    def _made(self) -> Analyzer:
        return _made(self.module, self.attribute)

    def falls(self, pile: Pile, block: str) -> frozenset[str]:
        return self._made().falls(pile, block)

    def marginal(self, pile: Pile, block: str) -> bool:
        return self._made().marginal(pile, block)

    def explain(self, pile: Pile, block: str) -> list[str]:
        return self._made().explain(pile, block)


@functools.cache
def _made(module: str, attribute: str) -> Analyzer:
    import importlib

    made: Analyzer = getattr(importlib.import_module(module), attribute)()
    return made


ANALYZERS: dict[str, Analyzer] = {
    "qs": QS(),
    "qs-literal": QS(LITERAL, name="qs-literal"),
    "qs-front": QSFront(),
    "qs+": QSPlus(),
    "lp": LP(),
    "lp-nominal": LP(name="lp-nominal", robust=False),
    "lp-robust": RobustLP(),
    "lp-robust-nominal": nominal(),
    "lp-sampled": SampledLP(),
    "lp-maxset": MaxSetLP(),
    "lp-maxset-nominal": MaxSetLP(name="lp-maxset-nominal", robust=False),
    "sim": Elsewhere("sim", "disasm.sim.lookahead", "Lookahead"),  # MuJoCo's lookahead
    "none": Blind(),  # the baseline: no reasoning, everything is safe
}


# what reasons on a pile several rows deep (issue 25); the others say so when asked
IN_DEPTH = ("qs", "qs-literal", "qs-front", "qs+", "lp", "lp-nominal", "lp-robust",
            "lp-robust-nominal", "lp-sampled", "sim", "none")  # fmt: skip
# old names still understood, each with the line that says what it is now
ALIASES = {"lp-robust-margin": ("lp-robust", "lp-robust-margin is lp-robust since issue 33 (the "
                                "margin reading is its default); use lp-robust")}  # fmt: skip


def check_in_depth(names: Sequence[str], parameter: str = "analyzer") -> None:
    """Refuse, in one line naming them, analyzers that reason on 2D piles only."""
    flat = [n for n in names if ALIASES.get(n, (n,))[0] not in IN_DEPTH]
    if flat:
        why = (f"{', '.join(flat)} reason{'s' if len(flat) == 1 else ''} on 2D piles only; for "
               f"piles several rows deep use {', '.join(IN_DEPTH)} (docs/depth.md)")  # fmt: skip
        raise InputError([Problem(parameter, "", why)])


def get_analyzer(name: str, parameter: str = "analyzer") -> Analyzer:
    """The analyzer called `name` (an old name warns with its new one: `errors.Deprecated`),
    or a clear error naming `parameter` and the known ones."""
    if name in ALIASES:
        name, line = ALIASES[name]
        warnings.warn(line, Deprecated, stacklevel=2)
    return pick(ANALYZERS, name, "analyzer", parameter)


def get_analyzers(names: str | Sequence[str], parameter: str = "analyzer") -> tuple[Analyzer, ...]:
    """Several analyzers, each named once: `"qs,lp"` or `["qs", "lp"]`."""
    text = names if isinstance(names, str) else ",".join(names)
    listed = [ALIASES.get(n.strip(), (n.strip(),))[0] for n in text.split(",")]
    for n in listed:
        if listed.count(n) > 1 or not n:
            raise InputError([Problem(parameter, "", f"'{text}': name each analyzer once")])
    for n in {n.strip() for n in text.split(",")} & set(ALIASES):
        warnings.warn(ALIASES[n][1], Deprecated, stacklevel=2)
    return tuple(get_analyzer(n, parameter) for n in listed)


__all__ = [
    "ALIASES", "ANALYZERS", "IN_DEPTH", "LP", "QS", "Analyzer", "Blind", "Elsewhere", "MaxSetLP",
    "QSPlus", "QSReading", "RobustLP", "SampledLP", "check_in_depth", "get_analyzer",
    "get_analyzers", "qual_stab",
]  # fmt: skip
