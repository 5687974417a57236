"""A benchmark's piles judged again, by analyzers told other masses (issue 26:
`disasm benchmark --from FOLDER --masses ...`, `make benchmark-masses`).

The world does not change with what the analyzers are told, so neither do the trials' simulated
outcomes: they are read from the earlier benchmark's `piles.jsonl`, and only the predictions are
made again, each pile in a worker, every block of it pulled from the intact pile. No trial is
simulated; `sim`, which simulates as its way of predicting, is the one analyzer that runs MuJoCo
here. Where an analyzer says what the worst masses are (`lp-robust`'s witness) and its verdict
is over-cautious, the pile is simulated once more with the witness masses and the block
removed, to see whether the price it made the robot pay was real: whether those masses,
which lie in the ranges, make something fall.
"""

from __future__ import annotations

import contextlib
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace
from functools import partial
from pathlib import Path
from typing import Any

from ..errors import InputError, Problem
from ..model.geometry import geometric_relations
from ..model.masses import MassKnowledge, told
from ..model.relations import Pile
from ..model.scene_file import parse_scene
from ..outputs import claim
from .parallel import parallel_map
from .predict import time_calls
from .results import Config, Evaluation, Trial
from .stream import STREAM_FILE, PileResult, read_stream

RESCORE_FILES = ("summary.json", "report.md", "manifest.json", "analyzers.png", "matrix_*.png",
                 "witness.json")  # fmt: skip


@dataclass(frozen=True)
class Judged:
    """One pile's trials with the new predictions, the calls timed, and the witnesses tried."""

    name: str
    scene_yaml: str
    trials: tuple[Trial, ...]
    seconds: dict[str, float]
    calls: dict[str, int]
    # per analyzer with a witness: (over-cautious verdicts, those whose witness drops something)
    witnessed: dict[str, tuple[int, int]]


def judge(pile: PileResult, analyzers: tuple[str, ...], knowledge: MassKnowledge) -> Judged:
    """The pile's predictions again (in a worker)."""
    from ..reasoning import ANALYZERS

    scene = parse_scene(pile.scene_yaml, f"piles/{pile.name}.yaml")
    rel = told(geometric_relations(scene), scene, knowledge)
    whole = Pile.of(rel)
    seconds, calls = {}, {}
    for a in analyzers:
        seconds[a], calls[a] = time_calls(ANALYZERS[a], rel)
    trials: list[Trial] = []
    witnessed: dict[str, tuple[int, int]] = {}
    for t in pile.trials:
        by = {a: tuple(whole.ordered(ANALYZERS[a].falls(whole, t.block))) for a in analyzers}
        trials.append(replace(t, predicted=by[analyzers[0]], predicted_by=by, cascade_by={},
                              cascade=False))  # fmt: skip
        for a in analyzers:
            witness = rel.mass_range and hasattr(ANALYZERS[a], "worst")  # lp-robust, ranged
            if t.error is None and by[a] and not t.observed and witness:
                cautious, fell = witnessed.get(a, (0, 0))
                witnessed[a] = (cautious + 1, fell + _witness_falls(ANALYZERS[a], whole, t.block))
    return Judged(pile.name, pile.scene_yaml, tuple(trials), seconds, calls, witnessed)


def _witness_falls(analyzer: Any, pile: Pile, block: str) -> bool:
    """Whether the pile with the analyzer's witness masses drops something in MuJoCo when
    `block` is removed (the geometry and friction its file gives)."""
    from ..sim.lookahead import Lookahead

    witness = analyzer.worst(pile, block).witness
    heavier = replace(pile.relations, mass={**pile.relations.mass, **witness})
    return bool(Lookahead().falls(Pile(heavier, pile.present), block))


@dataclass(frozen=True)
class Rescored:
    evaluation: Evaluation
    witnessed: dict[str, tuple[int, int]]  # summed over the piles
    wall_s: float
    torn: bool = False  # the source's last line was cut off, and was left out
    simulated_with: dict[str, Any] = field(default_factory=dict)  # the trials' versions

    def version_differences(self) -> list[str]:
        """'mujoco 4.0.0 (today 4.1.0)' for each package the trials were simulated with in
        another version than this process has (the trials are that version's outcomes)."""
        from ..provenance import versions

        today = versions()
        return [f"{k} {v} (today {today.get(k)})" for k, v in sorted(self.simulated_with.items())
                if k in today and today[k] != v and k != "disasm"]  # fmt: skip


def rescore(source: Path, analyzers: Sequence[str], knowledge: MassKnowledge, *,
            out_dir: Path | None = None, workers: int = 1, command: str = "",
            on_start: Callable[[int], None] | None = None,
            on_pile: Callable[[Any], None] | None = None) -> Rescored:  # fmt: skip
    """The piles of the benchmark in `source` judged again by `analyzers`, told `knowledge`.
    The source is read and checked, and the output folder claimed, before any pile is judged:
    a second judgement into the same folder is refused at once, not at the end."""
    if not str(source).strip():  # Path("") would be the current folder
        raise InputError([Problem("from", "", "the folder is empty (an unset variable?); name "
                                  "the benchmark's folder")])  # fmt: skip
    source = Path(source)
    if out_dir is not None:
        _check_out(source, Path(out_dir))
    stream = read_stream(source / STREAM_FILE)
    if stream.header.get("mode") != "vanish":
        why = (f"{source}'s benchmark pulled in {stream.header.get('mode')} mode; its piles are "
               "judged again from vanish trials only")  # fmt: skip
        raise InputError([Problem("from", "", why)])
    with contextlib.ExitStack() as stack:
        if out_dir is not None:
            stack.enter_context(claim(out_dir, RESCORE_FILES, command=command,
                                      inputs=[source / STREAM_FILE]))  # fmt: skip
        result = _judged(source, stream, tuple(analyzers), knowledge, workers, on_start, on_pile)
        if out_dir is not None:
            _write(result, source, Path(out_dir), command, workers, stream.header["params"])
    return result


def _check_out(source: Path, out_dir: Path) -> None:
    """An --out that is neither the source nor another command's results (a benchmark's or an
    evaluation's summary, report and manifest would be replaced)."""
    if out_dir.resolve() == source.resolve():
        why = (
            f"'{out_dir}' would write over the benchmark it judges again ({source}: its "
            "summary, report and pictures); give the new judgement a folder of its own"
        )
        raise InputError([Problem("out_dir", "", why)])
    if (out_dir / STREAM_FILE).exists() or (out_dir / STREAM_FILE).is_symlink():
        why = (
            f"'{out_dir}' holds a benchmark ({STREAM_FILE}), whose summary, report and "
            "manifest the judgement would replace; give it a folder of its own"
        )
        raise InputError([Problem("out_dir", "", why)])
    made_by = _manifest_command(out_dir)
    if made_by is not None and not made_by[1]:
        why = (
            f"'{out_dir}' holds the results of `{made_by[0]}`, which the judgement would "
            "replace; give it a folder of its own"
        )
        raise InputError([Problem("out_dir", "", why)])


def _manifest_command(folder: Path) -> tuple[str, bool] | None:
    """The command that wrote the folder's manifest.json, and whether it was a judgement
    (`benchmark --from`: its manifest names a source); None without a readable manifest."""
    import json

    try:
        with open(folder / "manifest.json", "rb") as f:
            doc = json.loads(f.read(1_000_000))
    except (OSError, ValueError, RecursionError):
        return None
    if not isinstance(doc, dict):
        return None
    return str(doc.get("command", "another command"))[:80], "source" in doc


def _judged(source: Path, stream: Any, names: tuple[str, ...], knowledge: MassKnowledge,
            workers: int, on_start: Callable[[int], None] | None,
            on_pile: Callable[[Any], None] | None) -> Rescored:  # fmt: skip
    piles = [stream.piles[k] for k in sorted(stream.piles)]
    if on_start:
        on_start(len(piles))
    start = time.perf_counter()
    done = parallel_map(partial(judge, analyzers=names, knowledge=knowledge), piles, workers,
                        on_done=on_pile, weight=lambda p: len(p.trials))  # fmt: skip
    configs = {}
    for j in done:
        scene = parse_scene(j.scene_yaml, f"piles/{j.name}.yaml")
        configs[scene.name] = Config(scene, j.trials, relations_match=True)
    calls = {n: sum(j.calls[n] for j in done) for n in names}
    us = {n: 1e6 * sum(j.seconds[n] for j in done) / max(calls[n], 1) for n in names}
    evaluation = Evaluation(
        suite=f"{source}: {len(piles)} piles judged again", mode="vanish", analyzer=names[0],
        prediction="geometry", seed=int(stream.header["seed"]), moved_cm=100 * float(
            stream.header["params"]["moved_m"]), configs=configs, pd=(), analyzers=names,
        us_per_call=us, masses=knowledge.to_json(),
    )  # fmt: skip
    witnessed: dict[str, tuple[int, int]] = {}
    for j in done:
        for a, (n, k) in j.witnessed.items():
            seen = witnessed.get(a, (0, 0))
            witnessed[a] = (seen[0] + n, seen[1] + k)
    return Rescored(evaluation, witnessed, time.perf_counter() - start, stream.torn,
                    dict(stream.header.get("versions", {})))  # fmt: skip


def _write(result: Rescored, source: Path, folder: Path, command: str, workers: int,
           params: dict[str, Any]) -> None:  # fmt: skip
    import json

    from ..atomic import write_text
    from ..provenance import SCHEMA_VERSION
    from .report import write_report

    witness = {a: {"over_cautious": n, "witness_falls": k}
               for a, (n, k) in result.witnessed.items()}  # fmt: skip
    write_text(folder / "witness.json", json.dumps(
        {"schema_version": SCHEMA_VERSION, "masses": result.evaluation.told,
         "analyzers": witness}, indent=2) + "\n")  # fmt: skip
    write_report(result.evaluation, folder, result.wall_s, 0, command, workers, params,
                 extra={"source": str(source), "trials_simulated_with": result.simulated_with,
                        "source_torn_line_left_out": result.torn})  # fmt: skip
