"""The unload benchmark: every pile unloaded by every analyzer, closed loop, and the table of how
it went (`make unload-benchmark`: 50 generated piles, vanish mode; `none` is the baseline that
pulls the highest block without reasoning).

Per analyzer: piles unloaded with no collapse (the goal met and no block moved in the world
beyond the one pulled), blocks lost to collapses (every block that moved in a step, counted
once per step), pulls, replans, stops for lack of a safe block, and wall time.
"""

from __future__ import annotations

import json
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from functools import partial
from pathlib import Path
from typing import Any

from ..atomic import write_text
from ..model.scene import Scene
from ..outputs import make_folder
from ..provenance import SCHEMA_VERSION, manifest
from ..sim.params import DEFAULT, SimParams
from .parallel import parallel_map

UNLOAD_BENCHMARK_FILES = ("summary.json", "table.md", "manifest.json", "episodes")


@dataclass(frozen=True)
class Row:
    analyzer: str
    piles: int
    clean: int  # unloaded with no collapse
    lost: int  # blocks that moved in a step (collapses, counted per step)
    pulls: int  # blocks taken out (a pull that failed is no pull)
    replans: int
    stuck: int  # stopped: no safe block
    budget: int  # stopped with a search budget run out
    wall_s: float
    failed: tuple[str, ...] = ()  # "scene: block: why" for each pull the arm could not make


def episode_of(job: tuple[Scene, str], mode: str, max_calls: int, params: SimParams = DEFAULT,
               masses: str = "scene", mass_range: str | None = None) -> dict[str, Any]:  # fmt: skip
    """One episode, as its JSON (a worker's task: module level, so it pickles)."""
    from ..api import unload

    scene, analyzer = job
    return unload(scene, analyzer=analyzer, mode=mode, max_calls=max_calls, log=False,
                  params=params, masses=masses, mass_range=mass_range).to_json()  # fmt: skip


def unload_benchmark(
    scenes: Sequence[Scene], analyzers: Sequence[str], mode: str = "vanish", *,
    workers: int = 1, max_calls: int = 20_000, out_dir: Path | None = None,
    command: str = "", on_done: Callable[[Any], None] | None = None,
    params: SimParams = DEFAULT, masses: str = "scene", mass_range: str | None = None,
) -> list[Row]:  # fmt: skip
    """Unload every scene with every analyzer; the table's rows, in the analyzers' order.
    `masses` and `mass_range` say what the analyzers are told (`model.masses`)."""
    from ..model.masses import parse_masses

    told = parse_masses(masses, mass_range).to_json()
    jobs = [(s, a) for s in scenes for a in analyzers]
    start = time.perf_counter()
    task = partial(episode_of, mode=mode, max_calls=max_calls, params=params, masses=masses,
                   mass_range=mass_range)  # fmt: skip
    docs = parallel_map(task, jobs, workers,
                        on_done=on_done, weight=lambda j: len(j[0].blocks))  # fmt: skip
    rows = [_row(a, [d for (_, b), d in zip(jobs, docs, strict=True) if b == a])
            for a in analyzers]  # fmt: skip
    if out_dir is not None:
        _write(out_dir, jobs, docs, rows, mode, command, time.perf_counter() - start, told)
    return rows


def _row(analyzer: str, docs: list[dict[str, Any]]) -> Row:
    steps = [s for d in docs for s in d["steps"]]
    clean = sum(d["stop"] == "done" and not any(s["moved"] for s in d["steps"]) for d in docs)
    stuck = sum(d["stop"] == "no safe block" for d in docs)
    spent = sum(bool(d.get("exhausted")) for d in docs)
    failed = tuple(f"{d['scene']}: {s['block']}: {s['failed']}"
                   for d in docs for s in d["steps"] if s.get("failed"))  # fmt: skip
    return Row(analyzer, len(docs), clean, sum(len(s["moved"]) for s in steps),
               len(steps) - len(failed), sum(s["replanned"] for s in steps), stuck, spent,
               sum(d["wall_s"] for d in docs), failed)  # fmt: skip


def table(rows: Sequence[Row]) -> list[str]:
    out = [
        "| analyzer | piles unloaded, no collapse | blocks lost to collapses | pulls | "
        "replans | stopped: no safe block | wall time |",
        "|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        budget = f" ({r.budget} with the search budget spent)" if r.budget else ""
        failed = f" ({len(r.failed)} more failed)" if r.failed else ""
        out.append(f"| {r.analyzer} | {r.clean} of {r.piles} | {r.lost} | {r.pulls}{failed} | "
                   f"{r.replans} | {r.stuck}{budget} | {r.wall_s:.0f} s |")  # fmt: skip
    return out


def _write(out: Path, jobs: list[tuple[Scene, str]], docs: list[dict[str, Any]], rows: list[Row],
           mode: str, command: str, wall_s: float, told: dict[str, Any]) -> None:  # fmt: skip
    for (scene, analyzer), doc in zip(jobs, docs, strict=True):
        folder = out / "episodes" / scene.name
        make_folder(folder)
        write_text(folder / f"{analyzer}.json", json.dumps(doc, indent=2) + "\n")
    about = manifest(command, mode=mode, scenes=list(dict.fromkeys(s.name for s, _ in jobs)),
                     analyzers=[r.analyzer for r in rows], wall_s=round(wall_s, 1),
                     masses=told)  # fmt: skip
    write_text(out / "manifest.json", json.dumps(about, indent=2) + "\n")
    write_text(out / "table.md", "\n".join(table(rows)) + "\n")
    summary = {"schema_version": SCHEMA_VERSION, "mode": mode, "masses": told,
               "rows": [vars(r) for r in rows]}  # fmt: skip
    write_text(out / "summary.json", json.dumps(summary, indent=2) + "\n")
