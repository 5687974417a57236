"""Speed of `lp` (the collapse mechanism) against the targets of issue #14, as times and ratios.

- one lp call on a 20-block pile: target <= 2 ms (lp-maxset, the MILP reading, took about 8 ms
  on the machine the target was set on; its time in the same run is printed as the yardstick);
- one lp call on a 100-block pile: target < 20 ms (a running-bond brick wall of 105 bricks);
- beside each, the ratio of the whole call to HiGHS's own `run` inside it: the limit, what is
  left of the call once the solver's time is taken out.

A call is one block pulled with the verdict's cache empty (the pile's HiGHS models stay built,
as they do for PD's hundreds of questions). Every block of every pile is asked once per round.
"""

from __future__ import annotations

import statistics
import time

from disasm.experiment.generate import Draw, draw_scene
from disasm.model.relations import Pile, relations_of
from disasm.reasoning import ANALYZERS

from bench_planners import brick_wall  # isort: skip (bench/ is the script's folder)

TARGETS_S = {20: 0.002, 100: 0.020}
PILES = 3  # generated 20-block piles
MAXSET_THEN_S = 0.008  # lp-maxset's call where the targets were set (issue #14: "about 8 ms")


def piles(blocks: int) -> list[Pile]:
    if blocks == 100:
        return [Pile.of(relations_of(brick_wall(10, 10, "running")))]
    out: list[Pile] = []
    index = 0
    while len(out) < PILES:
        scene = draw_scene(14, index, Draw((blocks, blocks), "packed"))
        index += 1
        if len(scene.blocks) == blocks:
            out.append(Pile.of(relations_of(scene)))
    return out


def solver_seconds(analyzer) -> float:  # type: ignore[no-untyped-def]
    """Time spent inside HiGHS's run() by every model the analyzer holds."""
    return sum(model.solver_seconds for _, model in analyzer._models.values())


def per_call(analyzer, group: list[Pile], rounds: int = 3) -> float:  # type: ignore[no-untyped-def]
    """The median over rounds of the mean time of one call (cache cleared, models kept)."""
    for pile in group:  # build the models
        analyzer.falls(pile, min(pile.present))
    means = []
    for _ in range(rounds):
        calls, t = 0, time.perf_counter()
        for pile in group:
            for b in sorted(pile.present):
                analyzer._cache.clear()
                analyzer.falls(pile, b)
                calls += 1
        means.append((time.perf_counter() - t) / calls)
    return statistics.median(means)


def main() -> None:
    lp, maxset = ANALYZERS["lp"], ANALYZERS["lp-maxset"]
    slower = 1.0  # this machine against the one the targets were set on (lp-maxset: 8 ms)
    for blocks, target in TARGETS_S.items():
        group = piles(blocks)
        call = per_call(lp, group, rounds=3 if blocks == 20 else 1)
        calls = sum(len(p.present) for p in group)
        before, t = solver_seconds(lp), time.perf_counter()
        per_call(lp, group, rounds=1)
        whole, solver = time.perf_counter() - t, solver_seconds(lp) - before
        verdict = "ok" if call < target else "MISSED"
        size = len(group[0].present)
        print(f"lp, one call, {size}-block pile {call * 1000:9.2f} ms   target "
              f"{target * 1000:.0f} ms   ratio {call / target:5.2f}   {verdict}")  # fmt: skip
        print(f"  whole call / HiGHS run() inside it    {whole / solver:9.2f}    "
              f"(HiGHS {solver / calls * 1000:.2f} ms per call)")  # fmt: skip
        if blocks == 20:
            old = per_call(maxset, group, rounds=1)
            slower = old / MAXSET_THEN_S
            print(f"  lp-maxset (MILP), same piles          {old * 1000:9.2f} ms   "
                  f"lp / lp-maxset {call / old:5.2f}   (at the target: 2 / 8 = 0.25)")  # fmt: skip
        scaled = call / slower
        print(f"  on the target's machine ({slower:.1f}x faster)  {scaled * 1000:9.2f} ms   "
              f"{'ok' if scaled < target else 'MISSED'}")  # fmt: skip


if __name__ == "__main__":
    main()
