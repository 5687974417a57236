"""A benchmark's results as they finish: `piles.jsonl`, one JSON line per pile.

The first line says what the benchmark is (seed, draw, analyzers, budget, simulation settings,
versions); every other line is one finished pile: its scene file's text, its trials and its PD
runs. Each line is flushed to disk before the next pile is reported, so a run that is killed
(even by SIGKILL) keeps every pile it finished; at worst its last line is torn, and reading
drops it. `--resume` reads what is there and runs the rest. Reading and writing are apart, as
in the `mcap` package: `read_stream` knows nothing of how lines get written.
"""

from __future__ import annotations

import hashlib
import json
import os
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import IO, Any

from ..atomic import write_bytes
from ..errors import InputError, Problem
from ..outputs import note
from .results import PdRun, Trial

STREAM_FILE = "piles.jsonl"


@dataclass(frozen=True)
class PileResult:
    """One pile of a benchmark, drawn, predicted and simulated."""

    index: int  # pile k of the seed
    name: str
    style: str
    attempts: int  # draws made, the accepted one included
    scene_yaml: str  # the scene file's text, as `generate` writes it
    trials: tuple[Trial, ...]
    pd: tuple[PdRun, ...]
    seconds: dict[str, float]  # per analyzer: the timed calls (measured, not repeatable)
    calls: dict[str, int]
    features: dict[str, int]  # the pile's towers, walls, overhangs, ... (index.json)

    def to_json(self) -> dict[str, Any]:
        return asdict(self)

    @staticmethod
    def from_json(d: dict[str, Any]) -> PileResult:
        return PileResult(
            index=d["index"], name=d["name"], style=d["style"], attempts=d["attempts"],
            scene_yaml=d["scene_yaml"], trials=tuple(_trial(t) for t in d["trials"]),
            pd=tuple(_pd_run(r) for r in d["pd"]), seconds=d["seconds"], calls=d["calls"],
            features=d["features"],
        )  # fmt: skip


def _trial(d: dict[str, Any]) -> Trial:
    return Trial(**{
        **d, "predicted": tuple(d["predicted"]), "observed": tuple(d["observed"]),
        "arm_contacts": tuple(d["arm_contacts"]),
        "predicted_by": {k: tuple(v) for k, v in d["predicted_by"].items()},
    })  # fmt: skip


def _pd_run(d: dict[str, Any]) -> PdRun:
    sequence = None if d["sequence"] is None else tuple(d["sequence"])
    moved = tuple(tuple(m) for m in d["moved_at_step"])
    return PdRun(**{**d, "sequence": sequence, "moved_at_step": moved})


@dataclass(frozen=True)
class Stream:
    header: dict[str, Any]
    piles: dict[int, PileResult]  # by index
    torn: bool  # the last line was cut off (the run was killed while writing it)


def read_stream(path: Path) -> Stream:
    """What a benchmark's stream holds. A torn last line is dropped; a bad line elsewhere is an
    error naming it."""
    try:
        if not path.is_file():
            raise _bad(path, 0, "not a file")
        lines = path.read_bytes().decode("utf-8").split("\n")
    except UnicodeDecodeError as exc:
        raise _bad(path, 0, f"not a benchmark stream: byte {exc.start} is not UTF-8 text") from None
    except OSError as exc:
        raise _bad(path, 0, f"cannot read it: {exc.strerror or exc}") from None
    torn = bool(lines[-1])  # a finished line ends with a newline, so the last piece is empty
    body = lines[:-1]
    if not body:
        raise _bad(path, 1, "it is empty: no header line")
    header = _parse(path, 1, body[0])
    if not isinstance(header.get("benchmark"), dict):
        raise _bad(path, 1, "the first line is not a benchmark header")
    piles = {}
    for k, line in enumerate(body[1:], 2):
        try:
            pile = PileResult.from_json(_parse(path, k, line))
        except (KeyError, TypeError) as exc:
            raise _bad(path, k, f"not a pile result ({exc})") from None
        piles[pile.index] = pile
    return Stream(header["benchmark"], piles, torn)


def _parse(path: Path, line: int, text: str) -> dict[str, Any]:
    try:
        value = json.loads(text)
    except json.JSONDecodeError as exc:
        raise _bad(path, line, f"not JSON ({exc.msg})") from None
    if not isinstance(value, dict):
        raise _bad(path, line, "not a JSON object")
    return value


def _bad(path: Path, line: int, why: str) -> InputError:
    return InputError([Problem(f"{path}:{line}" if line else str(path), "", why)])


class StreamWriter:
    """Appends one line per finished pile and forces it to disk before returning."""

    def __init__(self, path: Path, header: dict[str, Any], keep: Stream | None = None):
        """A new stream (the header first), or, with `keep`, the one read from `path`, rewritten
        without its torn line so that appended lines start on a line of their own."""
        self.path = path
        lines = [{"benchmark": header}, *(p.to_json() for p in (keep.piles.values() if keep
                                                                  else ()))]  # fmt: skip
        text = "".join(json.dumps(line) + "\n" for line in lines).encode()
        write_bytes(path, text, mine=keep is not None)  # a resumed stream was read and checked
        self._hash = hashlib.sha256(text)
        self._file: IO[bytes] = path.open("ab")

    def write(self, pile: PileResult) -> None:
        line = (json.dumps(pile.to_json()) + "\n").encode()
        note(self.path, whole=False)  # killed while appending, it is still provably ours
        self._file.write(line)
        _sync(self._file)
        self._hash.update(line)
        note(self.path, digest=self._hash.hexdigest())

    def close(self) -> None:
        self._file.close()


def _sync(f: IO[bytes]) -> None:
    f.flush()
    os.fsync(f.fileno())
