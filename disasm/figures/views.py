"""A pile in depth on paper: three views side by side (`plan --png`), and an oblique MuJoCo render
with the boxes coloured by the verdict (`plan --render`).

The views are orthographic, each painted far to near so that what is nearer hides what is
behind it, as a drawing of a wall would: the front (x-z, as the camera sees it), the side (y-z,
from the right, the camera on the left) and the top (x-y, from above, the camera at the
bottom). In each, the target is outlined in red and what falls is hatched in orange, where it
shows; lies_on arrows run from a block's centre to the middle of its contact patch in the front
and side views.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, replace
from pathlib import Path

import cv2
import numpy as np

from ..model.contacts import Contacts
from ..model.scene import GROUND, Scene
from .draw import arrow, bgr, centred, text, write_png
from .pile import ARROW_COLOR, BACKGROUND, GROUND_COLOR, _hatch, outline

VIEW_PX = 420  # the taller extent of the pile (z, or y on top) drawn this many pixels
MAX_VIEW_PX = 4 * VIEW_PX  # and its width at most this many
MARGIN = 40
CAPTION = 34
# (image axis -> box axis: x0/x1 index into the box's (x0, x1, y0, y1, z0, z1)), the axis the
# painter sorts by (far first) and its direction
VIEWS = {
    "front (x-z)": ((0, 4), 2, -1),  # across: x, up: z; nearest: smallest y
    "side (y-z, from the right)": ((2, 4), 0, 1),  # across: y, up: z; nearest: largest x
    "top (x-y, from above)": ((0, 2), 4, 1),  # across: x, up: y; nearest: highest top
}
RENDER_COLOURS = {"target": "#dc1e1e", "falls": "#ff8c00", "stays": "#c8c8c8"}


@dataclass(frozen=True)
class _View:
    labels: np.ndarray  # 0: empty, k + 1: block k
    origin: tuple[float, float]  # metres at the picture's bottom-left
    px_per_m: float

    def point(self, u: float, v: float) -> tuple[int, int]:
        rows = self.labels.shape[0]
        return (round((u - self.origin[0]) * self.px_per_m),
                round(rows - (v - self.origin[1]) * self.px_per_m))  # fmt: skip


def _paint(con: Contacts, axes: tuple[int, int], depth_axis: int, sign: int,
           px_per_m: float) -> _View:  # fmt: skip
    (a, b), names = axes, con.names
    u0 = min(con.box[n][a] for n in names)
    v0 = min(0.0, *(con.box[n][b] for n in names))
    u1 = max(con.box[n][a + 1] for n in names)
    v1 = max(con.box[n][b + 1] for n in names)
    labels = np.zeros((round((v1 - v0) * px_per_m), round((u1 - u0) * px_per_m)), np.int32)
    view = _View(labels, (u0, v0), px_per_m)
    # far first: by the near face along the depth axis, so the nearest face is painted last
    near = (
        (lambda n: con.box[n][depth_axis + 1]) if sign > 0 else (lambda n: -con.box[n][depth_axis])
    )
    for k, n in sorted(enumerate(names), key=lambda kn: near(kn[1])):
        box = con.box[n]
        (c0, r1), (c1, r0) = view.point(box[a], box[b]), view.point(box[a + 1], box[b + 1])
        labels[max(r0, 0) : r1, max(c0, 0) : c1] = k + 1
    return view


def _image(con: Contacts, scene: Scene, view: _View, title: str, target: str | None,
           falls: set[str], side_on: tuple[int, int] | None) -> np.ndarray:  # fmt: skip
    """One view; `side_on`, its axes when it looks along a horizontal (the front and the side:
    lies_on arrows and the ground), None for the top."""
    labels = view.labels
    img = np.full((*labels.shape, 3), BACKGROUND, np.uint8)
    colours = {b.name: bgr(b.color) for b in scene.blocks}
    for k, n in enumerate(con.names):
        mask = labels == k + 1
        img[mask] = colours[n]
        if n in falls:
            _hatch(img, mask)
    outline(img, labels, con.names, target)
    if side_on is not None:
        a, b = side_on
        for (upper, lower), rect in con.patch.items():
            if lower == GROUND:
                continue
            box, middle = con.box[upper], ((rect[0] + rect[1]) / 2, (rect[2] + rect[3]) / 2)
            start = ((box[a] + box[a + 1]) / 2, (box[b] + box[b + 1]) / 2)
            end = (middle[0] if a == 0 else middle[1], box[4])
            arrow(img, view.point(*start), view.point(*end), ARROW_COLOR, 1, 10)
    for k, n in enumerate(con.names):
        rows, cols = np.nonzero(labels == k + 1)
        if len(rows) > 200:  # a name only where the block shows enough of itself
            centred(img, n, (int(cols.mean()), int(rows.mean())), 0.5, thick=2 if n == target
                    else 1)  # fmt: skip
    ground = np.full((6, labels.shape[1], 3), GROUND_COLOR, np.uint8)
    body = img if side_on is None else np.vstack([img, ground])
    body = cv2.copyMakeBorder(body, CAPTION, MARGIN // 2, MARGIN // 2, MARGIN // 2,
                              cv2.BORDER_CONSTANT, value=BACKGROUND)  # fmt: skip
    text(body, title, (MARGIN // 2, 24), 0.6)
    return body


def panels(scene: Scene, con: Contacts, target: str | None = None,
           falls: Iterable[str] = ()) -> list[np.ndarray]:  # fmt: skip
    """The front, side and top views, each a BGR image with its title, at one scale."""
    extent = {k: max(con.box[n][k + 1] for n in con.names) - min(con.box[n][k] for n in con.names)
              for k in (0, 2, 4)}  # fmt: skip
    # the taller extent sets the scale, unless the pile is so wide that a view would pass
    # MAX_VIEW_PX across (two cartons 999 m apart asked for 7 GB)
    px_per_m = min(VIEW_PX / max(extent[2], extent[4], 1e-3), MAX_VIEW_PX / max(extent[0], 1e-3))
    fell = set(falls)
    return [_image(con, scene, _paint(con, axes, depth, sign, px_per_m), title, target, fell,
                   None if depth == 4 else axes)  # seen along z: the top
            for title, (axes, depth, sign) in VIEWS.items()]  # fmt: skip


def three_views(scene: Scene, con: Contacts, target: str | None = None,
                falls: Iterable[str] = ()) -> np.ndarray:  # fmt: skip
    """The three views side by side over a caption, as a BGR image."""
    fell = set(falls)
    views = panels(scene, con, target, fell)
    height = max(p.shape[0] for p in views)
    views = [cv2.copyMakeBorder(p, 0, height - p.shape[0], 0, 0, cv2.BORDER_CONSTANT,
                                value=BACKGROUND) for p in views]  # fmt: skip
    img = np.hstack(views)
    img = cv2.copyMakeBorder(img, CAPTION, 0, 0, 0, cv2.BORDER_CONSTANT, value=BACKGROUND)
    text(img, _caption(scene.name, target, sorted(fell, key=con.order.__getitem__)), (10, 26), 0.7)
    return img


def _caption(scene: str, target: str | None, falls: list[str]) -> str:
    if target is None:
        return f"{scene}: three views (arrows: lies_on, from a block to its contact patch)"
    if falls:
        return f"{scene}: pulling {target} (red) drops {', '.join(falls)} (hatched)"
    return f"{scene}: {target} (red) can be pulled out at once"


def draw_views(scene: Scene, con: Contacts, path: Path, target: str | None = None,
               falls: Iterable[str] = ()) -> None:  # fmt: skip
    """`disasm plan --png` on a pile in depth."""
    write_png(three_views(scene, con, target, falls), path)


def verdict_colours(scene: Scene, target: str | None, falls: Iterable[str]) -> Scene:
    """The scene with its boxes coloured by the verdict: the target red, what falls orange, the
    rest grey (what `--render` shows)."""
    fell = set(falls)

    def colour(name: str) -> str:
        kind = "target" if name == target else "falls" if name in fell else "stays"
        return RENDER_COLOURS[kind]

    return replace(scene, blocks=tuple(replace(b, color=colour(b.name)) for b in scene.blocks))


def draw_render(scene: Scene, path: Path, target: str | None = None,
                falls: Iterable[str] = ()) -> None:  # fmt: skip
    """`disasm plan --render`: MuJoCo's oblique view of the pile coloured by the verdict."""
    from ..sim.camera import render_oblique

    fell = tuple(falls)
    rgb = render_oblique(verdict_colours(scene, target, fell))
    img = cv2.copyMakeBorder(rgb[:, :, ::-1].copy(), CAPTION, 0, 0, 0, cv2.BORDER_CONSTANT,
                             value=BACKGROUND)  # fmt: skip
    words = (f"{scene.name}: the target red, what falls orange" if target is not None
             else f"{scene.name} from the front right")  # fmt: skip
    text(img, words, (10, 24), 0.6)
    write_png(img, path)
