"""Writing a file where disasm may: never over an input, only over a regular file, and in a
journaled folder only over a file disasm can prove it wrote."""

from __future__ import annotations

import contextlib
import os
import stat
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import IO

from ..errors import InputError, Problem
from .journal import is_ours, journal_of, note, note_ahead


def check_replaceable(path: Path, inputs: Sequence[Path] = (), journaled: bool = True) -> None:
    """Refuse to write over `path` when it is not a regular file, is an input, or lies in a
    folder disasm keeps a journal of without being provably disasm's (`journaled`)."""
    try:
        st = os.lstat(path)
    except FileNotFoundError:
        return
    except OSError as exc:
        raise _refused(path, exc.strerror or str(exc)) from None
    if not stat.S_ISREG(st.st_mode):
        raise _refused(path, f"it is {_kind(st)}, not a regular file; it is not replaced")
    if any(same(path, i) for i in inputs):
        raise _refused(path, "it is this command's input; choose another output")
    if journaled and journal_of(Path(path).parent) is not None and not is_ours(path):
        raise _refused(path, "disasm did not write it (or it was changed since), so it is not "
                       "replaced; move it away or choose another output")  # fmt: skip


def _refused(path: Path, why: str) -> InputError:
    return InputError([Problem(str(path), "", why)])


def _kind(st: os.stat_result) -> str:
    mode = st.st_mode
    if stat.S_ISDIR(mode):
        return "a folder"
    if stat.S_ISLNK(mode):
        return "a symbolic link"
    if stat.S_ISCHR(mode) or stat.S_ISBLK(mode):
        return "a device"
    if stat.S_ISFIFO(mode):
        return "a named pipe"
    if stat.S_ISSOCK(mode):
        return "a socket"
    return "not a regular file"


def same(a: Path, b: Path) -> bool:
    with contextlib.suppress(OSError):
        return os.path.samefile(a, b)
    return False


def file_target(path: Path, where: str, inputs: Sequence[Path] = ()) -> None:
    """A file the user named as an output: not empty, not a folder, never an input, and only a
    regular file is replaced; its folder must exist."""
    text = str(path)
    if not text or text.endswith("/") or Path(path).is_dir():
        raise InputError([Problem(where, "", f"'{text}' is a folder or empty; name the file "
                                  "to write")])  # fmt: skip
    parent = Path(path).parent
    if not parent.is_dir():
        raise InputError([Problem(where, "", f"folder '{parent}' does not exist; create it or "
                                  "choose another path")])  # fmt: skip
    try:
        check_replaceable(Path(path), inputs)
    except InputError as exc:
        raise InputError([Problem(where, "", f"{p.where}: {p.message}")
                          for p in exc.problems]) from None  # fmt: skip


@contextlib.contextmanager
def created(path: Path, inputs: Sequence[Path] = ()) -> Iterator[IO[bytes]]:
    """A new binary file at `path`, written in place (an MCAP log grows as its run goes):
    noted as being written when it is created, and as whole when it is closed. A file of ours
    already there is replaced; any other is refused."""
    path = Path(path)
    check_replaceable(path, inputs)
    with contextlib.suppress(FileNotFoundError):
        path.unlink()
    note_ahead(path)
    f = open(path, "xb")  # noqa: SIM115 - closed below
    note(path, whole=False)
    try:
        yield f
    finally:
        f.close()
        note(path)
