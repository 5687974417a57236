"""PNG pictures drawn from the bitmap the reasoning used (OpenCV; imported only when drawing).

`draw_pile`: every block in its colour with its name, the ground, lies_on arrows from each
block's mass centre down to the middle of its border with what it lies on, the target outlined
in red and the blocks QS says would fall hatched in orange.
"""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path

import cv2
import numpy as np

from ..model.bitmap import GROUND_LABEL, LabelBitmap, rasterize
from ..model.relations import Relations, relations_from_bitmap
from ..model.scene import Scene
from .draw import arrow, bgr, write_png

MAX_WIDTH_PX = 1400  # pictures wider than this are scaled down
MARGIN_PX = 40
CAPTION_PX = 30  # above the margin, for the caption
BACKGROUND = (250, 250, 250)
GROUND_COLOR = (150, 150, 150)
TARGET_COLOR = (30, 30, 220)  # BGR red
FALL_COLOR = (0, 140, 255)  # BGR orange
ARROW_COLOR = (60, 60, 60)
ARROW_TIP_PX = 10  # arrow heads of one size, however long the arrow


def draw_pile(
    scene: Scene, path: Path, target: str | None = None, falls: Iterable[str] = ()
) -> None:
    """Write a picture of the scene's bitmap, its relations, the target and its fall set."""
    write_png(pile_image(scene, target, falls), path)


def pile_image(scene: Scene, target: str | None = None, falls: Iterable[str] = (),
               bitmap: LabelBitmap | None = None) -> np.ndarray:  # fmt: skip
    """`draw_pile`'s picture, as a BGR image (of `bitmap`, the scene's, when the caller has
    rasterised it already)."""
    bitmap = bitmap or rasterize(scene)
    rel = relations_from_bitmap(bitmap, {b.name: b.mass for b in scene.blocks}, scene.tolerance_px)
    colors = {b.name: bgr(b.color) for b in scene.blocks}
    caption = _caption_text(scene.name, target, falls, rel)
    return bitmap_image(bitmap, rel, colors, caption, target, falls)


def draw_bitmap(
    bitmap: LabelBitmap,
    rel: Relations,
    colors: dict[str, tuple[int, int, int]],
    path: Path,
    caption: str,
    target: str | None = None,
    falls: Iterable[str] = (),
    background: np.ndarray | None = None,
) -> None:
    """Write `bitmap_image`'s picture to `path`."""
    write_png(bitmap_image(bitmap, rel, colors, caption, target, falls, background), path)


def bitmap_image(
    bitmap: LabelBitmap,
    rel: Relations,
    colors: dict[str, tuple[int, int, int]],
    caption: str,
    target: str | None = None,
    falls: Iterable[str] = (),
    background: np.ndarray | None = None,
) -> np.ndarray:
    """Draw a label bitmap: blocks in their colours (over `background`, an RGB image on the
    same pixel grid, when given), names, lies_on arrows, the target and the fall set."""
    falls = set(falls)
    scale = min(1.0, MAX_WIDTH_PX / bitmap.labels.shape[1])
    labels = cv2.resize(bitmap.labels, None, fx=scale, fy=scale, interpolation=cv2.INTER_NEAREST)
    if background is None:
        img = np.full((*labels.shape, 3), BACKGROUND, dtype=np.uint8)
        img[labels == GROUND_LABEL] = GROUND_COLOR
    else:
        img = cv2.resize(background[:, :, ::-1], (labels.shape[1], labels.shape[0]))
    for k, name in enumerate(bitmap.names):
        mask = labels == k + 1
        if background is None:
            img[mask] = colors[name]
        else:  # tint the segment, so the render shows through
            img[mask] = (0.45 * img[mask] + 0.55 * np.array(colors[name])).astype(np.uint8)
        if name in falls:
            _hatch(img, mask)
    outline(img, labels, bitmap.names, target)  # after the fills, so they stay visible
    rows = np.arange(labels.shape[0])
    for upper, lower in rel.pairs():  # arrow: upper's centre -> middle of its border with lower
        k = bitmap.names.index(upper) + 1
        present = (labels == k).any(axis=1)
        centre_row = rows[present].mean()
        bottom_row = rows[present].max()
        left, right = rel.border[(upper, lower)]
        start = (_col(bitmap, rel.centre[upper], scale), round(centre_row))
        end = (_col(bitmap, (left + right) / 2, scale), int(bottom_row))
        arrow(img, start, end, ARROW_COLOR, 1, ARROW_TIP_PX)
    for k, name in enumerate(bitmap.names):
        present = labels == k + 1
        row = int(np.nonzero(present.any(axis=1))[0].mean())
        _label(img, name, (_col(bitmap, rel.centre[name], scale), row), bold=name == target)
    img = cv2.copyMakeBorder(img, MARGIN_PX + CAPTION_PX, MARGIN_PX, MARGIN_PX, MARGIN_PX,
                             cv2.BORDER_CONSTANT, value=BACKGROUND)  # fmt: skip
    cv2.putText(
        img, caption, (MARGIN_PX, 30), cv2.FONT_HERSHEY_SIMPLEX, 0.7, (0, 0, 0), 1, cv2.LINE_AA
    )
    return img


def outline(img: np.ndarray, labels: np.ndarray, names: Iterable[str], target: str | None
            ) -> None:  # fmt: skip
    """Each block's outline where it shows (label k + 1 is the k-th name): the target's in red,
    thick."""
    for k, name in enumerate(names):
        mask = (labels == k + 1).astype(np.uint8)
        contours, _ = cv2.findContours(mask, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_SIMPLE)
        color, width = (TARGET_COLOR, 4) if name == target else ((40, 40, 40), 1)
        cv2.drawContours(img, contours, -1, color, width)


def _col(bitmap: LabelBitmap, x: float, scale: float) -> int:
    return round((x - bitmap.x0) * bitmap.px_per_m * scale)


def image_point(bitmap: LabelBitmap, x: float, z: float) -> tuple[int, int]:
    """Where the point (x, z), in metres, lands in `bitmap_image`'s picture of `bitmap`."""
    scale = min(1.0, MAX_WIDTH_PX / bitmap.labels.shape[1])
    row = (bitmap.labels.shape[0] - (z - bitmap.z0) * bitmap.px_per_m) * scale
    return _col(bitmap, x, scale) + MARGIN_PX, round(row) + MARGIN_PX + CAPTION_PX


def _hatch(img: np.ndarray, mask: np.ndarray) -> None:
    rows, cols = np.indices(mask.shape)
    stripes = ((rows + cols) // 6) % 3 == 0
    img[mask & stripes] = FALL_COLOR


def _label(img: np.ndarray, text: str, centre: tuple[int, int], bold: bool) -> None:
    font, size, thick = cv2.FONT_HERSHEY_SIMPLEX, 0.6, 2 if bold else 1
    (w, h), _ = cv2.getTextSize(text, font, size, thick)
    org = (centre[0] - w // 2, centre[1] + h // 2)
    cv2.rectangle(
        img, (org[0] - 3, org[1] - h - 3), (org[0] + w + 3, org[1] + 4), (255, 255, 255), -1
    )
    cv2.putText(img, text, org, font, size, (0, 0, 0), thick, cv2.LINE_AA)


def _caption_text(scene: str, target: str | None, falls: Iterable[str], rel: Relations) -> str:
    falls = sorted(falls, key=rel.order.__getitem__)
    if target is None:
        return f"{scene}: blocks and lies_on relations (arrow: upper -> what it lies on)"
    if falls:
        return f"{scene}: pulling {target} (red) drops {', '.join(falls)} (hatched)"
    return f"{scene}: {target} (red) can be pulled out at once"
