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


MAX_LINE_BYTES = 64_000_000  # a pile of 200 blocks with every PD run is under 1 MB
MAX_STREAM_BYTES = 4_000_000_000  # 2000 such piles, twice over


def read_stream(path: Path) -> Stream:
    """What a benchmark's stream holds, every line checked (issue 33: a header without
    `params`, a string seed, a pile given twice, a trial of a block its pile lacks, 5000 nested
    arrays each ended in a traceback or a wrong count). A torn last line is dropped and said
    (`Stream.torn`); a bad line elsewhere is an error naming it. Read with a bound, whatever
    the file's size says."""
    if not path.is_file():
        raise _bad(path, 0, "not a file")
    body, torn = _lines(path)
    if not body:
        raise _bad(path, 1, "it is empty: no header line")
    header = _header(path, _parse(path, 1, body[0]))
    piles: dict[int, PileResult] = {}
    named: dict[str, int] = {}
    for k, line in enumerate(body[1:], 2):
        pile = _pile(path, k, _parse(path, k, line))
        if pile.index in piles or pile.name in named:
            first = named.get(pile.name) or named.get(piles[pile.index].name)
            raise _bad(path, k, f"pile {pile.name} (index {pile.index}) is given twice (first "
                       f"on line {first}); a benchmark has each pile once")  # fmt: skip
        piles[pile.index], named[pile.name] = pile, k
    return Stream(header, piles, torn)


def _lines(path: Path) -> tuple[list[str], bool]:
    """The stream's finished lines, and whether a torn one followed them."""
    out: list[str] = []
    total = 0
    try:
        with open(path, "rb") as f:
            while line := f.readline(MAX_LINE_BYTES + 1):
                total += len(line)
                if len(line) > MAX_LINE_BYTES or total > MAX_STREAM_BYTES:
                    limit = f"{MAX_LINE_BYTES:,} bytes a line and {MAX_STREAM_BYTES:,} in all"
                    raise _bad(path, len(out) + 1, f"longer than a benchmark stream's {limit}")
                try:
                    out.append(line.decode("utf-8"))
                except UnicodeDecodeError as exc:
                    at = total - len(line) + exc.start
                    why = f"not a benchmark stream: byte {at} is not UTF-8 text"
                    raise _bad(path, 0, why) from None
    except OSError as exc:
        raise _bad(path, 0, f"cannot read it: {exc.strerror or exc}") from None
    torn = bool(out) and not out[-1].endswith("\n")  # a finished line ends with a newline
    return (out[:-1] if torn else out), torn


# the header's fields and what each must be (`_header`)
_HEADER = {"seed": int, "mode": str, "params": dict, "blocks": list, "style": str,
           "analyzers": list}  # fmt: skip


def _header(path: Path, doc: dict[str, Any]) -> dict[str, Any]:
    header = doc.get("benchmark")
    if not isinstance(header, dict):
        raise _bad(path, 1, "the first line is not a benchmark header")
    for key, kind in _HEADER.items():
        value = header.get(key)
        if not isinstance(value, kind) or isinstance(value, bool):
            got = "missing" if key not in header else f"{type(value).__name__} {_short(value)}"
            raise _bad(path, 1, f"benchmark.{key}: expected {_KIND[kind]}, got {got}")
    moved = header["params"].get("moved_m")
    if isinstance(moved, bool) or not isinstance(moved, int | float) or not 0 < moved < 100:
        raise _bad(path, 1, f"benchmark.params.moved_m: expected a distance in metres, got "
                   f"{_short(moved)}")  # fmt: skip
    if not isinstance(header.get("versions", {}), dict):
        raise _bad(path, 1, "benchmark.versions: expected a mapping of packages to versions")
    return header


_KIND = {int: "a whole number", str: "text", dict: "a mapping", list: "a list"}


def _short(value: Any) -> str:
    text = json.dumps(value)
    return text if len(text) <= 40 else text[:40] + "…"


def _pile(path: Path, line: int, doc: dict[str, Any]) -> PileResult:
    """A pile line, its trials and PD runs about blocks its own scene has."""
    from ..errors import SceneError
    from ..model.scene_file import parse_scene

    try:
        pile = PileResult.from_json(doc)
        if not isinstance(pile.index, int) or isinstance(pile.index, bool) or pile.index < 0:
            raise TypeError(f"index {_short(pile.index)} is not a whole number")
        if not isinstance(pile.name, str) or not isinstance(pile.scene_yaml, str):
            raise TypeError("name and scene_yaml must be text")
    except (KeyError, TypeError, ValueError, AttributeError) as exc:
        raise _bad(path, line, f"not a pile result ({exc})") from None
    try:
        names = set(parse_scene(pile.scene_yaml, f"piles/{pile.name}.yaml").names)
    except SceneError as exc:
        raise _bad(path, line, f"pile {pile.name}'s scene: {exc.problems[0]}") from None
    for t in pile.trials:
        strays = sorted({t.block, *t.observed, *t.predicted} - names)
        if strays:
            raise _bad(path, line, f"pile {pile.name}: a trial names {', '.join(strays)}, which "
                       "its scene does not have")  # fmt: skip
    for r in pile.pd:
        strays = sorted({r.target, *(r.sequence or ())} - names)
        if strays:
            raise _bad(path, line, f"pile {pile.name}: a PD run names {', '.join(strays)}, which "
                       "its scene does not have")  # fmt: skip
    return pile


def _parse(path: Path, line: int, text: str) -> dict[str, Any]:
    try:
        value = json.loads(text)
    except json.JSONDecodeError as exc:
        raise _bad(path, line, f"not JSON ({exc.msg})") from None
    except RecursionError:
        raise _bad(path, line, "not a benchmark line: nested too deeply") from None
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
