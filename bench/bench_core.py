"""Speed of the reasoning core against the targets of issue #2 (times and ratios).

- QS for all 45 blocks of C1-C3, once relations are built: target < 10 ms in total.
- `disasm plan scenes/c2.yaml` (the whole table) from a cold start: target < 1 s, and (issue 25)
  at most 2x a bare `python -c "import numpy, yaml"` measured beside it.
- The relations of C1-C3 from the geometry: target <= 3 ms together (issue 25), with the ratio
  to the bitmap path they must equal.
"""

from __future__ import annotations

import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

from disasm.model.relations import Pile, relations_of, relations_of_bitmap
from disasm.model.scene_file import load_scene
from disasm.planning import pile_dec
from disasm.reasoning import QS

ROOT = Path(__file__).resolve().parent.parent
QS_TARGET_S = 0.010
COLD_TARGET_S = 1.0
GEOMETRY_TARGET_S = 0.003
COLD_RATIO_TARGET = 2.0


def best_of(fn, repeat: int) -> float:
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return min(times)


def line(what: str, seconds: float, target: float | None = None) -> None:
    if target is None:
        print(f"{what:<52} {seconds * 1000:9.2f} ms")
    else:
        verdict = "ok" if seconds < target else "MISSED"
        print(f"{what:<52} {seconds * 1000:9.2f} ms   target {target * 1000:.0f} ms   "
              f"ratio {seconds / target:5.2f}   {verdict}")  # fmt: skip


def main() -> None:
    scenes = [load_scene(ROOT / "scenes" / f"{n}.yaml") for n in ("c1", "c2", "c3")]
    raster = best_of(lambda: [relations_of_bitmap(s) for s in scenes], 5)
    line("relations of C1-C3 through the bitmap (rasterise + lies_on)", raster)
    geometry = best_of(lambda: [relations_of(s) for s in scenes], 20)
    line("relations of C1-C3 from the geometry", geometry, GEOMETRY_TARGET_S)
    print(f"{'  the geometry against the bitmap':<52} {raster / geometry:9.0f} x faster")
    piles = [Pile.of(relations_of(s)) for s in scenes]
    qs = QS()

    def all_blocks() -> None:
        for pile in piles:
            for b in pile.present:
                qs.falls(pile, b)

    line("QS for all 45 blocks of C1-C3", best_of(all_blocks, 50), QS_TARGET_S)
    line("PD for C2/b2 (13 QS calls)", best_of(lambda: pile_dec("b2", piles[1], qs), 50))
    cmd = [sys.executable, "-m", "disasm", "plan", str(ROOT / "scenes" / "c2.yaml")]
    bare_cmd = [sys.executable, "-c", "import numpy, yaml"]
    # as on a user's machine: Python caches compiled modules (a CI or sandbox may turn that
    # off with PYTHONDONTWRITEBYTECODE, which would time compiling disasm's own sources), and
    # one run first writes the cache; the two commands alternate, so both see the same load
    env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
    subprocess.run(cmd, check=True, capture_output=True, env=env)
    runs, bare = [], []
    for _ in range(9):
        for command, times in ((cmd, runs), (bare_cmd, bare)):
            t = time.perf_counter()
            subprocess.run(command, check=True, capture_output=True, env=env)
            times.append(time.perf_counter() - t)
    cold = statistics.median(runs)
    line("disasm plan scenes/c2.yaml, cold start (median of 9)", cold, COLD_TARGET_S)
    ratio = cold / statistics.median(bare)
    verdict = "ok" if ratio <= COLD_RATIO_TARGET else "MISSED"
    label = '  against python -c "import numpy, yaml"'
    print(f"{label:<52} {ratio:9.2f} x      target {COLD_RATIO_TARGET:.0f} x   {verdict}")


if __name__ == "__main__":
    main()
