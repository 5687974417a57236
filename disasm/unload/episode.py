"""One unload episode: look, decide, pull, let the pile settle, look again.

The reasoning sees only what the camera saw (`look.Eye`); the world is told only where to pull:
the gripper takes whatever block is at the place the chosen segment was seen, so a wrong name
would pull the wrong block, as it would for a real robot. What moved is measured in the world
(the simulation's truth, as `simulate` reports it) and, separately, seen by the camera: the
camera's changes decide whether to replan, the world's decide whether the episode went clean.
"""

from __future__ import annotations

import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

from ..atomic import os_error_reason
from ..errors import EnvironmentProblem, SimulationError
from ..model.masses import SCENE, MassKnowledge
from ..model.relations import Pile
from ..model.scene import DEFAULT_DENSITY, Block, Scene, check_front_view
from ..perception.blocks import Calibration
from ..planning import Planner
from ..provenance import SCHEMA_VERSION, manifest
from ..reasoning import Analyzer
from ..sim.drive import drive, drive_to_park
from ..sim.params import DEFAULT, SimParams
from ..sim.runner import start_world
from ..sim.world import World
from .decide import Decider, Decision
from .log import EpisodeLog
from .look import Eye, Look, changes

STOPS = ("done", "no safe block", "max pulls", "target gone", "target never seen", "pull failed",
         "interrupted")  # fmt: skip


@dataclass(frozen=True)
class Nudge:
    """A test hook: after pull `after`, shift `block` sideways by `dx` metres in the world."""

    block: str
    dx: float
    after: int = 1


@dataclass(frozen=True)
class Step:
    block: str
    predicted: tuple[str, ...]  # what the analyzer said would fall with it
    moved: tuple[str, ...]  # what else moved in the world when it was pulled
    seen: tuple[str, ...]  # what the camera saw change next, beyond the pull itself, in words
    replanned: bool  # the decision was made on a new plan, not the one being followed
    risk: bool = False  # pulled with --accept-risk although something was predicted to fall
    nudged: str = ""  # what the --nudge hook did after this pull
    drove_m: float = 0.0  # how far the platform drove for it (arm mode: there and back)
    failed: str = ""  # why the arm could not take the block out (it is still in the pile)

    def to_json(self) -> dict[str, Any]:
        doc = {"block": self.block, "predicted": list(self.predicted), "moved": list(self.moved),
               "seen": list(self.seen), "replanned": self.replanned}  # fmt: skip
        if self.risk:
            doc["risk"] = True
        if self.nudged:
            doc["nudged"] = self.nudged
        if self.drove_m:
            doc["drove_m"] = self.drove_m
        if self.failed:
            doc["failed"] = self.failed
        return doc


@dataclass(frozen=True, eq=False, kw_only=True)
class Episode:
    scene: str
    target: str | None
    analyzer: str
    planner: str
    mode: str
    steps: tuple[Step, ...]
    remaining: tuple[str, ...]  # what the last look saw
    stop: str  # one of STOPS
    blocked_by: dict[str, tuple[str, ...]]  # when stopped for want of a safe block
    sim_s: float
    wall_s: float
    looks: tuple[Look, ...] = field(repr=False, default=())  # before each step, and the last
    calibration: Calibration | None = field(repr=False, default=None)  # the camera's
    exhausted: bool = False  # a search ran out of analyzer calls on the way
    unapplied: tuple[str, ...] = ()  # --nudge hooks that never came to be applied, and why
    masses: dict[str, Any] = field(default_factory=dict)  # what the analyzer was told

    @property
    def pulled(self) -> tuple[str, ...]:
        return tuple(s.block for s in self.steps if not s.failed)

    @property
    def clean(self) -> bool:
        """The goal was met and nothing moved that was not expected to."""
        return self.stop == "done" and not any(s.moved or s.seen for s in self.steps)

    def to_json(self) -> dict[str, Any]:
        return {
            "schema_version": SCHEMA_VERSION, "scene": self.scene, "target": self.target,
            "analyzer": self.analyzer, "planner": self.planner, "mode": self.mode,
            "steps": [s.to_json() for s in self.steps], "pulled": list(self.pulled),
            "remaining": list(self.remaining), "stop": self.stop,
            "blocked_by": {b: list(f) for b, f in self.blocked_by.items()},
            "clean": self.clean, "exhausted": self.exhausted, "sim_s": round(self.sim_s, 3),
            "wall_s": round(self.wall_s, 3), "unapplied_nudges": list(self.unapplied),
            "masses": self.masses or SCENE.to_json(),
        }  # fmt: skip


@dataclass(frozen=True, kw_only=True)
class Settings:
    analyzer: Analyzer
    planner: Planner
    analyzer_name: str
    planner_name: str
    target: str | None = None
    mode: str = "vanish"
    max_pulls: int | None = None
    accept_risk: bool = False
    nudges: Sequence[Nudge] = ()
    density: float = DEFAULT_DENSITY
    masses: MassKnowledge = SCENE  # what the analyzer is told (the world weighs the scene's)
    params: SimParams = DEFAULT
    max_calls: int | None = 200_000
    log: Path | None = None  # the episode's MCAP file; None: no log
    command: str = ""  # what started it, for the log's manifest


def unload(scene: Scene, settings: Settings,
           progress: Callable[[str], None] | None = None) -> Episode:  # fmt: skip
    """Run one episode (module docstring): until the goal is met, nothing is safe, or the pulls
    run out."""
    check_front_view(scene, "unload")
    s = settings
    say = progress or (lambda _: None)
    start = time.perf_counter()
    world, _ = start_world(scene, s.params, arm=s.mode == "arm")
    world.check_at_rest()
    eye = Eye(world, s.density, scene.depth, s.masses)
    log = EpisodeLog(s.log, _manifest(scene, s), world, eye.calibration) if s.log else None
    decider = Decider(s.analyzer, s.planner, s.target, s.accept_risk, s.max_calls)
    steps: list[Step] = []
    looks: list[Look] = []
    stop, blocked = "interrupted", {}
    seen = None
    try:
        seen = eye.look({b.name: b for b in scene.blocks})
        first = seen
        surprised: tuple[str, ...] = ()
        while True:
            stop = _goal_met(seen, s.target, steps, first)
            if stop or (s.max_pulls is not None and len(steps) >= s.max_pulls):
                stop = stop or "max pulls"
                break
            decision = decider.next(Pile.of(seen.relations), bool(surprised))
            if log:
                log.decision(seen, decision.block, surprised)
            if decision.block is None:
                stop, blocked = "no safe block", decision.blocked_by
                world.note(f"no safe block: left {', '.join(sorted(seen.blocks))}", "warning")
                break
            world.note(f"decided: pull {decision.block}" + (", replanned" if decision.replanned
                       else "") + (" (risk accepted)" if decision.risk else ""))  # fmt: skip
            say(f"[{len(steps) + 1}] pulling {decision.block}"
                + (" (replanned)" if decision.replanned else ""))  # fmt: skip
            looks.append(seen)
            step, seen, surprised = _pull(world, eye, seen, decision, s, len(steps) + 1)
            steps.append(step)
            if step.failed:
                stop = "pull failed"
            if log:
                log.step(step.to_json())
            if step.seen:
                say(f"    saw: {'; '.join(step.seen)}")
                world.note(f"the camera saw: {'; '.join(step.seen)}", "warning")
            if step.failed:
                say(f"    the pull failed: {step.failed}")
                break
        looks.append(seen)
    except KeyboardInterrupt:  # Ctrl-C or SIGTERM: the log is closed whole, saying so
        if log:
            _finish(log, _episode(scene, s, steps, looks, seen, "interrupted", {}, world, start,
                                  eye, decider))  # fmt: skip
        raise
    except OSError as exc:  # the log could not be written (a full disk): exit 3, said so
        if log:
            log.abandon()
        raise EnvironmentProblem(_write_failure(s.log, exc)) from None
    except BaseException:
        if log:
            log.abandon()  # cut off: `disasm log` says so, nothing passes for a finished log
        raise
    finally:
        eye.close()
    episode = _episode(scene, s, steps, looks, seen, stop, blocked, world, start, eye, decider)
    for why in episode.unapplied:
        say(f"note: {why}")
    if log:
        _finish(log, episode)
    return episode


def _finish(log: EpisodeLog, episode: Episode) -> None:
    """Close the log whole; where it cannot be written, leave it cut off (which `disasm log`
    reports) and say so: exit 3, as a full disk is."""
    try:
        log.finish(episode.to_json())
    except OSError as exc:
        log.abandon()
        raise EnvironmentProblem(_write_failure(log.path, exc)) from None


def _write_failure(path: Path | None, exc: OSError) -> str:
    return (f"{path}: cannot write the episode's log: {os_error_reason(exc)}; it is cut off and "
            "no episode.json claims the episode finished")  # fmt: skip


def _episode(scene: Scene, s: Settings, steps: list[Step], looks: list[Look], seen: Look | None,
             stop: str, blocked: dict[str, tuple[str, ...]], world: World, start: float,
             eye: Eye, decider: Decider) -> Episode:  # fmt: skip
    left = seen.blocks if seen is not None else {}
    return Episode(
        scene=scene.name, target=s.target, analyzer=s.analyzer_name, planner=s.planner_name,
        mode=s.mode, steps=tuple(steps), remaining=tuple(sorted(left, key=_scene_order(scene))),
        stop=stop, blocked_by=blocked, sim_s=world.time, wall_s=time.perf_counter() - start,
        looks=tuple(looks), calibration=eye.calibration, exhausted=decider.exhausted,
        unapplied=_unapplied(s.nudges, len(steps)), masses=s.masses.to_json(),
    )  # fmt: skip


def _unapplied(nudges: Sequence[Nudge], pulls: int) -> tuple[str, ...]:
    """The nudges whose pull never came (those whose block had left are told at their step)."""
    return tuple(f"--nudge {n.block}:{n.dx:g}@{n.after} was never applied: the episode ended "
                 f"after {pulls} pull{'s' if pulls != 1 else ''}"
                 for n in nudges if n.after > pulls)  # fmt: skip


def _manifest(scene: Scene, s: Settings) -> dict[str, Any]:
    return manifest(s.command or " ".join(sys.argv), scene=scene.name, scene_file=scene.source,
                    mode=s.mode, target=s.target, analyzer=s.analyzer_name,
                    planner=s.planner_name, params=s.params.manifest(),
                    masses=s.masses.to_json())  # fmt: skip


def _goal_met(seen: Look, target: str | None, steps: list[Step], first: Look) -> str:
    if target is None:
        return "done" if not seen.blocks else ""
    if any(st.block == target and not st.failed for st in steps):
        return "done"
    if target not in first.blocks:
        return "target never seen"
    return "" if target in seen.blocks else "target gone"


def _pull(world: World, eye: Eye, before: Look, decision: Decision, s: Settings, k: int
          ) -> tuple[Step, Look, tuple[str, ...]]:  # fmt: skip
    """One pull; the step, the look after it, and the names the camera saw change."""
    block = decision.block
    assert block is not None
    body = block_at(world, before.blocks[block])
    poses = world.poses()
    drove, failed = 0.0, ""
    if s.mode == "vanish":
        world.vanish(body)
    else:
        try:
            seen_scene = _seen_scene(world.scene, before)
            plan = world.arm.plan_pull(seen_scene, seen_scene.block(block))
            drove += drive(world, plan.base, plan.waypoints[0].q).distance_m
            world.pull(body, plan=plan)
        except SimulationError as exc:  # out of reach, or the cup missed a displaced block
            failed = str(exc)
            world.note(f"the pull of {block} failed: {failed}", "error")
    world.settle(world.params.settle_max_s, world.params.settle_min_s)
    moved = world.motion_since(poses).moved
    if s.mode == "arm":  # out of the camera's view before it looks again
        drove += drive_to_park(world).distance_m
    nudged = []
    if moved:
        world.note(f"after {block}: moved {', '.join(moved)}", "warning")
    for n in s.nudges:
        if n.after != k:
            continue
        if n.block in world.present():
            nudged.append(nudge(world, n))
        else:
            nudged.append(f"{n.block} not shifted: it is no longer in the pile")
        world.note(f"nudge (test hook): {nudged[-1]}", "warning")
    gone = "" if failed else block
    expected = {n: b for n, b in before.blocks.items() if n != gone}
    after = eye.look(expected)
    seen = changes(before, after, gone, world.params.moved_m)
    words = tuple(w for _, w in seen)
    step = Step(block, decision.predicted, moved, words, decision.replanned, decision.risk,
                "; ".join(nudged), round(drove, 3), failed)  # fmt: skip
    return step, after, tuple(sorted({n for n, _ in seen}))


def _seen_scene(scene: Scene, look: Look) -> Scene:
    """The pile as the camera saw it, for the arm's planner (where to put the cup, what to
    keep clear of); sizes and masses by name from the scene where it names the block."""
    known = {b.name: b for b in scene.blocks}
    blocks = []
    for name, s in look.blocks.items():
        mass = known[name].mass if name in known else 1.0
        blocks.append(Block(name, s.x, s.z, s.w, s.h, mass, s.color))
    return replace(scene, blocks=tuple(blocks))


def block_at(world: World, seen: Any) -> str:
    """The world's block whose mass centre is nearest the centre of a seen rectangle: what a
    gripper sent to that place would take."""
    cx, cz = (seen.x + seen.right) / 2, (seen.z + seen.top) / 2
    poses = world.poses()
    present = world.present()
    return min(present, key=lambda n: (poses[n].pos[0] - cx) ** 2 + (poses[n].pos[2] - cz) ** 2)


def nudge(world: World, n: Nudge) -> str:
    """Shift a block sideways in the world (the --nudge hook) and let the pile settle. The shift
    stops where another block is in the way (a teleport into a neighbour would explode)."""
    import mujoco

    room = _room(world, n.block, n.dx)
    dx = max(-room, min(room, n.dx))
    i = world.body_id(n.block)
    adr = world.model.jnt_qposadr[world.model.body_jntadr[i]]
    world.data.qpos[adr] += dx
    mujoco.mj_forward(world.model, world.data)
    world.settle(world.params.settle_max_s, world.params.settle_min_s)
    asked = f" of {n.dx * 100:+.1f} cm asked: a block is in the way" if dx != n.dx else ""
    return f"{n.block} shifted {dx * 100:+.1f} cm{asked}"


def _room(world: World, block: str, dx: float) -> float:
    """How far `block` can go along x in the direction of dx before it touches another."""
    poses = world.poses()

    def box(name: str) -> tuple[float, float, float, float]:
        spec, (x, _, z) = world.scene.block(name), poses[name].pos
        return x - spec.w / 2, x + spec.w / 2, z - spec.h / 2, z + spec.h / 2

    x0, x1, z0, z1 = box(block)
    room = abs(dx)
    for other in world.present():
        if other == block:
            continue
        a0, a1, b0, b1 = box(other)
        if min(z1, b1) - max(z0, b0) <= 1e-3:  # not beside it
            continue
        gap = a0 - x1 if dx > 0 else x0 - a1
        if gap >= -1e-6:
            room = min(room, max(gap, 0.0))
    return room


def _scene_order(scene: Scene) -> Callable[[str], tuple[int, str]]:
    index = {n: i for i, n in enumerate(scene.names)}
    return lambda n: (index.get(n, len(index)), n)
