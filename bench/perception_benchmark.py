"""`make perception-benchmark`: the eye on pictures it did not render (issue 24's yardstick).

C1-C3, the first 50 piles of generate's draw (seed 0, 8..20 blocks) and four of each hand-built
family (seesaw, cantilever, bridge, corbel, table: `experiment/families`), each drawn in every
style of `disasm.perception.foreign` and read back as `disasm perceive` reads a user's picture
(the perspective style through its camera, as `--camera` does). Prints the table per style; the
count that must be 0 is "confident wrong". With --figure PATH, also draws C2 in every style with
the boxes read outlined (docs/img/foreign_styles.png).

Then MuJoCo's own renders in the cardboard look, C1-C3 and 50 generated piles (seed 0), through
the orthographic front camera and the perspective one 10 degrees off-axis (rectified by its
calibration): how many have their relations exact.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from disasm.experiment.eyesight import benchmark, cardboard_renders, table
from disasm.experiment.families import family_piles
from disasm.experiment.generate import Draw, draw_scene
from disasm.model.scene_file import load_scene
from disasm.perception.foreign import STYLES
from disasm.provenance import version_text


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--figure", type=Path, help="also draw C2 in every style here (PNG)")
    parser.add_argument(
        "--angled-figure",
        type=Path,
        help="also draw C3 through MuJoCo's perspective camera here (PNG)",
    )
    args = parser.parse_args()
    piles = [load_scene(n) for n in ("c1", "c2", "c3")]
    piles += [draw_scene(0, k, Draw((8, 20), "mixed")) for k in range(50)]
    piles += family_piles(4)
    start = time.perf_counter()
    readings = benchmark(piles)
    print(f"perception on foreign pictures: {len(readings)} pictures of {len(piles)} piles "
          f"in {time.perf_counter() - start:.0f} s")  # fmt: skip
    print("\n".join(table(readings)))
    for r in readings:
        if r.outcome != "right":
            print(f"  {r.pile} {r.style}: {r.outcome}{': ' + r.why if r.why else ''}")
    renders = [load_scene(n) for n in ("c1", "c2", "c3")]
    renders += [draw_scene(0, k, Draw()) for k in range(50)]
    for angled, camera in ((False, "orthographic front camera"),
                           (True, "perspective front camera, 10 degrees off-axis")):  # fmt: skip
        start = time.perf_counter()
        read = cardboard_renders(renders, angled)
        exact = sum(not why for _, why in read)
        print(f"MuJoCo cardboard renders, {camera}: relations exact on {exact} of {len(read)} "
              f"piles ({time.perf_counter() - start:.0f} s)")  # fmt: skip
        for pile, why in read:
            if why:
                print(f"  {pile}: {why}")
    if args.figure:
        from disasm.figures.eyesight import style_sheet

        style_sheet(load_scene("c2"), STYLES, args.figure)
        print(f"wrote {args.figure}")
    if args.angled_figure:
        from disasm.figures.eyesight import angled_sheet

        angled_sheet(load_scene("c3"), args.angled_figure)
        print(f"wrote {args.angled_figure}")
    print(version_text().splitlines()[0], file=sys.stderr)


if __name__ == "__main__":
    main()
