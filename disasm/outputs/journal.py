"""The journal of an output folder, `.disasm`: what disasm made there, and the proof that it did.

One JSON line per file or folder. A finished file is disasm's while it has a size and SHA-256
noted for that path (which survive copying the folder); a file whose writer was killed mid-way
is disasm's while it is the inode last noted for that path; a folder is disasm's when it was
noted as made. Workers append their lines to it at once (O_APPEND: lines never mix).

What a file or folder will be is noted before it is made (`note_ahead`, `note_folder_ahead`):
a writer killed between making it and noting it (SIGKILL, a power cut) leaves nothing that a
rerun cannot prove and would refuse to replace.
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
COMPACTING = ".disasm.compacting"  # the journal's kept records while it is rewritten
BOOKKEEPING = (JOURNAL, COMPACTING)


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


def note_ahead(path: Path, data: bytes = b"") -> None:
    """Note, before writing it, that `path` is about to hold `data` (b"": a file about to be
    created, empty until its inode is noted)."""
    journal = journal_of(Path(path).parent)
    if journal is not None:
        digest = hashlib.sha256(data).hexdigest()
        _append(journal, {"p": relative(journal, path), "size": len(data), "sha256": digest})


def note_folder_ahead(path: Path) -> None:
    """Note, before making it, that the folder `path` is disasm's."""
    journal = journal_of(Path(path).parent)
    if journal is not None:
        _append(journal, {"p": relative(journal, path), "dir": True})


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


def read_records(journal: Path) -> dict[str, list[dict[str, Any]]]:
    """Path -> its records, oldest first (a torn or foreign line proves nothing and is
    skipped)."""
    out: dict[str, list[dict[str, Any]]] = {}
    text = ""
    for path in (journal.with_name(COMPACTING), journal):  # a rewrite killed half-way
        with contextlib.suppress(OSError):
            text += path.read_bytes().decode("utf-8", "replace") + "\n"
    for line in text.splitlines():
        with contextlib.suppress(ValueError):
            record = json.loads(line)
            if isinstance(record, dict) and isinstance(record.get("p"), str):
                out.setdefault(record["p"], []).append(record)
    return out


def proof(path: Path, st: os.stat_result, records: list[dict[str, Any]]) -> dict[str, Any] | None:
    """The record that proves `path` disasm's, or None. A content is proof wherever it stands
    (the file is what disasm wrote there); an inode only as the path's last record, since a
    finished file's inode number is reused once it is gone."""
    if stat.S_ISDIR(st.st_mode):
        return next((r for r in records if r.get("dir")), None)
    if not stat.S_ISREG(st.st_mode) or not records:
        return None
    if records[-1].get("ino") == st.st_ino:
        return records[-1]
    sized = [r for r in records if "sha256" in r and r.get("size") == st.st_size]
    digest = sha256_of(path) if sized else None
    return next((r for r in sized if r["sha256"] == digest), None)


def proven(path: Path, st: os.stat_result, records: list[dict[str, Any]]) -> bool:
    return proof(path, st, records) is not None


def is_ours(path: Path) -> bool:
    """Whether disasm can prove it wrote `path` (a regular file or a folder it made)."""
    journal = journal_of(Path(path).parent)
    if journal is None:
        return False
    try:
        st = os.lstat(path)
    except OSError:
        return False
    return proven(Path(path), st, read_records(journal).get(relative(journal, path), []))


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
        note_folder_ahead(d)
        with contextlib.suppress(FileExistsError):  # a worker beside us made it first
            d.mkdir()
