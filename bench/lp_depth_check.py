"""lp read in depth against lp in the plane, on the 200 piles of `make benchmark` (issue 25).

A 2D pile is a pile in depth whose blocks all span the scene's depth, so the 3D mechanism LP
(`admissible.rows_in_depth`) can read it too. This prints every (pile, pulled block, reading)
where the two disagree on the verdict or the fall set, with both answers; `lp` keeps the 2D LP
for 2D piles only if there are none (docs/depth.md).

    .venv/bin/python bench/lp_depth_check.py [--piles 200] [--workers 2]
"""

from __future__ import annotations

import argparse
import time
from multiprocessing import Pool

from disasm.experiment.generate import Draw, pile_at_rest
from disasm.model.contacts import contacts_of
from disasm.model.relations import Pile, relations_of
from disasm.provenance import versions
from disasm.reasoning.mechanism import LP

READINGS = {"lp": LP(), "lp-nominal": LP(name="lp-nominal", robust=False)}


def check(index: int) -> tuple[int, list[str], float, float]:
    scene = pile_at_rest(0, index, Draw(blocks=(8, 20)), 200).scene
    flat, deep = Pile.of(relations_of(scene)), Pile.of(contacts_of(scene))
    differences, t_flat, t_deep = [], 0.0, 0.0
    for name, lp in READINGS.items():
        for b in scene.names:
            start = time.perf_counter()
            plane = lp.falls(flat, b)
            t_flat += time.perf_counter() - start
            start = time.perf_counter()
            depth = lp.falls(deep, b)
            t_deep += time.perf_counter() - start
            if plane != depth:
                differences.append(f"{scene.name} {b} {name}: plane {sorted(plane)}, "
                                   f"depth {sorted(depth)}")  # fmt: skip
    return index, differences, t_flat, t_deep


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--piles", type=int, default=200)
    parser.add_argument("--workers", type=int, default=2)
    args = parser.parse_args()
    with Pool(args.workers) as pool:
        results = sorted(pool.map(check, range(args.piles)))
    differences = [d for _, ds, _, _ in results for d in ds]
    t_flat = sum(r[2] for r in results)
    t_deep = sum(r[3] for r in results)
    print(f"lp in the plane and in depth on {args.piles} benchmark piles (seed 0, 8..20 blocks),"
          f" both readings: {len(differences)} differences; total time plane {t_flat:.2f} s, "
          f"depth {t_deep:.2f} s")  # fmt: skip
    for d in differences:
        print("  " + d)
    v = versions()
    print("versions: " + ", ".join(f"{k} {v[k]}" for k in sorted(v)))


if __name__ == "__main__":
    main()
