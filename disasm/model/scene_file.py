"""Scene files: YAML -> validated, frozen `Scene` (scene.py), bundled scenes by name.

Every problem is collected before reporting, each located as `FILE:LINE field: message`, so a
user fixes a whole file in one go.
"""

from __future__ import annotations

import math
import re
from importlib import resources
from pathlib import Path
from typing import Any

import yaml

from ..errors import Problem, SceneError, did_you_mean
from .scene import (
    GROUND,
    MAX_BLOCKS,
    MAX_FILE_BYTES,
    MAX_NAME_CHARS,
    MAX_TOLERANCE_PX,
    PALETTE,
    RANGES,
    Block,
    Scene,
    scene_problems,
)  # fmt: skip

# YAML 1.1 reads `1e-3` (no dot) as text; a number is what the user meant
_NUMBER_TEXT = re.compile(r"[-+]?(\d+(\.\d*)?|\.\d+)([eE][-+]?\d+)?")

_COMPOSER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)  # libyaml when present: 3x faster
# \Z, not $: `$` also matches before a final newline, and "ground\n" must not pass
_NAME_RE = re.compile(rf"[A-Za-z][A-Za-z0-9_\-]{{0,{MAX_NAME_CHARS - 1}}}\Z")
_COLOR_RE = re.compile(r"#[0-9a-fA-F]{6}\Z")

_TOP_KEYS = {
    "name": True, "blocks": True, "description": False, "depth": False,
    "px_per_m": False, "tolerance_px": False, "friction": False, "mass_range_factor": False,
}  # fmt: skip
_BLOCK_KEYS = {
    "name": True, "x": True, "y": False, "z": True, "w": True, "d": False, "h": True,
    "mass": True, "mass_range": False, "color": False,
}  # fmt: skip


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


# how PNG, JPEG and TIFF files begin
PICTURE_MAGIC = (b"\x89PNG\r\n\x1a\n", b"\xff\xd8\xff", b"II*\x00", b"MM\x00*")


def load_scene(arg: str | Path) -> Scene:
    """Load and validate a scene file (or a bundled scene by name)."""
    path = resolve_scene(str(arg))
    label = str(arg) if Path(str(arg)).is_file() else f"{arg} ({path})"
    try:
        size = path.stat().st_size
        if size > MAX_FILE_BYTES:
            message = f"the file is {size:,} bytes; a scene file may have {MAX_FILE_BYTES:,}"
            raise SceneError([Problem(label, "", message)])
        data = path.read_bytes()
        if data.startswith(PICTURE_MAGIC):
            why = "is a picture, not a scene file (disasm perceive reads one picture at a time)"
            raise SceneError([Problem(label, "", why)])
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        why = f"is not a text file (byte {exc.start} is not UTF-8); a scene file is YAML text"
        raise SceneError([Problem(label, "", why)]) from None
    except OSError as exc:
        why = f"cannot read the file: {exc.strerror or exc}"
        raise SceneError([Problem(label, "", why)]) from None
    return parse_scene(text, str(arg) if Path(str(arg)).is_file() else str(path))


# ----------------------------------------------------------------------------- parsing


class YamlReader:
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

    def number(
        self, node: yaml.Node, path: str, limits: str | tuple[float, float, str]
    ) -> float | None:
        """A finite number within RANGES[limits] (or the (low, high, unit) given); the message
        gives the range."""
        low, high, unit = RANGES[limits] if isinstance(limits, str) else limits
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

    def pair(self, node: yaml.Node, path: str, limits: str | tuple[float, float, str]
             ) -> tuple[float, float] | None:  # fmt: skip
        """[low, high]: two numbers, each as `number` checks it (their order is the scene's
        check: it names both ends)."""
        if not isinstance(node, yaml.SequenceNode) or len(node.value) != 2:
            what = f"a list of {len(node.value)}" if isinstance(node, yaml.SequenceNode) else (
                _describe(node))  # fmt: skip
            self.add(node, path, f"expected [low, high], two numbers, got {what}")
            return None
        lo, hi = (self.number(n, f"{path}[{i}]", limits) for i, n in enumerate(node.value))
        return None if lo is None or hi is None else (lo, hi)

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


def compose_yaml(text: str, source: str, needs: str) -> yaml.Node:
    """The YAML node tree of `text` (lines kept for messages), or a SceneError naming the line;
    `needs` says what an empty file lacks."""
    try:
        root = yaml.compose(text, Loader=_COMPOSER)
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        line = mark.line + 1 if mark is not None else 1
        why = f"YAML syntax error: {exc.problem or exc}; fix the YAML"
        raise SceneError([Problem(f"{source}:{line}", "", why)]) from None
    except yaml.YAMLError as exc:
        raise SceneError([Problem(source, "", f"YAML error: {exc}")]) from None
    if root is None:
        raise SceneError([Problem(f"{source}:1", "", f"the file is empty; {needs}")])
    return root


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
    reader = YamlReader(source)
    root = compose_yaml(text, source, "a scene needs 'name' and 'blocks'")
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


def _read_settings(reader: YamlReader, top: dict[str, yaml.Node]) -> dict[str, Any]:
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
    if "mass_range_factor" in top:
        out["mass_range_factor"] = reader.pair(top["mass_range_factor"], "mass_range_factor",
                                               "mass_factor")  # fmt: skip
    return out


def _read_blocks(reader: YamlReader, node: yaml.Node | None, root: yaml.Node) -> list[Block]:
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


def _read_block(reader: YamlReader, node: yaml.Node, path: str, index: int) -> Block | None:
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
    optional: dict[str, Any] = {}  # a 2D pile's blocks say neither y nor d
    for key, limits in (("y", "position"), ("d", "size")):
        if key in keys:
            optional[key] = reader.number(keys[key], f"{path}.{key}", limits)
    if "mass" in keys:
        values["mass"] = reader.number(keys["mass"], f"{path}.mass", "mass")
    if "mass_range" in keys:
        optional["mass_range"] = reader.pair(keys["mass_range"], f"{path}.mass_range", "mass")
    color = PALETTE[index % len(PALETTE)]
    if "color" in keys:
        color = (
            reader.text(keys["color"], f"{path}.color", _COLOR_RE, 'a colour "#rrggbb"') or color
        )
    if len(reader.problems) > before or len(values) < 6:
        return None
    return Block(color=color, line=node.start_mark.line + 1, **values, **optional)
