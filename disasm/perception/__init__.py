"""Perception: the front camera's render turned into a bitmap of blocks (segment), scored against
the scene (report) and over noise and blur (sweep); a picture alone read into a scene (picture).

`is_picture` lives here, light: telling a picture's name from a scene's loads no OpenCV or
MuJoCo, so `perceive SCENE` with a wrong option is refused before either is imported."""

from pathlib import Path

IMAGE_SUFFIXES = (".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff")


def is_picture(arg: str) -> bool:
    """Whether a command-line argument names a picture (by its suffix) rather than a scene."""
    return Path(arg).suffix.lower() in IMAGE_SUFFIXES
