"""How the eye reads a picture it did not render: every style of `perception.foreign`, with the
boxes it read drawn over it (green outline: found, IoU >= 0.8 with a true box; red: wrong)."""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np

from ..errors import DisasmError
from ..model.scene import Scene
from .draw import write_png

PANEL_WIDTH_PX = 560
FOUND, WRONG = (60, 200, 60), (40, 40, 230)  # BGR


def style_sheet(scene: Scene, styles: tuple[str, ...], path: Path) -> None:
    """One panel per style, two per row: the picture as drawn, the boxes read outlined."""
    panels = [_panel(scene, s) for s in styles]
    height = max(p.shape[0] for p in panels)
    padded = [cv2.copyMakeBorder(p, 0, height - p.shape[0], 0, 0, cv2.BORDER_CONSTANT,
                                 value=(255, 255, 255)) for p in panels]  # fmt: skip
    if len(padded) % 2:
        padded.append(np.full_like(padded[0], 255))
    rows = [np.hstack(padded[i : i + 2]) for i in range(0, len(padded), 2)]
    write_png(np.vstack(rows), path)


def _panel(scene: Scene, style: str) -> np.ndarray:
    from ..experiment.eyesight import FOUND_IOU, as_given, iou
    from ..perception.foreign import draw_picture
    from ..perception.picture import scene_from_rgb

    rgb, ppm, (x_left, z_top) = as_given(draw_picture(scene, style))
    img = np.ascontiguousarray(rgb[:, :, ::-1])
    try:
        seen = scene_from_rgb(rgb, ppm, (x_left, z_top)).scene.blocks
        verdict = ""
    except DisasmError:
        seen, verdict = (), " (refused)"
    for b in seen:
        good = max(iou(t, b) for t in scene.blocks) >= FOUND_IOU
        c0, c1 = round((b.x - x_left) * ppm), round((b.right - x_left) * ppm) - 1
        r0, r1 = round((z_top - b.top) * ppm), round((z_top - b.z) * ppm) - 1
        cv2.rectangle(img, (c0, r0), (c1, r1), FOUND if good else WRONG, 2 if ppm >= 200 else 1)
    scale = PANEL_WIDTH_PX / img.shape[1]
    img = cv2.resize(img, (PANEL_WIDTH_PX, round(img.shape[0] * scale)),
                     interpolation=cv2.INTER_AREA)  # fmt: skip
    img = cv2.copyMakeBorder(img, 30, 6, 6, 6, cv2.BORDER_CONSTANT, value=(255, 255, 255))
    cv2.putText(img, style + verdict, (8, 22), cv2.FONT_HERSHEY_SIMPLEX, 0.7, (30, 30, 30), 2,
                cv2.LINE_AA)  # fmt: skip
    return img


def angled_sheet(scene: Scene, path: Path) -> None:
    """MuJoCo's perspective front camera on `scene` in the cardboard look: the render as the
    camera saw it, and beside it the picture rectified by its calibration with the segments
    read outlined and named (what `perceive SCENE --look cardboard` writes)."""
    from ..perception.angled import angled_report, labels_picture
    from ..sim.params import DEFAULT, with_look

    doc = angled_report(scene, with_look(DEFAULT, "cardboard"))
    panels = []
    for img, title in ((cv2.cvtColor(doc.rgb, cv2.COLOR_RGB2BGR), "as the camera saw it"),
                       (labels_picture(doc), "rectified, the segments read")):  # fmt: skip
        scale = PANEL_WIDTH_PX / img.shape[1]
        img = cv2.resize(img, (PANEL_WIDTH_PX, round(img.shape[0] * scale)),
                         interpolation=cv2.INTER_AREA)  # fmt: skip
        img = cv2.copyMakeBorder(img, 30, 6, 6, 6, cv2.BORDER_CONSTANT, value=(255, 255, 255))
        cv2.putText(img, title, (8, 22), cv2.FONT_HERSHEY_SIMPLEX, 0.7, (30, 30, 30), 2,
                    cv2.LINE_AA)  # fmt: skip
        panels.append(img)
    height = max(p.shape[0] for p in panels)
    write_png(np.hstack([cv2.copyMakeBorder(p, 0, height - p.shape[0], 0, 0,
                                            cv2.BORDER_CONSTANT, value=(255, 255, 255))
                         for p in panels]), path)  # fmt: skip
