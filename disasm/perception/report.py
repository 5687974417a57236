"""What `disasm perceive` reports and writes: the render, the segmentation drawn over it, the
perceived relations and how they compare with the scene's geometry."""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import cv2
import numpy as np

from ..atomic import write_text
from ..figures.draw import bgr, write_png
from ..figures.pile import draw_bitmap
from ..model.relations import Relations, relations_of
from ..model.scene import Scene, source_files
from ..outputs import claim
from ..provenance import SCHEMA_VERSION
from ..sim.params import DEFAULT, SimParams
from .segment import Perception, oracle_iou, perceive, perceived_relations


@dataclass(frozen=True, eq=False)
class PerceptionDoc:
    scene: Scene
    perception: Perception
    relations: Relations
    rgb: np.ndarray
    summary: dict[str, Any] = field(repr=False)


def perception_report(
    scene: Scene, noise: float = 0.0, blur: int = 0, seed: int = 0, params: SimParams = DEFAULT
) -> PerceptionDoc:
    perception, image = perceive(scene, noise, blur, seed, params, oracle=True)
    rel = perceived_relations(scene, perception)
    iou = oracle_iou(perception, image.oracle or {})
    geometric = set(relations_of(scene).pairs())
    seen = set(rel.pairs())
    blocks = {
        n: {"iou": round(iou[n], 4), "match_iou": round(perception.match_iou[n], 4)}
        for n in perception.bitmap.names
    }
    view = image.view
    summary = {
        "schema_version": SCHEMA_VERSION,
        "scene": scene.name,
        "blocks": blocks,
        "lies_on": [list(p) for p in rel.pairs()],
        "relations_match": seen == geometric and not perception.missing,
        "lies_on_missed": sorted(map(list, geometric - seen)),
        "lies_on_extra": sorted(map(list, seen - geometric)),
        "missing": list(perception.missing),
        "extra": [{"bbox_px": list(s.bbox), "area_px": s.area_px} for s in perception.extra],
        "camera": {
            "px_per_m": view.px_per_m,
            "x_left_m": view.x_left,
            "z_top_m": view.z_top,
            "size_px": [view.width_px, view.height_px],
        },
        "degradation": {"noise_sigma": noise, "blur_px": blur, "seed": seed},
    }
    return PerceptionDoc(scene, perception, rel, image.rgb, summary)


def write_perception(folder: Path, doc: PerceptionDoc) -> None:
    write_png(cv2.cvtColor(doc.rgb, cv2.COLOR_RGB2BGR), folder / "render.png")
    colors = {b.name: bgr(b.color) for b in doc.scene.blocks}
    caption = f"{doc.scene.name}: what the front camera sees, segmented (arrow: lies_on)"
    draw_bitmap(doc.perception.bitmap, doc.relations, colors, folder / "labels.png", caption,
                background=doc.rgb)  # fmt: skip
    write_text(folder / "relations.json", json.dumps(doc.summary, indent=1) + "\n")


def perceive_into(
    scene: Scene, out_dir: Path, noise: float = 0.0, blur: int = 0, seed: int = 0,
    params: SimParams = DEFAULT,
) -> dict[str, Any]:  # fmt: skip
    """Render, degrade, segment and score `scene`; write render.png, labels.png and
    relations.json into `out_dir`; return the summary (relations.json's object)."""
    with claim(out_dir, PERCEPTION_FILES, command="disasm perceive", inputs=source_files([scene])):
        doc = perception_report(scene, noise, blur, seed, params)
        write_perception(out_dir, doc)
    return doc.summary


PERCEPTION_FILES = ("render.png", "labels.png", "relations.json")
