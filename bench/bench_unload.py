"""Unload episodes on C2 in real time (issue 15): simulated seconds per wall second, the look's
cost beside it.

- vanish mode, logged (episode.mcap, episode.json, report.md, strip.png): target >= 2x real time
- where the wall time goes: one look (render, segment, read the relations)
- the host's speed, as a yardstick: `simulate c2 --block b6 --mode vanish --no-log`, which ran
  at 12-24x real time where the targets were set (docs/simulation.md); on a host that runs it
  slower, the episodes' ratios scale with it
"""

from __future__ import annotations

import os
import tempfile
import time
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")

from disasm import api
from disasm.model.scene_file import load_scene
from disasm.provenance import version_text
from disasm.sim.runner import simulate, start_world
from disasm.unload.look import Eye

CASES = [  # (label, target, analyzer, target ratio)
    ("c2 --target b2 (lp), logged", "b2", "lp", 2.0),
    ("c2 everything (qs), logged", None, "qs", 2.0),
    ("c2 everything (lp-nominal), logged", None, "lp-nominal", None),
]


YARDSTICK_X = 12.0  # simulate c2 b6, vanish, no log, where the targets were set (the low end)


def main() -> None:
    print(version_text())
    scene = load_scene("c2")
    run = simulate(scene, ["b6"], "vanish", log=False)
    host = run.sim_seconds / run.wall_seconds
    print(
        f"yardstick: simulate c2 b6 (vanish, no log) {host:.1f}x real time; "
        f"{YARDSTICK_X:.0f}x or more where the targets were set",
        flush=True,
    )
    with tempfile.TemporaryDirectory() as tmp:
        for i, (label, target, analyzer, goal) in enumerate(CASES):
            e = api.unload(scene, target, analyzer, out_dir=Path(tmp) / str(i))
            ratio = e.sim_s / e.wall_s
            text = (f"{label:<36} {len(e.steps):2d} pulls, {e.sim_s:5.1f} s sim in "
                    f"{e.wall_s:5.1f} s wall: {ratio:4.1f}x")  # fmt: skip
            if goal is not None:
                text += f"   target >= {goal:.0f}x   {'ok' if ratio >= goal else 'MISSED'}"
                scaled = ratio * max(1.0, YARDSTICK_X / host)
                text += f"   (host-scaled {scaled:.1f}x)"
            print(text, flush=True)
    world, _ = start_world(scene, arm=False)
    eye = Eye(world, 100.0, scene.depth)
    previous = {b.name: b for b in scene.blocks}
    eye.look(previous)
    times = []
    for _ in range(5):
        t = time.perf_counter()
        eye.look(previous)
        times.append(time.perf_counter() - t)
    eye.close()
    print(f"one look at C2 (1280x960: render, segment, track, relations): "
          f"{1000 * sorted(times)[2]:.0f} ms median of 5")  # fmt: skip


if __name__ == "__main__":
    main()
