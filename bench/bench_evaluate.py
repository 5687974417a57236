"""The paper's whole experiment against the target of issue #5: `disasm evaluate all-configs`
(arm mode, perceived predictions, PD verification, one MCAP per run) in under 5 minutes.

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

TARGET_S = 300.0


def main() -> None:
    env = {**os.environ, "MUJOCO_GL": os.environ.get("MUJOCO_GL", "egl")}
    disasm = Path(sys.executable).with_name("disasm")
    with tempfile.TemporaryDirectory() as tmp:
        start = time.perf_counter()
        subprocess.run(
            [str(disasm), "evaluate", "all-configs", "--out", tmp],
            check=True, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
        )  # fmt: skip
        wall = time.perf_counter() - start
        runs = json.loads((Path(tmp) / "manifest.json").read_text())["runs"]
        workers = json.loads((Path(tmp) / "manifest.json").read_text())["workers"]
    verdict = "ok" if wall < TARGET_S else "MISSED"
    print(
        f"evaluate all-configs (arm, {runs} runs, {workers} workers)   {wall:6.1f} s   "
        f"target < {TARGET_S:.0f} s   ratio {wall / TARGET_S:.2f}   {verdict}",
        flush=True,
    )


if __name__ == "__main__":
    main()
