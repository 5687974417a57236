"""Scene specs: YAML -> validated, frozen `Scene` in SI units.

Every problem is collected before reporting, each located as `FILE:LINE field: message`,
so a user fixes a whole file in one go. Geometry is checked here too (overlaps, floating
blocks, blocks below the ground), because every later stage assumes a pile that can exist.
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

import yaml

from .errors import Problem, SceneError, did_you_mean, unknown_block

GROUND = "ground"  # the support that never falls; reserved, no block may take this name

DEFAULT_DEPTH_M = 0.3
DEFAULT_PX_PER_M = 1000.0
DEFAULT_TOLERANCE_PX = 3
DEFAULT_FRICTION = 0.5
CONTACT_EPS_M = 1e-6  # faces closer than this touch; overlaps thinner than this are not overlaps
MAX_BITMAP_PIXELS = 40_000_000  # beyond this the bitmap would not fit comfortably in memory
MAX_FILE_BYTES = 5_000_000  # a scene of 10 000 blocks is 1 MB; more is not a pile but a mistake
MAX_NAME_CHARS = 64  # names become folder names (runs/.../trials/c1/b3)
MAX_BLOCKS = 2000  # the geometry checks compare every pair of blocks

# Physical ranges, (low, high, unit): beyond them MuJoCo stalls (mass 1e308), fails (1e-300)
# or the pile is no carton pile at all. The message quotes the range.
RANGES = {
    "mass": (1e-3, 1e4, "kg"),
    "size": (1e-3, 100.0, "m"),
    "position": (-1000.0, 1000.0, "m"),
    "depth": (1e-3, 100.0, "m"),
    "px_per_m": (10.0, 1e6, "pixels per metre"),
    "friction": (0.0, 10.0, "Coulomb coefficient"),
}
MAX_TOLERANCE_PX = 1000
# YAML 1.1 reads `1e-3` (no dot) as text; a number is what the user meant
_NUMBER_TEXT = re.compile(r"[-+]?(\d+(\.\d*)?|\.\d+)([eE][-+]?\d+)?")

# Carton-like colours, distinct enough for a segmenter that relies on colour.
PALETTE = (
    "#c8a064", "#8fb3d9", "#d98f8f", "#9fd98f", "#d9c58f", "#b38fd9", "#8fd9cf", "#d9a38f",
    "#a3a3a3", "#e0d070", "#70a0e0", "#e07090", "#70e0a0", "#c09060", "#9070c0", "#60c0c0",
)  # fmt: skip

_COMPOSER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)  # libyaml when present: 3x faster
# \Z, not $: `$` also matches before a final newline, and "ground\n" must not pass
_NAME_RE = re.compile(rf"[A-Za-z][A-Za-z0-9_\-]{{0,{MAX_NAME_CHARS - 1}}}\Z")
_COLOR_RE = re.compile(r"#[0-9a-fA-F]{6}\Z")

_TOP_KEYS = {
    "name": True, "blocks": True, "description": False, "depth": False,
    "px_per_m": False, "tolerance_px": False, "friction": False,
}  # fmt: skip
_BLOCK_KEYS = {
    "name": True, "x": True, "z": True, "w": True, "h": True, "mass": True, "color": False,
}  # fmt: skip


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

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(b.name for b in self.blocks)

    def block(self, name: str) -> Block:
        for b in self.blocks:
            if b.name == name:
                return b
        raise KeyError(name)

    def where(self, block: Block | None = None) -> str:
        """'file:line' of a block (or of the file) for messages about this scene."""
        src = self.source or self.name
        return f"{src}:{block.line}" if block is not None and block.line else src


# ----------------------------------------------------------------------------- finding files


def bundled_scene_names() -> tuple[str, ...]:
    """Names of the scenes shipped with the package (`c1`, `c2`, `c3`, ...)."""
    root = resources.files("disasm.scenes")
    return tuple(sorted(p.name[:-5] for p in root.iterdir() if p.name.endswith(".yaml")))


def resolve_scene(arg: str) -> Path:
    """A scene argument is a path or the name of a bundled scene; return the file."""
    path = Path(arg)
    if path.is_file():
        return path
    bundled = bundled_scene_names()
    if arg in bundled:
        return Path(str(resources.files("disasm.scenes") / f"{arg}.yaml"))
    hint = did_you_mean(arg, bundled)
    raise SceneError(
        [
            Problem(
                arg,
                "",
                f"no such scene file{hint}; give a path to a .yaml file or one of the "
                f"bundled scenes: {', '.join(bundled)}",
            )
        ]
    )


def load_scene(arg: str | Path) -> Scene:
    """Load and validate a scene file (or a bundled scene by name)."""
    path = resolve_scene(str(arg))
    label = str(arg) if Path(str(arg)).is_file() else f"{arg} ({path})"
    try:
        size = path.stat().st_size
        if size > MAX_FILE_BYTES:
            message = f"the file is {size:,} bytes; a scene file may have {MAX_FILE_BYTES:,}"
            raise SceneError([Problem(label, "", message)])
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise SceneError([Problem(label, "", f"cannot read the file: {exc}")]) from None
    return parse_scene(text, str(arg) if Path(str(arg)).is_file() else str(path))


# ----------------------------------------------------------------------------- parsing


class _Reader:
    """Walks a composed YAML node tree, converting values and collecting problems."""

    def __init__(self, source: str):
        self.source = source
        self.problems: list[Problem] = []
        self._constructor = yaml.SafeLoader("")

    def add(self, node: yaml.Node | None, path: str, message: str, line: int = 0) -> None:
        line = line or (node.start_mark.line + 1 if node is not None else 1)
        self.problems.append(Problem(f"{self.source}:{line}", path, message))

    def scalar(self, node: yaml.Node) -> Any:
        """The node's value, or UNREADABLE when YAML cannot construct it (a tag such as
        `!!float abc`, `!foo`, `!!timestamp 2001-99-99`, `!!python/name:`, a merge key)."""
        try:
            return self._constructor.construct_object(node, deep=True)
        except Exception:  # the constructor raises many types, per tag
            return UNREADABLE

    def mapping(
        self, node: yaml.Node, path: str, keys: dict[str, bool], what: str
    ) -> dict[str, yaml.Node] | None:
        if not isinstance(node, yaml.MappingNode):
            self.add(node, path, f"expected a mapping ({what}), got {_describe(node)}")
            return None
        out: dict[str, yaml.Node] = {}
        for key_node, value_node in node.value:
            key = self.scalar(key_node) if isinstance(key_node, yaml.ScalarNode) else None
            sub = f"{path}.{key}" if path else str(key)
            if not isinstance(key, str):
                self.add(key_node, path, f"keys must be names, got {_describe(key_node)}")
            elif key in out:
                self.add(key_node, sub, "given twice; keep one")
            elif key not in keys:
                hint = did_you_mean(key, keys)
                allowed = ", ".join(keys)
                self.add(key_node, sub, f"unknown key{hint}; {what} keys are: {allowed}")
            else:
                out[key] = value_node
        for key, required in keys.items():
            if required and key not in out:
                sub = f"{path}.{key}" if path else key
                self.add(node, sub, f"missing; {what} needs '{key}'")
        return out

    def number(self, node: yaml.Node, path: str, limits: str) -> float | None:
        """A finite number within RANGES[limits]; the message gives the range."""
        low, high, unit = RANGES[limits]
        value = self.scalar(node) if isinstance(node, yaml.ScalarNode) else None
        if isinstance(value, str) and _NUMBER_TEXT.fullmatch(value.strip()):
            value = float(value)
        expected = f"a number from {low:g} to {high:g} ({unit})"
        if isinstance(value, bool) or not isinstance(value, int | float):
            self.add(node, path, f"expected {expected}, got {_describe(node)}")
            return None
        try:
            value = float(value)  # an integer of 310 digits does not fit
        except OverflowError:
            value = math.inf
        if not (low <= value <= high):  # NaN fails this too
            self.add(node, path, f"expected {expected}, got {_shorten(node.value)}")
            return None
        return value

    def integer(
        self, node: yaml.Node, path: str, minimum: int, maximum: int, unit: str
    ) -> int | None:
        value = self.scalar(node) if isinstance(node, yaml.ScalarNode) else None
        if isinstance(value, bool) or not isinstance(value, int) or not minimum <= value <= maximum:
            expected = f"a whole number from {minimum} to {maximum} ({unit})"
            self.add(node, path, f"expected {expected}, got {_describe(node)}")
            return None
        return value

    def text(
        self, node: yaml.Node, path: str, pattern: re.Pattern[str] | None, what: str
    ) -> str | None:
        value = self.scalar(node) if isinstance(node, yaml.ScalarNode) else None
        if not isinstance(value, str) or (pattern is not None and not pattern.match(value)):
            self.add(node, path, f"expected {what}, got {_describe(node)}")
            return None
        return value


UNREADABLE = object()  # a scalar YAML could not construct


def _shorten(text: str, limit: int = 40) -> str:
    return text if len(text) <= limit else f"{text[:limit]}… ({len(text)} characters)"


def _describe(node: yaml.Node) -> str:
    if isinstance(node, yaml.MappingNode):
        return "a mapping"
    if isinstance(node, yaml.SequenceNode):
        return "a list"
    if node.tag.endswith(":null"):
        return "nothing"
    shown = _shorten(node.value)
    # a local tag (`!foo 0`) is named: the value alone would look fine
    return f"{shown!r} tagged {node.tag}" if node.tag.startswith("!") else repr(shown)


def parse_scene(text: str, source: str) -> Scene:
    """Parse scene YAML text; `source` names the file in every message."""
    reader = _Reader(source)
    try:
        root = yaml.compose(text, Loader=_COMPOSER)
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        line = mark.line + 1 if mark is not None else 1
        raise SceneError(
            [
                Problem(
                    f"{source}:{line}", "", f"YAML syntax error: {exc.problem or exc}; fix the YAML"
                )
            ]
        ) from None
    except yaml.YAMLError as exc:
        raise SceneError([Problem(source, "", f"YAML error: {exc}")]) from None
    if root is None:
        raise SceneError(
            [Problem(f"{source}:1", "", "the file is empty; a scene needs 'name' and 'blocks'")]
        )
    top = reader.mapping(root, "", _TOP_KEYS, "scene")
    if top is None:
        raise SceneError(reader.problems)

    settings = _read_settings(reader, top)
    blocks = _read_blocks(reader, top.get("blocks"), root)
    if not reader.problems:
        scene = Scene(blocks=tuple(blocks), source=source, **settings)
        reader.problems.extend(scene_problems(scene))
    if reader.problems:
        raise SceneError(reader.problems)
    return scene


def _read_settings(reader: _Reader, top: dict[str, yaml.Node]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    if "name" in top:
        out["name"] = reader.text(
            top["name"],
            "name",
            _NAME_RE,
            f"a scene name (a letter, then letters, digits, _ or -; at most {MAX_NAME_CHARS})",
        )
    if "description" in top:
        out["description"] = reader.text(top["description"], "description", None, "a text")
    if "depth" in top:
        out["depth"] = reader.number(top["depth"], "depth", "depth")
    if "px_per_m" in top:
        out["px_per_m"] = reader.number(top["px_per_m"], "px_per_m", "px_per_m")
    if "tolerance_px" in top:
        out["tolerance_px"] = reader.integer(
            top["tolerance_px"], "tolerance_px", 2, MAX_TOLERANCE_PX, "pixels; 2 means touching"
        )
    if "friction" in top:
        out["friction"] = reader.number(top["friction"], "friction", "friction")
    return out


def _read_blocks(reader: _Reader, node: yaml.Node | None, root: yaml.Node) -> list[Block]:
    if node is None:
        return []
    if not isinstance(node, yaml.SequenceNode):
        reader.add(node, "blocks", f"expected a list of blocks, got {_describe(node)}")
        return []
    if not node.value:
        reader.add(node, "blocks", "the list is empty; a scene needs at least one block")
        return []
    if len(node.value) > MAX_BLOCKS:
        reader.add(node, "blocks", f"{len(node.value):,} blocks; a scene may have {MAX_BLOCKS:,}")
        return []
    blocks: list[Block] = []
    for i, item in enumerate(node.value):
        block = _read_block(reader, item, f"blocks[{i}]", i)
        if block is not None:
            blocks.append(block)
    return blocks


def _read_block(reader: _Reader, node: yaml.Node, path: str, index: int) -> Block | None:
    keys = reader.mapping(node, path, _BLOCK_KEYS, "block")
    if keys is None:
        return None
    values: dict[str, Any] = {}
    before = len(reader.problems)
    if "name" in keys:
        values["name"] = reader.text(
            keys["name"],
            f"{path}.name",
            _NAME_RE,
            f"a block name (a letter, then letters, digits, _ or -; at most {MAX_NAME_CHARS})",
        )
        if values["name"] == GROUND:
            reader.add(
                keys["name"],
                f"{path}.name",
                f"'{GROUND}' is reserved for the floor; choose another name",
            )
    for key, limits in (("x", "position"), ("z", "position"), ("w", "size"), ("h", "size")):
        if key in keys:
            values[key] = reader.number(keys[key], f"{path}.{key}", limits)
    if "mass" in keys:
        values["mass"] = reader.number(keys["mass"], f"{path}.mass", "mass")
    color = PALETTE[index % len(PALETTE)]
    if "color" in keys:
        color = (
            reader.text(keys["color"], f"{path}.color", _COLOR_RE, 'a colour "#rrggbb"') or color
        )
    if len(reader.problems) > before or len(values) < 6:
        return None
    return Block(color=color, line=node.start_mark.line + 1, **values)


# ----------------------------------------------------------------------------- geometry


def scene_problems(scene: Scene) -> list[Problem]:
    """Everything that makes a pile impossible or unusable, in file order."""
    problems: list[Problem] = []

    def at(block: Block, index: int, fld: str, message: str) -> None:
        problems.append(Problem(scene.where(block), f"blocks[{index}]{fld}", message))

    _check_names(scene, at)
    _check_sizes(scene, at)
    overlapping = _check_overlaps(scene, at)
    _check_support(scene, at, skip=overlapping)  # an overlap says more than "rests on nothing"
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
        for key, size in (("w", b.w), ("h", b.h)):
            if size < smallest:
                at(
                    b, i, f".{key}",
                    f"{size:g} m is {size * scene.px_per_m:.1f} px at px_per_m {scene.px_per_m:g}; "
                    f"a block must span at least tolerance_px = {scene.tolerance_px} px",
                )  # fmt: skip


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
            if dx > CONTACT_EPS_M and dz > CONTACT_EPS_M:
                at(
                    b, j, "",
                    f"block '{b.name}' overlaps block '{a.name}' (blocks[{i}]) by "
                    f"{_length(dx)} × {_length(dz)}; blocks may touch but not overlap",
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


def check_block_names(scene: Scene, parameter: str, names: Sequence[str]) -> None:
    """Reject block names from the command line that the scene does not have."""
    for name in names:
        if name not in scene.names:
            raise unknown_block(parameter, name, scene.names, scene.name)
