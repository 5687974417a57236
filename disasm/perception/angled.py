"""What `disasm perceive SCENE --look cardboard` reports and writes: the perspective front camera's
render and its camera file (as a user's camera would come), the picture rectified by it with
the segments read drawn over it, and the relations seen against the scene's geometry.

`perceive angled.png --camera angled_camera.yaml` then reads that render as anyone's picture
(the camera file carries the scale it is rectified at).
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import cv2
import numpy as np

from ..atomic import write_text
from ..figures.draw import write_png
from ..model.relations import relations_of
from ..model.scene import DEFAULT_DENSITY, Scene, source_files
from ..outputs import claim
from ..provenance import SCHEMA_VERSION
from ..sim.params import SimParams
from .blocks import Calibration, SeenBlock, relations_of_look, see_world
from .camera import Camera, camera_yaml, rectify
from .seen import angled_picture
from .segment import degrade
from .track import track

ANGLED_FILES = ("angled.png", "angled_camera.yaml", "labels.png", "relations.json")


@dataclass(frozen=True, eq=False)
class AngledDoc:
    rgb: np.ndarray = field(repr=False)  # the perspective render, as the camera saw it
    camera: Camera
    rectified: np.ndarray = field(repr=False)
    segments: np.ndarray = field(repr=False)
    named: dict[str, SeenBlock]  # the scene's names (and new1, new2, ...) -> what was seen
    summary: dict[str, Any] = field(repr=False)


def angled_report(scene: Scene, params: SimParams, noise: float = 0.0, blur: int = 0,
                  seed: int = 0) -> AngledDoc:  # fmt: skip
    """Render `scene` through the perspective camera (`params.look` must have one), degrade,
    rectify and read it as a picture; name what was seen by overlap with the scene."""
    raw, camera = angled_picture(scene, params)
    raw = degrade(raw, noise, blur, np.random.default_rng(seed))
    flat = rectify(raw, camera, f"{scene.name}'s perspective render")
    cal = Calibration(flat.px_per_m, *flat.origin)
    segments, seen = see_world(flat.rgb, cal, params.look)
    tracked = track({b.name: b for b in scene.blocks}, seen)
    names = dict(tracked.names)
    names.update({s.label: f"new{k + 1}" for k, s in enumerate(tracked.new)})
    named = {names[s.label]: s for s in seen}
    order = [n for n in scene.names if n in named] + [n for n in named if n not in scene.names]
    masses = {b.name: b.mass for b in scene.blocks}
    masses.update({n: DEFAULT_DENSITY * s.w * s.h * scene.depth for n, s in named.items()
                   if n not in masses})  # fmt: skip
    rel = relations_of_look(params.look, segments, seen, names, order, cal, masses,
                            scene.tolerance_px, scene.friction)  # fmt: skip
    geometric, found = set(relations_of(scene).pairs()), set(rel.pairs())
    summary = {
        "schema_version": SCHEMA_VERSION,
        "scene": scene.name,
        "look": params.look,
        "lies_on": [list(p) for p in rel.pairs()],
        "relations_match": found == geometric and not tracked.missing and not tracked.new,
        "lies_on_missed": sorted(map(list, geometric - found)),
        "lies_on_extra": sorted(map(list, found - geometric)),
        "missing": list(tracked.missing),
        "extra": [n for n in named if n not in scene.names],
        "blocks": {
            n: {"x": s.x, "z": s.z, "w": round(s.w, 6), "h": round(s.h, 6)}
            for n, s in named.items()
        },
        "camera": {
            "file": "angled_camera.yaml",
            "rectified_px_per_m": flat.px_per_m,
            "rectified_origin_m": list(flat.origin),
        },
        "degradation": {"noise_sigma": noise, "blur_px": blur, "seed": seed},
    }
    return AngledDoc(raw, camera, flat.rgb, segments, named, summary)


def labels_picture(doc: AngledDoc) -> np.ndarray:
    """The rectified picture (BGR) with each segment outlined and named."""
    out = cv2.cvtColor(doc.rectified, cv2.COLOR_RGB2BGR)
    palette = ((40, 40, 230), (230, 120, 30), (40, 180, 40), (200, 40, 200), (20, 170, 220))
    for k, (name, s) in enumerate(doc.named.items()):
        mask = (doc.segments == s.label).astype(np.uint8)
        contours, _ = cv2.findContours(mask, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_SIMPLE)
        colour = (0, 0, 255) if name.startswith("new") else palette[k % len(palette)]
        cv2.drawContours(out, contours, -1, colour, 2)
        x, y, _, _ = cv2.boundingRect(mask)
        cv2.putText(out, name, (x + 4, y + 18), cv2.FONT_HERSHEY_SIMPLEX, 0.55, colour, 2)
    return out


def write_angled(folder: Path, doc: AngledDoc) -> None:
    write_png(cv2.cvtColor(doc.rgb, cv2.COLOR_RGB2BGR), folder / "angled.png")
    write_text(folder / "angled_camera.yaml", camera_yaml(doc.camera))
    write_png(labels_picture(doc), folder / "labels.png")
    write_text(folder / "relations.json", json.dumps(doc.summary, indent=1) + "\n")


def angled_into(scene: Scene, out_dir: Path, params: SimParams, noise: float = 0.0,
                blur: int = 0, seed: int = 0) -> dict[str, Any]:  # fmt: skip
    """`angled_report` of `scene`, written into `out_dir`; its summary (relations.json)."""
    with claim(out_dir, ANGLED_FILES, command="disasm perceive --look",
               inputs=source_files([scene])):  # fmt: skip
        doc = angled_report(scene, params, noise, blur, seed)
        write_angled(out_dir, doc)
    return doc.summary
