"""PD against `optimal`: time and analyzer calls, side by side, as the fall set grows.

1. Targets of generated piles whose fall set (QS) has 4 ... 12 blocks: up to three per size,
   PD with a budget (calls and seconds), optimal without one. Both must agree.
2. A worst case for PD: a plank on the target with n boxes on it, each safe to take off in
   any order: PD tries orderings (n! of them), optimal sets (2^n).
3. optimal alone: the bottom block with the largest fall set of generated piles of 50-100
   blocks, and a bottom block of a 45-block brick wall (target < 1 s).
"""

from __future__ import annotations

import statistics
import sys
import time
from collections import defaultdict
from functools import partial

from disasm.experiment.generate import Draw, draw_scene
from disasm.model.relations import Pile, relations_of
from disasm.model.scene import Block, Scene
from disasm.planning import pile_dec
from disasm.planning.optimal import optimal
from disasm.reasoning import ANALYZERS

QS = ANALYZERS["qs"]
PD_CALLS, PD_SECONDS = 200_000, 10.0
WALL_TARGET_S = 1.0


def timed(fn):
    t = time.perf_counter()
    result = fn()
    return result, time.perf_counter() - t


def targets_by_fall_size(sizes: range, per_size: int = 3, max_piles: int = 400):
    """(pile, block) pairs from generated piles, grouped by |fall(b, B) \\ {b}| under QS."""
    found: dict[int, list[tuple[Pile, str]]] = defaultdict(list)
    for index in range(max_piles):
        pile = Pile.of(relations_of(draw_scene(11, index, Draw((12, 40)))))
        for b in pile.ordered(pile.present):
            n = len(QS.falls(pile, b))
            if n in sizes and len(found[n]) < per_size:
                found[n].append((pile, b))
        if all(len(found[n]) >= per_size for n in sizes):
            break
    return found


def compare(pile: Pile, b: str):
    pd, t_pd = timed(lambda: pile_dec(b, pile, QS, max_calls=PD_CALLS, max_seconds=PD_SECONDS,
                                      keep_failed=False))  # fmt: skip
    opt, t_opt = timed(lambda: optimal(b, pile, QS))
    if not pd.exhausted:
        assert pd.sequence == opt.sequence, (b, pd.sequence, opt.sequence)
    return pd, t_pd, opt, t_opt


def fall_size_table() -> None:
    print("1. generated piles: PD (budget 200k calls / 10 s) and optimal, QS, medians")
    print(" |fall|  targets   PD time     PD calls   optimal time  optimal calls  time ratio"
          "  calls ratio")  # fmt: skip
    for n, cases in sorted(targets_by_fall_size(range(4, 13)).items()):
        rows = [compare(p, b) for p, b in cases]
        t_pd = statistics.median(r[1] for r in rows)
        t_opt = statistics.median(r[3] for r in rows)
        c_pd = statistics.median(r[0].analyzer_calls for r in rows)
        c_opt = statistics.median(r[2].analyzer_calls for r in rows)
        over = sum(r[0].exhausted for r in rows)
        flag = f"  ({over} PD over budget)" if over else ""
        ratio_t, ratio_c = t_pd / max(t_opt, 1e-9), c_pd / max(c_opt, 1)
        print(
            f" {n:>6}  {len(rows):>7}  {t_pd * 1000:8.1f} ms  {c_pd:>9.0f}  "
            f"{t_opt * 1000:10.1f} ms  {c_opt:>13.0f}  {ratio_t:>9.0f}x  {ratio_c:>10.1f}x{flag}"
        )


def plank(n: int) -> Scene:
    """The target t, a plank p on it, and n boxes on the plank."""
    blocks = [Block("t", 0.0, 0.0, 0.4 * n, 0.2, 5.0, "#c8a064"),
              Block("p", 0.0, 0.2, 0.4 * n, 0.05, 1.0, "#8fb3d9")]  # fmt: skip
    blocks += [Block(f"x{i}", 0.4 * i + 0.05, 0.25, 0.3, 0.2, 1.0, "#d98f8f") for i in range(n)]
    return Scene(name=f"plank{n}", blocks=tuple(blocks))


def worst_case_table() -> None:
    print("2. a plank with n boxes on the target: PD's orderings against optimal's sets")
    print("      n   PD time     PD calls   optimal time  optimal calls")
    for n in (3, 5, 7, 8, 9):
        pile = Pile.of(relations_of(plank(n)))
        pd, t_pd, opt, t_opt = compare(pile, "t")
        over = " (over budget)" if pd.exhausted else ""
        print(
            f" {n:>6}  {t_pd * 1000:8.1f} ms  {pd.analyzer_calls:>9}  {t_opt * 1000:10.1f} ms"
            f"  {opt.analyzer_calls:>13}{over}"
        )


def brick_wall(courses: int = 9, bricks: int = 5, bond: str = "stack") -> Scene:
    w, h = 0.4, 0.2
    blocks = []
    for c in range(courses):
        xs = [(i * w, w) for i in range(bricks)]
        if bond == "running" and c % 2:
            xs = [(0.0, w / 2), *[(w / 2 + i * w, w) for i in range(bricks - 1)],
                  (w / 2 + (bricks - 1) * w, w / 2)]  # fmt: skip
        for x, width in xs:
            blocks.append(Block(f"b{len(blocks) + 1}", round(x, 3), round(c * h, 3), width, h,
                                round(30 * width * h, 3), "#c8a064"))  # fmt: skip
    return Scene(name=f"wall_{bond}", blocks=tuple(blocks))


def large_table() -> None:
    print("3. optimal alone on large piles (QS)")
    print(" pile               blocks  target  |fall|  length   time        calls")
    for index in range(4):
        scene = draw_scene(12, index, Draw((50, 100), "packed"))
        pile = Pile.of(relations_of(scene))
        bottom = [b.name for b in scene.blocks if b.z == 0.0]
        b = max(bottom, key=lambda x: (len(QS.falls(pile, x)), x))
        opt, t = timed(partial(optimal, b, pile, QS, max_seconds=60))
        length = len(opt.sequence) if opt.sequence else "-"
        print(
            f" {scene.name:<18} {len(scene.blocks):>6}  {b:>6}  {len(opt.falls):>6}  {length!s:>6}"
            f"  {t * 1000:8.1f} ms  {opt.analyzer_calls:>6}"
        )
    for bond in ("stack", "running"):
        scene = brick_wall(bond=bond)
        pile = Pile.of(relations_of(scene))
        b = "b3"  # the middle of the bottom course
        opt, t = timed(partial(optimal, b, pile, QS, max_seconds=60))
        verdict = "ok" if t < WALL_TARGET_S else "MISSED"
        length = len(opt.sequence) if opt.sequence else "-"
        print(
            f" {scene.name:<18} {len(scene.blocks):>6}  {b:>6}  {len(opt.falls):>6}  {length!s:>6}"
            f"  {t * 1000:8.1f} ms  {opt.analyzer_calls:>6}   target {WALL_TARGET_S:.0f} s  "
            f"ratio {t / WALL_TARGET_S:.3f}  {verdict}"
        )


def main() -> int:
    fall_size_table()
    print()
    worst_case_table()
    print()
    large_table()
    return 0


if __name__ == "__main__":
    sys.exit(main())
