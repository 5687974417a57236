"""The perception sweep as heat maps: the share of trials whose perceived relations are exact, and
whose QS verdicts agree, over noise (rows) and blur (columns), one panel per tolerance c."""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np

from ..perception.sweep import BLUR, NOISE, TOLERANCE, Cell
from .draw import write_png

CELL_PX = 54
LABEL_PX = 70


def draw(cells: list[Cell], path: Path) -> None:
    """Two rows of heatmaps (relations exact, QS verdicts agree), one column per c."""
    panels = []
    for metric, title in (
        ("exact", "perceived lies_on = geometric"),
        ("verdicts", "QS verdicts agree"),
    ):
        row = [_panel(cells, c, metric, f"{title}, c = {c}") for c in TOLERANCE]
        panels.append(cv2.hconcat(row))
    img = cv2.vconcat(panels)
    header = np.full((40, img.shape[1], 3), 255, np.uint8)
    title = "perception robustness: share of trials, rows = noise sigma, columns = blur (px)"
    cv2.putText(header, title,
                (10, 27), cv2.FONT_HERSHEY_SIMPLEX, 0.6, (0, 0, 0), 1, cv2.LINE_AA)  # fmt: skip
    write_png(cv2.vconcat([header, img]), path)


def _panel(cells: list[Cell], c: int, metric: str, title: str) -> np.ndarray:
    h = LABEL_PX + CELL_PX * len(NOISE) + 10
    w = LABEL_PX + CELL_PX * len(BLUR) + 20
    img = np.full((h, w, 3), 255, np.uint8)
    cv2.putText(img, title, (6, 20), cv2.FONT_HERSHEY_SIMPLEX, 0.42, (0, 0, 0), 1, cv2.LINE_AA)
    by_key = {(x.noise, x.blur): x for x in cells if x.c == c}
    for j, blur in enumerate(BLUR):
        cv2.putText(img, str(blur), (LABEL_PX + j * CELL_PX + 20, LABEL_PX - 10),
                    cv2.FONT_HERSHEY_SIMPLEX, 0.45, (0, 0, 0), 1, cv2.LINE_AA)  # fmt: skip
    for i, noise in enumerate(NOISE):
        y = LABEL_PX + i * CELL_PX
        cv2.putText(
            img,
            f"{noise:g}",
            (20, y + 32),
            cv2.FONT_HERSHEY_SIMPLEX,
            0.45,
            (0, 0, 0),
            1,
            cv2.LINE_AA,
        )
        for j, blur in enumerate(BLUR):
            value = getattr(by_key[(noise, blur)], metric)
            x = LABEL_PX + j * CELL_PX
            color = (int(70 + 30 * value), int(70 + 150 * value), int(225 - 145 * value))  # BGR
            cv2.rectangle(img, (x, y), (x + CELL_PX - 2, y + CELL_PX - 2), color, -1)
            cv2.putText(img, f"{value * 100:.0f}", (x + 12, y + 32), cv2.FONT_HERSHEY_SIMPLEX, 0.5,
                        (0, 0, 0), 1, cv2.LINE_AA)  # fmt: skip
    return img
