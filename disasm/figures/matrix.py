"""An evaluation's pictures: the classification matrix of each configuration (the paper's Fig. 3: a
row per pulled block, a column per block) and the analyzers side by side."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import cv2
import numpy as np

from ..experiment.results import Config, Evaluation, cell, outcome
from .draw import FONT, centred, text, write_png

CELL_PX = 34
LABEL_PX = 56
TITLE_PX = 44
LEGEND_PX = 64
OUTCOME_PX = 150  # the column naming each row's outcome
# BGR
HIT = (80, 175, 76)  # predicted and seen
MISS = (60, 60, 220)  # seen but not predicted
OVER = (220, 140, 40)  # predicted but not seen
PULLED = (70, 70, 70)
ERROR = (170, 170, 170)
GRID = (215, 215, 215)
INK = (30, 30, 30)


def draw_matrix(config: Config, title: str, path: Path) -> None:
    names = config.scene.names
    n = len(names)
    width = LABEL_PX + n * CELL_PX + OUTCOME_PX
    height = TITLE_PX + LABEL_PX + n * CELL_PX + LEGEND_PX
    img = np.full((height, width, 3), 255, np.uint8)
    text(img, title, (12, 28), 0.6, INK, 1)
    top = TITLE_PX + LABEL_PX
    text(img, "row: the block pulled out; column: a block predicted to fall or seen falling",
         (12, TITLE_PX + 12), 0.42, INK)  # fmt: skip
    colours = {"hit": HIT, "miss": MISS, "over": OVER, "pulled": PULLED}
    for j, name in enumerate(names):
        x = LABEL_PX + j * CELL_PX
        centred(img, name, (x + CELL_PX // 2, top - 14), 0.45, INK)
    for i, trial in enumerate(config.trials):
        y = top + i * CELL_PX
        centred(img, trial.block, (LABEL_PX // 2, y + CELL_PX // 2), 0.45, INK)
        for j, name in enumerate(names):
            x = LABEL_PX + j * CELL_PX
            kind = "error" if trial.error and name != trial.block else cell(trial, name)
            colour = ERROR if kind == "error" else colours.get(kind)
            if colour:
                cv2.rectangle(img, (x + 1, y + 1), (x + CELL_PX - 2, y + CELL_PX - 2), colour, -1)
            cv2.rectangle(img, (x, y), (x + CELL_PX - 1, y + CELL_PX - 1), GRID, 1)
            symbol = {"hit": "+", "miss": "-"}.get(kind)
            if symbol:
                centred(img, symbol, (x + CELL_PX // 2, y + CELL_PX // 2), 0.6, (255, 255, 255), 2)
        text(img, outcome(trial), (LABEL_PX + n * CELL_PX + 10, y + CELL_PX // 2 + 5), 0.45, INK)
    _legend(img, top + n * CELL_PX + 20)
    write_png(img, path)


def draw_comparison(ev: Evaluation, path: Path) -> None:
    """Left, one bar per analyzer: its trials split into exact, other hits, over-cautious and
    dangerous, in the matrices' colours. Right, the errors alone on their own scale: the
    dangerous sliver is what matters and is too thin to see on the left."""
    rows = ev.comparison()
    width, bar_h, left, panel = 1180, 34, 150, 880
    img = np.full((TITLE_PX + len(rows) * (bar_h + 14) + LEGEND_PX, width, 3), 255, np.uint8)
    text(img, f"{ev.suite}: analyzers vs MuJoCo ({ev.mode})", (12, 28), 0.6, INK, 2)
    parts = (
        ("exact", HIT), ("fall, other set", GRID), ("over-cautious", OVER), ("dangerous", MISS),
    )  # fmt: skip
    for i, (name, c) in enumerate(rows.items()):
        y = TITLE_PX + i * (bar_h + 14)
        other = c["trials"] - c["exact"] - c["over_cautious"] - c["dangerous"]
        values = (c["exact"], other, c["over_cautious"], c["dangerous"])
        text(img, name, (12, y + 23), 0.55, INK, 1)
        x = float(left)
        for (_, colour), v in zip(parts, values, strict=True):
            w = (panel - left - 20) * v / max(c["trials"], 1)
            cv2.rectangle(img, (round(x), y), (round(x + w), y + bar_h), colour, -1)
            x += w
        note = f"{c['exact']} exact of {c['trials']}"
        text(img, note, (left + 8, y + 22), 0.45, INK, 1)
        _error_bars(img, c, y, bar_h, panel, width, rows)
    text(img, "errors (count)", (panel, TITLE_PX - 4), 0.45, INK, 1)
    y = img.shape[0] - LEGEND_PX + 24
    x = left
    for label, colour in parts:
        cv2.rectangle(img, (x, y - 12), (x + 16, y + 4), colour, -1)
        text(img, label, (x + 22, y + 2), 0.45, INK, 1)
        x += 40 + 9 * len(label)
    write_png(img, path)


def _error_bars(
    img: np.ndarray, c: dict[str, Any], y: int, bar_h: int, x0: int, width: int,
    rows: dict[str, dict[str, Any]],
) -> None:  # fmt: skip
    """Dangerous and over-cautious counts of one analyzer, scaled to the largest of all."""
    top = max(max(r["dangerous"], r["over_cautious"]) for r in rows.values()) or 1
    span = width - x0 - 60
    for k, (key, colour) in enumerate((("dangerous", MISS), ("over_cautious", OVER))):
        yy = y + k * (bar_h // 2)
        w = round(span * c[key] / top)
        cv2.rectangle(img, (x0, yy + 1), (x0 + w, yy + bar_h // 2 - 1), colour, -1)
        text(img, str(c[key]), (x0 + w + 6, yy + bar_h // 2 - 3), 0.45, INK, 1)


def _legend(img: np.ndarray, y: int) -> None:
    x = 12
    for colour, label in (
        (HIT, "+ fall predicted and seen"),
        (MISS, "- seen, not predicted"),
        (OVER, "predicted, not seen"),
        (PULLED, "pulled block"),
    ):
        cv2.rectangle(img, (x, y), (x + 16, y + 16), colour, -1)
        text(img, label, (x + 22, y + 13), 0.42, INK)
        x += 30 + cv2.getTextSize(label, FONT, 0.42, 1)[0][0]
