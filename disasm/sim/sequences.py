"""Many removal sequences of one pile, in memory, each distinct beginning simulated once.

A pile's runs begin alike: every PD sequence starts with a block that is also pulled alone (its
trial), and the sequences for different targets often share their first blocks. MuJoCo is
deterministic, so the world after a beginning is the same whichever run gets there: each
beginning (prefix) is simulated once, a copy of the world after it is kept while a longer
sequence still has to go on from it, and every run is put together from its prefixes. The
outcomes are those of one `simulate` per sequence, bit for bit (tested). A run that writes a
log cannot share (its log is the whole run), so `evaluate --out` runs go through `simulate`.
"""

from __future__ import annotations

import time
from collections import Counter
from collections.abc import Sequence

from ..errors import DisasmError
from .runner import RunOutcome, StepOutcome, remove, warnings_into
from .settled import Settled

Prefix = tuple[str, ...]


def run_sequences(start: Settled, sequences: Sequence[Prefix]) -> list[RunOutcome]:
    """Each sequence taken off the pile in vanish mode, stopping at its first collapse, as
    `simulate(scene, sequence, "vanish", start=start, log=False)` would; in the order given."""
    if start.arm:
        raise ValueError("run_sequences is for vanish mode (an arm run plans all its pulls first)")
    # how many sequences still have to go on from each prefix: its copy is dropped at zero
    waiting = Counter(seq[:k] for seq in sequences for k in range(1, len(seq)))
    after: dict[Prefix, Settled] = {}
    done: dict[Prefix, StepOutcome | str] = {}  # a prefix's last step, or why it failed
    wall: dict[Prefix, float] = {}
    out = []
    for seq in sequences:
        steps: list[StepOutcome] = []
        error = None
        for k in range(1, len(seq) + 1):
            prefix = seq[:k]
            if prefix not in done:
                _simulate_step(start, after, done, wall, prefix, waiting[prefix] > 0)
            if k > 1:  # the step from the shorter prefix is made: one fewer to go on from it
                waiting[prefix[:-1]] -= 1
                if waiting[prefix[:-1]] == 0:
                    after.pop(prefix[:-1], None)
            step = done[prefix]
            if isinstance(step, str):
                error, steps = step, []  # as `simulate` raises: no step of the run counts
                break
            steps.append(step)
            if step.moved:
                break
        out.append(
            _outcome(
                start,
                seq,
                steps,
                error,
                sum(wall.get(seq[:i], 0.0) for i in range(1, len(steps) + 1)),
            )
        )
    return out


def _simulate_step(
    start: Settled, after: dict[Prefix, Settled], done: dict[Prefix, StepOutcome | str],
    wall: dict[Prefix, float], prefix: Prefix, keep: bool,
) -> None:  # fmt: skip
    began = time.perf_counter()
    if start.problem is not None:
        done[prefix] = start.problem
        return
    world = (after[prefix[:-1]] if len(prefix) > 1 else start).world()
    restore = warnings_into(world)
    try:
        done[prefix] = remove(world, prefix[-1], "vanish", 0.0, None)
    except DisasmError as exc:
        done[prefix] = str(exc)
    finally:
        restore()
    step = done[prefix]
    if keep and not isinstance(step, str) and not step.moved:  # a run stops at a collapse
        after[prefix] = start.after(world)
    wall[prefix] = time.perf_counter() - began


def _outcome(
    start: Settled, sequence: Prefix, steps: list[StepOutcome], error: str | None, wall_s: float
) -> RunOutcome:
    return RunOutcome(
        start.scene.name, "vanish", tuple(sequence), tuple(steps),
        collapsed=any(s.moved for s in steps), interrupted=False, out_dir=None, mcap=None,
        sim_seconds=sum(s.sim_seconds for s in steps), wall_seconds=wall_s,
        params=start.params, error=error,
    )  # fmt: skip
