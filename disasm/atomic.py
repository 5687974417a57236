"""Files that are either whole or absent: written to a temporary name beside the target, then
renamed onto it. A reader (or a user) never finds a half-written summary.json passing for a
finished one, whatever stops the writer: Ctrl-C, SIGTERM, a full disk."""

from __future__ import annotations

import errno
import os
from pathlib import Path

from .errors import EnvironmentProblem


def os_error_reason(exc: OSError) -> str:
    """What went wrong, in words: 'the disk is full' for ENOSPC, the system's text otherwise."""
    return "the disk is full" if exc.errno == errno.ENOSPC else (exc.strerror or str(exc))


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
        raise EnvironmentProblem(
            f"{path}: cannot write it: {os_error_reason(exc)}; nothing was left there"
        ) from None
