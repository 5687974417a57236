"""Segmentation speed against the target of issue #4: one 1280x960 frame in under 50 ms."""

from __future__ import annotations

import os
import time
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")

from disasm.model.scene_file import load_scene
from disasm.perception import segment as vision
from disasm.sim.camera import render_front

ROOT = Path(__file__).resolve().parent.parent
TARGET_S = 0.050


def main() -> None:
    for name in ("c1", "c2", "c3"):
        image = render_front(load_scene(ROOT / "scenes" / f"{name}.yaml"))
        h, w = image.rgb.shape[:2]
        times = []
        for _ in range(10):
            t = time.perf_counter()
            vision.segment(
                image.rgb, vision.seam_px(image.view.px_per_m), vision.inset_px(image.view.px_per_m)
            )
            times.append(time.perf_counter() - t)
        best, median = min(times), sorted(times)[len(times) // 2]
        verdict = "ok" if median < TARGET_S else "MISSED"
        timing = f"median {median * 1000:6.1f} ms (best {best * 1000:5.1f})"
        target = f"target {TARGET_S * 1000:.0f} ms   ratio {median / TARGET_S:4.2f}   {verdict}"
        print(f"segment {name} ({w}x{h})          {timing}   {target}")


if __name__ == "__main__":
    main()
