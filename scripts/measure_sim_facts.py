"""Pull every block of C1-C3 in MuJoCo (both modes) and print what moved beside QS's prediction.

Used to fill the simulation column of docs/paper-facts.md; `disasm evaluate` (issue 5) turns
the same measurement into classification matrices.  Usage: python scripts/measure_sim_facts.py
"""

from __future__ import annotations

import json
import os
import sys
import tempfile
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")


def trial(args: tuple[str, str, str]) -> tuple[str, str, str, list[str], list[str]]:
    from disasm.scene import load_scene
    from disasm.sim.runner import simulate

    name, block, mode = args
    with tempfile.TemporaryDirectory() as tmp:
        r = simulate(load_scene(name), [block], mode, out_dir=Path(tmp), log=False)  # type: ignore[arg-type]
    touched = sorted({b for s in r.steps for b in s.arm_contacts})
    return name, block, mode, list(r.moved), touched


def main() -> None:
    from disasm.reasoning import QS
    from disasm.relations import Pile, relations_of
    from disasm.scene import load_scene

    modes = sys.argv[1:] or ["vanish", "arm"]
    jobs = [(n, f"b{i}", m) for n in ("c1", "c2", "c3") for i in range(1, 16) for m in modes]
    with ProcessPoolExecutor(max_workers=os.cpu_count()) as pool:
        results = list(pool.map(trial, jobs))
    qs = {}
    for n in ("c1", "c2", "c3"):
        pile = Pile.of(relations_of(load_scene(n)))
        qs[n] = {b: sorted(QS().falls(pile, b), key=pile.relations.order.get) for b in pile.present}
    out = {}
    for name, block, mode, moved, touched in results:
        out.setdefault(name, {}).setdefault(block, {"qs": qs[name][block]})[mode] = moved
        if touched:
            out[name][block][f"{mode}_arm_touched"] = touched
    print(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
