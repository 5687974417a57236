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

from .claim import Claim, claim, holder, in_use
from .files import check_replaceable, created, file_target
from .journal import JOURNAL, is_ours, journal_of, make_folder, note, note_ahead, sha256_of

__all__ = [
    "JOURNAL", "Claim", "check_replaceable", "claim", "created", "file_target", "holder",
    "in_use", "is_ours", "journal_of", "make_folder", "note", "note_ahead", "sha256_of",
]  # fmt: skip
