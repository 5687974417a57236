"""A collapse mechanism drawn over the pile: the pulled block outlined, the falling blocks
hatched (as `pile.draw_pile` draws them), an arrow per falling block for the velocity of its mass
centre, and a ring on the point each one turns about."""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np

from ..bitmap import rasterize
from ..reasoning.mechanism import Mechanism
from ..scene import Scene
from .draw import text, write_png
from .pile import MARGIN_PX, MAX_WIDTH_PX, draw_pile, pile_image

VELOCITY_COLOR = (160, 40, 40)  # BGR dark blue
PIVOT_COLOR = (20, 20, 20)
ARROW_M = 0.25  # a unit velocity is drawn this long, in metres


def draw_mechanism(scene: Scene, mechanism: Mechanism, path: Path, target: str) -> None:
    """Write the picture of `mechanism` (what pulling `target` sets in motion) to `path`."""
    bitmap = rasterize(scene)
    scale = min(1.0, MAX_WIDTH_PX / bitmap.labels.shape[1])
    img = pile_image(scene, target, mechanism.falls)

    def px(x: float, z: float) -> tuple[int, int]:
        col = (x - bitmap.x0) * bitmap.px_per_m * scale + MARGIN_PX
        row = (bitmap.labels.shape[0] - (z - bitmap.z0) * bitmap.px_per_m) * scale + MARGIN_PX + 30
        return round(col), round(row)

    blocks = {b.name: b for b in scene.blocks}
    for name in sorted(mechanism.falls):
        b = blocks[name]
        vx, vz, _ = mechanism.velocity[name]
        start = px(b.x + b.w / 2, b.z + b.h / 2)
        end = px(b.x + b.w / 2 + ARROW_M * vx, b.z + b.h / 2 + ARROW_M * vz)
        length = float(np.hypot(end[0] - start[0], end[1] - start[1]))
        if length < 2:  # too slow to show a direction (it moves only because others do)
            cv2.circle(img, start, 4, VELOCITY_COLOR, -1, cv2.LINE_AA)
        else:  # the head 14 px long, or the whole of a short arrow
            tip = min(1.0, 14 / length)
            cv2.arrowedLine(img, start, end, VELOCITY_COLOR, 3, cv2.LINE_AA, tipLength=tip)
        pivot = mechanism.pivots.get(name)
        if pivot is not None:
            cv2.circle(img, px(*pivot), 9, PIVOT_COLOR, 2, cv2.LINE_AA)
    note = (f"arrows: velocity of each falling block's mass centre; rings: the points they turn "
            f"about; the mass centre drops {-mechanism.rate:.3f} per unit of motion")  # fmt: skip
    img = cv2.copyMakeBorder(img, 0, 30, 0, 0, cv2.BORDER_CONSTANT, value=(250, 250, 250))
    text(img, note, (MARGIN_PX, img.shape[0] - 12), 0.5)
    write_png(img, path)


def draw_verdict(scene: Scene, pile: object, analyzer: object, path: Path,
                 target: str | None, falls: tuple[str, ...]) -> None:  # fmt: skip
    """`disasm plan --png`: the pile, the target and its fall set; for a mechanism analyzer
    with a target that brings something down, the mechanism too."""
    from ..reasoning.mechanism import LP

    if target is not None and falls and isinstance(analyzer, LP):
        draw_mechanism(scene, analyzer.mechanism(pile, target), path, target)
    else:
        draw_pile(scene, path, target=target, falls=falls)
