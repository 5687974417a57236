"""The simulated world: settle a pile, remove blocks, judge which blocks moved.

A block *moved* if it was displaced more than `moved_m` or turned more than `moved_deg`
between the moment just before a removal and the moment the world is at rest again.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import mujoco
import numpy as np

from ..errors import SimulationError
from ..model.scene import Block, Scene
from .arm import HOLD_FORCE_N, STOW_Q, SUCTION_TOLERANCE_M, Arm, PullPlan
from .mjcf import arm_park_position, block_body
from .params import DEFAULT, SimParams

PARK_Z_M = -50.0  # where removed blocks wait, far below the floor, out of every camera's view
# MuJoCo's warnings for a state that went NaN, infinite or huge (it then resets the state)
_DIVERGED = (mujoco.mjtWarning.mjWARN_BADQPOS, mujoco.mjtWarning.mjWARN_BADQVEL,
             mujoco.mjtWarning.mjWARN_BADQACC)  # fmt: skip
RUNAWAY = 1000.0  # m/s or rad/s: no carton falling a few metres gets near it
RUNAWAY_EVERY = 50  # steps between checks (a check costs about a tenth of a step)
PULL_PRIORITY = 1  # the pulled block's contact parameters win over its neighbours' (geom priority)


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
        return [n for n in self.scene.names if n not in self.removed]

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

    def pull(self, block: str, pull_friction: float = 0.0, plan: PullPlan | None = None) -> None:
        """The arm pulls `block` out along -y, carries it aside, releases it and goes home."""
        arm = self.arm
        spec = self.scene.block(block)
        plan = plan or arm.plan_pull(self.scene, spec)
        # the platform brings the arm, already in its working pose, in front of the block
        arm.place(self.data, plan.base)
        self.data.qpos[arm.qadr] = plan.waypoints[0].q
        self.data.qvel[arm.dadr] = 0.0
        self.data.ctrl[arm.actuators] = plan.waypoints[0].q
        mujoco.mj_forward(self.model, self.data)
        self.note(
            f"platform in front of {block} at x = {plan.base[0]:.2f} m, height {plan.base[2]:.2f} m"
        )
        times = np.array([w.t for w in plan.waypoints])
        qs = np.array([w.q for w in plan.waypoints])
        bases = np.array(_fill_bases(plan))
        start = self.time
        held = released = False
        # the pile is every block still in it but the one being pulled (once gripped, it is the
        # arm's; a tall one may lean on the wrist after release, far from the pile)
        block_geoms = {
            self.model.body_geomadr[self.body_id(n)]: n for n in self.present() if n != block
        }
        is_arm = np.zeros(self.model.ngeom, bool)
        is_arm[list(arm.arm_geoms)] = True
        while self.time - start < plan.duration:
            t = self.time - start
            q_ref, base_ref = _interpolate(times, qs, t), _interpolate(times, bases, t)
            arm.steer(self.data, base_ref)
            self.data.ctrl[arm.actuators] = q_ref
            if not held and not released and t >= plan.suction_on_at:
                self._grip(spec, pull_friction)
                held = True
            elif held and t >= plan.release_at:
                arm.suction_off(self.data, block)
                self.note(f"suction off: {block} released in the drop zone")
                held, released = False, True
            self.step()
            if held and arm.weld_force(self.data, block) > HOLD_FORCE_N:
                arm.suction_off(self.data, block)
                self.note(
                    f"suction lost {block}: the hold needed more than the cup's limit", "warning"
                )
                held, released = False, True
            self._watch_arm_contacts(is_arm, block_geoms)
        self.vanish(block)  # collected from the drop zone
        self.note(f"{block} collected from the drop zone")

    def _grip(self, spec: Block, pull_friction: float) -> None:
        arm = self.arm
        if not arm.cup_on_face(self.data, self.scene, spec):
            raise SimulationError(
                f"suction failed: the cup is not on {spec.name}'s front face "
                f"(within {1000 * SUCTION_TOLERANCE_M:.0f} mm); the arm did not reach it"
            )
        g = self.model.body_geomadr[self.body_id(spec.name)]
        self.model.geom_friction[g, 0] = pull_friction  # the paper: no friction while pulling
        self.model.geom_priority[g] = PULL_PRIORITY
        arm.suction_on(self.data, spec.name)
        self.note(f"suction on: {spec.name}")

    def _watch_arm_contacts(self, is_arm: np.ndarray, pile_geoms: dict[int, str]) -> None:
        # vectorised: this runs every step, and a Python loop over ~90 contacts cost more than
        # the physics step itself
        pairs = self.data.contact.geom[: self.data.ncon]
        hits = is_arm[pairs[:, 0]] | is_arm[pairs[:, 1]]
        for g1, g2 in pairs[hits]:
            for a, b in ((g1, g2), (g2, g1)):
                if is_arm[a] and b in pile_geoms:
                    self.arm_contacts.append((self.time, self.model.geom(a).name, pile_geoms[b]))

    def set_contacts(self, block: str, on: bool) -> None:
        g = self.model.body_geomadr[self.body_id(block)]
        self.model.geom_contype[g] = 1 if on else 0
        self.model.geom_conaffinity[g] = 1 if on else 0


def _interpolate(times: np.ndarray, values: np.ndarray, t: float) -> np.ndarray:
    """Piecewise-linear value at time t of a sampled trajectory (held at both ends)."""
    k = int(np.searchsorted(times, t))
    if k == 0:
        return values[0]
    if k >= len(times):
        return values[-1]
    s = (t - times[k - 1]) / (times[k] - times[k - 1])
    return values[k - 1] + s * (values[k] - values[k - 1])


def _fill_bases(plan: PullPlan) -> list[np.ndarray]:
    """The platform position at every waypoint (a waypoint without one keeps the last)."""
    out, last = [], plan.base
    for w in plan.waypoints:
        last = w.base if w.base is not None else last
        out.append(last)
    return out
