"""The paper's whole experiment against its targets: `disasm evaluate all-configs` (perceived
predictions, PD verification, one MCAP per run) in arm mode in under 5 minutes (issue #5), and
in vanish mode in at most half the 10.9 s it took before each pile was settled once and runs
shared their beginnings (issue 16; measured on 2026-12-17 on the host where the target was set,
with the locked versions).

Runs the real command in a subprocess, so start-up, worker spawning and report writing count.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

TARGETS_S = {"vanish": 10.9 / 2, "arm": 300.0}


def timed(mode: str) -> tuple[float, int, int]:
    env = {**os.environ, "MUJOCO_GL": os.environ.get("MUJOCO_GL", "egl")}
    disasm = Path(sys.executable).with_name("disasm")
    with tempfile.TemporaryDirectory() as tmp:
        start = time.perf_counter()
        subprocess.run(
            [str(disasm), "evaluate", "all-configs", "--mode", mode, "--out", tmp],
            check=True, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
        )  # fmt: skip
        wall = time.perf_counter() - start
        about = json.loads((Path(tmp) / "manifest.json").read_text())
    return wall, about["runs"], about["workers"]


def main() -> None:
    for mode, target in TARGETS_S.items():
        wall, runs, workers = timed(mode)
        verdict = "ok" if wall <= target else "MISSED"
        print(
            f"evaluate all-configs ({mode}, {runs} runs, {workers} workers)   {wall:6.1f} s   "
            f"target <= {target:.1f} s   ratio {wall / target:.2f}   {verdict}",
            flush=True,
        )


if __name__ == "__main__":
    main()
