"""How far perception can be trusted: relation accuracy against pixel noise, blur and c.

For every combination of noise sigma, blur kernel and tolerance c, over the given scenes and
a few noise seeds: does the perceived lies_on relation equal the geometric one, how many of
its pairs are right (precision, recall), and does QS reach the same verdict for every block?
Written as sweep.png (heatmaps, noise x blur, one panel per c) and sweep.md (the table).
"""

from __future__ import annotations

import dataclasses
import itertools
import json
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..atomic import write_text
from ..model.relations import Pile, Relations, relations_from_bitmap, relations_of
from ..model.scene import Scene, source_files
from ..outputs import claim
from ..reasoning import QS
from ..sim.camera import render_front
from ..sim.params import DEFAULT, SimParams
from .segment import degrade, identify, inset_px, seam_px, segment

NOISE = (0.0, 5.0, 10.0, 20.0, 40.0)  # sigma, on the 0-255 scale
BLUR = (0, 3, 5, 9)  # Gaussian kernel, pixels (0: none)
TOLERANCE = (2, 3, 4, 6)  # c, pixels
SEEDS = (0, 1)


@dataclass(frozen=True)
class Cell:
    noise: float
    blur: int
    c: int
    trials: int
    exact: float  # share of trials whose perceived lies_on equals the geometric one
    precision: float
    recall: float
    verdicts: float  # share of blocks whose QS fall set equals the geometric one
    min_iou_match: float  # lowest match IoU of any found block (1.0: every outline exact)


def sweep(
    scenes: Sequence[Scene],
    progress: Callable[[str], None] | None = None,
    params: SimParams = DEFAULT,
) -> list[Cell]:
    """Run the whole grid; each scene is rendered once and degraded per cell."""
    cells: dict[tuple[float, int, int], list[dict[str, float]]] = {}
    qs = QS()
    for scene in scenes:
        image = render_front(scene, params)
        masses = {b.name: b.mass for b in scene.blocks}
        truth = {c: _truth(scene, c, qs) for c in TOLERANCE}
        for noise, blur, seed in itertools.product(NOISE, BLUR, SEEDS):
            if progress:
                progress(f"{scene.name}: noise {noise:g}, blur {blur}, seed {seed}")
            rgb = degrade(image.rgb, noise, blur, np.random.default_rng(seed))
            perception = identify(
                segment(rgb, seam_px(image.view.px_per_m), inset_px(image.view.px_per_m)),
                scene,
                image.view,
            )
            for c in TOLERANCE:
                rel = (
                    relations_from_bitmap(perception.bitmap, masses, c)
                    if perception.bitmap.names
                    else None
                )
                cells.setdefault((noise, blur, c), []).append(_score(rel, truth[c], perception, qs))
    return [_cell(key, rows) for key, rows in sorted(cells.items())]


def _truth(scene: Scene, c: int, qs: QS) -> tuple[set[tuple[str, str]], dict[str, frozenset[str]]]:
    rel = relations_of(dataclasses.replace(scene, tolerance_px=c))
    pile = Pile.of(rel)
    return set(rel.pairs()), {b: qs.falls(pile, b) for b in scene.names}


def _score(rel: Relations | None, truth, perception, qs: QS) -> dict[str, float]:
    pairs, falls = truth
    seen = set(rel.pairs()) if rel else set()
    agree = 0
    if rel is not None and not perception.missing:
        pile = Pile.of(rel)
        agree = sum(qs.falls(pile, b) == f for b, f in falls.items())
    return {
        "exact": float(seen == pairs and not perception.missing),
        "precision": len(seen & pairs) / len(seen) if seen else 0.0,
        "recall": len(seen & pairs) / len(pairs),
        "verdicts": agree / len(falls),
        "min_iou": min(perception.match_iou.values(), default=0.0),
    }


def _cell(key: tuple[float, int, int], rows: list[dict[str, float]]) -> Cell:
    mean = {k: float(np.mean([r[k] for r in rows])) for k in rows[0]}
    worst = float(min(r["min_iou"] for r in rows))
    return Cell(
        *key, len(rows), mean["exact"], mean["precision"], mean["recall"], mean["verdicts"], worst
    )


# ----------------------------------------------------------------------------- outputs


def table(cells: list[Cell]) -> str:
    """Markdown: one row per (noise, blur); per c, relations exact % / QS verdicts agree %."""
    head = (
        "| noise σ | blur px | "
        + " | ".join(f"c = {c}: exact / verdicts" for c in TOLERANCE)
        + " | lowest IoU |"
    )
    lines = [head, "|" + "---|" * (3 + len(TOLERANCE))]
    by = {(x.noise, x.blur, x.c): x for x in cells}
    for noise, blur in itertools.product(NOISE, BLUR):
        cells_c = [by[(noise, blur, c)] for c in TOLERANCE]
        row = [f"{x.exact * 100:.0f} % / {x.verdicts * 100:.0f} %" for x in cells_c]
        iou = by[(noise, blur, TOLERANCE[0])].min_iou_match
        lines.append(f"| {noise:g} | {blur} | " + " | ".join(row) + f" | {iou:.3f} |")
    return "\n".join(lines) + "\n"


def write(cells: list[Cell], folder: Path, scenes: Sequence[Scene]) -> str:
    """sweep.png, sweep.md and sweep.json into `folder`; returns sweep.md's text."""
    from ..figures.sweep import draw  # the picture imports this module's axes

    draw(cells, folder / "sweep.png")
    names = ", ".join(s.name for s in scenes)
    intro = (f"# Perception robustness ({names}; {len(SEEDS)} noise seeds per cell)\n\n"
             "exact: the perceived lies_on relation equals the geometric one (every block found);\n"
             "verdicts: blocks whose QS fall set equals the geometric one.\n\n")  # fmt: skip
    markdown = intro + table(cells)
    write_text(folder / "sweep.md", markdown)
    write_text(folder / "sweep.json", json.dumps([dataclasses.asdict(c) for c in cells],
                                                 indent=1) + "\n")  # fmt: skip
    return markdown


def sweep_into(
    scenes: Sequence[Scene], out_dir: Path, params: SimParams = DEFAULT,
    progress: Callable[[str], None] | None = None,
) -> str:  # fmt: skip
    """The whole study, written into `out_dir` (sweep.png, sweep.md, sweep.json); returns
    sweep.md's text."""
    with claim(out_dir, ("sweep.png", "sweep.md", "sweep.json"), command="disasm perceive --sweep",
               inputs=source_files(scenes)):  # fmt: skip
        return write(sweep(scenes, progress, params), out_dir, scenes)
