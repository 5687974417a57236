"""An episode's MCAP log: the world as `simulate` logs it (scene, transforms, events), and
per decision the frame it used, the segments perceived on it (Foxglove ImageAnnotations: each
block's outline and name, the block chosen in white, what moved unexpectedly in red), the step
(decision, predicted fall set, what moved) and, last, the episode itself."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import cv2

from ..perception.blocks import Calibration, SeenBlock
from ..sim.log import McapLog, stamp
from ..sim.recorder import JPEG_QUALITY, Recorder
from ..sim.world import World
from .look import Look

WHITE = {"r": 1.0, "g": 1.0, "b": 1.0, "a": 1.0}
RED = {"r": 0.9, "g": 0.15, "b": 0.15, "a": 1.0}
GREY = {"r": 0.8, "g": 0.8, "b": 0.8, "a": 1.0}
CLEAR = {"r": 0.0, "g": 0.0, "b": 0.0, "a": 0.0}
LABEL_BACK = {"r": 0.0, "g": 0.0, "b": 0.0, "a": 0.6}


class EpisodeLog:
    def __init__(self, path: Path, manifest: dict[str, Any], world: World, cal: Calibration):
        self.world, self.cal = world, cal
        self.path = path
        self.mcap = McapLog(path, manifest, episode=True)
        # no video: the frames that matter are the decisions'; the 3D scene shows the drive
        self.recorder = Recorder(world, self.mcap, images=False)
        world.on_step = self.recorder

    def decision(self, look: Look, chosen: str | None, surprised: tuple[str, ...]) -> None:
        """The frame a decision was made on, and what was perceived on it."""
        t = self.world.time
        ok, jpeg = cv2.imencode(".jpg", look.rgb[:, :, ::-1], [cv2.IMWRITE_JPEG_QUALITY,
                                                              JPEG_QUALITY])  # fmt: skip
        if ok:
            self.mcap.image(t, jpeg.tobytes(), "/camera/decision")
        points, texts = [], []
        for name, b in look.blocks.items():
            colour = WHITE if name == chosen else RED if name in surprised else GREY
            points.append({"timestamp": stamp(t), "type": 2, "points": self._corners(b),
                           "outline_color": colour, "outline_colors": [], "fill_color": CLEAR,
                           "thickness": 4.0 if colour is not GREY else 2.0})  # fmt: skip
            x0, y0 = self._px(b.x, b.top)
            texts.append({"timestamp": stamp(t), "position": {"x": x0 + 6, "y": y0 + 22},
                          "text": name, "font_size": 18.0, "text_color": colour,
                          "background_color": LABEL_BACK})  # fmt: skip
        self.mcap.write("/camera/decision/segments", t,
                        {"circles": [], "points": points, "texts": texts})  # fmt: skip

    def step(self, doc: dict[str, Any]) -> None:
        self.mcap.write("/disasm/step", self.world.time, doc)

    def finish(self, episode: dict[str, Any]) -> None:
        self.recorder.record()
        self.recorder.close()
        self.mcap.write("/disasm/episode", self.world.time, episode)
        self.mcap.close()

    def abandon(self) -> None:
        self.recorder.close()
        self.mcap.abandon()

    def _px(self, x: float, z: float) -> tuple[float, float]:
        return (x - self.cal.x_left) * self.cal.px_per_m, (self.cal.z_top - z) * self.cal.px_per_m

    def _corners(self, b: SeenBlock) -> list[dict[str, float]]:
        corners = ((b.x, b.top), (b.right, b.top), (b.right, b.z), (b.x, b.z))
        return [dict(zip(("x", "y"), self._px(x, z), strict=True)) for x, z in corners]
