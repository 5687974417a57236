"""Simulation speed on C2 against the targets of issue #3 (simulated s per wall s).

- vanish mode, no logging: target >= 10x real time
- arm mode, logged (MCAP with front-camera frames): target >= 2x real time
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")

from disasm.model.scene_file import load_scene
from disasm.sim.runner import simulate

ROOT = Path(__file__).resolve().parent.parent
CASES = [  # (label, mode, sequence, log, target ratio)
    ("vanish b6, no log", "vanish", ["b6"], False, 10.0),
    ("vanish b10 (collapse), no log", "vanish", ["b10"], False, None),
    ("vanish b6, logged", "vanish", ["b6"], True, None),
    ("arm b6, no log", "arm", ["b6"], False, None),
    ("arm b6, logged", "arm", ["b6"], True, 2.0),
]


def main() -> None:
    scene = load_scene(ROOT / "scenes" / "c2.yaml")
    with tempfile.TemporaryDirectory() as tmp:
        for i, (label, mode, seq, log, target) in enumerate(CASES):
            r = simulate(scene, seq, mode, out_dir=Path(tmp) / str(i), log=log)  # type: ignore[arg-type]
            ratio = r.sim_seconds / r.wall_seconds
            text = (
                f"{label:<32} {r.sim_seconds:6.1f} s sim in {r.wall_seconds:5.1f} s wall: "
                f"{ratio:5.1f}x"
            )
            if target is not None:
                text += f"   target >= {target:.0f}x   {'ok' if ratio >= target else 'MISSED'}"
            print(text, flush=True)


if __name__ == "__main__":
    main()
