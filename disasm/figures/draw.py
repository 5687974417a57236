"""What every picture shares: writing a PNG (or a one-line error naming the file), scene colours,
and text drawn in one font."""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np

from ..atomic import write_bytes
from ..errors import InputError, Problem

FONT = cv2.FONT_HERSHEY_SIMPLEX
BLACK = (0, 0, 0)


def bgr(hex_color: str) -> tuple[int, int, int]:
    r, g, b = (int(hex_color[i : i + 2], 16) for i in (1, 3, 5))
    return (b, g, r)


def write_png(img: np.ndarray, path: Path) -> None:
    """Encode and write a BGR image, or a one-line error naming the file."""
    ok, data = cv2.imencode(".png", img)
    if not ok:
        raise InputError([Problem(str(path), "", "could not encode the picture as PNG")])
    write_bytes(Path(path), data.tobytes())


def arrow(img: np.ndarray, start: tuple[int, int], end: tuple[int, int],
          colour: tuple[int, int, int], thick: int, head_px: float) -> None:  # fmt: skip
    """An arrow whose head is `head_px` long however long the arrow (the whole of a shorter
    one; cv2 rejects a head longer than its arrow); a dot where the two ends meet."""
    length = float(np.hypot(end[0] - start[0], end[1] - start[1]))
    if length < 2:
        cv2.circle(img, start, thick + 1, colour, -1, cv2.LINE_AA)
    else:
        tip = min(1.0, head_px / length)
        cv2.arrowedLine(img, start, end, colour, thick, cv2.LINE_AA, tipLength=tip)


def text(
    img: np.ndarray, words: str, org: tuple[int, int], size: float,
    colour: tuple[int, int, int] = BLACK, thick: int = 1,
) -> None:  # fmt: skip
    cv2.putText(img, words, org, FONT, size, colour, thick, cv2.LINE_AA)


def centred(
    img: np.ndarray, words: str, centre: tuple[int, int], size: float,
    colour: tuple[int, int, int] = BLACK, thick: int = 1,
) -> None:  # fmt: skip
    (w, h), _ = cv2.getTextSize(words, FONT, size, thick)
    text(img, words, (centre[0] - w // 2, centre[1] + h // 2), size, colour, thick)
