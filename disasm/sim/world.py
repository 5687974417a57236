"""The simulated world: settle a pile, remove blocks, judge which blocks moved.

A block *moved* if it was displaced more than `moved_m` or turned more than `moved_deg`
between the moment just before a removal and the moment the world is at rest again.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING

import mujoco
import numpy as np

from ..errors import SimulationError
from ..model.scene import Scene
from .arm import STOW_Q, Arm, PullPlan
from .mjcf import BLOCK_AFFINITY_WITH_NOSE, arm_park_position, block_body
from .params import DEFAULT, SimParams

if TYPE_CHECKING:
    from .pull import Grip

PARK_Z_M = -50.0  # where removed blocks wait, far below the floor, out of every camera's view
# MuJoCo's warnings for a state that went NaN, infinite or huge (it then resets the state)
_DIVERGED = (mujoco.mjtWarning.mjWARN_BADQPOS, mujoco.mjtWarning.mjWARN_BADQVEL,
             mujoco.mjtWarning.mjWARN_BADQACC)  # fmt: skip
SNAP_M = 1e-3  # a block this close to its file's place is planned at that place (`scene_now`)
RUNAWAY = 1000.0  # m/s or rad/s: no carton falling a few metres gets near it
RUNAWAY_EVERY = 50  # steps between checks (a check costs about a tenth of a step)


@dataclass(frozen=True)
class Pose:
    pos: tuple[float, float, float]
    quat: tuple[float, float, float, float]  # w, x, y, z


@dataclass(frozen=True)
class Motion:
    """How far each block went during one step, and which of them count as moved."""

    displacement_m: dict[str, float]
    rotation_deg: dict[str, float]
    moved: tuple[str, ...]


@dataclass(frozen=True)
class Event:
    """Something worth a line in the log: suction on/off, a release, the pile at rest."""

    time: float
    level: str  # info, warning, error
    message: str


@dataclass
class World:
    """MjModel and MjData of a scene, with the block bookkeeping the experiments need."""

    scene: Scene
    model: mujoco.MjModel
    data: mujoco.MjData
    params: SimParams = DEFAULT
    removed: list[str] = field(default_factory=list)
    lost: list[str] = field(default_factory=list)  # dropped by the pad: where they fell
    on_step: Callable[[World], None] | None = None  # called after every physics step (logging)
    events: list[Event] = field(default_factory=list)
    arm_contacts: list[tuple[float, str, str]] = field(default_factory=list)  # (t, arm geom, block)
    steps_done: int = 0  # physics steps taken (unlike data.time, never reset by MuJoCo)
    _arm: Arm | None = None
    _watched: tuple[int, np.ndarray] | None = None  # (removals counted, the dofs watched)

    @property
    def arm(self) -> Arm:
        """The arm's planner, built on first use (only a world with an arm has one)."""
        if self._arm is None:
            self._arm = Arm(self.model)
        return self._arm

    def note(self, message: str, level: str = "info") -> None:
        self.events.append(Event(self.time, level, message))

    @staticmethod
    def from_xml(scene: Scene, xml: str, params: SimParams = DEFAULT) -> World:
        model = mujoco.MjModel.from_xml_string(xml)
        data = mujoco.MjData(model)
        mujoco.mj_forward(model, data)
        return World(scene, model, data, params)

    # ------------------------------------------------------------------------- bookkeeping

    def body_id(self, block: str) -> int:
        return self.model.body(block_body(block)).id

    def present(self) -> list[str]:
        """The blocks still in the pile: not taken away, not dropped."""
        return [n for n in self.scene.names if n not in self.removed and n not in self.lost]

    def poses(self) -> dict[str, Pose]:
        out = {}
        for n in self.scene.names:
            i = self.body_id(n)
            out[n] = Pose(tuple(self.data.xpos[i]), tuple(self.data.xquat[i]))
        return out

    @property
    def time(self) -> float:
        return float(self.data.time)

    # ------------------------------------------------------------------------- running

    def step(self, n: int = 1) -> None:
        for _ in range(n):
            mujoco.mj_step(self.model, self.data)
            self.steps_done += 1
            # checked every RUNAWAY_EVERY steps, not every step (that cost a tenth of a step): a
            # state MuJoCo reset on divergence (time back to 0) is caught within that many
            if self.steps_done % RUNAWAY_EVERY == 0:
                self._check_diverged()
            if self.on_step is not None:
                self.on_step(self)

    def _check_diverged(self) -> None:
        warning = self.data.warning
        if any(warning[w].number for w in _DIVERGED):
            # a run that went on would loop forever in any `while time < end` and flood
            # MUJOCO_LOG.TXT
            raise self._diverged("became unstable (NaN or huge values)")
        if np.abs(self.data.qvel[self._watched_dofs()]).max(initial=0.0) > RUNAWAY:
            raise self._diverged(f"ran away (a body moves faster than {RUNAWAY:g} m/s or rad/s)")

    def _watched_dofs(self) -> np.ndarray:
        """Every degree of freedom but those of removed blocks: a parked block falls freely far
        below the floor where the model has no gravity compensation compiled in (vanish mode,
        no arm), and after 100 s it would pass for a runaway."""
        if self._watched is None or self._watched[0] != len(self.removed):
            keep = np.ones(self.model.nv, bool)
            for n in self.removed:
                adr = self.model.jnt_dofadr[self.model.body_jntadr[self.body_id(n)]]
                keep[adr : adr + 6] = False
            self._watched = (len(self.removed), keep)
        return self._watched[1]

    def _diverged(self, what: str) -> SimulationError:
        # steps_done, not data.time: MuJoCo has reset the time when the state went NaN
        t = self.steps_done * self.model.opt.timestep
        return SimulationError(
            f"the simulation of {self.scene.name} {what} at t = {t:.3f} s; check the scene's "
            "masses, sizes and friction and the options given"
        )

    def run(self, seconds: float) -> None:
        self.step(max(1, round(seconds / self.model.opt.timestep)))

    def present_ids(self) -> np.ndarray:
        return np.array([self.body_id(n) for n in self.present()], dtype=int)

    def at_rest(self, ids: np.ndarray | None = None) -> bool:
        """No present block moves or spins faster than the rest thresholds."""
        ids = self.present_ids() if ids is None else ids
        v = self.data.cvel[ids]  # rows (angular, linear) in a world-aligned frame
        sq = v * v
        p = self.params
        # the norms by hand: np.linalg.norm's checks cost more than the sums (this runs every
        # step); the same sums, so the same bits
        return bool(
            (np.sqrt(sq[:, 3] + sq[:, 4] + sq[:, 5]) <= p.rest_speed_mps).all()
            and (np.sqrt(sq[:, 0] + sq[:, 1] + sq[:, 2]) <= p.rest_spin_radps).all()
        )

    def settle(self, max_s: float, min_s: float = 0.0) -> float:
        """Run until at rest for `rest_window_s` (at least `min_s`, at most `max_s`)."""
        dt = self.model.opt.timestep
        start = self.time
        window = round(self.params.rest_window_s / dt)
        # only the last `window` steps before a stop can count, and no stop comes before min_s:
        # the rest test before then cannot change when the run stops, and is skipped
        self.step(max(0, math.floor(min_s / dt) - window))
        calm = 0
        ids = self.present_ids()
        while self.time - start < max_s:
            self.step()
            calm = calm + 1 if self.at_rest(ids) else 0
            if calm >= window and self.time - start >= min_s:
                break
        return self.time - start

    # ------------------------------------------------------------------------- outcomes

    def motion_since(self, before: dict[str, Pose]) -> Motion:
        now = self.poses()
        disp, rot = {}, {}
        for n in self.present():
            disp[n] = float(np.linalg.norm(np.subtract(now[n].pos, before[n].pos)))
            diff = np.zeros(3)
            mujoco.mju_subQuat(diff, np.array(now[n].quat), np.array(before[n].quat))
            rot[n] = float(np.degrees(np.linalg.norm(diff)))
        p = self.params
        moved = tuple(n for n in self.present() if disp[n] > p.moved_m or rot[n] > p.moved_deg)
        return Motion(disp, rot, moved)

    def check_at_rest(self) -> Motion:
        """The intact pile must stay where the scene puts it; returns how far each block went.

        Measured from the scene's own poses, not after the pre-settle: a pile that collapses
        within the first fraction of a second must not pass for one at rest.
        """
        p = self.params
        before = self.poses()
        self.run(p.presettle_s + p.stability_check_s)
        motion = self.motion_since(before)
        if motion.moved:
            worst = max(motion.moved, key=lambda n: motion.displacement_m[n])
            raise SimulationError(
                f"scene {self.scene.name} is not stable at rest: {worst} moved "
                f"{motion.displacement_m[worst] * 100:.1f} cm "
                f"(turned {motion.rotation_deg[worst]:.1f}°) "
                f"in {p.presettle_s + p.stability_check_s:.1f} s; fix its geometry "
                "(docs/scene-format.md)"
            )
        return motion

    # ------------------------------------------------------------------------- removal

    def vanish(self, block: str) -> None:
        """The block leaves the world at once: no contacts, parked far away (weightless where the
        model compiles gravity compensation in, i.e. with the arm; else it falls, touching
        nothing, and neither the rest rule nor the runaway check looks at it)."""
        i = self.body_id(block)
        self.set_contacts(block, False)
        self.model.body_gravcomp[i] = 1.0
        adr = self.model.jnt_qposadr[self.model.body_jntadr[i]]
        vadr = self.model.jnt_dofadr[self.model.body_jntadr[i]]
        self.data.qpos[adr : adr + 7] = (self.scene.names.index(block), 0.0, PARK_Z_M, 1, 0, 0, 0)
        self.data.qvel[vadr : vadr + 6] = 0.0
        mujoco.mj_forward(self.model, self.data)
        self.removed.append(block)

    def park_arm(self) -> None:
        """Stow the arm on its platform, left of and in front of the pile."""
        self.arm.place(self.data, np.array(arm_park_position(self.scene, self.params)))
        self.data.qpos[self.arm.qadr] = STOW_Q
        self.data.ctrl[self.arm.actuators] = STOW_Q
        mujoco.mj_forward(self.model, self.data)

    def pull(self, block: str, pull_friction: float = 0.0, plan: PullPlan | None = None
             ) -> Grip:  # fmt: skip
        """The arm pulls `block` out onto the conveyor nose (`pull.pull`), planned in the pile
        as it stands now unless `plan` is given; how the grip went."""
        from .pull import pull

        if plan is None:
            now = self.scene_now()
            plan = self.arm.plan_pull(now, now.block(block))
        return pull(self, block, pull_friction, plan)

    def scene_now(self) -> Scene:
        """The pile as it stands now: every block still in the world (the pile's, and those
        the pad dropped, which are in the way as much), as the box its present pose fills (a
        turned carton: the box around it). What moved less than SNAP_M keeps the file's
        place and size, so that a plan in a pile at rest is the plan in its file."""
        blocks = []
        for b in self.scene.blocks:
            if b.name in self.removed:
                continue
            i = self.body_id(b.name)
            centre, turn = self.data.xpos[i], self.data.xmat[i].reshape(3, 3)
            w, d, h = np.abs(turn) @ np.array([b.w, self.scene.depth_of(b), b.h])
            front = -self.scene.depth / 2  # the world y of the front plane
            x, y, z = centre[0] - w / 2, centre[1] - d / 2 - front, centre[2] - h / 2
            d_was = self.scene.depth_of(b)
            blocks.append(replace(
                b, x=_snap(x, b.x), y=_snap(y, b.y), z=_snap(z, b.z), w=_snap(w, b.w),
                h=_snap(h, b.h), d=None if _snap(d, d_was) == self.scene.depth else _snap(d, d_was),
            ))  # fmt: skip
        return replace(self.scene, blocks=tuple(blocks))

    def turned_deg(self, block: str) -> float:
        """How far the block has turned from the pose its file gives it (degrees)."""
        quat = self.data.xquat[self.body_id(block)]
        return float(np.degrees(2 * np.arccos(min(1.0, abs(float(quat[0]))))))

    def lose(self, block: str) -> None:
        """The pad dropped `block`: out of the pile, but still in the world where it fell."""
        self.lost.append(block)

    def set_contacts(self, block: str, on: bool) -> None:
        g = self.model.body_geomadr[self.body_id(block)]
        self.model.geom_contype[g] = 1 if on else 0
        self.model.geom_conaffinity[g] = self._affinity if on else 0

    @property
    def _affinity(self) -> int:
        """A block's collision affinity: with the arm's nose in the world, that too."""
        with_nose = self.model.nmocap > 0
        return BLOCK_AFFINITY_WITH_NOSE if with_nose else 1


def _snap(now: float, then: float) -> float:
    """`then` if `now` is within SNAP_M of it, else `now` to the tenth of a millimetre."""
    return then if abs(now - then) < SNAP_M else round(now, 4)
