"""A picture of a pile, seen from the front, becomes a scene file: `disasm perceive IMAGE.png`.

The picture is all there is: blocks are its segments (`blocks.see`), in metres by the scale the
user gives; names go bottom to top, left to right; masses are density x volume. Without an
origin the image's left edge is x = 0 and the lowest block's bottom is the ground, z = 0. The
scene's bitmap is the picture's own resolution, so every size in its messages is in the
picture's pixels.

It knows when it cannot read a picture: one segment filling the frame (no background it can
tell from the boxes: noise, a white sheet) is refused, a block the frame cuts off is a warning
naming it, and segments that are no pile of resting boxes are refused in the picture's terms.
"""

from __future__ import annotations

import contextlib
import os
import re
import struct
import sys
import tempfile
from collections.abc import Iterator
from dataclasses import dataclass, replace
from pathlib import Path

import cv2
import numpy as np

from ..errors import InputError, Problem
from ..model.scene import RANGES, Scene, scene_problems
from . import faces
from .blocks import Calibration, SceneSettings, SeenBlock, as_scene, by_position, see, snapped
from .camera import Camera, rectify

FILL_WARN = 0.9  # a segment filling less of its rectangle is no upright box (tilted, occluded)
COARSE_PX_PER_M = 200  # below this, seams and clutter are a pixel or two (measured: issue 24)
ALIGNED_PX = 1.5  # edges this close line up
ALIKE_LEVELS = 12  # median colours this close (per channel) look alike
UNSURE_PX = 2.0  # a corner this close to another block's edge may or may not rest on it
FRAME_SHARE = 0.5  # a segment over this share of the frame is the background, not a box
# about 5800 x 4300; measured (issue 33): a 19.7 MP picture is read in 22 s with 1.3 GB, so this
# many hold within 100 s and 2 GB on a 2-core machine
MAX_PIXELS = 25_000_000
MAX_BYTES = 200_000_000


@dataclass(frozen=True)
class Picture:
    scene: Scene
    calibration: Calibration
    size_px: tuple[int, int]  # width, height
    warnings: tuple[str, ...]


def read_rgb(path: Path) -> np.ndarray:
    """The picture's pixels (rows, cols, RGB), or a one-line error naming the file. Its size is
    read from its header and checked before a pixel is decoded."""
    if not path.is_file():
        raise _bad(path, "no such image file")
    size = path.stat().st_size
    if size > MAX_BYTES:
        raise _bad(path, f"the file is {size:,} bytes; disasm reads pictures of up to "
                   f"{MAX_BYTES:,}")  # fmt: skip
    with open(path, "rb") as f:
        head = f.read(1 << 16)
    dims = header_size(head)
    if dims is not None:
        _check_pixels(path, *dims)
    if head.startswith(PNG) and not _png_whole(path):
        raise _bad(path, "the PNG is cut off (it has no end chunk): was it copied whole?")
    with _decoder_stderr() as said:
        bgr = cv2.imread(str(path), cv2.IMREAD_COLOR)
    if bgr is None:
        why = f" ({said[-1]})" if said else ""
        raise _bad(path, f"cannot read it as an image (PNG, JPEG, ...){why}")
    _check_pixels(path, bgr.shape[1], bgr.shape[0])
    return np.ascontiguousarray(bgr[:, :, ::-1])


PNG = b"\x89PNG\r\n\x1a\n"


def header_size(head: bytes) -> tuple[int, int] | None:
    """(width, height) from a PNG's or JPEG's header, or None for another format."""
    if head.startswith(PNG) and head[12:16] == b"IHDR":
        width, height = struct.unpack(">II", head[16:24])
        return int(width), int(height)
    if head.startswith(b"\xff\xd8"):
        i = 2
        while i + 9 < len(head) and head[i] == 0xFF:
            marker, length = head[i + 1], struct.unpack(">H", head[i + 2 : i + 4])[0]
            if 0xC0 <= marker <= 0xCF and marker not in (0xC4, 0xC8, 0xCC):  # a frame header
                h, w = struct.unpack(">HH", head[i + 5 : i + 9])
                return w, h
            i += 2 + length
    return None


@contextlib.contextmanager
def _decoder_stderr() -> Iterator[list[str]]:
    """The decoders' own lines (libpng writes "libpng error: ..." straight to the process's
    stderr) caught, so that a bad picture is one line of ours; the last is quoted in it."""
    said: list[str] = []
    sys.stderr.flush()
    with tempfile.TemporaryFile() as caught:
        saved = os.dup(2)
        os.dup2(caught.fileno(), 2)
        try:
            yield said
        finally:
            os.dup2(saved, 2)
            os.close(saved)
            caught.seek(0)
            said += [ln.strip() for ln in caught.read().decode(errors="replace").splitlines()
                     if ln.strip()]  # fmt: skip


def _png_whole(path: Path) -> bool:
    with open(path, "rb") as f:
        f.seek(max(path.stat().st_size - 12, 0))
        return f.read(12)[4:8] == b"IEND"


def _check_pixels(path: Path, width: int, height: int) -> None:
    if width * height > MAX_PIXELS:
        raise _bad(path, f"the picture is {width:,} x {height:,} px ({width * height / 1e6:.0f} "
                   f"MP); disasm reads pictures of up to {MAX_PIXELS / 1e6:.0f} MP: scale it "
                   "down (and --px-per-m with it)")  # fmt: skip


def _bad(path: Path, why: str) -> InputError:
    return InputError([Problem(str(path), "", why)])


def scene_from_picture(
    path: Path, px_per_m: float, origin: tuple[float, float] | None = None,
    settings: SceneSettings | None = None,
) -> Picture:  # fmt: skip
    """The scene a front picture shows; `origin` is the world (x, z) of its top-left corner."""
    return scene_from_rgb(read_rgb(path), px_per_m, origin, settings, path)


def scene_through_camera(path: Path, camera: Camera,
                         settings: SceneSettings | None = None) -> Picture:  # fmt: skip
    """The scene a picture by `camera` shows: rectified onto the front plane, then read."""
    flat = rectify(read_rgb(path), camera, str(path))
    return scene_from_rgb(flat.rgb, flat.px_per_m, flat.origin, settings, path, placed="camera")


def scene_from_rgb(
    rgb: np.ndarray, px_per_m: float, origin: tuple[float, float] | None = None,
    settings: SceneSettings | None = None, path: Path = Path("picture"), placed: str = "origin",
) -> Picture:  # fmt: skip
    """As `scene_from_picture`, from pixels already read (`path` names them in messages);
    `placed` says what gave the origin: the user's `--origin`, or a camera file's pose."""
    cal = Calibration(px_per_m, *(origin or (0.0, 0.0)))
    _, seen = see(rgb, cal)
    if not seen:
        raise _bad(path, "no boxes found: nothing in it stands out from the colours along its "
                   "border (the wall and floor around a pile, seen from the front)")  # fmt: skip
    height, width = rgb.shape[:2]
    edges = {s.label: _cut_by(s, cal, width, height) for s in seen}
    _check_frame(path, seen, edges, width * height)
    if origin is None:  # the lowest bottom is the ground
        cal = replace(cal, z_top=-min(s.z for s in seen))
        seen = _shifted(seen, cal.z_top)
    seen = by_position(snapped(seen, px_per_m, faces.seam_px(px_per_m)), px_per_m)
    names = [f"b{i + 1}" for i in range(len(seen))]
    if origin is not None and seen[0].z < 0:
        below = f"{names[0]}'s bottom at z = {seen[0].z:.3f} m, below the ground"
        if placed == "camera":  # the pose placed the picture: its pitch or height is off
            raise _bad(path, f"the camera file's pose puts {below}: check its rvec (a camera "
                       "pitched down or up) and tvec (its height)")  # fmt: skip
        raise InputError([Problem("origin", "", f"it puts {below}: the origin is the world X,Z "
                                  "of the picture's top-left corner")])  # fmt: skip
    _check_scale(path, seen, px_per_m)
    low, high, _ = RANGES["px_per_m"]
    own = replace(settings or SceneSettings(), px_per_m=min(max(px_per_m, low), high))
    scene = replace(as_scene(seen, names, own), source=str(path))
    problems = scene_problems(scene)
    if problems:
        raise _not_a_pile(path, [p.message for p in problems])
    unsure = _unsure_contacts(seen, names, px_per_m, faces.seam_px(px_per_m))
    alike = _look_alike(seen, names, px_per_m)
    warnings = (*_coarse(px_per_m), *_warnings(seen, names, edges), *unsure, *alike)
    return Picture(scene, cal, (width, height), warnings)


def _check_frame(path: Path, seen: list[SeenBlock], edges: dict[int, list[str]],
                 frame_px: int) -> None:  # fmt: skip
    """A segment that fills the frame is the background: the picture shows no boxes the
    segmenter can tell apart (pure noise, an empty wall, a white sheet)."""
    for s in seen:
        share = s.area_px / frame_px
        if share > FRAME_SHARE or len(edges[s.label]) >= 3:
            raise _bad(path, f"one segment fills {share:.0%} of the frame, edge to edge: no box "
                       "stands out from a background here (the wall and floor around a pile, "
                       "seen from the front)")  # fmt: skip


def _check_scale(path: Path, seen: list[SeenBlock], px_per_m: float) -> None:
    """Boxes no scene may have (under 1 mm, over 100 m) are a scale that is off, not a pile."""
    low, high, _ = RANGES["size"]
    sizes = [v for s in seen for v in (s.right - s.x, s.top - s.z)]
    if min(sizes) < low or max(sizes) > high:
        raise _bad(path, f"at {px_per_m:g} px/m its boxes would be {min(sizes):.3g} to "
                   f"{max(sizes):.3g} m across: is the scale right? (--px-per-m, or the camera "
                   "file's px_per_m: a picture of cartons 0.2-0.6 m across a few hundred pixels "
                   "each is some 400-2000 px/m)")  # fmt: skip


def _cut_by(s: SeenBlock, cal: Calibration, width: int, height: int) -> list[str]:
    """The frame's edges (left, right, top) that a block touches: it may go on beyond them."""
    ppm = cal.px_per_m
    c0, c1 = (s.x - cal.x_left) * ppm, (s.right - cal.x_left) * ppm
    r0 = (cal.z_top - s.top) * ppm
    touching = (("left", c0 < 0.5), ("right", c1 > width - 0.5), ("top", r0 < 0.5))
    return [side for side, yes in touching if yes]


def _not_a_pile(path: Path, messages: list[str]) -> InputError:
    first = re.sub(r" \(blocks\[\d+\]\)", "", messages[0])
    more = f" (and {len(messages) - 1} more problems)" if len(messages) > 1 else ""
    return _bad(path, f"the segments are not a pile of resting boxes: {first}{more}; is this a "
                "front picture of a pile of boxes, and is its scale right?")  # fmt: skip


def _shifted(seen: list[SeenBlock], dz: float) -> list[SeenBlock]:
    return [replace(s, z=round(s.z + dz, 6), top=round(s.top + dz, 6)) for s in seen]


def _warnings(seen: list[SeenBlock], names: list[str], edges: dict[int, list[str]]) -> list[str]:
    out = []
    for s, n in zip(seen, names, strict=True):
        if edges[s.label]:
            out.append(f"{n} touches the picture's {' and '.join(edges[s.label])} edge: the frame "
                       "may cut it off, and its size is only what is visible")  # fmt: skip
        if s.fill < FILL_WARN:
            out.append(f"{n} matches its rectangle only {s.fill:.0%}: it may be tilted, partly "
                       "hidden, or two boxes run together")  # fmt: skip
    return out


def _look_alike(seen: list[SeenBlock], names: list[str], px_per_m: float) -> list[str]:
    """Blocks that touch, line up edge for edge and have one colour: one box, which tape or
    print across it cut in two, looks just like that."""
    out = []
    tol = ALIGNED_PX / px_per_m
    for i, a in enumerate(seen):
        for b, bn in zip(seen[i + 1 :], names[i + 1 :], strict=True):
            stacked = _near(a.x, b.x, tol) and _near(a.right, b.right, tol) and (
                _near(a.top, b.z, tol) or _near(b.top, a.z, tol))  # fmt: skip
            beside = _near(a.z, b.z, tol) and _near(a.top, b.top, tol) and (
                _near(a.right, b.x, tol) or _near(b.right, a.x, tol))  # fmt: skip
            if (stacked or beside) and _same_colour(a.color, b.color):
                out.append(f"{names[i]} and {bn} line up edge for edge and look alike: they may "
                           "be one box that tape or print across it cut in two")  # fmt: skip
    return out


def _near(a: float, b: float, tol: float) -> bool:
    return abs(a - b) <= tol


def _same_colour(a: str, b: str) -> bool:
    return all(
        abs(int(a[i : i + 2], 16) - int(b[i : i + 2], 16)) <= ALIKE_LEVELS for i in (1, 3, 5)
    )


def _coarse(px_per_m: float) -> tuple[str, ...]:
    if px_per_m >= COARSE_PX_PER_M:
        return ()
    return (f"at {px_per_m:g} px/m a pixel is {1000 / px_per_m:.1f} mm: seams between boxes and "
            "the tape and labels on them are a pixel or two wide, so boxes may have been split "
            f"or run together; a picture of at least {COARSE_PX_PER_M} px/m is read "
            "reliably",)  # fmt: skip


def _unsure_contacts(seen: list[SeenBlock], names: list[str], px_per_m: float,
                     seam_px: int) -> list[str]:  # fmt: skip
    """Blocks whose corner meets another's edge within UNSURE_PX: the pixels cannot tell
    whether one rests on the other, and lies_on turns on it."""
    out = []
    for u, un in zip(seen, names, strict=True):
        for low, ln in zip(seen, names, strict=True):
            if abs(u.z - low.top) * px_per_m > seam_px:
                continue
            overlap = (min(u.right, low.right) - max(u.x, low.x)) * px_per_m
            if -UNSURE_PX <= overlap <= UNSURE_PX:
                rests = "rests" if overlap > 0 else "does not rest"
                out.append(f"{un} {rests} on {ln} by {abs(overlap):.1f} px: too close to call "
                           "at this resolution")  # fmt: skip
    return out
