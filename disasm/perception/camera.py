"""A camera that is not orthographic: `perceive IMAGE --camera CAMERA.yaml` (issue 24).

A pinhole camera in OpenCV's conventions: intrinsics fx, fy, cx, cy (pixels; a pixel's centre
is at whole coordinates), distortion k1, k2, p1, p2[, k3], and the pose of the pile's front
plane in the camera's frame, as `cv2.solvePnP` returns it for a target on that plane: a world
point (x, z) of the front plane is the object point (x, -z, 0), i.e. X right, Y down, Z into
the pile. A camera square to the pile, its centre at world (x_c, z_c) and d metres in front,
has rvec 0, 0, 0 and tvec -x_c, z_c, d.

`rectify` undoes the lens and the perspective: it warps the picture onto the front plane at a
scale of its own (the camera's at the middle of the picture, unless `px_per_m` is given),
keeping the largest upright rectangle the picture covers, and says where that rectangle is in
the world. What comes out is a fronto-parallel picture with its calibration, read like any
other.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np
import yaml

from ..errors import InputError, Problem, SceneError
from ..model.yaml_file import YamlReader, compose_yaml, read_text

MAX_FILE_BYTES = 100_000
# measured (issue 33): rectified to 21 MP a picture is read in 23 s with 1.4 GB, to 42 MP in 53 s
# with 2.8 GB; this many (as `picture.MAX_PIXELS`) hold within 100 s and 2 GB on two cores
MAX_RECTIFIED_PX = 25_000_000
_KEYS = {"fx": True, "fy": True, "cx": True, "cy": True, "distortion": False, "rvec": True,
         "tvec": True, "size": False, "px_per_m": False}  # fmt: skip
_PIXELS = (1e-3, 1e6, "pixels")


@dataclass(frozen=True)
class Camera:
    fx: float
    fy: float
    cx: float
    cy: float
    rvec: tuple[float, float, float]
    tvec: tuple[float, float, float]  # metres
    distortion: tuple[float, ...] = (0.0, 0.0, 0.0, 0.0, 0.0)
    size: tuple[int, int] | None = None  # width, height the calibration is for
    px_per_m: float | None = None  # the rectified picture's scale, if not the camera's own

    @property
    def matrix(self) -> np.ndarray:
        return np.array([[self.fx, 0, self.cx], [0, self.fy, self.cy], [0, 0, 1]], np.float64)

    def plane_to_image(self) -> np.ndarray:
        """The homography from front-plane (x, z, 1) to image pixels (undistorted)."""
        rotation, _ = cv2.Rodrigues(np.array(self.rvec, np.float64))
        columns = np.column_stack([rotation[:, 0], -rotation[:, 1], np.array(self.tvec)])
        return self.matrix @ columns

    def project(self, points_xz: np.ndarray) -> np.ndarray:
        """Image pixels (distorted, as the camera sees them) of front-plane points (N x 2)."""
        obj = np.column_stack([points_xz[:, 0], -points_xz[:, 1], np.zeros(len(points_xz))])
        px, _ = cv2.projectPoints(obj, np.array(self.rvec, np.float64),
                                  np.array(self.tvec, np.float64), self.matrix,
                                  np.array(self.distortion, np.float64))  # fmt: skip
        return np.asarray(px).reshape(-1, 2)


@dataclass(frozen=True)
class Rectified:
    rgb: np.ndarray
    px_per_m: float
    origin: tuple[float, float]  # world (x, z) of the rectified picture's top-left corner


def load_camera(path: Path) -> Camera:
    """A camera file, checked: every problem names the file, the line and the field."""
    label = str(path)
    return parse_camera(read_text(path, label, MAX_FILE_BYTES, "camera file"), label)


def parse_camera(text: str, source: str) -> Camera:
    reader = YamlReader(source)
    root = compose_yaml(text, source, "a camera needs fx, fy, cx, cy, rvec and tvec")
    top = reader.mapping(root, "", _KEYS, "camera")
    if top is None:
        raise SceneError(reader.problems)
    values = {k: reader.number(top[k], k, _PIXELS) for k in ("fx", "fy", "cx", "cy") if k in top}
    rvec = _numbers(reader, top.get("rvec"), "rvec", 3, 3, (-10.0, 10.0, "radians"))
    tvec = _numbers(reader, top.get("tvec"), "tvec", 3, 3, (-1000.0, 1000.0, "m"))
    dist = _numbers(reader, top.get("distortion"), "distortion", 4, 5, (-100.0, 100.0, ""))
    size = _numbers(reader, top.get("size"), "size", 2, 2, (1.0, 100_000.0, "pixels"))
    ppm = reader.number(top["px_per_m"], "px_per_m", (1.0, 1e6, "pixels per metre")) \
        if "px_per_m" in top else None  # fmt: skip
    if tvec is not None and tvec[2] <= 0:
        why = "the front plane's origin must be in front of the camera (tvec's third number, "
        reader.add(top["tvec"], "tvec", why + "its distance along the axis, above 0)")
    if reader.problems:
        raise SceneError(reader.problems)
    assert rvec is not None and tvec is not None
    return Camera(
        values["fx"] or 0.0, values["fy"] or 0.0, values["cx"] or 0.0, values["cy"] or 0.0,
        (rvec[0], rvec[1], rvec[2]), (tvec[0], tvec[1], tvec[2]),
        tuple(dist) if dist is not None else Camera.distortion,
        (int(size[0]), int(size[1])) if size is not None else None, ppm,
    )  # fmt: skip


def _numbers(reader: YamlReader, node: yaml.Node | None, path: str, least: int, most: int,
             limits: tuple[float, float, str]) -> list[float] | None:  # fmt: skip
    if node is None:
        return None
    count = f"{least}" if least == most else f"{least} or {most}"
    if not isinstance(node, yaml.SequenceNode) or not least <= len(node.value) <= most:
        reader.add(node, path, f"expected a list of {count} numbers, such as [0, 0, 1]")
        return None
    values = [reader.number(v, f"{path}[{i}]", limits) for i, v in enumerate(node.value)]
    return None if any(v is None for v in values) else [float(v) for v in values if v is not None]


def rectify(rgb: np.ndarray, camera: Camera, source: str = "picture") -> Rectified:
    """The picture as a fronto-parallel one of the front plane, and its calibration."""
    height, width = rgb.shape[:2]
    if camera.size is not None and camera.size != (width, height):
        w, h = camera.size
        raise _bad(
            source, f"the picture is {width} x {height} px; its camera file is for {w} x {h}"
        )
    k, dist = camera.matrix, np.array(camera.distortion, np.float64)
    flat = cv2.undistort(rgb, k, dist) if np.any(dist) else rgb
    to_image = camera.plane_to_image()
    to_plane = np.linalg.inv(to_image)
    # the picture's outer edges (a pixel's centre is at whole coordinates, its edges at halves)
    w, h = width - 0.5, height - 0.5
    corners = np.array([[-0.5, -0.5], [w, -0.5], [w, h], [-0.5, h]], np.float64)
    tl, tr, br, bl = _apply(to_plane, corners)
    x_left, x_right = max(tl[0], bl[0]), min(tr[0], br[0])
    z_top, z_bottom = min(tl[1], tr[1]), max(bl[1], br[1])
    if not (x_right > x_left and z_top > z_bottom):
        raise _bad(source, "the camera file's pose does not look at the front plane: the picture "
                   "covers no upright rectangle of it")  # fmt: skip
    ppm = camera.px_per_m or own_scale(camera, width, height)
    cols = math.floor((x_right - x_left) * ppm + 1e-6)
    rows = math.floor((z_top - z_bottom) * ppm + 1e-6)
    if cols < 1 or rows < 1:  # a pose too close, or a scale too coarse, for one pixel
        raise _bad(source, f"the picture covers {x_right - x_left:.3g} x {z_top - z_bottom:.3g} "
                   f"m of the front plane, under a pixel at {ppm:g} px/m: check the pose (tvec's "
                   "third number is the camera's distance) or raise px_per_m")  # fmt: skip
    if cols * rows > MAX_RECTIFIED_PX:
        fix = "lower its px_per_m" if camera.px_per_m else "give the camera file a px_per_m"
        raise _bad(source, f"rectified at {ppm:g} px/m the picture would be {cols:,} x {rows:,} "
                   f"px (it covers {x_right - x_left:.3g} x {z_top - z_bottom:.3g} m of the "
                   f"front plane), and disasm rectifies to at most {MAX_RECTIFIED_PX / 1e6:.0f} "
                   f"MP; {fix}, or check fx, fy and the pose")  # fmt: skip
    to_world = np.array([[1 / ppm, 0, x_left + 0.5 / ppm], [0, -1 / ppm, z_top - 0.5 / ppm],
                         [0, 0, 1]])  # fmt: skip
    warped = cv2.warpPerspective(flat, to_image @ to_world, (cols, rows),
                                 flags=cv2.INTER_LINEAR | cv2.WARP_INVERSE_MAP,
                                 borderMode=cv2.BORDER_REPLICATE)  # fmt: skip
    return Rectified(
        np.ascontiguousarray(warped), ppm, (round(float(x_left), 6), round(float(z_top), 6))
    )


def of_mujoco(pos: np.ndarray, xmat: np.ndarray, fovy_deg: float, size: tuple[int, int],
              plane_y: float) -> Camera:  # fmt: skip
    """The calibration of a MuJoCo perspective camera (at `pos`, its axes the columns of
    `xmat`, rendered `size` = width, height px) for the front plane y = `plane_y`: square
    pixels, the principal point in the middle, no distortion. MuJoCo's camera looks along its
    -z with y up; OpenCV's along +z with y down."""
    width, height = size
    f = (height / 2) / math.tan(math.radians(fovy_deg) / 2)
    flip = np.diag([1.0, -1.0, -1.0])
    to_world = np.array([[1.0, 0, 0], [0, 0, 1], [0, -1, 0]])  # object (x, -z, 0) -> world
    rotation = flip @ xmat.T @ to_world
    tvec = flip @ xmat.T @ (np.array([0.0, plane_y, 0.0]) - pos)
    rvec = cv2.Rodrigues(rotation)[0].ravel()
    return Camera(f, f, (width - 1) / 2, (height - 1) / 2, _floats(rvec), _floats(tvec),
                  size=(width, height))  # fmt: skip


def _floats(v: np.ndarray) -> tuple[float, float, float]:
    return float(v[0]), float(v[1]), float(v[2])


def camera_yaml(camera: Camera) -> str:
    """`camera` as a camera file `perceive IMAGE --camera` reads."""

    def num(v: float) -> str:  # 12 digits: a rotation's 1e-16 is 0
        return f"{v:.12g}" if abs(v) > 1e-12 else "0"

    lines = [f"{k}: {num(getattr(camera, k))}" for k in ("fx", "fy", "cx", "cy")]
    lines += [f"{k}: [{', '.join(num(v) for v in getattr(camera, k))}]"
              for k in ("rvec", "tvec", "distortion")]  # fmt: skip
    if camera.size is not None:
        lines.append(f"size: [{camera.size[0]}, {camera.size[1]}]")
    if camera.px_per_m is not None:
        lines.append(f"px_per_m: {num(camera.px_per_m)}")
    return "\n".join(lines) + "\n"


def _bad(source: str, why: str) -> InputError:
    return InputError([Problem(source, "", why)])


def _apply(h: np.ndarray, points: np.ndarray) -> np.ndarray:
    out = cv2.perspectiveTransform(points.reshape(-1, 1, 2).astype(np.float64), h)
    return np.asarray(out).reshape(-1, 2)


def own_scale(camera: Camera, width: int, height: int) -> float:
    """Pixels per metre the camera has at the middle of its picture (width x height px), in
    the finer direction, rounded."""
    to_image = camera.plane_to_image()
    to_plane = np.linalg.inv(to_image)
    centre = _apply(to_plane, np.array([[(width - 1) / 2, (height - 1) / 2]]))[0]
    step = 0.01
    around = centre + np.array([[0, 0], [step, 0], [0, step]])
    px = _apply(to_image, around)
    finer = max(np.linalg.norm(px[1] - px[0]), np.linalg.norm(px[2] - px[0])) / step
    # a round scale keeps the scene's edges on round numbers (399 px/m would not)
    return float(max(1, round(finer, -1) if finer >= 100 else round(finer)))
