"""Files that are either whole or absent: written to a temporary name beside the target, then
renamed onto it. A reader (or a user) never finds a half-written summary.json passing for a
finished one, whatever stops the writer: Ctrl-C, SIGTERM, a full disk. Each file is noted in
its folder's journal (`outputs`), and only a regular file of ours is ever replaced."""

from __future__ import annotations

import contextlib
import errno
import os
from collections.abc import Sequence
from pathlib import Path

from .errors import EnvironmentProblem
from .outputs import check_replaceable, is_ours, note, note_ahead


def os_error_reason(exc: OSError) -> str:
    """What went wrong, in words: 'the disk is full' for ENOSPC, the system's text otherwise."""
    return "the disk is full" if exc.errno == errno.ENOSPC else (exc.strerror or str(exc))


def write_text(path: Path, text: str, inputs: Sequence[Path] = (), *, mine: bool = False) -> None:
    """Write `text` to `path` atomically; a full disk or another OS error is one clear line."""
    write_bytes(path, text.encode("utf-8"), inputs, mine=mine)


def write_bytes(
    path: Path, data: bytes, inputs: Sequence[Path] = (), *, mine: bool = False
) -> None:
    """Write `data` to `path` atomically. Refused (one line, nothing written) when `path` is
    not a regular file, is one of `inputs`, or is a file disasm cannot prove it wrote in a
    folder it keeps a journal of (unless `mine`: the caller has read and checked it as its own,
    as `--resume` does a benchmark's stream)."""
    path = Path(path)
    check_replaceable(path, inputs, journaled=not mine)
    tmp = path.with_name(f".{path.name}.partial")
    try:
        fd, tmp = _create(tmp)
        try:
            note(tmp, whole=False)
            view = memoryview(data)
            while view:
                view = view[os.write(fd, view) :]
            os.fsync(fd)
        finally:
            os.close(fd)
        note_ahead(path, data)
        os.replace(tmp, path)
    except OSError as exc:
        with contextlib.suppress(OSError):  # a read-only file system refuses this too
            tmp.unlink()
        raise EnvironmentProblem(
            f"{path}: cannot write it: {os_error_reason(exc)}; nothing was left there"
        ) from None


def _create(tmp: Path) -> tuple[int, Path]:
    """The temporary file, new: one an earlier, killed writer of ours left is replaced, and
    beside anybody else's the name gets this process's id."""
    if os.path.lexists(tmp):
        if is_ours(tmp):
            tmp.unlink()
        else:
            tmp = tmp.with_name(f"{tmp.name}.{os.getpid()}")
    note_ahead(tmp)
    return os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o644), tmp
