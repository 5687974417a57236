"""A picture of a pile, seen from the front, becomes a scene file: `disasm perceive IMAGE.png`.

The picture is all there is: blocks are its segments (`blocks.see`), in metres by the scale the
user gives; names go bottom to top, left to right; masses are density x volume. Without an
origin the image's left edge is x = 0 and the lowest block's bottom is the ground, z = 0.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from pathlib import Path

import cv2
import numpy as np

from ..errors import InputError, Problem, SceneError
from ..scene import Scene, scene_problems
from .blocks import Calibration, SceneSettings, SeenBlock, as_scene, by_position, see, snapped

FILL_WARN = 0.9  # a segment filling less of its rectangle is no upright box (tilted, occluded)
IMAGE_SUFFIXES = (".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff")


@dataclass(frozen=True)
class Picture:
    scene: Scene
    calibration: Calibration
    size_px: tuple[int, int]  # width, height
    warnings: tuple[str, ...]


def is_picture(arg: str) -> bool:
    return Path(arg).suffix.lower() in IMAGE_SUFFIXES


def read_rgb(path: Path) -> np.ndarray:
    """The picture's pixels (rows, cols, RGB), or a one-line error naming the file."""
    if not path.is_file():
        raise InputError([Problem(str(path), "", "no such image file")])
    bgr = cv2.imread(str(path), cv2.IMREAD_COLOR)
    if bgr is None:
        raise InputError([Problem(str(path), "", "cannot read it as an image (PNG, JPEG, ...)")])
    return np.ascontiguousarray(bgr[:, :, ::-1])


def scene_from_picture(
    path: Path, px_per_m: float, origin: tuple[float, float] | None = None,
    settings: SceneSettings | None = None,
) -> Picture:  # fmt: skip
    """The scene a front picture shows; `origin` is the world (x, z) of its top-left corner."""
    rgb = read_rgb(path)
    cal = Calibration(px_per_m, *(origin or (0.0, 0.0)))
    _, seen = see(rgb, cal)
    if not seen:
        raise InputError([Problem(str(path), "", "no blocks found: the segmenter wants bright "
                                  "faces on a dark background, seen from the front")])  # fmt: skip
    if origin is None:  # the lowest bottom is the ground
        cal = replace(cal, z_top=-min(s.z for s in seen))
        seen = _shifted(seen, cal.z_top)
    seen = by_position(snapped(seen, px_per_m), px_per_m)
    names = [f"b{i + 1}" for i in range(len(seen))]
    scene = replace(as_scene(seen, names, settings or SceneSettings()), source=str(path))
    problems = scene_problems(scene)
    if problems:
        raise SceneError(problems)
    warnings = tuple(_warnings(seen, names))
    return Picture(scene, cal, (rgb.shape[1], rgb.shape[0]), warnings)


def _shifted(seen: list[SeenBlock], dz: float) -> list[SeenBlock]:
    return [replace(s, z=round(s.z + dz, 6), top=round(s.top + dz, 6)) for s in seen]


def _warnings(seen: list[SeenBlock], names: list[str]) -> list[str]:
    return [f"{n} fills only {s.fill:.0%} of its rectangle: it may be tilted or partly hidden"
            for s, n in zip(seen, names, strict=True) if s.fill < FILL_WARN]  # fmt: skip
