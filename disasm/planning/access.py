"""Which blocks the arm can reach: it pulls a block straight out towards the camera, so nothing may
stand in front of it. A constraint of the planning layer, which the analyzers need not know: a
block behind others can be pulled only once those in front of it are out, safe or not.

In a 2D pile every block's front face is on the front plane, so every block is accessible.
"""

from __future__ import annotations

from collections.abc import Callable, Collection, Sequence
from dataclasses import dataclass, replace
from typing import Any

from ..model.relations import Pile, Relations
from ..model.scene import CONTACT_EPS_M, Block, Scene
from ..reasoning import Analyzer
from .plan import Plan


def in_front_of(scene: Scene, block: str, present: Collection[str]) -> tuple[str, ...]:
    """The blocks still in the pile (`present`) that stand in front of `block`: their x-z
    extent overlaps its own over an area and they lie nearer the camera. In scene order."""
    b = scene.block(block)
    return tuple(o.name for o in scene.blocks
                 if o.name != block and o.name in present and _blocks(scene, o, b))  # fmt: skip


BESIDE_M = 0.01  # blocks whose depths overlap by more than this stand beside each other


def _blocks(scene: Scene, front: Block, back: Block) -> bool:
    """Whether `front` stands in the way of pulling `back` towards the camera: it lies in
    front of it, its back face no deeper than `back`'s front face (to BESIDE_M). In a pile as
    given the two overlap in x and z only if they lie one behind the other; in the pile as it
    stands in the world (`World.scene_now`), a neighbour pushed a centimetre aside overlaps in x
    and stands beside, not in front."""
    overlap_x = min(front.right, back.right) - max(front.x, back.x)
    overlap_z = min(front.top, back.top) - max(front.z, back.z)
    ahead = front.y + scene.depth_of(front) <= back.y + BESIDE_M
    return overlap_x > CONTACT_EPS_M and overlap_z > CONTACT_EPS_M and ahead


def blocked_pulls(scene: Scene, sequence: Sequence[str]) -> list[tuple[str, tuple[str, ...]]]:
    """Each block of `sequence` that something still stands in front of when its turn comes
    (the blocks before it in the sequence are out by then), with what stands there."""
    present = set(scene.names)
    out = []
    for block in sequence:
        ahead = in_front_of(scene, block, present)
        if ahead:
            out.append((block, ahead))
        present.discard(block)
    return out


def blockers(pile: Pile, block: str) -> tuple[str, ...]:
    """What stands in front of `block` in `pile` (nothing, in a 2D pile)."""
    if isinstance(pile.relations, Relations):
        return ()
    return in_front_of(pile.relations.scene, block, pile.present)


@dataclass(frozen=True)
class Reachable:
    """An analyzer as a planner uses it on a pile in depth: what stands in front of a block
    counts with what falls when it is pulled, since the arm must take those out first (and the
    analyzer then judges each of those pulls in turn). On a 2D pile it is the analyzer.

    The planners take off only the blocks this returns for the target (PD's fall(b, B), Alg. 4
    line 7), so it is closed under what the arm needs: what stands in front of any of them, and
    what falls when one that stands in front is pulled. Without that, a target behind a carton
    that carries another had no safe sequence (`walls.bonded_wall`'s b11, behind b1, which
    carries the half carton b31: b31 -> b1 -> b41 -> b11). It adds
    nothing where nothing stands in front, so a block's verdict (safe: empty) is the analyzer's
    and access's alone, and a 2D pile's plans are the paper's."""

    inner: Analyzer

    @property
    def name(self) -> str:
        return self.inner.name

    def falls(self, pile: Pile, block: str) -> frozenset[str]:
        falling = set(self.inner.falls(pile, block))
        ahead = set(blockers(pile, block))
        new = falling | ahead
        while new:
            more_ahead = {y for x in new for y in blockers(pile, x)} - ahead
            more_falling = {y for x in new & ahead for y in self.inner.falls(pile, x)} - falling
            ahead |= more_ahead
            falling |= more_falling
            new = (more_ahead | more_falling) - {block}
        return frozenset((falling | ahead) - {block})

    def marginal(self, pile: Pile, block: str) -> bool:
        return self.inner.marginal(pile, block)

    def explain(self, pile: Pile, block: str) -> list[str]:
        ahead = blockers(pile, block)
        note = [f"in front of {block}: {', '.join(ahead)}"] if ahead else []
        return [*note, *self.inner.explain(pile, block)]


def reachable_plan(search: Callable[..., Plan], target: str, pile: Pile, analyzer: Analyzer,
                   *args: Any, **options: Any) -> Plan:  # fmt: skip
    """`search`'s plan for `target` as the arm must carry it out: judged with `Reachable`, so
    what stands in front of a block comes out first, and reporting the analyzer's own fall set
    and what stands in front of the target (`Plan.in_front`)."""
    found = search(target, pile, Reachable(analyzer), *args, **options)
    falls = tuple(pile.ordered(analyzer.falls(pile, target)))
    return replace(found, falls=falls, in_front=blockers(pile, target))
