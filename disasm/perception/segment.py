"""Perception: the front camera's render, segmented with OpenCV, becomes the label bitmap.

The segmenter reads the RGB image alone. Blocks are bright faces; between blocks that touch,
the camera sees a thin dark seam (the cartons' edges, `mjcf.SEAM_M`), and around the pile the
black background. So:

1. seeds: pixels brighter than BACKGROUND_V and not much darker than their neighbourhood's
   brightest (a seam, or a deep shadow line, is), grouped into connected components;
2. growth: the camera draws faces inset by half a seam, so every segment grows by that much
   (`inset_px`); a pixel next to two segments is the middle of a seam and stays empty. This
   restores free edges and closes narrow seams exactly in their middle;
3. seams: what is left of a wider dark run (at most `seam_px` in all) with segments on *both*
   sides along a row (or a column) goes to the nearer one, so touching blocks touch again in
   the bitmap (one empty row still reads as lies_on with c >= 3). Wider gaps
   between blocks stay empty, and so do concave corners of the pile's outline (there the seeds
   are on adjacent sides, not opposite ones, and filling them would invent a lies_on);
4. identities: each segment is matched to the scene's expected block it overlaps best (IoU of
   the segment with the block's projected rectangle, at least MATCH_IOU). A segment that
   matches nothing is reported as extra, a block without a segment as missing.

MuJoCo's segmentation buffer is the oracle in the tests, never an input here. Everything below
z = 0 (the calibrated front view tells which rows those are) is the ground.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import cv2
import numpy as np

from ..model.bitmap import GROUND_LABEL, LabelBitmap
from ..model.relations import Relations, relations_from_bitmap
from ..model.scene import Scene
from ..sim.camera import FrontImage, render_front
from ..sim.mjcf import SEAM_M, FrontView, front_view
from ..sim.params import DEFAULT, SimParams

BACKGROUND_V = 25  # of 255: darker pixels are background or seam
SEAM_RATIO = 0.6  # darker than this share of the neighbourhood's brightest: a seam, not a face
NEIGHBOURHOOD_PX = 7  # the neighbourhood of that comparison
MIN_SEGMENT_PX = 200  # bright specks smaller than this are noise, not blocks
MATCH_IOU = 0.5  # a segment is block b when it overlaps b's expected rectangle at least this well
# measured on C1-C3 (docs/perception.md): seams of 0.8 px (200 px/m) still separate every block,
# seams of 0.4 px (100 px/m) do not
MIN_SEAM_PX = 0.8


@dataclass(frozen=True)
class Segment:
    """One segment the segmenter found, before or without a name."""

    label: int
    area_px: int
    bbox: tuple[int, int, int, int]  # x, y, w, h in pixels


@dataclass(frozen=True, eq=False)
class Perception:
    bitmap: LabelBitmap  # the named blocks that were found, plus the ground
    match_iou: dict[str, float]  # block -> IoU of its segment with its expected rectangle
    missing: tuple[str, ...]  # expected blocks without a segment
    extra: tuple[Segment, ...]  # segments that match no block
    segments: np.ndarray = field(repr=False)  # raw segment labels, image grid


def seam_px(px_per_m: float) -> int:
    """The widest dark run that is still a seam between touching blocks, in pixels."""
    return max(2, math.ceil(SEAM_M * px_per_m) + 1)


def inset_px(px_per_m: float) -> int:
    """How far inside a block's true outline the camera draws its face, in whole pixels."""
    return max(1, round(SEAM_M / 2 * px_per_m))


def coarse_view_warning(scene: Scene, params: SimParams = DEFAULT) -> str | None:
    """Why the camera's resolution is too low for this scene, with a size that is enough;
    None when it is fine."""
    view = front_view(scene, params)
    seam = SEAM_M * view.px_per_m
    if seam >= MIN_SEAM_PX:
        return None
    w, h = params.image_width_px, params.image_height_px
    k = 1.0
    while seam < MIN_SEAM_PX:
        k += 0.25
        bigger = replace(params, image_width_px=_even(w * k), image_height_px=_even(h * k))
        seam = SEAM_M * front_view(scene, bigger).px_per_m
    return (
        f"at {w}x{h} the camera sees {scene.name} at {view.px_per_m:.0f} px/m: seams between "
        f"touching blocks are {SEAM_M * view.px_per_m:.1f} px, under the {MIN_SEAM_PX} px the "
        f"segmenter needs, so blocks may merge; "
        f"{bigger.image_width_px}x{bigger.image_height_px} is enough"
    )


def _even(px: float) -> int:
    return 2 * math.ceil(px / 2)


def perceive(
    scene: Scene,
    noise_sigma: float = 0.0,
    blur: int = 0,
    seed: int = 0,
    params: SimParams = DEFAULT,
    oracle: bool = False,
) -> tuple[Perception, FrontImage]:
    """Render the front camera, degrade it as asked, segment it and name the segments.

    With `oracle`, the image also carries MuJoCo's segmentation, for scoring only."""
    image = render_front(scene, params, oracle=oracle)
    rgb = degrade(image.rgb, noise_sigma, blur, np.random.default_rng(seed))
    segments = segment(rgb, seam_px(image.view.px_per_m), inset_px(image.view.px_per_m))
    return identify(segments, scene, image.view), replace(image, rgb=rgb)


def segment(rgb: np.ndarray, max_seam_px: int, inset_px: int = 1) -> np.ndarray:
    """Segment labels (0: none) for an RGB image of a pile seen from the front."""
    # no denoising: seams are about 2 px wide, and any smoothing (a 3x3 median included, which
    # was tried: the robustness sweep got worse) erodes them before noise does
    r, g, b = cv2.split(rgb)
    v = cv2.max(cv2.max(r, g), b)  # brightness; numpy's max over the colour axis is 20x slower
    kernel = np.ones((NEIGHBOURHOOD_PX, NEIGHBOURHOOD_PX), np.uint8)
    local = cv2.dilate(v, kernel)
    face = (v > BACKGROUND_V) & (v.astype(np.float32) >= SEAM_RATIO * local)
    _, seeds, stats, _ = cv2.connectedComponentsWithStats(face.astype(np.uint8), connectivity=4)
    small = np.flatnonzero(stats[:, cv2.CC_STAT_AREA] < MIN_SEGMENT_PX)
    if small.size:
        seeds[np.isin(seeds, small)] = 0
    # faces are drawn inset by half a seam: growing every segment by that much restores free
    # edges and closes narrow seams, split in the middle; the rest of a wider seam is closed next
    grown = _fill_notches(_grow(seeds, inset_px))
    return _close_seams(grown, max(1, max_seam_px - 2 * inset_px))


def _close_seams(seeds: np.ndarray, k: int) -> np.ndarray:
    """Give each dark run of at most k pixels with seeds on both sides to the nearer seed.

    A pixel exactly in the middle of a run belongs to neither side and stays empty: a corner
    pixel lit less than the rest of its row can make a run odd, and a tie there would let one
    block's label creep between two others, inventing a lies_on.
    """
    out = seeds.copy()
    best = np.full(seeds.shape, k + 1, np.int32)
    present = (seeds > 0).astype(np.uint8)
    for axis, shape in ((1, (1, 2 * k + 1)), (0, (2 * k + 1, 1))):  # along rows, then columns
        near = cv2.dilate(present, np.ones(shape, np.uint8)) > 0
        ys, xs = np.nonzero(near & (seeds == 0))  # the few pixels a seam fill could concern
        before, d_before = _nearest(seeds, ys, xs, k, axis, -1)
        after, d_after = _nearest(seeds, ys, xs, k, axis, +1)
        ok = (before > 0) & (after > 0) & (d_before + d_after - 1 <= k) & (d_before != d_after)
        label = np.where(d_before < d_after, before, after)
        dist = np.minimum(d_before, d_after)
        ok &= dist < best[ys, xs]
        out[ys[ok], xs[ok]] = label[ok]
        best[ys[ok], xs[ok]] = dist[ok]
    return out


def _nearest(
    seeds: np.ndarray, ys: np.ndarray, xs: np.ndarray, k: int, axis: int, step: int
) -> tuple[np.ndarray, np.ndarray]:
    """For each pixel (ys, xs): label of, and distance to, the nearest seed within k pixels
    towards `step` (-1: left/up, +1: right/down) along `axis`."""
    label = np.zeros(ys.size, seeds.dtype)
    dist = np.full(ys.size, k + 1, np.int32)
    limit = seeds.shape[axis]
    for d in range(1, k + 1):
        if axis == 1:
            y, x = ys, xs + step * d
            inside = (x >= 0) & (x < limit)
        else:
            y, x = ys + step * d, xs
            inside = (y >= 0) & (y < limit)
        found = np.zeros(ys.size, seeds.dtype)
        found[inside] = seeds[y[inside], x[inside]]
        fresh = (label == 0) & (found > 0)
        label[fresh] = found[fresh]
        dist[fresh] = d
    return label, dist


def _grow(labels: np.ndarray, r: int) -> np.ndarray:
    """Grow every segment by r pixels into empty pixels; a pixel next to two different
    segments is left alone (it is the middle of a seam).

    Diagonal neighbours count too, so corners grow like the edges beside them: a rectangle
    stays a rectangle, and its mass centre stays exactly where the block's is (C1 has cartons
    centred exactly over a seam, where a shift of a hair flips QS's verdict).
    """
    out = labels.copy()
    square = np.ones((3, 3), np.uint8)
    rows, cols = out.shape
    for _ in range(r):
        near = cv2.dilate((out > 0).astype(np.uint8), square) > 0
        ys, xs = np.nonzero(near & (out == 0))  # the ring of empty pixels around segments
        votes = np.zeros(ys.size, out.dtype)
        clash = np.zeros(ys.size, bool)
        for dy, dx in _EIGHT:
            y, x = ys + dy, xs + dx
            inside = (y >= 0) & (y < rows) & (x >= 0) & (x < cols)
            nb = np.zeros(ys.size, out.dtype)
            nb[inside] = out[y[inside], x[inside]]
            clash |= (votes > 0) & (nb > 0) & (nb != votes)
            votes = np.where(votes == 0, nb, votes)
        take = (votes > 0) & ~clash
        out[ys[take], xs[take]] = votes[take]
    return out


def _fill_notches(labels: np.ndarray) -> np.ndarray:
    """An empty pixel with the same segment above or below *and* left or right, and no other
    segment beside it, is a notch in that segment's rectangle: fill it. (A face's corner
    pixel is lit on two sides at once and may fail the face test; growth then misses the
    outer corner, and a rectangle one pixel short has its mass centre a hair off.)"""
    out = labels.copy()
    rows, cols = out.shape
    near = cv2.dilate((out > 0).astype(np.uint8), np.ones((3, 3), np.uint8)) > 0
    ys, xs = np.nonzero(near & (out == 0))

    def at(dy: int, dx: int) -> np.ndarray:
        y, x = ys + dy, xs + dx
        inside = (y >= 0) & (y < rows) & (x >= 0) & (x < cols)
        v = np.zeros(ys.size, out.dtype)
        v[inside] = out[y[inside], x[inside]]
        return v

    up, down, left, right = at(-1, 0), at(1, 0), at(0, -1), at(0, 1)
    vertical = np.where(up > 0, up, down)
    horizontal = np.where(left > 0, left, right)
    around = np.stack([up, down, left, right])
    single = ((around == 0) | (around == vertical)).all(axis=0)
    take = (vertical > 0) & (vertical == horizontal) & single
    out[ys[take], xs[take]] = vertical[take]
    return out


_EIGHT = tuple((dy, dx) for dy in (-1, 0, 1) for dx in (-1, 0, 1) if dy or dx)


def identify(segments: np.ndarray, scene: Scene, view: FrontView) -> Perception:
    """Name the segments after the scene's expected blocks; build the label bitmap."""
    ids, counts = np.unique(segments[segments > 0], return_counts=True)
    area = dict(zip(ids.tolist(), counts.tolist(), strict=True))
    candidates = []
    for b in scene.blocks:
        c0, c1 = _px(b.x - view.x_left, view), _px(b.right - view.x_left, view)
        r0, r1 = _px(view.z_top - b.top, view), _px(view.z_top - b.z, view)
        window = segments[max(r0, 0) : r1, max(c0, 0) : c1]
        inside_ids, inside = np.unique(window[window > 0], return_counts=True)
        rect = (c1 - c0) * (r1 - r0)
        for s, n in zip(inside_ids.tolist(), inside.tolist(), strict=True):
            candidates.append((n / (rect + area[s] - n), b.name, s))
    named: dict[int, str] = {}
    iou: dict[str, float] = {}
    for score, name, s in sorted(candidates, reverse=True):
        if score >= MATCH_IOU and name not in iou and s not in named:
            named[s], iou[name] = name, score
    found = tuple(n for n in scene.names if n in iou)
    labels = np.zeros(segments.shape, np.int32)
    for s, name in named.items():
        labels[segments == s] = found.index(name) + 1
    ground_row = _px(view.z_top, view)  # rows from here down lie below z = 0
    labels[ground_row:, :][labels[ground_row:, :] == 0] = GROUND_LABEL
    extra = tuple(_segment(segments, s, area[s]) for s in area if s not in named)
    z0 = view.z_top - view.height_px / view.px_per_m
    bitmap = LabelBitmap(labels, found, view.px_per_m, view.x_left, z0)
    missing = tuple(n for n in scene.names if n not in iou)
    return Perception(bitmap, {n: iou[n] for n in found}, missing, extra, segments)


def _px(metres: float, view: FrontView) -> int:
    return math.floor(metres * view.px_per_m + 0.5)


def _segment(segments: np.ndarray, s: int, area: int) -> Segment:
    rows, cols = np.nonzero(segments == s)
    x, y = int(cols.min()), int(rows.min())
    return Segment(s, area, (x, y, int(cols.max()) - x + 1, int(rows.max()) - y + 1))


def degrade(rgb: np.ndarray, noise_sigma: float, blur: int, rng: np.random.Generator) -> np.ndarray:
    """The render as a worse camera would see it: Gaussian blur (odd kernel), then pixel noise."""
    out = rgb
    if blur > 1:
        k = blur if blur % 2 else blur + 1
        out = cv2.GaussianBlur(out, (k, k), 0)
    if noise_sigma > 0:
        noisy = out.astype(np.float32) + rng.normal(0.0, noise_sigma, out.shape).astype(np.float32)
        out = np.clip(noisy, 0, 255).astype(np.uint8)
    return out


def perceived_relations(scene: Scene, perception: Perception) -> Relations:
    """The relations QS reads, taken from the perceived bitmap (masses from the scene)."""
    masses = {b.name: b.mass for b in scene.blocks}
    return relations_from_bitmap(perception.bitmap, masses, scene.tolerance_px, scene.friction)


def oracle_iou(perception: Perception, oracle: dict[str, np.ndarray]) -> dict[str, float]:
    """IoU of each found block's segment with MuJoCo's segmentation of the true box."""
    out = {}
    for k, name in enumerate(perception.bitmap.names):
        mine = perception.bitmap.labels == k + 1
        union = (mine | oracle[name]).sum()
        out[name] = float((mine & oracle[name]).sum() / union) if union else 0.0
    return out
