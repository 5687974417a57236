"""Random piles nobody hand-picked: the benchmark's scenes.

Every block is *dropped*: it is given an abscissa and a size and comes to rest on the highest
top under it (or the ground), so a drawn pile never overlaps or floats. Three styles:
- `packed`: rows laid like bricks, each row shorter than the one below: walls and towers;
- `shifted`: rows as in `packed`, each shifted against the one below and with gaps between
  its cartons: overhangs, bridges over the gaps, counterweights at the row ends;
- `irregular`: cartons of any size dropped anywhere over a base: towers, bridges, overhangs.
Whether a drawn pile stays at rest is for the simulation to say: `pile_at_rest` redraws until
one does (and is the only part of this module that loads MuJoCo).

Pile k of seed s is drawn from its own stream (s, k), so pile k does not depend on how many
draws the piles before it needed, and the same (seed, k) always gives the same scene.
"""

from __future__ import annotations

import json
from collections import Counter
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass, field, replace
from functools import partial
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ..atomic import os_error_reason, write_text
from ..errors import EXIT_NO, DisasmError, InputError, Problem
from ..model.contacts import Contacts, contacts_of
from ..model.relations import Relations, pivots, projection, relations_of
from ..model.scene import PALETTE, Block, Scene, scene_problems
from ..model.scene_write import scene_yaml
from ..outputs import claim, make_folder
from ..provenance import SCHEMA_VERSION
from .parallel import parallel_map
from .walls import MAX_CARTONS, draw_wall, wall_features

# in depth, a pile is kept only if its at-rest check turns no box more than this (`leans`)
LEAN_DEG = 0.1

if TYPE_CHECKING:  # loads MuJoCo
    from ..sim.settled import Settled

STYLES = ("packed", "shifted", "irregular")  # 2D, and the ones "mixed" takes in turn
WALL_STYLE = "wall3d"  # walls several rows deep (`walls`), drawn only when asked for
FEATURES = ("tower", "wall", "overhang", "bridge", "counterweight")
DENSITY = 110.0  # kg/m3, a carton of goods
# how often a block is put down without looking whether its centre is over support: the source
# of overhangs, counterweights and of the piles the simulation rejects
CARELESS = {"packed": 0.05, "shifted": 0.6, "irregular": 0.3}
_MM = 1000.0
# draws of one attempt that may miss the block counts asked for (a wall of 60+ cartons comes
# in 2 % of draws, of 70+ in 0.05 %); beyond, the pile is given up, as --max-attempts does
MAX_DRAWS = 2000


@dataclass(frozen=True)
class Draw:
    """What to draw: how many blocks and which style."""

    blocks: tuple[int, int] = (8, 30)
    style: str = "mixed"  # one of STYLES, or "mixed": pile k takes STYLES[k % 3]

    def __post_init__(self) -> None:
        if self.style == WALL_STYLE and self.blocks[0] > MAX_CARTONS:
            why = (f"{self.blocks[0]}..{self.blocks[1]}: a {WALL_STYLE} wall has at most "
                   f"{MAX_CARTONS} cartons (one a cell of 6 columns, 3 rows and 5 layers), and "
                   "more than 60 in 2 % of draws; ask for fewer")  # fmt: skip
            raise InputError([Problem("blocks", "", why)])

    def style_of(self, index: int) -> str:
        return STYLES[index % len(STYLES)] if self.style == "mixed" else self.style


def _mm(value: float) -> float:
    return round(value * _MM) / _MM


class _Dropper:
    """Drops blocks one by one onto what is already there."""

    def __init__(self, rng: np.random.Generator):
        self.rng = rng
        self.blocks: list[Block] = []

    def rest_height(self, x: float, w: float) -> float:
        under = [b.top for b in self.blocks if min(b.right, x + w) - max(b.x, x) > 1e-9]
        return max(under, default=0.0)

    def support(self, x: float, w: float) -> tuple[float, float]:
        """The span (within the block) of the blocks it would come to rest on."""
        z = self.rest_height(x, w)
        if z == 0.0:
            return (x, x + w)
        under = [
            b for b in self.blocks if abs(b.top - z) < 1e-9 and min(b.right, x + w) > max(b.x, x)
        ]
        return max(x, min(b.x for b in under)), min(x + w, max(b.right for b in under))

    def supported(self, x: float, w: float, margin: float = 0.01) -> bool:
        """Would the block's own centre lie over what it comes to rest on?"""
        left, right = self.support(x, w)
        return left + margin < x + w / 2 < right - margin

    def drop(self, x: float, w: float, h: float, careless: float) -> Block | None:
        """Drop a block; a careful hand (all but `careless` of the time) puts it down only
        over support, as people stacking cartons mostly do."""
        x, w, h = _mm(x), _mm(w), _mm(h)
        over_support = self.supported(x, w)
        if not over_support:
            left, right = self.support(x, w)
            if self.rng.random() >= careless or right - left < 0.35 * w:
                return None  # careful, or so far out that nothing would hold it
        mass = DENSITY * w * h * 0.3 * float(self.rng.uniform(0.5, 2.0))
        block = self._add(x, w, h, mass)
        if not over_support and self.rng.random() < 0.8:
            self._counterweight(block)
        return block

    def _add(self, x: float, w: float, h: float, mass: float) -> Block:
        k = len(self.blocks)
        mass = max(round(mass, 2), 0.1)
        z = _mm(self.rest_height(x, w))
        block = Block(f"b{k + 1}", x, z, w, h, mass, PALETTE[k % len(PALETTE)])
        self.blocks.append(block)
        return block

    def _counterweight(self, block: Block) -> None:
        """A heavy carton on the inner end of an overhanging one, as if put there to hold it."""
        under = [
            b for b in self.blocks[:-1]
            if abs(b.top - block.z) < 1e-9 and min(b.right, block.right) > max(b.x, block.x)
        ]  # fmt: skip
        left = max(block.x, min(b.x for b in under))
        right = min(block.right, max(b.right for b in under))
        pivot, inner_right = (left, True) if block.cx <= left else (right, False)
        w = _mm(block.w * float(self.rng.uniform(0.25, 0.45)))
        x = block.right - w if inner_right else block.x
        arm = abs(x + w / 2 - pivot)  # the counterweight's lever, on the inner side
        if (x + w / 2 > pivot) != inner_right or arm < 0.02:
            return
        # heavy enough that the pair's centre comes back over the support, with a margin
        mass = block.mass * abs(block.cx - pivot) / arm * float(self.rng.uniform(1.3, 2.5))
        if self.rest_height(x, w) == block.top and mass <= 40.0:
            self._add(x, w, _mm(float(self.rng.uniform(0.1, 0.25))), mass)


def _rows(rng: np.random.Generator, n: int, shift: bool) -> list[tuple[float, float, float]]:
    """(x, w, h) for n blocks laid row by row, each row over the one below."""
    out: list[tuple[float, float, float]] = []
    left, right = 0.0, float(rng.uniform(1.0, 2.4)) * max(1.0, n / 20)  # wider for big piles
    while len(out) < n and right - left >= 0.15:
        h = float(rng.choice([0.1, 0.15, 0.2, 0.25, 0.3]))
        x = left
        while x < right - 0.1 and len(out) < n:
            w = min(float(rng.uniform(0.15, 0.6)), right - x)
            if w < 0.1:
                break
            out.append((x, w, h))
            gap = float(rng.choice([0.0, 0.0, 0.0, rng.uniform(0.01, 0.12)])) if shift else 0.0
            x += w + gap
        if shift:
            left += float(rng.uniform(-0.25, 0.35))
            right -= float(rng.uniform(-0.25, 0.35))
        else:
            left += float(rng.uniform(0.0, 0.2))
            right -= float(rng.uniform(0.0, 0.2))
    return out


def _scatter(rng: np.random.Generator, n: int) -> list[tuple[float, float, float]]:
    """(x, w, h) for a base row and then cartons dropped anywhere over it."""
    span = float(rng.uniform(0.8, 2.0)) * max(1.0, n / 20)
    base = _rows(rng, max(2, n // 4), shift=False)[: max(2, n // 4)]
    base = [(x * span / 2.4, w * span / 2.4, h) for x, w, h in base]
    out = list(base)
    while len(out) < n:
        w = float(rng.uniform(0.1, 0.7))
        h = float(rng.uniform(0.08, 0.35))
        out.append((float(rng.uniform(-0.1, span - w + 0.1)), w, h))
    return out


def pile_name(seed: int, index: int) -> str:
    """Pile `index` of `seed`: s0_001, ..."""
    return f"s{seed}_{index:03d}"


def draw_scene(seed: int, index: int, draw: Draw = Draw(), attempt: int = 0) -> Scene:
    """Pile `index` of `seed` (its `attempt`-th redraw): valid geometry, not yet known at rest."""
    style = draw.style_of(index)
    rng = np.random.default_rng([seed, index, attempt])
    lo, hi = draw.blocks
    description = f"random {style} pile {index} of seed {seed} (attempt {attempt})"
    for _ in range(MAX_DRAWS if style == WALL_STYLE else 0):
        wall = draw_wall(rng, pile_name(seed, index), description, draw.blocks)
        if wall is not None:
            return wall
    for _ in range(0 if style == WALL_STYLE else MAX_DRAWS):
        n = int(rng.integers(lo, hi + 1))
        layout = _scatter(rng, n) if style == "irregular" else _rows(rng, n, style == "shifted")
        if len(layout) < lo:
            continue
        dropper = _Dropper(rng)
        careless = CARELESS[style]
        for x, w, h in layout:
            dropper.drop(x, w, h, careless)
        if len(dropper.blocks) < lo:
            continue
        scene = Scene(name=pile_name(seed, index), blocks=tuple(dropper.blocks),
                      description=description)  # fmt: skip
        if not scene_problems(scene):
            return scene
    raise NoPileAtRest(f"pile {index}: no {style} draw had {lo}..{hi} blocks in {MAX_DRAWS} "
                       "tries")  # fmt: skip


def features(scene: Scene, rel: Relations | None = None) -> dict[str, int]:
    """How many of each pile feature the scene has (towers and walls count once per pile)."""
    if scene.in_depth:
        contacts = contacts_of(scene)
        return {"tower": int(_tallest_column(contacts) >= 3), "wall": int(_widest_row(scene) >= 4),
                **wall_features(contacts)}  # fmt: skip
    rel = rel or relations_of(scene)
    bridge = sum(len([x for x in rel.lies_on[b] if x in rel.mass]) >= 2 for b in rel.names)
    overhang = counterweight = 0
    for b in rel.names:
        support = list(rel.lies_on[b])
        left, right = projection(rel, support)
        if rel.extent[b][0] < left - 1e-9 or rel.extent[b][1] > right + 1e-9:
            overhang += 1
        span = pivots(rel, [b], support)
        if span is not None and not span[0] < rel.centre[b] < span[1]:
            counterweight += 1  # its own centre is outside its pivots: something holds it down
    return {
        "tower": int(_tallest_column(rel) >= 3),
        "wall": int(_widest_row(scene) >= 4),
        "overhang": overhang,
        "bridge": bridge,
        "counterweight": counterweight,
    }


def _tallest_column(rel: Relations | Contacts) -> int:
    """Length of the longest chain of blocks each resting on exactly one block."""
    depth: dict[str, int] = {}

    def chain(b: str) -> int:
        if b not in depth:
            below = [x for x in rel.lies_on[b] if x in rel.mass]
            depth[b] = 1 + chain(below[0]) if len(rel.lies_on[b]) == 1 and below else 1
        return depth[b]

    return max((chain(b) for b in rel.names), default=0)


def _widest_row(scene: Scene) -> int:
    """Most blocks sharing one bottom height, side by side (a course of a wall)."""
    rows: dict[float, int] = {}
    for b in scene.blocks:
        rows[round(b.z, 3)] = rows.get(round(b.z, 3), 0) + 1
    return max(rows.values(), default=0)


def attempts(seed: int, index: int, draw: Draw = Draw()) -> Iterator[Scene]:
    """Pile `index`'s draws in order: the first one the simulation accepts is the pile."""
    attempt = 0
    while True:
        yield draw_scene(seed, index, draw, attempt)
        attempt += 1


@dataclass(frozen=True)
class Generated:
    """A pile the simulation accepted, and what it took to draw it."""

    scene: Scene
    index: int
    style: str
    attempts: int  # draws made, the accepted one included
    features: dict[str, int] = field(default_factory=dict)  # as `features` counts them


class NoPileAtRest(DisasmError):
    """No draw of a pile stayed at rest within the allowed attempts."""

    exit_code = EXIT_NO

    def lines(self) -> list[str]:
        return [f"{self}; try other block counts or another style"]


def pile_at_rest(seed: int, index: int, draw: Draw, max_attempts: int) -> Generated:
    """The first draw of pile `index` that stays at rest in simulation (imports MuJoCo), with
    its features counted (here, in the worker: they read the pile's bitmap)."""
    drawn = settled_pile(seed, index, draw, max_attempts)[0]
    return replace(drawn, features=features(drawn.scene))


def settled_pile(seed: int, index: int, draw: Draw, max_attempts: int) -> tuple[Generated, Settled]:
    """`pile_at_rest`, and its world at the end of the at-rest check that accepted it."""
    from ..sim.settled import Settled

    for k, scene in enumerate(attempts(seed, index, draw)):
        if k >= max_attempts:
            raise NoPileAtRest(f"pile {index}: no draw stayed at rest in {max_attempts} attempts")
        settled = Settled.of(scene)
        if settled.problem is None and not leans(scene, settled):
            return Generated(scene, index, draw.style_of(index), k + 1), settled
    raise AssertionError("unreachable")


def leans(scene: Scene, settled: Settled) -> bool:
    """A pile in depth whose at-rest check turned a box by more than LEAN_DEG: the box tips
    onto a neighbour across a gap the file leaves open, and comes to rest leaning on it (up to
    3 degrees in the 200 walls of `make benchmark-3d`, the 12th most 0.05). Every analyzer would
    read a pile the file does not hold, so the drawing is redrawn. 2D piles keep the at-rest test
    alone, so that their benchmark stays the one published."""
    return scene.in_depth and settled.turned_deg > LEAN_DEG


@dataclass(frozen=True)
class PileFiles:
    """Generated piles written as scene files, with the folder's `index.json`."""

    folder: Path
    index: dict[str, Any]  # what index.json holds
    others: tuple[str, ...]  # scene files in the folder that are not of this set

    @property
    def piles(self) -> list[dict[str, Any]]:
        return self.index["piles"]

    def styles(self) -> Counter[str]:
        return Counter(p["style"] for p in self.piles)

    def having(self) -> dict[str, int]:
        """Per feature (tower, wall, ...): how many piles have one."""
        return {f: sum(p["features"][f] > 0 for p in self.piles) for f in FEATURES}


def generate_piles(
    out_dir: Path, n: int, seed: int = 0, draw: Draw = Draw(), max_attempts: int = 200,
    workers: int = 1, on_done: Callable[[int], None] | None = None, command: str = "",
    on_start: Callable[[], None] | None = None,
) -> PileFiles:  # fmt: skip
    """`n` piles at rest (pile k of a seed is always the same pile), drawn in parallel and
    written into `out_dir` as scene files with an `index.json`; the files are the same whatever
    the workers."""
    with claim(out_dir, GENERATED_FILES, command=command):
        if on_start:
            on_start()
        try:
            pile_k = partial(pile_at_rest, seed, draw=draw, max_attempts=max_attempts)
            piles = parallel_map(pile_k, range(n), workers, on_done)
            return write_piles(out_dir, piles, seed, draw)
        except OSError as exc:
            raise InputError([Problem("out_dir", "", f"{out_dir}: cannot write: "
                                      f"{os_error_reason(exc)}")]) from None  # fmt: skip


GENERATED_FILES = ("*.yaml", "index.json")  # what generate writes, cleared before it writes again


def pile_folder(out_dir: Path) -> None:
    """Make the folder the piles go into, or say why it cannot be one."""
    if out_dir.exists() and not out_dir.is_dir():
        raise InputError([Problem(str(out_dir), "", "exists and is not a folder")])
    try:
        make_folder(out_dir)
    except OSError as exc:
        raise InputError([Problem("out_dir", "", f"{out_dir}: cannot write: "
                                  f"{os_error_reason(exc)}")]) from None  # fmt: skip


def write_piles(out: Path, piles: Sequence[Generated], seed: int, draw: Draw) -> PileFiles:
    """The piles' scene files and index.json in `out` (made if missing)."""
    pile_folder(out)
    entries = []
    for g in piles:
        path = out / f"{g.scene.name}.yaml"
        write_text(path, scene_yaml(g.scene))
        entries.append({"file": path.name, "name": g.scene.name, "style": g.style,
                        "blocks": len(g.scene.blocks), "attempts": g.attempts,
                        "features": g.features or features(g.scene)})  # fmt: skip
    index = {"schema_version": SCHEMA_VERSION, "seed": seed, "blocks": list(draw.blocks),
             "style": draw.style, "piles": entries}  # fmt: skip
    write_text(out / "index.json", json.dumps(index, indent=2) + "\n")
    others = sorted({p.name for p in out.glob("*.yaml")} - {p["file"] for p in entries})
    return PileFiles(out, index, tuple(others))
