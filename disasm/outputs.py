"""What disasm writes into a folder, and the proof that it wrote it.

A command that writes a folder (`--out`) first claims it (`claim`): a new or empty folder, or
one that disasm wrote before. Every file and folder disasm makes inside is noted in the folder's
journal, `.disasm` (one JSON line each), so that a later command can prove which files
are its own: a finished file is ours while it has the size and SHA-256 noted when it was
written (which survive copying the folder); a file whose writer was killed mid-way is ours while
it is the inode noted when it was created.

Only such files are ever removed. When a command would clear a name it writes (summary.json,
trials/, matrix_*.png, ...) and finds there anything it cannot prove it wrote, it refuses in one
line and removes nothing; a folder holding anything else with no journal is refused too. The
journal is also the folder's lock (flock, released by the kernel when its holder dies): two
commands never write one folder at once, and the one refused is told who holds it.

A file a user names as the output itself (`--png FILE`, `perceive IMAGE --out FILE`) is
checked by `file_target`: never an input, only a regular file is replaced.
"""

from __future__ import annotations

import contextlib
import fcntl
import hashlib
import json
import os
import stat
import time
from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import IO, Any

from .errors import InputError, Problem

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
        record: dict[str, Any] = {"p": _rel(journal, path)}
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


def _rel(journal: Path, path: Path) -> str:
    return os.path.relpath(os.path.abspath(path), journal.parent)


def _append(journal: Path, record: dict[str, Any]) -> None:
    # one write(2) on an O_APPEND file: the workers' lines never interleave
    fd = os.open(journal, os.O_WRONLY | os.O_APPEND)
    try:
        os.write(fd, (json.dumps(record, separators=(",", ":")) + "\n").encode())
    finally:
        os.close(fd)


def _records(journal: Path) -> dict[str, dict[str, Any]]:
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


def _proven(path: Path, st: os.stat_result, record: dict[str, Any] | None) -> bool:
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
    return _proven(Path(path), st, _records(journal).get(_rel(journal, path)))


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
    if any(_same(path, i) for i in inputs):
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


def _same(a: Path, b: Path) -> bool:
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
    f = open(path, "xb")  # noqa: SIM115 - closed below
    note(path, whole=False)
    try:
        yield f
    finally:
        f.close()
        note(path)


# ---- claiming a folder ------------------------------------------------------------------------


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
    journal = journal_of(folder)
    if journal is None and folder.exists():
        theirs = sorted(n for n in os.listdir(folder) if n != JOURNAL)
        if theirs:
            why = f"'{folder}' holds files disasm did not write ({_listing(theirs)})"
            raise InputError([Problem(where, "", why + "; choose a new or empty folder")])
    make_folder(folder)
    if journal is None:
        journal = folder / JOURNAL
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
    """What to remove (files, then folders deepest first) and what is in the way."""
    records = _records(journal)
    files: list[Path] = []
    dirs: list[Path] = []
    theirs: list[str] = []
    skip = {p for pattern in keep for p in folder.glob(pattern)}
    for pattern in owned:
        for top in sorted(folder.glob(pattern)):
            if top in skip or top.name == JOURNAL:
                continue
            for path in _tree(top):
                st = os.lstat(path)
                rel = _rel(journal, path)
                if path.name == JOURNAL and path != top:
                    files.append(path)
                elif any(_same(path, i) for i in inputs):
                    theirs.append(f"{path.relative_to(folder)} (an input of this command)")
                elif not _proven(path, st, records.get(rel)):
                    theirs.append(str(path.relative_to(folder)))
                else:
                    (dirs if stat.S_ISDIR(st.st_mode) else files).append(path)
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
    in place (it is the lock) while nothing else writes: killed half-way, it proves less, and
    disasm then removes less, never more."""
    kept = []
    for rel, record in _records(journal).items():
        path = journal.parent / rel
        with contextlib.suppress(OSError):
            if _proven(path, os.lstat(path), record):
                kept.append(json.dumps(record, separators=(",", ":")))
    os.ftruncate(fd, 0)
    os.write(fd, "".join(line + "\n" for line in kept).encode())
