"""Scenes to files: the writing half of `scene_file` (which only reads), so that a generated or a
perceived pile becomes a file every command accepts."""

from __future__ import annotations

import json

from .scene import Scene


def scene_yaml(scene: Scene, comment: str = "written by disasm generate", digits: int = 3) -> str:
    """The scene as a file `load_scene` reads back to an equal Scene (lengths to `digits`
    decimals of a metre: 3 for piles drawn on a millimetre grid, 6 for ones read from pixels)."""
    lines = [
        f"# {comment}",
        f"name: {scene.name}",
        f"description: {json.dumps(scene.description, ensure_ascii=False)}",
        f"depth: {scene.depth}",
        f"px_per_m: {scene.px_per_m:g}",
        f"tolerance_px: {scene.tolerance_px}",
        f"friction: {scene.friction}",
    ]
    if scene.mass_range_factor is not None:
        lines.append("mass_range_factor: [{:.10g}, {:.10g}]".format(*scene.mass_range_factor))
    lines.append("blocks:")
    d = digits
    for b in scene.blocks:
        # y and d only for a pile in depth: a 2D pile's file reads as it always did
        y = f"y: {b.y:.{d}f}, " if scene.in_depth else ""
        depth = f"d: {scene.depth_of(b):.{d}f}, " if scene.in_depth else ""
        known = "" if b.mass_range is None else (
            "mass_range: [{:.10g}, {:.10g}], ".format(*b.mass_range))  # fmt: skip
        lines.append(
            f"  - {{name: {b.name}, x: {b.x:.{d}f}, {y}z: {b.z:.{d}f}, w: {b.w:.{d}f}, "
            f"{depth}h: {b.h:.{d}f}, mass: {b.mass:.2f}, {known}color: '{b.color}'}}"
        )
    return "\n".join(lines) + "\n"
