"""`sim`, the physics-lookahead analyzer (issue 26): the approach of Pathak & Muthusamy,
"Collapse and Collision Aware Grasping for Cluttered Shelf Picking" (2025). Build the pile as
the analyzer knows it in MuJoCo, take the block away, let it settle, and report what moved.

What it knows is what every analyzer is told (`model.masses`): the pile's geometry (its scene,
or for a pile read off a bitmap, the blocks' extents at the scene's default depth), the masses
it is told, and the nominal friction. It knows nothing the world hides from it, so with the
scene's own masses and geometry it is the benchmark's own simulation, and where the masses it is
told are off, it simulates another pile. Each question runs in its own copy of the known pile,
settled once (`sim.settled.Settled`): the blocks already pulled leave the world (vanish) and
it settles, then the block is pulled (vanish) and what moves beyond the run's thresholds
(`SimParams.moved_m`, `moved_deg`) is what falls. A known pile that does not stand intact makes
every pull unsafe: what falls is what moved in its at-rest check.

It is the expensive reference: a question costs a settle of half a second to four simulated
seconds, where lp takes milliseconds.
"""

from __future__ import annotations

import math
from collections import OrderedDict
from collections.abc import Iterable
from dataclasses import dataclass, field, replace
from typing import Any

from ..model.contacts import Contacts
from ..model.relations import Pile, Relations
from ..model.scene import DEFAULT_DEPTH_M, RANGES, Block, Scene
from .params import DEFAULT, SimParams


def known_scene(rel: Relations | Contacts) -> Scene:
    """The pile as the analyzer knows it: the scene its relations were told of, or blocks
    rebuilt from a bitmap's extents."""
    if isinstance(rel, Contacts):
        return rel.scene
    if rel.scene is not None:
        return rel.scene
    blocks = tuple(Block(b, rel.extent[b][0], rel.height[b][0],
                         rel.extent[b][1] - rel.extent[b][0], rel.height[b][1] - rel.height[b][0],
                         rel.mass[b], "#c8a064") for b in rel.names)  # fmt: skip
    return Scene(name="known", blocks=blocks, depth=DEFAULT_DEPTH_M, friction=rel.friction)


def mujoco_scale(masses: Iterable[float]) -> float:
    """A power of ten that brings the heaviest told mass within the scene's mass range (1 g to
    10 t), or 1 where it is already in it. Told density x volume can weigh micrograms
    (`--masses density:0.01`); a common factor changes no rigid body's motion under gravity,
    so the verdict is the same and MuJoCo keeps masses its solver is made for (issue 33: the
    told masses used to be floored at 1 g, which made every block of C2 weigh the same)."""
    heaviest = max(masses, default=1.0)
    low, high, _ = RANGES["mass"]
    if heaviest <= 0 or low <= heaviest <= high:
        return 1.0
    return float(10.0 ** round(math.log10(1.0 / heaviest)))


@dataclass
class Lookahead:
    """`sim` (module docstring)."""

    name: str = "sim"
    params: SimParams = DEFAULT
    cache_size: int = 20_000
    _cache: OrderedDict = field(default_factory=OrderedDict, repr=False, compare=False)
    _settled: OrderedDict = field(default_factory=OrderedDict, repr=False, compare=False)

    def falls(self, pile: Pile, block: str) -> frozenset[str]:
        scene = known_scene(pile.relations)
        scale = mujoco_scale(pile.relations.mass.values())
        scene = replace(scene, blocks=tuple(replace(b, mass=pile.relations.mass[b.name] * scale)
                                            for b in scene.blocks))  # fmt: skip
        key = (scene, pile.present, block)
        hit = self._cache.get(key)
        if hit is None:
            hit = self._cache[key] = self._run(scene, pile.present, block)
            if len(self._cache) > self.cache_size:
                self._cache.popitem(last=False)
        return hit

    def _run(self, scene: Scene, present: frozenset[str], block: str) -> frozenset[str]:
        from .runner import remove

        settled = self._intact(scene)
        if settled.problem is not None:
            return self._moved_at_rest(scene) - {block}
        world = settled.world()
        gone = [b for b in scene.names if b not in present]
        if gone:
            for b in gone:
                world.vanish(b)
            world.settle(self.params.settle_max_s, self.params.settle_min_s)
        return frozenset(remove(world, block, "vanish", 0.0, None).moved) - {block}

    def _intact(self, scene: Scene) -> Any:
        from .settled import Settled

        hit = self._settled.get(scene)
        if hit is None:
            hit = self._settled[scene] = Settled.of(scene, self.params)
            if len(self._settled) > 16:
                self._settled.popitem(last=False)
        return hit

    def _moved_at_rest(self, scene: Scene) -> frozenset[str]:
        from .runner import start_world

        world, _ = start_world(scene, self.params, arm=False)
        before = world.poses()
        world.run(self.params.presettle_s + self.params.stability_check_s)
        return frozenset(world.motion_since(before).moved)

    def marginal(self, pile: Pile, block: str) -> bool:
        return False

    def explain(self, pile: Pile, block: str) -> list[str]:
        falls = self.falls(pile, block)
        what = f"{', '.join(pile.ordered(falls))} moved" if falls else "nothing moved"
        return [
            f"{self.name}: the pile as known (its geometry, the masses told, friction "
            f"{pile.relations.friction:g}) simulated without {block}: {what} "
            f"(beyond {self.params.moved_m * 100:g} cm or {self.params.moved_deg:g}°)"
        ]
