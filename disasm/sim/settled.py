"""A pile settled and checked once, from which every one of its runs starts.

Every run of a pile used to rebuild its world, pre-settle it and re-run the at-rest check
(2.3 s simulated, most of a vanish trial's cost), although each arrives at the same state:
MuJoCo is deterministic. `Settled` does that once and hands each run a world of its own that
is a bit-for-bit copy of the settled one, model included (runs change the model: a vanished
block loses its contacts, a gripped one its friction, the suction weld its pose), so no run
can leak into the next.
"""

from __future__ import annotations

import copy
from collections import Counter
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import mujoco

from ..errors import SimulationError
from ..model.scene import Scene
from .params import DEFAULT, SimParams
from .world import Event, World


@dataclass(frozen=True, eq=False)
class Settled:
    """The world of a pile at the end of its at-rest check, or why the check failed."""

    scene: Scene
    params: SimParams
    arm: bool
    xml: str  # the run folders' scene.xml: the state before the check, as the viewer opens it
    model: mujoco.MjModel = field(repr=False)
    data: mujoco.MjData = field(repr=False)
    steps_done: int = 0
    events: tuple[Event, ...] = ()
    problem: str | None = None  # why the pile is not at rest (then no run can start from it)
    removed: tuple[str, ...] = ()  # blocks already taken off (a snapshot part-way through a run)
    turned_deg: float = 0.0  # the most any block turned in the at-rest check

    @staticmethod
    def of(scene: Scene, params: SimParams = DEFAULT, arm: bool = False) -> Settled:
        """Build the pile's world, run its at-rest check and keep the state it ends in."""
        from .runner import start_world, warnings_into

        world, xml = start_world(scene, params, arm=arm)
        restore = warnings_into(world)
        problem, turned = None, 0.0
        try:
            turned = max(world.check_at_rest().rotation_deg.values(), default=0.0)
            world.note("pile at rest")
        except SimulationError as exc:  # each run of the pile stops on it, as it used to
            problem = str(exc)
        finally:
            restore()
        return Settled(scene, params, arm, xml, world.model, world.data, world.steps_done,
                       tuple(world.events), problem, turned_deg=turned)  # fmt: skip

    def after(self, world: World) -> Settled:
        """A snapshot of `world`, a world of this pile part-way through a run, to go on from
        (copies: the world runs on unchanged)."""
        model, data = _copied(world.model, world.data)
        return Settled(self.scene, self.params, self.arm, self.xml, model, data, world.steps_done,
                       tuple(world.events), None, tuple(world.removed),
                       self.turned_deg)  # fmt: skip

    def world(self) -> World:
        """A world of its own in the settled state: the same bits as if it had run the check."""
        model, data = _copied(self.model, self.data)
        return World(self.scene, model, data, self.params, removed=list(self.removed),
                     events=list(self.events), steps_done=self.steps_done)  # fmt: skip


def _copied(model: mujoco.MjModel, data: mujoco.MjData) -> tuple[mujoco.MjModel, mujoco.MjData]:
    """A model and its data, copied whole (mj_copyModel: every array, not a view)."""
    model = copy.copy(model)
    copied = mujoco.MjData(model)
    mujoco.mj_copyData(copied, model, data)
    return model, copied


Prefix = tuple[str, ...]


@dataclass(frozen=True, eq=False)
class Checkpoint:
    """A run part-way through: the world after its first removals, their outcomes, and what its
    log holds so far, for a run that begins the same way to go on from."""

    prefix: Prefix  # the blocks taken off so far, in order
    settled: Settled = field(repr=False)  # the world after them
    steps: tuple[Any, ...]  # runner.StepOutcome of each
    tape: tuple[tuple[str, float, Any], ...] | None = field(default=None, repr=False)
    recorder: Any = None  # recorder.Recorder's state (None: the run was not logged)


class Shelf:
    """The checkpoints a pile's runs leave for one another.

    MuJoCo is deterministic, so the world after a beginning is the same whichever run gets
    there: a run goes on from the deepest checkpoint of its sequence on the shelf, and leaves
    one after each of its removals that a later run begins with. A checkpoint leaves the
    shelf once no run still to come begins with it."""

    def __init__(self, start: Settled, sequences: Sequence[Prefix]):
        self.start = start
        self.waiting = Counter(tuple(s[:k]) for s in sequences for k in range(1, len(s) + 1))
        self.kept: dict[Prefix, Checkpoint] = {}

    def start_for(self, sequence: Sequence[str]) -> Settled | Checkpoint:
        """Where a run of `sequence` begins; it is counted as no longer to come."""
        seq = tuple(sequence)
        best = next((self.kept[seq[:k]] for k in range(len(seq), 0, -1) if seq[:k] in self.kept),
                    self.start)  # fmt: skip
        for k in range(1, len(seq) + 1):
            self.waiting[seq[:k]] -= 1
            if self.waiting[seq[:k]] <= 0:
                self.kept.pop(seq[:k], None)
        return best

    def wants(self, prefix: Prefix) -> bool:
        return self.waiting[prefix] > 0 and prefix not in self.kept

    def keep(self, checkpoint: Checkpoint) -> None:
        self.kept[checkpoint.prefix] = checkpoint
