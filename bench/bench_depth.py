"""Speed in depth against the targets of issues 25 and 33, as times and ratios.

- the contacts of a 240-box wall (10 columns x 8 layers x 3 rows): target <= 20 ms;
- one lp call on a 30-box wall: target <= 10 ms; on the 240-box wall: <= 150 ms;
- beside each, the ratio of the whole call to HiGHS's own `run` inside it, and the time to
  build the pile's models once (PD asks hundreds of questions of one build);
- issue 33: every pull of two 240-carton walls, the bonded one and one stacked straight (0.3 m
  cubes, 10 x 3 x 8, `walls.straight_wall`, whose pulls drop columns): the 95th percentile of
  a call <= 150 ms, and `disasm plan WALL --analyzer lp`, the survey of every block, <= 60 s.

A call is one block pulled with the verdict's cache empty, the pile's models built, as in
bench_statics.py, and every block of every pile is pulled. The 30-box walls are `generate
--style wall3d`'s (seed 3); the 240-box wall is `walls.bonded_wall`, a running bond of 0.4 x
0.4 x 0.3 m cartons three rows deep, on which lp asks its LPs near the pull
(reasoning/local.py). Beside it, for scale, three of its pulls asked of the whole pile's LPs.
"""

from __future__ import annotations

import time

from disasm.experiment.generate import WALL_STYLE, Draw, draw_scene
from disasm.experiment.walls import bonded_wall, straight_wall
from disasm.model.contacts import contacts_of
from disasm.model.relations import Pile
from disasm.model.scene import Scene
from disasm.reasoning.mechanism import LP, Kinematics
from disasm.reasoning.statics import reading

from bench_core import best_of, line  # isort: skip (bench/ is the script's folder)
from bench_statics import per_call, solver_seconds  # isort: skip

CONTACTS_TARGET_S = 0.020
CALL_TARGETS_S = {30: 0.010, 240: 0.150}
P95_TARGET_S = 0.150  # a pull of a 240-carton wall, straight or bonded (issue 33)
SURVEY_TARGET_S = 60.0  # plan WALL --analyzer lp: every block's verdict


def walls(blocks: int, count: int = 3) -> list[Scene]:
    out, index = [], 0
    while len(out) < count:
        scene = draw_scene(3, index, Draw((blocks - 2, blocks + 2), WALL_STYLE))
        index += 1
        if len(scene.blocks) == blocks:
            out.append(scene)
    return out


def main() -> None:
    big = bonded_wall()
    assert len(big.blocks) == 240
    line("contacts of a 240-box wall (10 x 8 x 3)", best_of(lambda: contacts_of(big), 5),
         CONTACTS_TARGET_S)  # fmt: skip
    for blocks, target in CALL_TARGETS_S.items():
        group = [Pile.of(contacts_of(s)) for s in ([big] if blocks == 240 else walls(blocks))]
        lp = LP()
        start = time.perf_counter()
        for pile in group:  # build the models (one per pile and reading)
            lp.falls(pile, min(pile.present))
        build = (time.perf_counter() - start) / len(group)
        call = per_call(lp, group, rounds=3 if blocks < 100 else 1)
        before, t = solver_seconds(lp), time.perf_counter()
        per_call(lp, group, rounds=1)
        whole, solver = time.perf_counter() - t, solver_seconds(lp) - before
        line(f"lp in depth, one call, {blocks}-box wall", call, target)
        print(f"  whole call / HiGHS run() inside it    {whole / solver:9.2f}    "
              f"(HiGHS {solver / (whole / call) * 1000:.2f} ms per call)")  # fmt: skip
        line("  building its models once", build)
    whole_pile(big)
    for wall in (big, straight_wall()):
        every_pull(wall)
    whole_pile(straight_wall(), ("b1", "b41", "b81"))


def every_pull(wall: Scene) -> None:
    """Issue 33's targets: every pull of the wall (the verdict's cache empty, the models kept),
    its 95th percentile and its worst, and the survey from the command line."""
    import os
    import subprocess
    import sys
    import tempfile
    from pathlib import Path

    from disasm.model.scene_write import scene_yaml

    pile, lp = Pile.of(contacts_of(wall)), LP()
    lp.falls(pile, wall.names[0])
    times = []
    for b in wall.names:
        lp._cache.clear()
        t = time.perf_counter()
        lp.falls(pile, b)
        times.append(time.perf_counter() - t)
    times.sort()
    name = f"{wall.name} ({len(wall.blocks)} cartons)"
    line(f"lp in depth, every pull of the {name}, p95", times[int(0.95 * len(times))],
         P95_TARGET_S)  # fmt: skip
    line("  median", times[len(times) // 2])
    line("  worst", times[-1])
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / f"{wall.name}.yaml"
        path.write_text(scene_yaml(wall))
        disasm = Path(sys.executable).with_name("disasm")
        t = time.perf_counter()
        subprocess.run([str(disasm), "plan", str(path), "--analyzer", "lp"], check=True,
                       capture_output=True, env={**os.environ})  # fmt: skip
        line(f"  disasm plan (every block's verdict), {wall.name}", time.perf_counter() - t,
             SURVEY_TARGET_S)  # fmt: skip


def whole_pile(big: Scene, pulls: tuple[str, ...] = ("b1", "b41", "b161")) -> None:
    """Three pulls of a 240-box wall asked of the whole pile's LPs (`Kinematics`), as lp
    asked them before it asked near the pull (on the bonded wall: one that drops a carton, two
    that do not; on the straight one, three that drop a column)."""
    con = contacts_of(big)
    mu, delta = reading(con, "robust", LP().friction_factor, LP().delta_m)
    start = time.perf_counter()
    whole = Kinematics(con, mu, 0.0, delta)
    build = time.perf_counter() - start
    start = time.perf_counter()
    for b in pulls:
        whole.collapse(frozenset(big.names) - {b})
    line(f"  {big.name}: the whole pile's LPs instead, one call",
         (time.perf_counter() - start) / len(pulls))  # fmt: skip
    line("    building them once", build)


if __name__ == "__main__":
    main()
