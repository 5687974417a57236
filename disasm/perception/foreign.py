"""Pictures of piles drawn outside the renderer, with the truth beside each (issue 24).

The segmenter was tuned on MuJoCo's renders; these are drawn with OpenCV alone, in the styles a
truck's wall of cartons shows a camera: flat distinct colours on a dark background, cardboard
tones on a grey wall and floor under a lighting gradient with paper texture and sensor noise,
the same with packing tape, shipping labels and printed logos, and the labelled look blurred,
JPEG-compressed or at a third of the resolution. Faces are drawn exactly over the blocks'
rectangles (no renderer's seam inset), touching boxes touch, and nothing here knows the
segmenter. Each picture comes with its calibration, so `perceive` reads it as a user's would.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np

from ..model.scene import Scene
from .camera import Camera

STYLES = ("flat", "cardboard", "labelled", "shadowed", "blurred", "jpeg", "low-res", "perspective")
CLUTTERED = ("labelled", "shadowed", "blurred", "jpeg", "low-res", "perspective")
YAW_DEG, PITCH_DEG, DISTANCE_M = 10.0, -4.0, 3.0  # the perspective camera, aimed at the pile
PX_PER_M = 400.0  # the drawing's scale; low-res divides it by 3
MARGIN_M = 0.25  # wall around the pile; the floor shows below z = 0
CARDBOARD = ((96, 140, 178), (84, 126, 166), (110, 150, 190), (74, 112, 150))  # BGR browns


@dataclass(frozen=True)
class Drawn:
    """A picture of `truth` in `style` (RGB), and where it sits in the world."""

    rgb: np.ndarray
    truth: Scene
    style: str
    px_per_m: float
    origin: tuple[float, float]  # world (x, z) of the top-left corner
    camera: Camera | None = None  # the perspective style's: read the picture through it


def draw_picture(scene: Scene, style: str, seed: int = 0) -> Drawn:
    """`scene` drawn in `style` (one of STYLES); the same scene, style and seed give the same
    pixels."""
    if style not in STYLES:
        raise ValueError(f"unknown style {style!r}; use one of {', '.join(STYLES)}")
    rng = np.random.default_rng([seed, STYLES.index(style)])
    x_left = min(b.x for b in scene.blocks) - MARGIN_M
    z_top = max(b.top for b in scene.blocks) + MARGIN_M
    width = round((max(b.right for b in scene.blocks) + MARGIN_M - x_left) * PX_PER_M)
    height = round((z_top + MARGIN_M) * PX_PER_M)
    ground_row = round(z_top * PX_PER_M)
    img = _background(style, width, height, ground_row, rng)
    boxes = [(round((b.x - x_left) * PX_PER_M), round((z_top - b.top) * PX_PER_M),
              round((b.right - x_left) * PX_PER_M), round((z_top - b.z) * PX_PER_M))
             for b in scene.blocks]  # fmt: skip
    if style == "shadowed":
        _shadows(img, boxes, ground_row)
    for box, b in zip(boxes, scene.blocks, strict=True):
        _face(img, style, box, b.color, rng)
    camera = None
    if style == "perspective":
        img, camera = _through_camera(img, scene, (x_left, z_top))
    img = _camera(img, style, rng)
    ppm = PX_PER_M / 3 if style == "low-res" else PX_PER_M
    if style == "low-res":
        img = cv2.resize(img, (width // 3, height // 3), interpolation=cv2.INTER_AREA)
    rgb = np.ascontiguousarray(img[:, :, ::-1])
    return Drawn(rgb, scene, style, ppm, (x_left, z_top), camera)


def _background(style: str, width: int, height: int, ground_row: int,
                rng: np.random.Generator) -> np.ndarray:  # fmt: skip
    if style == "flat":
        return np.full((height, width, 3), 18, np.uint8)
    img = np.empty((height, width, 3), np.uint8)
    img[:ground_row] = (150, 150, 146)  # a grey wall
    img[ground_row:] = (105, 108, 110)  # a darker floor
    return img


def _face(img: np.ndarray, style: str, box: tuple[int, int, int, int], color: str,
          rng: np.random.Generator) -> None:  # fmt: skip
    c0, r0, c1, r1 = box
    if style == "flat":
        r, g, b = (int(color[i : i + 2], 16) for i in (1, 3, 5))
        img[r0:r1, c0:c1] = (b, g, r)
        return
    tone = np.array(CARDBOARD[int(rng.integers(len(CARDBOARD)))], np.float32)
    face = np.tile(tone, (r1 - r0, c1 - c0, 1))
    face += rng.normal(0, 6, face.shape[:2])[:, :, None]  # paper fibre
    face[:, :2] *= 0.8  # the box's edges, a little darker than its face
    face[:, -2:] *= 0.8
    face[:2] *= 0.85
    face[-2:] *= 0.75
    img[r0:r1, c0:c1] = np.clip(face, 0, 255).astype(np.uint8)
    if style in CLUTTERED:
        _clutter(img, box, rng)


def _clutter(img: np.ndarray, box: tuple[int, int, int, int], rng: np.random.Generator) -> None:
    """Packing tape along the top, a shipping label with lines of print, a printed logo."""
    c0, r0, c1, r1 = box
    w, h = c1 - c0, r1 - r0
    tape = max(3, h // 8)
    img[r0 + h // 10 : r0 + h // 10 + tape, c0 + 2 : c1 - 2] = (120, 170, 205)
    if w > 40 and h > 40:
        lw, lh = int(w * rng.uniform(0.3, 0.45)), int(h * rng.uniform(0.25, 0.35))
        lx, ly = c0 + int(w * rng.uniform(0.1, 0.5)), r0 + int(h * rng.uniform(0.35, 0.55))
        img[ly : ly + lh, lx : lx + lw] = (236, 238, 240)
        for line in range(ly + 4, ly + lh - 3, 6):
            cv2.line(img, (lx + 3, line), (lx + lw - 4, line), (40, 40, 40), 1)
        centre = (c0 + int(w * 0.78), r0 + int(h * 0.25))
        cv2.circle(img, centre, max(3, min(w, h) // 10), (60, 60, 150), -1)


def _shadows(img: np.ndarray, boxes: list[tuple[int, int, int, int]], ground_row: int) -> None:
    """Soft shadows the boxes cast on the wall behind them, down and to the right (a lamp up
    on the left): under an overhang the wall is darker."""
    dx, dy = round(0.04 * PX_PER_M), round(0.06 * PX_PER_M)
    mask = np.zeros(img.shape[:2], np.float32)
    for c0, r0, c1, r1 in boxes:
        mask[r0 + dy : min(r1 + dy, ground_row), c0 + dx : c1 + dx] = 1.0
    soft = np.asarray(cv2.GaussianBlur(mask, (0, 0), 0.015 * PX_PER_M))
    img[:] = np.clip(img * (1.0 - 0.45 * soft[:, :, None]), 0, 255).astype(np.uint8)


def _through_camera(img: np.ndarray, scene: Scene,
                    origin: tuple[float, float]) -> tuple[np.ndarray, Camera]:  # fmt: skip
    """The drawing as a pinhole camera sees it from DISTANCE_M, turned YAW_DEG about the
    vertical and PITCH_DEG about the horizontal, aimed at the pile's middle."""
    height, width = img.shape[:2]
    x_left, z_top = origin
    target = np.array(
        [
            (min(b.x for b in scene.blocks) + max(b.right for b in scene.blocks)) / 2,
            -max(b.top for b in scene.blocks) / 2,
            0.0,
        ]
    )  # object frame: Y down
    yaw, pitch = math.radians(YAW_DEG), math.radians(PITCH_DEG)
    turn = np.array([[math.cos(yaw), 0, -math.sin(yaw)], [0, 1, 0],
                     [math.sin(yaw), 0, math.cos(yaw)]])  # fmt: skip
    tilt = np.array([[1, 0, 0], [0, math.cos(pitch), -math.sin(pitch)],
                     [0, math.sin(pitch), math.cos(pitch)]])  # fmt: skip
    rotation = tilt @ turn  # object -> camera
    centre = target - DISTANCE_M * rotation.T @ np.array([0.0, 0.0, 1.0])
    tvec = -rotation @ centre
    rvec = cv2.Rodrigues(rotation)[0].ravel()
    f = PX_PER_M * DISTANCE_M
    camera = Camera(f, f, (width - 1) / 2, (height - 1) / 2, _three(rvec), _three(tvec),
                    size=(width, height))  # fmt: skip
    drawing_from_plane = np.array([[PX_PER_M, 0, -x_left * PX_PER_M - 0.5],
                                   [0, -PX_PER_M, z_top * PX_PER_M - 0.5], [0, 0, 1]])  # fmt: skip
    to_drawing = drawing_from_plane @ np.linalg.inv(camera.plane_to_image())
    seen = cv2.warpPerspective(img, to_drawing, (width, height),
                               flags=cv2.INTER_LINEAR | cv2.WARP_INVERSE_MAP,
                               borderMode=cv2.BORDER_REPLICATE)  # fmt: skip
    return np.asarray(seen), camera


def _three(v: np.ndarray) -> tuple[float, float, float]:
    return float(v[0]), float(v[1]), float(v[2])


def _camera(img: np.ndarray, style: str, rng: np.random.Generator) -> np.ndarray:
    """Light falling off across the frame, sensor noise, then the optics and the codec."""
    if style == "flat":
        return img
    w = img.shape[1]
    ramp = np.linspace(1.08, 0.82, w, dtype=np.float32)[None, :, None]
    lit = img.astype(np.float32) * ramp + rng.normal(0, 3, img.shape)
    out: np.ndarray = np.clip(lit, 0, 255).astype(np.uint8)
    if style in ("blurred", "jpeg"):
        out = np.asarray(cv2.GaussianBlur(out, (3, 3), 0))
    if style == "jpeg":
        ok, data = cv2.imencode(".jpg", out, [cv2.IMWRITE_JPEG_QUALITY, 70])
        assert ok
        out = np.asarray(cv2.imdecode(data, cv2.IMREAD_COLOR))
    return out
