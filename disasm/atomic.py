"""Files that are either whole or absent: written to a temporary name beside the target, then
renamed onto it. A reader (or a user) never finds a half-written summary.json passing for a
finished one, whatever stops the writer: Ctrl-C, SIGTERM, a full disk."""

from __future__ import annotations

import os
from pathlib import Path

from .errors import EnvironmentProblem


def write_text(path: Path, text: str) -> None:
    """Write `text` to `path` atomically; a full disk or another OS error is one clear line."""
    path = Path(path)
    tmp = path.with_name(f".{path.name}.partial")
    try:
        with open(tmp, "w", encoding="utf-8") as f:
            f.write(text)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except OSError as exc:
        tmp.unlink(missing_ok=True)
        reason = "the disk is full" if exc.errno == 28 else (exc.strerror or str(exc))
        raise EnvironmentProblem(
            f"{path}: cannot write it: {reason}; nothing was left there"
        ) from None
