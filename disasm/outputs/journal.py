"""The journal of an output folder, `.disasm`: what disasm made there, and the proof that it did.

One JSON line per file or folder. A finished file is disasm's while it has the size and SHA-256
noted when it was written (which survive copying the folder); a file whose writer was killed
mid-way is disasm's while it is the inode noted when it was created; a folder is disasm's when
it was noted as made. Workers append their lines to it at once (O_APPEND: lines never mix).
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
import stat
from pathlib import Path
from typing import Any

JOURNAL = ".disasm"  # the bookkeeping itself: never removed, never in the way


def journal_of(folder: Path) -> Path | None:
    """The journal that covers `folder`: its own, or its nearest ancestor's."""
    here = Path(os.path.abspath(folder))
    for d in (here, *here.parents):
        if (d / JOURNAL).is_file():
            return d / JOURNAL
    return None


def note(path: Path, whole: bool = True, digest: str | None = None) -> None:
    """Note in the covering journal (if any) that disasm made `path`: a file being written
    (`whole` False: its inode), a finished one (its size and SHA-256, `digest` when the caller
    has it), or a folder. Nothing is noted where no journal covers the path (a file the user
    named, in a folder of theirs)."""
    journal = journal_of(Path(path).parent)
    if journal is None:
        return
    with contextlib.suppress(OSError):  # an unnoted file is merely one we will not remove
        st = os.lstat(path)
        record: dict[str, Any] = {"p": relative(journal, path)}
        if stat.S_ISDIR(st.st_mode):
            record["dir"] = True
        elif whole:
            record.update(size=st.st_size, sha256=digest or sha256_of(Path(path)))
        else:
            record["ino"] = st.st_ino
        _append(journal, record)


def sha256_of(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        while chunk := f.read(1 << 20):
            h.update(chunk)
    return h.hexdigest()


def relative(journal: Path, path: Path) -> str:
    return os.path.relpath(os.path.abspath(path), journal.parent)


def _append(journal: Path, record: dict[str, Any]) -> None:
    # one write(2) on an O_APPEND file: the workers' lines never interleave
    fd = os.open(journal, os.O_WRONLY | os.O_APPEND)
    try:
        os.write(fd, (json.dumps(record, separators=(",", ":")) + "\n").encode())
    finally:
        os.close(fd)


def read_records(journal: Path) -> dict[str, dict[str, Any]]:
    """Path -> its last record (a torn or foreign line proves nothing and is skipped)."""
    out: dict[str, dict[str, Any]] = {}
    try:
        text = journal.read_bytes().decode("utf-8", "replace")
    except OSError:
        return out
    for line in text.splitlines():
        with contextlib.suppress(ValueError):
            record = json.loads(line)
            if isinstance(record, dict) and isinstance(record.get("p"), str):
                out[record["p"]] = record
    return out


def proven(path: Path, st: os.stat_result, record: dict[str, Any] | None) -> bool:
    if record is None:
        return False
    if stat.S_ISDIR(st.st_mode):
        return bool(record.get("dir"))
    if not stat.S_ISREG(st.st_mode):
        return False
    if "sha256" in record:
        return record.get("size") == st.st_size and record["sha256"] == sha256_of(path)
    return record.get("ino") == st.st_ino


def is_ours(path: Path) -> bool:
    """Whether disasm can prove it wrote `path` (a regular file or a folder it made)."""
    journal = journal_of(Path(path).parent)
    if journal is None:
        return False
    try:
        st = os.lstat(path)
    except OSError:
        return False
    return proven(Path(path), st, read_records(journal).get(relative(journal, path)))


def make_folder(folder: Path) -> None:
    """`folder` and any missing parents, each noted as disasm's under a covering journal."""
    missing = []
    p = Path(folder)
    while not p.exists():
        missing.append(p)
        if p.parent == p:
            break
        p = p.parent
    for d in reversed(missing):
        with contextlib.suppress(FileExistsError):  # a worker beside us made it first
            d.mkdir()
            note(d)
