"""A collapse mechanism drawn over the pile: the pulled block outlined, the falling blocks
hatched (as `pile.draw_pile` draws them), an arrow per falling block for the velocity of its mass
centre, and a ring on the point each one turns about."""

from __future__ import annotations

from pathlib import Path

import cv2

from ..model.bitmap import rasterize
from ..model.contacts import Contacts
from ..model.relations import Pile
from ..model.scene import Scene
from ..reasoning.mechanism import Mechanism
from .draw import arrow, text, write_png
from .pile import MARGIN_PX, draw_pile, image_point, pile_image

VELOCITY_COLOR = (160, 40, 40)  # BGR dark blue
PIVOT_COLOR = (20, 20, 20)
ARROW_M = 0.25  # a unit velocity is drawn this long, in metres


def draw_mechanism(scene: Scene, mechanism: Mechanism, path: Path, target: str) -> None:
    """Write the picture of `mechanism` (what pulling `target` sets in motion) to `path`."""
    bitmap = rasterize(scene)
    img = pile_image(scene, target, mechanism.falls, bitmap)
    blocks = {b.name: b for b in scene.blocks}
    for name in sorted(mechanism.falls):
        b = blocks[name]
        vx, vz, _ = mechanism.velocity[name]
        cx, cz = b.x + b.w / 2, b.z + b.h / 2
        # a block too slow to show a direction (it moves only because others do) gets a dot
        arrow(
            img,
            image_point(bitmap, cx, cz),
            image_point(bitmap, cx + ARROW_M * vx, cz + ARROW_M * vz),
            VELOCITY_COLOR,
            3,
            14,
        )
        pivot = mechanism.pivots.get(name)
        if pivot is not None:
            cv2.circle(img, image_point(bitmap, *pivot), 9, PIVOT_COLOR, 2, cv2.LINE_AA)
    note = (f"arrows: velocity of each falling block's mass centre; rings: the points they turn "
            f"about; the mass centre drops {-mechanism.rate:.3f} per unit of motion")  # fmt: skip
    img = cv2.copyMakeBorder(img, 0, 30, 0, 0, cv2.BORDER_CONSTANT, value=(250, 250, 250))
    text(img, note, (MARGIN_PX, img.shape[0] - 12), 0.5)
    write_png(img, path)


def draw_verdict(scene: Scene, pile: Pile, analyzer: object, path: Path,
                 target: str | None, falls: tuple[str, ...]) -> None:  # fmt: skip
    """`disasm plan --png`: the pile, the target and its fall set; for a mechanism analyzer
    with a target that brings something down, the mechanism too. A pile in depth gets its
    three views (`views.draw_views`)."""
    from ..reasoning.mechanism import LP

    if isinstance(pile.relations, Contacts):  # a pile in depth
        from .views import draw_views

        draw_views(scene, pile.relations, path, target, falls)
        return
    if target is not None and falls and isinstance(analyzer, LP):
        draw_mechanism(scene, analyzer.mechanism(pile, target), path, target)
    else:
        draw_pile(scene, path, target=target, falls=falls)
