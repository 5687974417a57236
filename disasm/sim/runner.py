"""One simulated run: settle the pile, take blocks off in order, record what moved.

A run writes a self-describing folder: `scene.xml` (open it with MuJoCo's viewer),
`manifest.json`, `run.mcap` (open it in Foxglove) and `outcome.json`.
"""

from __future__ import annotations

import json
import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, Literal

import mujoco
import numpy as np

from ..atomic import os_error_reason, write_text
from ..errors import DisasmError, EnvironmentProblem, SimulationError
from ..model.scene import Scene
from ..outputs import make_folder
from ..provenance import SCHEMA_VERSION, manifest
from .arm import PullPlan
from .gripper import DEFAULT_PAD, Pad
from .log import McapLog
from .mjcf import add_start_keyframe, build_tree, to_xml
from .params import DEFAULT, SimParams
from .pull import Grip
from .recorder import Recorder
from .settled import Checkpoint, Settled, Shelf
from .world import World

Mode = Literal["arm", "vanish"]


@dataclass(frozen=True)
class StepOutcome:
    block: str
    moved: tuple[str, ...]
    displacement_m: dict[str, float]
    rotation_deg: dict[str, float]
    sim_seconds: float
    arm_contacts: tuple[str, ...] = ()  # blocks touched by an arm part other than the cup
    grip: Grip | None = None  # arm mode: how the pad did (lost: the carton was dropped)
    ended: str = ""  # where a dropped carton came to rest (`resting_place`)
    failed: str = ""  # why the pull could not be made (refused before anything moved)

    @property
    def lost(self) -> bool:
        return self.grip is not None and self.grip.lost

    @property
    def clean(self) -> bool:
        """The carton came out and nothing else moved."""
        return not (self.moved or self.lost or self.failed)


@dataclass(frozen=True)
class RunOutcome:
    scene: str
    mode: Mode
    sequence: tuple[str, ...]
    steps: tuple[StepOutcome, ...]
    collapsed: bool
    interrupted: bool
    out_dir: Path | None  # None: the run was made in memory, nothing written
    mcap: Path | None
    sim_seconds: float  # simulated by this run (a settled start has its at-rest check behind it)
    wall_seconds: float
    params: SimParams = field(default=DEFAULT)
    error: str | None = None  # why the run stopped before its end (pile not at rest, ...)

    @property
    def moved(self) -> tuple[str, ...]:
        seen: list[str] = []
        for s in self.steps:
            seen += [b for b in s.moved if b not in seen]
        return tuple(seen)

    @property
    def lost(self) -> tuple[str, ...]:
        """The cartons the pad dropped."""
        return tuple(s.block for s in self.steps if s.lost)

    @property
    def failed(self) -> tuple[str, ...]:
        """The pulls that could not be made."""
        return tuple(s.block for s in self.steps if s.failed)

    @property
    def clean(self) -> bool:
        """Every pull made, nothing dropped, nothing else moved."""
        return bool(self.steps) and all(s.clean for s in self.steps) and self.error is None

    def to_json(self) -> dict[str, Any]:
        return {
            "schema_version": SCHEMA_VERSION,
            "scene": self.scene,
            "mode": self.mode,
            "steps": [_step_json(s) for s in self.steps],
            "moved": list(self.moved),
            **(
                {"lost": list(self.lost), "failed": list(self.failed), "clean": self.clean}
                if self.mode == "arm"
                else {}
            ),  # vanish mode drops nothing, fails nothing
            "collapsed": self.collapsed,
            "interrupted": self.interrupted,
            "completed": self.error is None and not self.interrupted,
            "error": self.error,
            "thresholds": {"moved_m": self.params.moved_m, "moved_deg": self.params.moved_deg},
            # relative to the run folder, so that a moved or copied folder still points at its log
            "mcap": self.mcap.name if self.mcap else None,
            "sim_seconds": round(self.sim_seconds, 3),
            "wall_seconds": round(self.wall_seconds, 3),
        }


def _step_json(s: StepOutcome) -> dict[str, Any]:
    out = {
        "block": s.block,
        "moved": list(s.moved),
        "displacement": {k: round(v, 6) for k, v in s.displacement_m.items()},
        "rotation_deg": {k: round(v, 3) for k, v in s.rotation_deg.items()},
        "arm_contacts": list(s.arm_contacts),
    }
    if s.grip is not None:
        out["grip"] = {**s.grip.to_json(), **({"ended": s.ended} if s.lost else {})}
    if s.failed:
        out["failed"] = s.failed
    return out


def default_out_dir(scene: Scene, root: Path = Path("runs")) -> Path:
    return root / f"{time.strftime('%Y%m%d-%H%M%S')}_{scene.name}"


def simulate(
    scene: Scene,
    sequence: Sequence[str],
    mode: Mode = "arm",
    out_dir: Path | None = None,
    params: SimParams = DEFAULT,
    keep_going: bool = False,
    pull_friction: float = 0.0,
    log: bool = True,
    images: bool = True,
    seed: int = 0,
    command: str = "",
    progress: Callable[[str], None] | None = None,
    start: Settled | Checkpoint | None = None,
    shelf: Shelf | None = None,
    pad: Pad = DEFAULT_PAD,
) -> RunOutcome:
    """Take `sequence` off `scene` in order and report which blocks moved at each step.

    With `out_dir` the run writes its folder (scene.xml, manifest.json, run.mcap unless `log` is
    off, outcome.json); with None it is made in memory and writes nothing. With `start` (the
    same scene, params and mode, settled once for many runs) the run begins where its at-rest
    check ended instead of running the check again; the outcome is the same, bit for bit, and
    the log begins at the end of the check. With a `Checkpoint` of a run that began as this one
    does, it goes on from there (its log gets the beginning's messages); with a `shelf`, it
    leaves checkpoints on it for the runs to come (sim/settled.Shelf)."""
    out = out_dir
    if out is not None:
        try:
            make_folder(out)
        except OSError as exc:
            raise EnvironmentProblem(_write_failure(out, exc)) from None
    begun = start if isinstance(start, Checkpoint) else None
    settled = start.settled if isinstance(start, Checkpoint) else start
    if settled is not None:
        _check_start(settled, scene, params, mode, begun, sequence, log and out is not None)
        world, xml = settled.world(), settled.xml
    else:
        if shelf is not None:
            raise ValueError("runs share checkpoints only from a settled start")
        world, xml = start_world(scene, params, arm=mode == "arm")
    # what made the run, for its folder (the versions' lookup costs a run in memory 2 ms)
    about = (_manifest(scene, sequence, mode, params, seed, command, pull_friction, pad)
             if out else {})  # fmt: skip
    if out is not None:
        write_text(out / "scene.xml", xml)
        write_text(out / "manifest.json", json.dumps(about, indent=2) + "\n")
    if mode == "arm":  # every pull is planned when its turn comes, in the pile as it is then
        world.arm.pad = pad
    mcap = out / "run.mcap" if log and out is not None else None
    try:
        writer = McapLog(mcap, about) if mcap else None
    except OSError as exc:
        raise EnvironmentProblem(_write_failure(out or Path("."), exc)) from None
    if writer and shelf:
        writer.tape = []  # kept for the checkpoints; the replay below goes onto it too
    if writer and begun:
        writer.replay(begun.tape or ())
    recorder = (
        Recorder(world, writer, images, begun.recorder if begun else None) if writer else None
    )
    world.on_step = recorder
    steps: list[StepOutcome] = list(begun.steps) if begun else []
    collapsed, interrupted = any(s.moved for s in steps), False
    error: str | None = None
    began, sim_began = time.perf_counter(), world.time - sum(s.sim_seconds for s in steps)
    restore_warnings = warnings_into(world)
    try:
        if settled is None:
            world.check_at_rest()
            world.note("pile at rest")
        elif settled.problem is not None:
            raise SimulationError(settled.problem)
        for i, block in enumerate(sequence, 1):
            if i <= len(steps):  # taken off before the checkpoint
                continue
            if progress:
                progress(
                    f"[{i}/{len(sequence)}] {block}: {'pulling' if mode == 'arm' else 'removing'}"
                )
            step = remove(world, block, mode, pull_friction)
            steps.append(step)
            world.note(_after(step), "info" if step.clean else "warning")
            if progress:
                progress(f"[{i}/{len(sequence)}] {block}: {_after(step)}")
            if shelf and shelf.wants(tuple(sequence[:i])) and (keep_going or not step.moved):
                assert settled is not None  # checked: a shelf comes with a settled start
                shelf.keep(_checkpoint(settled, world, steps, writer, recorder,
                                       tuple(sequence[:i])))  # fmt: skip
            collapsed = collapsed or bool(step.moved)
            if not step.clean and not keep_going:
                break
    except KeyboardInterrupt:
        interrupted = True
        world.note("interrupted", "error")
    except DisasmError as exc:  # recorded as such, so no file passes for a finished run
        error = str(exc)
        world.note(f"stopped: {error}", "error")
        raise
    except OSError as exc:  # writing the log: a full disk, most likely
        error = _write_failure(out or Path("."), exc)
        raise EnvironmentProblem(error) from None
    finally:
        restore_warnings()
        result = RunOutcome(
            scene.name, mode, tuple(sequence), tuple(steps), collapsed, interrupted, out, mcap,
            world.time - sim_began, time.perf_counter() - began, params, error,
        )  # fmt: skip
        _finish(result, recorder, writer, world.time)
    if interrupted:
        raise KeyboardInterrupt
    return result


def _check_start(
    start: Settled, scene: Scene, params: SimParams, mode: Mode, begun: Checkpoint | None,
    sequence: Sequence[str], logged: bool,
) -> None:  # fmt: skip
    if start.scene != scene or start.params != params or start.arm != (mode == "arm"):
        raise ValueError(f"the settled start of {start.scene.name} is not this run's world")
    if begun and tuple(sequence[: len(begun.prefix)]) != begun.prefix:
        raise ValueError(
            f"the checkpoint after {', '.join(begun.prefix)} is not how this run begins"
        )
    if begun and logged and begun.tape is None:
        raise ValueError("a logged run cannot go on from a checkpoint of a run without a log")


def _checkpoint(
    start: Settled, world: World, steps: list[StepOutcome], writer: McapLog | None,
    recorder: Recorder | None, prefix: tuple[str, ...],
) -> Checkpoint:  # fmt: skip
    tape = tuple(writer.tape) if writer and writer.tape is not None else None
    return Checkpoint(prefix, start.after(world), tuple(steps), tape,
                      recorder.state() if recorder else None)  # fmt: skip


def _write_failure(out: Path, exc: OSError) -> str:
    return (
        f"{out}: cannot write the run: {os_error_reason(exc)}; its log is cut off and no "
        "outcome.json claims it finished"
    )


def _finish(
    result: RunOutcome, recorder: Recorder | None, writer: McapLog | None, now: float
) -> None:
    """Close the log and write outcome.json, on every way out of a run. When the disk is full
    the log stays cut off (`disasm log` says so) and outcome.json is not written at all."""
    try:
        if recorder:
            recorder.record()
            recorder.close()
        if writer:
            writer.write("/disasm/outcome", now, result.to_json())
            writer.close()
        if result.out_dir is not None:
            outcome = json.dumps(result.to_json(), indent=2) + "\n"
            write_text(result.out_dir / "outcome.json", outcome)
    except OSError as exc:
        if writer:
            writer.abandon()
        if result.error is None:  # the run itself went well: this failure is the news
            raise EnvironmentProblem(_write_failure(result.out_dir or Path("."), exc)) from None
    except EnvironmentProblem:
        if result.error is None:
            raise


def warnings_into(world: World) -> Callable[[], None]:
    """MuJoCo's warnings become events of the run (in its log, inside its folder), instead of
    lines on stderr and a MUJOCO_LOG.TXT in whatever folder the user stood in. Returns the
    function that puts the previous handler back."""
    previous = mujoco.get_mju_user_warning()
    mujoco.set_mju_user_warning(lambda message: world.note(f"MuJoCo: {message.strip()}", "warning"))
    return lambda: mujoco.set_mju_user_warning(previous)


def start_world(scene: Scene, params: SimParams = DEFAULT, arm: bool = True) -> tuple[World, str]:
    """The world at a run's start (blocks where the scene puts them, the arm parked in its stowed
    pose), and its MJCF with that state as the first keyframe: the `scene.xml` users open."""
    tree = build_tree(scene, params, arm=arm)
    world = World.from_xml(scene, to_xml(tree), params)
    if arm:
        world.park_arm()
    add_start_keyframe(tree, world.model, world.data)
    return world, to_xml(tree)


def write_start_scene(scene: Scene, out_dir: Path) -> tuple[World, Path]:
    """The world at a run's start, and its `scene.xml` written into `out_dir` (for the viewer)."""
    world, xml = start_world(scene)
    make_folder(out_dir)
    write_text(out_dir / "scene.xml", xml)
    return world, out_dir / "scene.xml"


def remove(
    world: World, block: str, mode: Mode, pull_friction: float, plan: PullPlan | None = None
) -> StepOutcome:
    """Take `block` off (vanish, or the arm's pull, planned in the pile as it stands now
    unless `plan` is given) and let the world settle: what moved, and how the pull went. A
    pull the arm cannot make is refused before anything moves (`failed`), and the run goes
    on."""
    before = world.poses()
    t0 = world.time
    contacts_before = len(world.arm_contacts)
    grip, failed = None, ""
    if mode == "vanish":
        world.vanish(block)
    else:
        try:
            plan = plan or _plan_now(world, block)
            grip = world.pull(block, pull_friction, plan)
        except SimulationError as exc:
            failed = str(exc)
            world.note(f"the pull of {block} failed: {failed}", "error")
    world.settle(world.params.settle_max_s, world.params.settle_min_s)
    motion = world.motion_since(before)
    touched = tuple(sorted({b for _, _, b in world.arm_contacts[contacts_before:]}))
    ended = resting_place(world, block) if grip is not None and grip.lost else ""
    return StepOutcome(block, motion.moved, motion.displacement_m, motion.rotation_deg,
                       world.time - t0, touched, grip, ended, failed)  # fmt: skip


def _after(step: StepOutcome) -> str:
    """A step in words, for the log and the progress line."""
    if step.failed:
        return f"not pulled: {step.failed}"
    said = f"moved {', '.join(step.moved) or 'nothing'}"
    if step.lost and step.grip is not None:
        said = f"DROPPED {step.block} ({step.grip.why}; it is {step.ended}); {said}"
    return f"after {step.block}: {said}"


def _plan_now(world: World, block: str) -> PullPlan:
    """The pull of `block` planned in the pile as it stands now: refused, naming them, when
    blocks stand in front of it (a pile in depth: the arm pulls straight towards the camera)."""
    from ..planning.access import in_front_of

    turned = world.turned_deg(block)
    if turned > UPRIGHT_DEG:
        raise SimulationError(
            f"block '{block}' cannot be pulled: it lies turned {turned:.0f}° from upright (it "
            "moved in an earlier step), and the pad needs its front face where the file puts it"
        )
    now = world.scene_now()
    ahead = in_front_of(now, block, [b for b in now.names if b != block])
    if ahead:
        them = ",".join(ahead)
        raise SimulationError(
            f"{now.where(now.block(block))} block '{block}' cannot be pulled: {', '.join(ahead)} "
            f"{'stands' if len(ahead) == 1 else 'stand'} in front of it now; take "
            f"{'it' if len(ahead) == 1 else 'them'} out first (--sequence {them},{block}), or "
            "use --mode vanish"
        )
    return world.arm.plan_pull(now, now.block(block))


def resting_place(world: World, block: str) -> str:
    """Where a dropped carton came to rest, in words: on the floor (tipped over, if it turned
    past 30 degrees), half out of the pile (still partly in its footprint), or on the pile."""
    spec = world.scene.block(block)
    i = world.body_id(block)
    pos = world.data.xpos[i]
    up = world.data.xmat[i].reshape(3, 3)[:, 2]
    tilt = float(np.degrees(np.arccos(np.clip(abs(up[2]), -1.0, 1.0))))
    bottom = pos[2] - abs(up[2]) * spec.h / 2
    front = -world.scene.depth / 2
    inside = pos[1] + world.scene.depth_of(spec) / 2 > front
    if bottom < 0.02 + (1 - abs(up[2])) * max(spec.w, spec.h):
        where = "on the floor" if tilt < 30 else f"on the floor, tipped over {tilt:.0f}°"
        return where + (", half out of the pile" if inside else "")
    return "half out of the pile" if inside else "on the pile"


UPRIGHT_DEG = 10.0  # a carton turned further than this from its file's pose is not pulled

RUN_FILES = ("outcome.json", "manifest.json", "run.mcap", "scene.xml")  # what a run writes


def _manifest(
    scene: Scene, sequence: Sequence[str], mode: Mode, params: SimParams, seed: int, command: str,
    pull_friction: float, pad: Pad,
) -> dict[str, Any]:  # fmt: skip
    return manifest(
        command or " ".join(sys.argv),
        seed=seed,
        scene=scene.name,
        scene_file=scene.source,
        mode=mode,
        sequence=list(sequence),
        pull_friction=pull_friction,
        params=params.manifest(),
        **({"gripper": pad.to_json()} if mode == "arm" else {}),
    )


def with_thresholds(
    params: SimParams, moved_cm: float | None, moved_deg: float | None
) -> SimParams:
    changes: dict[str, Any] = {}
    if moved_cm is not None:
        changes["moved_m"] = moved_cm / 100
    if moved_deg is not None:
        changes["moved_deg"] = moved_deg
    return replace(params, **changes) if changes else params


def rest_problem(scene: Scene, params: SimParams = DEFAULT) -> str | None:
    """Why the intact pile does not stay at rest in simulation, or None when it does."""
    return Settled.of(scene, params).problem
