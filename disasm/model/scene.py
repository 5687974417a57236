"""The scene model: frozen `Block`s and a `Scene` in SI units, the ranges their values may take,
and the checks that make a pile one that can exist (overlaps, floating blocks, blocks below the
ground), because every later stage assumes that. Reading scene files is `scene_file`'s job.

Axes: x to the right, z up, y away from the camera. A block occupies [x, x+w] x [y, y+d] x
[z, z+h]; y is measured from the pile's front plane (the plane the camera looks at) into the
pile, 0 by default, and d is the scene's `depth` unless the block says otherwise. A pile whose
blocks all keep those defaults is a 2D pile, exactly as the paper has it (`Scene.in_depth`).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace
from functools import cached_property
from pathlib import Path

from ..errors import InputError, Problem, unknown_block

GROUND = "ground"  # the support that never falls; reserved, no block may take this name

DEFAULT_DEPTH_M = 0.3
DEFAULT_PX_PER_M = 1000.0
DEFAULT_TOLERANCE_PX = 3
DEFAULT_FRICTION = 0.5
DEFAULT_DENSITY = 100.0  # kg/m^3 of a carton of goods, where only sizes are known (C1-C3: 40-600)
CONTACT_EPS_M = 1e-6  # faces closer than this touch; overlaps thinner than this are not overlaps
MAX_BITMAP_PIXELS = 40_000_000  # beyond this the bitmap would not fit comfortably in memory
MAX_FILE_BYTES = 5_000_000  # a scene of 10 000 blocks is 1 MB; more is not a pile but a mistake
MAX_NAME_CHARS = 64  # names become folder names (runs/.../trials/c1/b3)
MAX_BLOCKS = 2000  # the geometry checks compare every pair of blocks
MAX_SEED = 2**32 - 1  # one rule for every seed: NumPy's generators take no negative one

# Physical ranges, (low, high, unit): beyond them MuJoCo stalls (mass 1e308), fails (1e-300)
# or the pile is no carton pile at all. The message quotes the range.
RANGES = {
    "mass": (1e-3, 1e4, "kg"),
    "size": (1e-3, 100.0, "m"),
    "position": (-1000.0, 1000.0, "m"),
    "depth": (1e-3, 100.0, "m"),
    "px_per_m": (10.0, 1e6, "pixels per metre"),
    "friction": (0.0, 10.0, "Coulomb coefficient"),
    "mass_factor": (1e-3, 1e3, "times the mass"),
    "density": (1e-3, 1e5, "kg/m^3"),
}
MAX_TOLERANCE_PX = 1000

# Carton-like colours, distinct enough for a segmenter that relies on colour.
PALETTE = (
    "#c8a064", "#8fb3d9", "#d98f8f", "#9fd98f", "#d9c58f", "#b38fd9", "#8fd9cf", "#d9a38f",
    "#a3a3a3", "#e0d070", "#70a0e0", "#e07090", "#70e0a0", "#c09060", "#9070c0", "#60c0c0",
)  # fmt: skip


@dataclass(frozen=True)
class Block:
    """An axis-aligned cuboid seen from the front: x = left edge, z = bottom edge (metres)."""

    name: str
    x: float
    z: float
    w: float
    h: float
    mass: float  # kg, uniformly distributed
    color: str  # "#rrggbb"
    line: int = field(default=0, compare=False)  # where it was written, for later errors
    y: float = 0.0  # m: its front face, from the pile's front plane into the pile
    d: float | None = None  # m: its depth; None: the scene's `depth`
    mass_range: tuple[float, float] | None = None  # kg it may weigh, where known (issue 26)

    @property
    def right(self) -> float:
        return self.x + self.w

    @property
    def top(self) -> float:
        return self.z + self.h

    @property
    def cx(self) -> float:
        return self.x + self.w / 2


@dataclass(frozen=True)
class Scene:
    """A validated pile. Blocks keep the order of the file: that order is the scene order."""

    name: str
    blocks: tuple[Block, ...]
    depth: float = DEFAULT_DEPTH_M  # m, shared by all blocks (the paper: equal depth)
    px_per_m: float = DEFAULT_PX_PER_M  # bitmap resolution used by the reasoning
    tolerance_px: int = DEFAULT_TOLERANCE_PX  # c in the lies_on definition
    friction: float = DEFAULT_FRICTION  # Coulomb coefficient between all surfaces
    description: str = ""
    source: str = field(default="", compare=False)  # the file it came from, for messages
    # what every block may weigh, as factors on its mass, where the block says nothing itself
    mass_range_factor: tuple[float, float] | None = None

    def __post_init__(self) -> None:
        # one form for one pile: a block's own depth equal to the scene's is no depth of its own
        if any(b.d is not None and b.d == self.depth for b in self.blocks):
            canonical = tuple(replace(b, d=None) if b.d == self.depth else b for b in self.blocks)
            object.__setattr__(self, "blocks", canonical)

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(b.name for b in self.blocks)

    def block(self, name: str) -> Block:
        for b in self.blocks:
            if b.name == name:
                return b
        raise KeyError(name)

    def depth_of(self, block: Block) -> float:
        """The block's extent in y: its own `d`, or the scene's depth."""
        return self.depth if block.d is None else block.d

    @cached_property
    def in_depth(self) -> bool:
        """Whether any block stands off the front plane or has a depth of its own: a pile
        several rows deep, which the front view alone does not show."""
        return any(b.y != 0.0 or self.depth_of(b) != self.depth for b in self.blocks)

    def mass_ranges(self) -> dict[str, tuple[float, float]]:
        """What the blocks may weigh (kg), where the scene says: a block's own `mass_range`,
        else `mass_range_factor` times its mass. A block in neither has a known mass."""
        out = {b.name: b.mass_range for b in self.blocks if b.mass_range is not None}
        if self.mass_range_factor is not None:
            lo, hi = self.mass_range_factor
            out = {b.name: out.get(b.name, (lo * b.mass, hi * b.mass)) for b in self.blocks}
        return {b.name: out[b.name] for b in self.blocks if b.name in out}

    def where(self, block: Block | None = None) -> str:
        """'file:line' of a block (or of the file) for messages about this scene."""
        src = self.source or self.name
        return f"{src}:{block.line}" if block is not None and block.line else src


def source_files(scenes: Sequence[Scene]) -> list[Path]:
    """The files the scenes were read from: a command's inputs, which it never writes over."""
    return [Path(s.source) for s in scenes if s.source]


# ----------------------------------------------------------------------------- geometry


def scene_problems(scene: Scene) -> list[Problem]:
    """Everything that makes a pile impossible or unusable, in file order."""
    problems: list[Problem] = []

    def at(block: Block, index: int, fld: str, message: str) -> None:
        problems.append(Problem(scene.where(block), f"blocks[{index}]{fld}", message))

    _check_names(scene, at)
    _check_sizes(scene, at)
    _check_mass_ranges(scene, at, problems)
    overlapping = _check_overlaps(scene, at)
    _check_support(scene, at, skip=overlapping)  # an overlap says more than "rests on nothing"
    if not scene.in_depth:  # a pile in depth is reasoned on from its geometry, never rasterised
        _check_bitmap_size(scene, problems)
    return problems


_At = Callable[[Block, int, str, str], None]


def _check_names(scene: Scene, at: _At) -> None:
    first: dict[str, int] = {}
    for i, b in enumerate(scene.blocks):
        if b.name in first:
            j = first[b.name]
            at(b, i, ".name", f"duplicate name '{b.name}' (also blocks[{j}]); names must be unique")
        else:
            first[b.name] = i


def _check_sizes(scene: Scene, at: _At) -> None:
    smallest = scene.tolerance_px / scene.px_per_m
    for i, b in enumerate(scene.blocks):
        if b.z < -CONTACT_EPS_M:
            at(b, i, ".z", f"block '{b.name}' is below the ground (z = {b.z:g} m); z must be ≥ 0")
        if b.y < -CONTACT_EPS_M:
            at(b, i, ".y", f"block '{b.name}' stands in front of the pile's front plane (y = "
               f"{b.y:g} m); y is measured from it into the pile and must be ≥ 0")  # fmt: skip
        own_depth = () if b.d is None else (("d", b.d),)  # the scene's depth has its own range
        for key, size in (("w", b.w), ("h", b.h), *own_depth):
            if size < smallest:
                at(
                    b, i, f".{key}",
                    f"{size:g} m is {size * scene.px_per_m:.1f} px at px_per_m {scene.px_per_m:g}; "
                    f"a block must span at least tolerance_px = {scene.tolerance_px} px",
                )  # fmt: skip


def _check_mass_ranges(scene: Scene, at: _At, problems: list[Problem]) -> None:
    factor = scene.mass_range_factor
    if factor is not None and factor[0] > factor[1]:
        problems.append(Problem(scene.where(), "mass_range_factor", f"[{factor[0]:g}, "
                                f"{factor[1]:g}]: the low end is above the high one"))  # fmt: skip
    for i, b in enumerate(scene.blocks):
        if b.mass_range is None:
            continue
        lo, hi = b.mass_range
        if lo > hi:
            at(b, i, ".mass_range", f"[{lo:g}, {hi:g}] kg: the low end is above the high one")
        elif not lo <= b.mass <= hi:
            at(b, i, ".mass_range", f"[{lo:g}, {hi:g}] kg does not hold the block's own mass "
               f"({b.mass:g} kg), which is what the world weighs")  # fmt: skip


def _overlap(a0: float, a1: float, b0: float, b1: float) -> float:
    return min(a1, b1) - max(a0, b0)


def _length(metres: float) -> str:
    """A length for a message, in units that show it (a 0.1 mm overlap must not read '0.0 cm')."""
    return f"{metres * 100:.1f} cm" if metres >= 0.01 else f"{metres * 1000:.2g} mm"


def _check_overlaps(scene: Scene, at: _At) -> set[str]:
    blocks = scene.blocks
    found: set[str] = set()
    for i, a in enumerate(blocks):
        for j in range(i + 1, len(blocks)):
            b = blocks[j]
            dx = _overlap(a.x, a.right, b.x, b.right)
            dz = _overlap(a.z, a.top, b.z, b.top)
            dy = _overlap(a.y, a.y + scene.depth_of(a), b.y, b.y + scene.depth_of(b))
            if dx > CONTACT_EPS_M and dz > CONTACT_EPS_M and dy > CONTACT_EPS_M:
                size = f"{_length(dx)} × {_length(dz)}"
                if scene.in_depth:
                    size = f"{_length(dx)} × {_length(dy)} × {_length(dz)} (x, y, z)"
                at(
                    b, j, "",
                    f"block '{b.name}' overlaps block '{a.name}' (blocks[{i}]) by "
                    f"{size}; blocks may touch but not overlap",
                )  # fmt: skip
                found |= {a.name, b.name}
    return found


def _check_support(scene: Scene, at: _At, skip: set[str]) -> None:
    for i, b in enumerate(scene.blocks):
        if b.z <= CONTACT_EPS_M or b.name in skip:
            continue
        below = [
            o for o in scene.blocks
            if o is not b and o.top <= b.z + CONTACT_EPS_M
            and _overlap(o.x, o.right, b.x, b.right) > CONTACT_EPS_M
            and _overlap(o.y, o.y + scene.depth_of(o), b.y, b.y + scene.depth_of(b)) > CONTACT_EPS_M
        ]  # fmt: skip
        if any(abs(o.top - b.z) <= CONTACT_EPS_M for o in below):
            continue
        if below:
            nearest = max(below, key=lambda o: o.top)
            gap = (
                f"{(b.z - nearest.top) * 1000:.1f} mm above '{nearest.name}' "
                f"(top at z = {nearest.top:g} m)"
            )
        else:
            gap = f"{b.z * 1000:.1f} mm above the ground with nothing below it"
        at(b, i, ".z", f"block '{b.name}' rests on nothing: its bottom (z = {b.z:g} m) is {gap}")


def _check_bitmap_size(scene: Scene, problems: list[Problem]) -> None:
    if not scene.blocks:
        return
    width = (max(b.right for b in scene.blocks) - min(b.x for b in scene.blocks)) * scene.px_per_m
    height = max(b.top for b in scene.blocks) * scene.px_per_m
    if width * height > MAX_BITMAP_PIXELS:
        problems.append(
            Problem(
                scene.where(),
                "px_per_m",
                f"the bitmap would be {width:.0f} × {height:.0f} px; lower px_per_m "
                f"(at most {MAX_BITMAP_PIXELS:,} pixels)",
            )
        )


def check_front_view(scene: Scene, what: str) -> None:
    """Refuse a pile in depth to what reads the front camera (`what`): the camera sees the
    front faces only, and perception in depth does not exist yet."""
    if scene.in_depth:
        why = (f"{what} reads the front camera, which cannot see a pile several rows deep "
               "(blocks with y or d); reason on its geometry instead (evaluate --geometry, "
               "plan without --from-render)")  # fmt: skip
        raise InputError([Problem(scene.where(), "", why)])


def check_block_names(scene: Scene, parameter: str, names: Sequence[str]) -> None:
    """Reject block names from the command line that the scene does not have."""
    for name in names:
        if name not in scene.names:
            raise unknown_block(parameter, name, scene.names, scene.name)
