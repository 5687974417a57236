"""lp asked near the pull against the whole pile's LPs, on every pull of a 240-carton wall of
`make bench` (issue 25; reasoning/local.py): the bonded one, or (issue 33) the straight one.

For each reading (lp's margin, and the exact one of lp-nominal) and each of the wall's 240
cartons, the pull is answered by `LocalKinematics` and by `Kinematics` (the whole pile's two
LPs, about 5 s a pull). This prints every pull where the two differ in the verdict, the fall
set, or the rate (beyond 1e-8), the pulls the local one gave back to the whole pile, and the
times. It takes about 40 minutes.

    .venv/bin/python bench/local_check.py [--wall bonded|straight] [--readings robust,exact]
                                          [--workers 2]
"""

from __future__ import annotations

import argparse
import time
from multiprocessing import Pool

from disasm.experiment.walls import bonded_wall, straight_wall
from disasm.model.contacts import contacts_of
from disasm.provenance import versions
from disasm.reasoning.local import LocalKinematics
from disasm.reasoning.mechanism import LP, Kinematics
from disasm.reasoning.statics import reading

WALLS = {"bonded": bonded_wall, "straight": straight_wall}


def check(job: tuple[str, str, int, int]) -> tuple[str, list[str], int, float, float]:
    """One worker's share of a reading's pulls: (reading, differences, pulls the local LPs
    gave back, seconds local, seconds whole)."""
    which, kind, part, parts = job
    wall = WALLS[which]()
    con = contacts_of(wall)
    mu, delta = reading(con, kind, LP().friction_factor, LP().delta_m)
    local, whole = LocalKinematics(con, mu, 0.0, delta), Kinematics(con, mu, 0.0, delta)
    out, t_local, t_whole = [], 0.0, 0.0
    for b in wall.names[part::parts]:
        alive = frozenset(wall.names) - {b}
        t = time.perf_counter()
        mine = local.collapse(alive)
        t_local += time.perf_counter() - t
        t = time.perf_counter()
        theirs = whole.collapse(alive)
        t_whole += time.perf_counter() - t
        if mine.falls != theirs.falls or abs(mine.rate - theirs.rate) > 1e-8:
            out.append(f"{kind} {b}: near {sorted(mine.falls)} ({mine.rate:.3e}), whole "
                       f"{sorted(theirs.falls)} ({theirs.rate:.3e})")  # fmt: skip
    return kind, out, local.handed_back, t_local, t_whole


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--wall", choices=tuple(WALLS), default="bonded")
    parser.add_argument("--readings", default="robust,exact")
    parser.add_argument("--workers", type=int, default=2)
    args = parser.parse_args()
    kinds = args.readings.split(",")
    jobs = [(args.wall, k, part, args.workers) for k in kinds for part in range(args.workers)]
    with Pool(args.workers) as pool:
        results = pool.map(check, jobs)
    for kind in kinds:
        mine = [r for r in results if r[0] == kind]
        differences = [d for r in mine for d in r[1]]
        print(f"{kind}: 240 pulls, {len(differences)} differences, "
              f"{sum(r[2] for r in mine)} given back to the whole pile; local "
              f"{sum(r[3] for r in mine) / 240 * 1000:.1f} ms a pull, whole "
              f"{sum(r[4] for r in mine) / 240 * 1000:.0f} ms")  # fmt: skip
        for d in differences:
            print("  " + d)
    print(versions())


if __name__ == "__main__":
    main()
