"""How well the eye reads pictures it did not render (issue 24): `make perception-benchmark`.

Every pile is drawn in every style of `perception.foreign` and read back by `perceive`'s path
(`scene_from_rgb`, with the drawing's calibration, as a user would give it). A reading is
**right** when every block is found (rectangle IoU >= 0.8), nothing is extra and the lies_on
relation equals the truth's; otherwise it was **refused** (one line, exit 2), **warned** (a
scene written with a warning), or a **confident wrong** scene: written with exit 0 and no
warning, the one outcome that must not happen.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Sequence
from dataclasses import asdict, dataclass

import numpy as np

from ..errors import DisasmError
from ..model.relations import GROUND, relations_of
from ..model.scene import Block, Scene
from ..perception.blocks import SceneSettings
from ..perception.foreign import STYLES, Drawn, draw_picture

FOUND_IOU = 0.8


@dataclass(frozen=True)
class Reading:
    pile: str
    style: str
    outcome: str  # right, refused, warned, confident wrong
    found: int  # truth blocks matched with IoU >= 0.8
    blocks: int  # truth blocks
    extra: int  # perceived blocks matched to none
    worst_edge_px: float | None  # over the matched blocks, in the picture's pixels
    why: str = ""  # the refusal or the first warning


def read_back(drawn: Drawn) -> Reading:
    """Read one drawn picture as `perceive` would, and score it against its truth."""
    from ..perception.picture import scene_from_rgb

    truth = drawn.truth
    settings = SceneSettings(name=truth.name, depth=truth.depth)
    try:
        rgb, ppm, origin = as_given(drawn)
        seen = scene_from_rgb(rgb, ppm, origin, settings)
    except DisasmError as exc:
        return Reading(truth.name, drawn.style, "refused", 0, len(truth.blocks), 0, None,
                       str(exc).splitlines()[0])  # fmt: skip
    pairs = {t.name: max(seen.scene.blocks, key=lambda s: iou(t, s)) for t in truth.blocks}
    found = {t: s for t, s in pairs.items() if iou(truth.block(t), s) >= FOUND_IOU}
    matched = {s.name for s in found.values()}
    extra = sum(s.name not in matched for s in seen.scene.blocks)
    edges = [_edge_m(truth.block(t), s) * ppm for t, s in found.items()]
    named = {s.name: t for t, s in found.items()}
    right = (len(found) == len(truth.blocks) and not extra
             and _lies_on(truth) == _lies_on(seen.scene, named))  # fmt: skip
    outcome = "right" if right else ("warned" if seen.warnings else "confident wrong")
    why = seen.warnings[0] if seen.warnings else ""
    return Reading(truth.name, drawn.style, outcome, len(found), len(truth.blocks), extra,
                   round(max(edges), 2) if edges else None, why)  # fmt: skip


def as_given(drawn: Drawn) -> tuple[np.ndarray, float, tuple[float, float]]:
    """The picture as `perceive` would have it, with its scale and origin: a perspective one
    rectified through its camera (as `--camera` does), any other as drawn."""
    if drawn.camera is None:
        return drawn.rgb, drawn.px_per_m, drawn.origin
    from ..perception.camera import rectify

    flat = rectify(drawn.rgb, drawn.camera)
    return flat.rgb, flat.px_per_m, flat.origin


def iou(a: Block, b: Block) -> float:
    w = min(a.right, b.right) - max(a.x, b.x)
    h = min(a.top, b.top) - max(a.z, b.z)
    inter = max(w, 0.0) * max(h, 0.0)
    return inter / (a.w * a.h + b.w * b.h - inter)


def _edge_m(a: Block, b: Block) -> float:
    return max(abs(a.x - b.x), abs(a.right - b.right), abs(a.z - b.z), abs(a.top - b.top))


def _lies_on(scene: Scene, names: dict[str, str] | None = None) -> set[tuple[str, str]]:
    """The lies_on pairs, renamed to the truth's names where `names` maps them."""
    rename = (lambda n: n if n == GROUND else names.get(n, "?" + n)) if names else (lambda n: n)
    return {(rename(u), rename(low)) for u, low in relations_of(scene).pairs()}


def benchmark(piles: Sequence[Scene], styles: Sequence[str] = STYLES,
              seed: int = 0) -> list[Reading]:  # fmt: skip
    """Every pile in every style, read back, in pile then style order."""
    return [read_back(draw_picture(p, s, seed)) for p in piles for s in styles]


def table(readings: Sequence[Reading]) -> list[str]:
    """The markdown table, one row per style."""
    out = ["| style | pictures | fully right | blocks found | extra | worst edge (px) | refused "
           "| warned | confident wrong |", "|---|---|---|---|---|---|---|---|---|"]  # fmt: skip
    for style in dict.fromkeys(r.style for r in readings):
        rows = [r for r in readings if r.style == style]
        n = Counter(r.outcome for r in rows)
        edges = [r.worst_edge_px for r in rows if r.worst_edge_px is not None]
        out.append(
            f"| {style} | {len(rows)} | {n['right']} | {sum(r.found for r in rows)} of "
            f"{sum(r.blocks for r in rows)} | {sum(r.extra for r in rows)} | "
            f"{max(edges) if edges else '-'} | {n['refused']} | {n['warned']} | "
            f"{n['confident wrong']} |"
        )
    return out


def cardboard_renders(piles: Sequence[Scene], angled: bool) -> list[tuple[str, str]]:
    """Each pile rendered by MuJoCo in the cardboard look, through the orthographic front camera
    or the perspective one (`angled`, rectified by its calibration), and read as a picture:
    (pile, "") when its relations are exact, (pile, what differed) otherwise."""
    from ..perception.seen import relations_seen
    from ..sim.params import DEFAULT, with_look

    params = with_look(DEFAULT, "cardboard")
    out = []
    for pile in piles:
        try:
            seen = set(relations_seen(pile, params, angled).pairs())
        except DisasmError as exc:
            out.append((pile.name, str(exc)))
            continue
        truth = set(relations_of(pile).pairs())
        wrong = sorted(truth ^ seen)
        out.append((pile.name, f"lies_on differs: {wrong}" if wrong else ""))
    return out


def summary(readings: Sequence[Reading]) -> dict[str, object]:
    return {"readings": [asdict(r) for r in readings], "table": table(readings)}
