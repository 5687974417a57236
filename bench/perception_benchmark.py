"""`make perception-benchmark`: the eye on pictures it did not render (issue 24's yardstick).

C1-C3 and the first 50 piles of generate's draw (seed 0, 8..20 blocks), each drawn in the six
styles of `disasm.perception.foreign` (318 pictures) and read back as `disasm perceive` reads a
user's picture. Prints the table per style; the count that must reach 0 is "confident wrong".
"""

from __future__ import annotations

import sys
import time

from disasm.experiment.eyesight import benchmark, table
from disasm.experiment.generate import Draw, draw_scene
from disasm.provenance import version_text
from disasm.scene_file import load_scene


def main() -> None:
    piles = [load_scene(n) for n in ("c1", "c2", "c3")]
    piles += [draw_scene(0, k, Draw((8, 20), "mixed")) for k in range(50)]
    start = time.perf_counter()
    readings = benchmark(piles)
    print(f"perception on foreign pictures: {len(readings)} pictures of {len(piles)} piles "
          f"in {time.perf_counter() - start:.0f} s")  # fmt: skip
    print("\n".join(table(readings)))
    print(version_text().splitlines()[0], file=sys.stderr)


if __name__ == "__main__":
    main()
