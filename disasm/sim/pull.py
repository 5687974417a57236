"""One pull by the arm, as it happens in the world: the platform placed, the nose set flush
under the carton, the pad on its face, the carton drawn onto the nose, the conveyor taking it.

Every step the pad's wrench is read off the weld's constraint forces and held against what its
sealed cups hold (`gripper.Pad.lets_go`); past it the pad lets go, and the carton falls where it
falls. A pull ends in one of two ways, both reported (`Grip`): the carton rests on the nose and
the conveyor takes it (it leaves the world), or the pad lost it and it stays where it fell (the
world counts it lost: no longer in the pile, still in the way).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import mujoco
import numpy as np

from ..errors import SimulationError
from ..model.scene import Block
from .arm import SUCTION_TOLERANCE_M, Nose, PullPlan
from .mjcf import NOSE, NOSE_PARK, NOSE_THICKNESS_M

if TYPE_CHECKING:
    from .world import World

PULL_PRIORITY = 1  # the pulled block's contact parameters win over its neighbours' (geom priority)
CONVEY_S = 0.3  # after the pad lets go, the conveyor takes a carton resting on the nose
_EQUALITY = int(mujoco.mjtConstraint.mjCNSTR_EQUALITY)


@dataclass(frozen=True)
class Grip:
    """How the pad did on one pull."""

    block: str
    cups: int  # cups that sealed on the face
    lost: bool  # the pad let go before the carton was on the nose
    phase: str = ""  # where in the pull it let go (approach, pull, carry, release)
    why: str = ""  # the pad's limit that was passed
    at_s: float = 0.0  # seconds into the pull

    def to_json(self) -> dict[str, object]:
        out: dict[str, object] = {"block": self.block, "cups": self.cups, "lost": self.lost}
        if self.lost:
            out.update(phase=self.phase, why=self.why, at_s=round(self.at_s, 3))
        return out


def pull(world: World, block: str, pull_friction: float, plan: PullPlan) -> Grip:
    """The arm pulls `block` out along -y onto the nose (module docstring)."""
    arm = world.arm
    spec = world.scene.block(block)
    arm.place(world.data, plan.base)
    world.data.qpos[arm.qadr] = plan.waypoints[0].q
    world.data.qvel[arm.dadr] = 0.0
    world.data.ctrl[arm.actuators] = plan.waypoints[0].q
    mujoco.mj_forward(world.model, world.data)
    world.note(f"platform in front of {block} at x = {plan.base[0]:.2f} m, "
               f"height {plan.base[2]:.2f} m")  # fmt: skip
    times = np.array([w.t for w in plan.waypoints])
    qs = np.array([w.q for w in plan.waypoints])
    bases = np.array(_fill_bases(plan))
    nose = _Nose(world, plan.nose)
    start = world.time
    held = released = False
    grip = Grip(block, 0, lost=False)
    # the pile is every block still in it but the one being pulled (once gripped, it is the
    # arm's)
    block_geoms = {world.model.body_geomadr[world.body_id(n)]: n for n in world.present()
                   if n != block}  # fmt: skip
    is_arm = np.zeros(world.model.ngeom, bool)
    is_arm[list(arm.arm_geoms)] = True
    collected = False
    while world.time - start < plan.duration:
        t = world.time - start
        q_ref, base_ref = _interpolate(times, qs, t), _interpolate(times, bases, t)
        arm.steer(world.data, base_ref)
        world.data.ctrl[arm.actuators] = q_ref
        if not held and not released and t >= plan.suction_on_at:
            cups = _grip(world, spec, pull_friction)
            grip, held = Grip(block, len(cups), lost=False), True
        elif held and t >= plan.release_at:
            arm.suction_off(world.data, block)
            world.note(f"suction off: {block} released on the conveyor nose")
            held, released = False, True
        if released and not collected and t >= plan.release_at + CONVEY_S:
            grip, collected = _collect(world, nose, grip, t), True
        world.step()
        if held:
            why = arm.pad.lets_go(_cups(world, spec), pad_wrench(world, block))
            if why is not None:
                arm.suction_off(world.data, block)
                phase = plan.waypoints[max(int(np.searchsorted(times, t)) - 1, 0)].phase
                world.note(f"suction lost {block} during the {phase}: {why}", "warning")
                grip = Grip(block, grip.cups, True, phase, why, t)
                held, released = False, True
        _watch_arm_contacts(world, is_arm, block_geoms)
    if not collected:
        grip = _collect(world, nose, grip, world.time - start)
    nose.park()
    return grip


def _collect(world: World, nose: _Nose, grip: Grip, t: float) -> Grip:
    """The conveyor takes the carton if it rests on the nose; otherwise it is lost where it
    is, its own friction back (it no longer slides as the pulled one does)."""
    block = grip.block
    if nose.carries(world, block):
        world.vanish(block)
        world.note(f"{block} taken away by the conveyor")
        return grip
    g = world.model.body_geomadr[world.body_id(block)]
    world.model.geom_friction[g, 0] = world.scene.friction
    world.model.geom_priority[g] = 0
    world.lose(block)
    if grip.lost:
        return grip
    world.note(f"{block} fell: it was not on the nose when the pad let go", "warning")
    return Grip(block, grip.cups, True, "release", "the carton was not on the nose", t)


def _grip(world: World, spec: Block, pull_friction: float) -> np.ndarray:
    """Suction on: the cups sealed on the face, or a SimulationError when none is."""
    arm = world.arm
    cups = arm.cups_on_face(world.data, world.scene, spec)
    if len(cups) == 0:
        raise SimulationError(
            f"suction failed: the pad is not on {spec.name}'s front face "
            f"(within {1000 * SUCTION_TOLERANCE_M:.0f} mm, a cup wholly on it); the arm did not "
            "reach it"
        )
    g = world.model.body_geomadr[world.body_id(spec.name)]
    world.model.geom_friction[g, 0] = pull_friction  # the paper: no friction while pulling
    world.model.geom_priority[g] = PULL_PRIORITY
    arm.suction_on(world.data, spec.name)
    world.note(f"suction on: {spec.name} ({len(cups)} of {arm.pad.name}'s cups)")
    return cups


def _cups(world: World, spec: Block) -> np.ndarray:
    """The cups sealed now: those on the face where the pad holds it (the weld keeps the
    pad where it sealed, to the weld's sag)."""
    cups = world.arm.cups_on_face(world.data, world.scene, spec)
    return cups if len(cups) else world.arm.pad.cups_on(spec.w, spec.h)


def pad_wrench(world: World, block: str) -> np.ndarray:
    """What the pad exerts on the carton now, at the pad's centre and in its frame: (tension
    towards the robot, shear across, shear up, moment about the across axis, about the up
    axis). Read off the weld's rows of the constraint forces: J' f on the block's free joint
    is the force at its mass centre (world frame) and the torque about it (body frame)."""
    model, data, arm = world.model, world.data, world.arm
    ne = data.ne
    rows = np.flatnonzero((data.efc_type[:ne] == _EQUALITY)
                          & (data.efc_id[:ne] == arm.weld_id(block)))  # fmt: skip
    if rows.size == 0:
        return np.zeros(5)
    f = np.zeros(data.nefc)
    f[rows] = data.efc_force[rows]
    generalised = np.zeros(model.nv)
    mujoco.mj_mulJacTVec(model, data, generalised, f)
    body = world.body_id(block)
    dof = model.jnt_dofadr[model.body_jntadr[body]]
    force = generalised[dof : dof + 3]
    torque = data.xmat[body].reshape(3, 3) @ generalised[dof + 3 : dof + 6]
    at_pad = torque + np.cross(data.xpos[body] - data.site_xpos[arm.site], force)
    # the pad's frame: across = +x, up = +z, its normal = +y, into the face
    return np.array([-force[1], force[0], force[2], at_pad[0], at_pad[2]])


class _Nose:
    """The mocap plate: set for the pull (it stays in front of the face while the carton is
    drawn along it), parked after it."""

    def __init__(self, world: World, nose: Nose | None):
        self.world, self.nose = world, nose
        model = world.model
        self._body = model.body(NOSE).id
        self._mocap = model.body_mocapid[self._body]
        g = model.geom(NOSE).id
        if nose is not None:
            half = np.array([nose.width / 2, nose.length / 2, NOSE_THICKNESS_M / 2])
            model.geom_size[g] = half
            model.geom_aabb[g, 3:] = half
            model.geom_rbound[g] = float(np.linalg.norm(half))
            world.data.mocap_pos[self._mocap] = nose.centre(NOSE_THICKNESS_M)

    def carries(self, world: World, block: str) -> bool:
        """Whether `block` rests on the nose where it is now."""
        if self.nose is None:
            return False
        pos = world.data.xpos[world.body_id(block)]
        return self.nose.holds(pos, pos[2] - world.scene.block(block).h / 2)

    def park(self) -> None:
        self.world.data.mocap_pos[self._mocap] = NOSE_PARK


def _watch_arm_contacts(world: World, is_arm: np.ndarray, pile_geoms: dict[int, str]) -> None:
    # vectorised: this runs every step, and a Python loop over ~90 contacts cost more than
    # the physics step itself
    data = world.data
    pairs = data.contact.geom[: data.ncon]
    hits = is_arm[pairs[:, 0]] | is_arm[pairs[:, 1]]
    for g1, g2 in pairs[hits]:
        for a, b in ((g1, g2), (g2, g1)):
            if is_arm[a] and b in pile_geoms:
                world.arm_contacts.append((world.time, world.model.geom(a).name, pile_geoms[b]))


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
