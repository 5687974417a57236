"""Scene files: YAML -> validated, frozen `Scene` (scene.py), bundled scenes by name.

Every problem is collected before reporting, each located as `FILE:LINE field: message`, so a
user fixes a whole file in one go.
"""

from __future__ import annotations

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
    Block,
    Scene,
    scene_problems,
)  # fmt: skip
from .yaml_file import YamlReader, compose_yaml, describe, read_text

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
    if path.is_dir():
        known = ", ".join(bundled_scene_names())
        why = f"is a folder; give a scene file (.yaml) or one of the bundled scenes: {known}"
        raise SceneError([Problem(arg, "", why)])
    if path.exists():  # a file, or a pipe or device (read with a bound: `load_scene`)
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
    given = Path(str(arg)).exists()
    label = str(arg) if given else f"{arg} ({path})"
    picture = "is a picture, not a scene file (disasm perceive reads one picture at a time)"
    text = read_text(path, label, MAX_FILE_BYTES, "scene file", PICTURE_MAGIC, picture)
    return parse_scene(text, str(arg) if given else str(path))


# ----------------------------------------------------------------------------- parsing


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
        reader.add(node, "blocks", f"expected a list of blocks, got {describe(node)}")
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
