"""Claiming an output folder: new, empty or disasm's; locked; cleared of what an earlier command
wrote under the names this one writes, and of nothing else."""

from __future__ import annotations

import contextlib
import fcntl
import json
import os
import stat
import time
from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..errors import InputError, Problem
from .files import same
from .journal import (
    BOOKKEEPING,
    COMPACTING,
    JOURNAL,
    journal_of,
    make_folder,
    proof,
    proven,
    read_records,
    relative,
)


@dataclass
class Claim:
    """A folder this process writes into, locked until `release` (or the end of a `with`)."""

    folder: Path
    removed: tuple[str, ...]
    _lock: int | None = field(default=None, repr=False)

    def release(self) -> None:
        if self._lock is not None:
            os.close(self._lock)
            self._lock = None

    def __enter__(self) -> Claim:
        return self

    def __exit__(self, *exc: object) -> None:
        self.release()


def claim(
    folder: Path | str, owned: Sequence[str], *, command: str = "", inputs: Sequence[Path] = (),
    keep: Sequence[str] = (), where: str = "out_dir",
) -> Claim:  # fmt: skip
    """Make `folder` this command's: create it, or accept it when it is empty or disasm's, lock
    it, and remove what an earlier command left under the names or globs of `owned` (but not
    those of `keep`). Anything there that disasm cannot prove it wrote, or an input of this
    command, is refused before anything is removed."""
    if not str(folder).strip():  # Path("") would be the current folder
        raise InputError([Problem(where, "", "the folder is empty (an unset variable?); name a "
                                  "new or empty folder")])  # fmt: skip
    folder = Path(folder)
    try:
        return _claim(folder, owned, command, inputs, keep, where)
    except OSError as exc:
        why = f"cannot write to '{folder}': {exc.strerror or exc}; choose another folder"
        raise InputError([Problem(where, "", why)]) from None


def _claim(folder: Path, owned: Sequence[str], command: str, inputs: Sequence[Path],
           keep: Sequence[str], where: str) -> Claim:  # fmt: skip
    if folder.exists() and not folder.is_dir():
        why = f"'{folder}' is a file, not a folder; name a new or empty folder"
        raise InputError([Problem(where, "", why)])
    journal = _journal_for(folder, where)
    make_folder(folder)
    lock = _lock(journal, folder, command, where)
    try:
        removable, theirs = _sweep(folder, journal, owned, keep, inputs)
        if theirs:
            raise InputError([Problem(where, "", f"'{folder}': {_listing(theirs)} "
                                      f"{'was' if len(theirs) == 1 else 'were'} not written by "
                                      "disasm (or changed since), and disasm writes there; "
                                      "nothing was removed: move it away or choose another "
                                      "folder")])  # fmt: skip
        for path in removable:
            path.rmdir() if path.is_dir() and not path.is_symlink() else path.unlink()
        _compact(journal, lock)
        _hold(lock, command)
    except BaseException:
        os.close(lock)
        raise
    shown = dict.fromkeys(p.relative_to(folder).parts[0] for p in removable)
    return Claim(folder, tuple(shown), lock)


def _journal_for(folder: Path, where: str) -> Path:
    """The journal a claim of `folder` keeps and locks: its own; for a new or empty folder a new
    one of its own (even inside another command's folder, so sibling runs do not wait on one
    lock); for a folder that holds files and no journal, the nearest above it that can prove
    them, or a refusal."""
    own = folder / JOURNAL
    theirs = (
        sorted(n for n in os.listdir(folder) if n not in BOOKKEEPING) if folder.is_dir() else []
    )
    if own.is_file() or not theirs:
        return own
    above = journal_of(folder)
    if above is None:
        why = f"'{folder}' holds files disasm did not write ({_listing(theirs)})"
        raise InputError([Problem(where, "", why + "; choose a new or empty folder")])
    return above


def _listing(names: Sequence[str], shown: int = 3) -> str:
    more = len(names) - shown
    return ", ".join(names[:shown]) + (f" and {more} more" if more > 0 else "")


def _lock(journal: Path, folder: Path, command: str, where: str) -> int:
    """The folder's lock (the journal of a folder it claims, or of the tree it lies in)."""
    fd = os.open(journal, os.O_RDWR | os.O_CREAT | os.O_APPEND, 0o644)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        os.close(fd)
        why = f"'{folder}' is in use by {holder(journal)}"
        raise InputError([Problem(where, "", why + "; wait for it to end or choose another "
                                  "folder")]) from None  # fmt: skip
    return fd


def _hold(fd: int, command: str) -> None:
    about = {"holder": {"pid": os.getpid(), "command": command or "disasm",
                        "since": time.strftime("%Y-%m-%d %H:%M:%S")}}  # fmt: skip
    os.write(fd, (json.dumps(about) + "\n").encode())


def holder(journal: Path) -> str:
    """Who holds (or last held) a journal's lock, in words."""
    about: Any = None
    with contextlib.suppress(OSError):
        for line in journal.read_bytes().decode("utf-8", "replace").splitlines():
            with contextlib.suppress(ValueError):
                about = json.loads(line).get("holder", about)
    try:
        return f"{about['command']} (pid {about['pid']}, since {about['since']})"
    except (KeyError, TypeError):
        return "another disasm command"


def in_use(folder: Path) -> str | None:
    """Who is writing into `folder` now (or into the tree it lies in), or None when nobody is."""
    path = journal_of(Path(folder))
    if path is None:
        return None
    try:
        fd = os.open(path, os.O_RDONLY)
    except OSError:
        return None
    try:
        fcntl.flock(fd, fcntl.LOCK_SH | fcntl.LOCK_NB)
    except BlockingIOError:
        return holder(path)
    finally:
        os.close(fd)
    return None


def _sweep(folder: Path, journal: Path, owned: Sequence[str], keep: Sequence[str],
           inputs: Sequence[Path]) -> tuple[list[Path], list[str]]:  # fmt: skip
    """What to remove (files, then folders deepest first) and what is in the way. Each path is
    proved by the journal nearest above it (a run folder inside may keep its own)."""
    journals: dict[Path, dict[str, list[dict[str, Any]]]] = {}

    def records(path: Path) -> list[dict[str, Any]]:
        nearest = journal_of(path.parent) or journal
        if nearest not in journals:
            journals[nearest] = read_records(nearest)
        return journals[nearest].get(relative(nearest, path), [])

    files: list[Path] = []
    dirs: list[Path] = []
    theirs: list[str] = []
    skip = {p for pattern in keep for p in folder.glob(pattern)}
    for pattern in owned:
        for top in sorted(folder.glob(pattern)):
            if top in skip or top.name in BOOKKEEPING:
                continue
            for path in _tree(top):
                st = os.lstat(path)
                if path.name in BOOKKEEPING and path != top:
                    files.append(path)
                elif any(same(path, i) for i in inputs):
                    theirs.append(f"{path.relative_to(folder)} (an input of this command)")
                elif not proven(path, st, records(path)):
                    theirs.append(str(path.relative_to(folder)))
                else:
                    (dirs if stat.S_ISDIR(st.st_mode) else files).append(path)
    for pattern in owned:  # a killed writer's temporary file: removed if ours, else let be
        for left in sorted(folder.glob(f".{pattern}.partial*")):
            if left not in skip and proven(left, os.lstat(left), records(left)):
                files.append(left)
    return files + sorted(set(dirs), key=lambda p: -len(p.parts)), theirs


def _tree(top: Path) -> Iterator[Path]:
    """`top` and, for a real folder (not a link to one), everything under it."""
    yield top
    if top.is_dir() and not top.is_symlink():
        for root, dirnames, filenames in os.walk(top):
            for name in sorted(dirnames) + sorted(filenames):
                yield Path(root) / name


def _compact(journal: Path, fd: int) -> None:
    """Drop the records of what is gone, so the journal does not grow run after run. Rewritten
    in place (it is the lock) while nothing else writes, after the kept records are safe beside
    it (`COMPACTING`, read with it): killed half-way, it still proves all it did."""
    kept = []
    for rel, records in read_records(journal).items():
        path = journal.parent / rel
        with contextlib.suppress(OSError):
            if (record := proof(path, os.lstat(path), records)) is not None:
                kept.append(json.dumps(record, separators=(",", ":")))
    text = "".join(line + "\n" for line in kept).encode()
    side = journal.with_name(COMPACTING)
    kept_fd = os.open(side, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o644)
    try:
        _write_synced(kept_fd, text)
    finally:
        os.close(kept_fd)
    os.ftruncate(fd, 0)
    _write_synced(fd, text)
    side.unlink()


def _write_synced(fd: int, data: bytes) -> None:
    view = memoryview(data)
    while view:
        view = view[os.write(fd, view) :]
    os.fsync(fd)
