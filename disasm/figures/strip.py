"""The strip of an unload episode: the pile as the camera saw it before each pull and at the end,
the block about to be pulled outlined in white, blocks that moved unexpectedly in red."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np

from .draw import centred, text, write_png

PANEL_W_PX = 320  # each look, scaled to this width
PER_ROW = 5
LABEL_PX = 28
PULL_COLOR = (255, 255, 255)
SURPRISE_COLOR = (40, 40, 230)  # BGR red


@dataclass(frozen=True)
class Panel:
    rgb: np.ndarray  # the look, RGB
    caption: str  # "1: b13"
    pull: tuple[int, int, int, int] | None  # x0, y0, x1, y1 in the look's pixels
    surprises: Sequence[tuple[int, int, int, int]] = ()


def strip_image(panels: Sequence[Panel], title: str) -> np.ndarray:
    tiles = [_tile(p) for p in panels]
    h = max(t.shape[0] for t in tiles)
    rows = []
    for i in range(0, len(tiles), PER_ROW):
        row = [np.pad(t, ((0, h - t.shape[0]), (0, 0), (0, 0))) for t in tiles[i : i + PER_ROW]]
        rows.append(np.hstack(row))
    width = max(r.shape[1] for r in rows)
    rows = [np.pad(r, ((0, 0), (0, width - r.shape[1]), (0, 0))) for r in rows]
    head = np.full((LABEL_PX + 8, width, 3), 250, np.uint8)
    text(head, title, (8, LABEL_PX - 4), 0.6)
    return np.vstack([head, *rows])


def _tile(p: Panel) -> np.ndarray:
    img = np.ascontiguousarray(p.rgb[:, :, ::-1])
    scale = PANEL_W_PX / img.shape[1]
    for box in p.surprises:
        _box(img, box, SURPRISE_COLOR, scale)
    if p.pull is not None:
        _box(img, p.pull, PULL_COLOR, scale)
    small = cv2.resize(img, (PANEL_W_PX, round(img.shape[0] * scale)), interpolation=cv2.INTER_AREA)
    label = np.full((LABEL_PX, PANEL_W_PX, 3), 250, np.uint8)
    centred(label, p.caption, (PANEL_W_PX // 2, LABEL_PX // 2), 0.5,
            SURPRISE_COLOR if p.surprises else (0, 0, 0))  # fmt: skip
    return np.pad(np.vstack([label, small]), ((0, 4), (0, 4), (0, 0)), constant_values=250)


def _box(img: np.ndarray, box: tuple[int, int, int, int], colour: tuple[int, int, int],
         scale: float) -> None:  # fmt: skip
    thick = max(2, round(2 / scale))  # about 2 px once scaled down
    cv2.rectangle(img, box[:2], box[2:], colour, thick)


def draw_strip(panels: Sequence[Panel], title: str, path: Path) -> None:
    write_png(strip_image(panels, title), path)
