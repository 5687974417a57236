"""Speed of the readings that do not know the masses (issue 26), as times and ratios.

- lp-robust, one call on a 20-block pile told density masses and the range 0.5-2: target
  <= 20 ms; beside it lp told the same masses without a range, lp-sampled (5 draws), and the
  ratio of the whole call to HiGHS's own `run` inside it;
- sim, one call (the pile as told simulated without the block), the reference they are
  compared with.

The piles are `generate`'s draws (seed 3, 20 blocks; not simulated, statics needs no rest), as
`make benchmark-masses` tells them: density 110 kg/m^3 x volume, each block 0.5-2x that.
"""

from __future__ import annotations

import time

from disasm.experiment.generate import Draw, draw_scene
from disasm.model.geometry import geometric_relations
from disasm.model.masses import parse_masses, told
from disasm.model.relations import Pile
from disasm.reasoning import ANALYZERS, LP, RobustLP, SampledLP

from bench_core import line  # isort: skip (bench/ is the script's folder)
from bench_statics import per_call  # isort: skip

ROBUST_TARGET_S = 0.020
PILES = 4


def piles(blocks: int = 20) -> list[Pile]:
    knowledge = parse_masses("density:110", "0.5,2")
    out, index = [], 0
    while len(out) < PILES:
        scene = draw_scene(3, index, Draw((blocks, blocks)))
        index += 1
        out.append(Pile.of(told(geometric_relations(scene), scene, knowledge)))
    return out


def solver(analyzer) -> float:  # type: ignore[no-untyped-def]
    return sum(getattr(m, "solver_seconds", 0.0) for _, m in analyzer._models.values())


def main() -> None:
    group = piles()
    robust = RobustLP()
    call = per_call(robust, group)
    before, t = solver(robust), time.perf_counter()
    per_call(robust, group, rounds=1)
    whole, inside = time.perf_counter() - t, solver(robust) - before
    line("lp-robust, one call, 20 blocks, range 0.5-2", call, ROBUST_TARGET_S)
    print(f"  whole call / HiGHS run() inside it    {whole / inside:9.2f}")
    unranged = [Pile.of(_without_ranges(p.relations)) for p in group]
    line("  lp, the same masses, no range", per_call(LP(), unranged))
    line("  lp-sampled, 5 draws", per_call(SampledLP(), group))
    sim = ANALYZERS["sim"]
    start = time.perf_counter()
    pile = group[0]
    for b in sorted(pile.present)[:5]:
        sim.falls(pile, b)
    line("sim, one call (MuJoCo, the pile as told)", (time.perf_counter() - start) / 5)


def _without_ranges(rel):  # type: ignore[no-untyped-def]
    from dataclasses import replace

    return replace(rel, mass_range={})


if __name__ == "__main__":
    main()
