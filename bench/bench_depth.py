"""Speed in depth against the targets of issue 25, as times and ratios.

- the contacts of a 240-box wall (10 columns x 8 layers x 3 rows): target <= 20 ms;
- one lp call on a 30-box wall: target <= 10 ms; on the 240-box wall: <= 150 ms;
- beside each, the ratio of the whole call to HiGHS's own `run` inside it, and the time to
  build the pile's models once (PD asks hundreds of questions of one build).

A call is one block pulled with the verdict's cache empty, the pile's HiGHS models built, as in
bench_statics.py. The 30-box walls are `generate --style wall3d`'s (seed 3); the 240-box wall is
a running bond of 0.4 x 0.4 x 0.3 m cartons, three rows deep.
"""

from __future__ import annotations

import time

from disasm.experiment.generate import WALL_STYLE, Draw, draw_scene
from disasm.model.contacts import contacts_of
from disasm.model.relations import Pile
from disasm.model.scene import Block, Scene
from disasm.reasoning.mechanism import LP

from bench_core import best_of, line  # isort: skip (bench/ is the script's folder)
from bench_statics import per_call, solver_seconds  # isort: skip

CONTACTS_TARGET_S = 0.020
CALL_TARGETS_S = {30: 0.010, 240: 0.150}
BIG_CALLS = 6  # calls timed on the 240-box wall (each block once would take minutes)


def bonded_wall(columns: int = 10, layers: int = 8, rows: int = 3) -> Scene:
    """A wall of cartons in running bond: odd layers shifted by half a carton."""
    w, d, h = 0.4, 0.4, 0.3
    blocks: list[Block] = []
    for layer in range(layers):
        xs = [(i * w, w) for i in range(columns)]
        if layer % 2:
            xs = [(0.0, w / 2), *[(w / 2 + i * w, w) for i in range(columns - 1)]]
        for row in range(rows):
            for x, width in xs:
                blocks.append(Block(f"b{len(blocks) + 1}", round(x, 3), round(layer * h, 3),
                                    width, h, 5.0, "#c8a064", y=round(row * d, 3)))  # fmt: skip
    return Scene(name="bonded_wall", blocks=tuple(blocks), depth=rows * d)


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
        scenes = [big] if blocks == 240 else walls(blocks)
        group = [Pile.of(contacts_of(s)) for s in scenes]
        lp = LP()
        start = time.perf_counter()
        for pile in group:  # build the models (one per pile and reading)
            lp.falls(pile, min(pile.present))
        build = (time.perf_counter() - start) / len(group)
        if blocks < 100:
            call = per_call(lp, group, rounds=3)
            before, t = solver_seconds(lp), time.perf_counter()
            per_call(lp, group, rounds=1)
            whole, solver = time.perf_counter() - t, solver_seconds(lp) - before
        else:  # a few pulls spread over the wall: each takes seconds
            before, t = solver_seconds(lp), time.perf_counter()
            for b in big.names[:: len(big.names) // BIG_CALLS]:
                lp._cache.clear()
                lp.falls(group[0], b)
            whole, solver = time.perf_counter() - t, solver_seconds(lp) - before
            call = whole / len(big.names[:: len(big.names) // BIG_CALLS])
        line(f"lp in depth, one call, {blocks}-box wall", call, target)
        print(f"  whole call / HiGHS run() inside it    {whole / solver:9.2f}    "
              f"(HiGHS {solver / (whole / call) * 1000:.2f} ms per call)")  # fmt: skip
        line("  building its models once", build)


if __name__ == "__main__":
    main()
