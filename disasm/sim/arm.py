"""The arm: placement in front of a block, inverse kinematics, trajectories, the suction weld.

Everything a pull needs is planned before anything moves, on a kinematic copy of the world, so
a block the arm cannot reach, or one its pad cannot hold, is reported before the pile is
touched. The plan is a list of timed joint waypoints that position actuators follow.

The gripper is a vacuum pad of several cups (`gripper.py`), placed on the front face where the
most of its cups seal. The pull is an unloader's (issue 34): the platform's conveyor nose is set
flush under the carton, in front of its face, and the arm draws the carton straight out onto it,
so the nose, not the pad, takes its weight; the conveyor then takes it away. Suction is a weld
equality between the cup and the block: "on" freezes their relative pose at that instant (no
snap), and only when the cup face is on the block's front face; the weld lets go when its
wrench is more than the sealed cups hold (`pull.py`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import mujoco
import numpy as np

from ..errors import SimulationError
from ..model.scene import Block, Scene
from .gripper import DEFAULT_PAD, Pad
from .mjcf import NOSE_THICKNESS_M, SUCTION_PREFIX, block_body, y_span
from .timing import Waypoint, line_time, platform_move, timed_line

JOINTS = tuple(f"arm/joint{i}" for i in range(1, 8))
PLATFORM = tuple(f"arm/platform_{axis}" for axis in "xyz")  # slide joints, 0 where it parks
CUP_SITE = "arm/cup_face"  # the pad's centre, on its face
WRIST_TO_FACE_M = 0.166  # joint 6 axis to the cup face along the flange axis
SHOULDER_HEIGHT_M = 0.36  # base to joint 2
PLATFORM_LIFT_M = 1.5  # the platform raises the base at most this high
SHOULDER_OFFSET_M = 0.45  # shoulder this far below (or above) the face centre: room to pull
REACH_OUT_M = (0.47, 0.55, 0.63)  # horizontal shoulder-to-wrist distances tried at contact
APPROACH_GAP_M = 0.08  # the cup pauses this far in front of the face before the approach
CONTACT_GAP_M = 0.001  # the cup stops this close to the face (a seal needs no pressure)
SUCTION_TOLERANCE_M = 0.005  # suction engages only within this distance of the front face
PULL_MARGIN_M = 0.10  # pull out by the depth plus this
# the arm's straight pull goes this far at most, enough to draw the carton onto the nose; the
# platform backing away with it (the carry) pulls the rest out along the same line. A longer
# arm pull folds the arm, and a tall carton's top edge came into the elbow (issue 34)
ARM_PULL_M = 0.15
PULL_SPEED_MPS = 0.08  # mean speed of the straight-line pull
MOVE_SPEED_RADPS = 1.0  # mean joint speed of free moves
NOSE_GAP_M = 0.003  # the nose's back edge this far in front of the face (or of what is under it)
NOSE_DROP_M = 0.004  # its top this far below the carton's bottom: the carton's edge, sunk a
# fraction of a millimetre into its support, slides over the nose's edge instead of into it
NOSE_BEYOND_M = 0.05  # it reaches this much further towards the robot than the carton is pulled
G = 9.81
IK_TOL_M, IK_TOL_RAD, IK_DAMPING, IK_ITERS = 1e-4, 1e-3, 0.02, 300
# Stowed: nearly upright over the base, clear of the pile; the platform only moves like this.
STOW_Q = np.radians([90.0, -10.0, 0.0, 20.0, 0.0, 80.0, 0.0])

ARM_CLEARANCE_M = 0.005  # no arm part but the cup may come closer than this to any block
IK_STEP_RAD = 0.2  # at most this much joint motion per iteration (large errors, wild steps)

# The cup's orientation for every pull: its axis (site z) along +y. The cup is round, so its
# roll is free; it is fixed at the home pose's (site x down), so no joint has to wind up.
CUP_R = np.array([[0.0, -1.0, 0.0], [0.0, 0.0, 1.0], [-1.0, 0.0, 0.0]])


@dataclass(frozen=True)
class Nose:
    """Where the conveyor nose stands for a pull (world metres, when the platform is at the
    plan's base): its top flush with the carton's bottom, its back edge in front of the face."""

    x: float  # centre across
    back_y: float  # its edge towards the pile
    top_z: float
    width: float
    length: float  # towards the robot

    def centre(self, thickness: float) -> np.ndarray:
        return np.array([self.x, self.back_y - self.length / 2, self.top_z - thickness / 2])

    def holds(self, pos: np.ndarray, bottom: float) -> bool:
        """Whether a carton whose mass centre is at `pos`, bottom at `bottom`, rests on it."""
        return (abs(pos[0] - self.x) <= self.width / 2
                and self.back_y - self.length <= pos[1] <= self.back_y
                and abs(bottom - self.top_z) <= 0.02)  # fmt: skip


@dataclass(frozen=True)
class Placement:
    """Where the pad goes on a face: its centre's offset from the face's centre, and the cups
    that seal there (pad frame: across, up)."""

    offset: tuple[float, float]
    cups: np.ndarray


@dataclass(frozen=True)
class PullPlan:
    block: str
    base: np.ndarray  # where the platform puts the arm's base
    waypoints: tuple[Waypoint, ...]
    suction_on_at: float  # plan time at which suction engages
    release_at: float  # ... and lets go, the carton on the nose
    placement: Placement | None = None
    nose: Nose | None = None

    @property
    def duration(self) -> float:
        return self.waypoints[-1].t


def placement(pad: Pad, block: Block) -> Placement:
    """Where on the front face the most cups seal (the centre first, then half a pitch off it
    either way), wherever within SUCTION_TOLERANCE_M of that point the pad lands: a small
    carton takes the cups that fit, and a face the planner accepts is one the pad holds."""
    steps = (0.0, -pad.pitch_m / 2, pad.pitch_m / 2)
    width, height = block.w - 2 * SUCTION_TOLERANCE_M, block.h - 2 * SUCTION_TOLERANCE_M
    best = None
    for du in steps:
        for dv in steps:
            cups = pad.cups_on(width, height, (du, dv))
            if best is None or len(cups) > len(best.cups):
                best = Placement((du, dv), cups)
    assert best is not None
    return best


def hold_needed(scene: Scene, block: Block, nose: Nose) -> np.ndarray:
    """The worst wrench the pad must exert during the pull, in its frame (`Pad.lets_go`): with
    the nose flush and close enough that the carton's mass centre is always over a support,
    only the pull's own acceleration; with a wider gap, the carton crosses it cantilevered,
    and the pad holds its weight at arm's length (its mass centre half its depth behind)."""
    mass = block.mass_range[1] if block.mass_range else block.mass
    depth = scene.depth_of(block)
    face = y_span(scene, block)[0]
    # a minimum-jerk line of length L at mean speed v peaks at 5.77 v^2 / L
    tension = mass * 5.77 * PULL_SPEED_MPS**2 / max(_arm_pull_m(scene, block), 0.05)
    if face - nose.back_y <= depth / 2 - 0.02:
        return np.array([tension, 0.0, 0.0, 0.0, 0.0])
    return np.array([tension, 0.0, mass * G, mass * G * depth / 2, 0.0])


class Arm:
    """Indices into the model for the arm, and the kinematic planner."""

    def __init__(self, model: mujoco.MjModel, pad: Pad = DEFAULT_PAD):
        self.model, self.pad = model, pad
        joint_ids = [model.joint(j).id for j in JOINTS]
        self.qadr = np.array([model.jnt_qposadr[j] for j in joint_ids])
        self.dadr = np.array([model.jnt_dofadr[j] for j in joint_ids])
        self.range = np.array([model.jnt_range[j] for j in joint_ids])
        self.actuators = np.array([model.actuator(j).id for j in JOINTS])
        self.site = model.site(CUP_SITE).id
        platform = [model.joint(j).id for j in PLATFORM]
        self.base_q = np.array([model.jnt_qposadr[j] for j in platform])
        self.base_dof = np.array([model.jnt_dofadr[j] for j in platform])
        self.base_act = np.array([model.actuator(j).id for j in PLATFORM])
        # where the platform was built (it parks there): the joints measure from it
        self.base_origin = model.body_pos[model.body("arm/platform").id].copy()
        self.cup_body = model.body("arm/cup").id
        self.arm_geoms = {
            g
            for g in range(model.ngeom)
            if model.body(model.geom_bodyid[g]).name.startswith("arm/")
        }
        self.cup_geom = model.geom("arm/cup").id
        self._kin = mujoco.MjData(model)
        # the parts that must keep clear of the pile: every arm capsule but the cup (the base
        # and its platform stand well in front of the face)
        self._clear_geoms = np.array(
            [
                g
                for g in sorted(self.arm_geoms)
                if model.geom_type[g] == mujoco.mjtGeom.mjGEOM_CAPSULE
            ]
        )

    # ----------------------------------------------------------------------------- kinematics

    def site_pose(self, data: mujoco.MjData) -> tuple[np.ndarray, np.ndarray]:
        return data.site_xpos[self.site].copy(), data.site_xmat[self.site].reshape(3, 3).copy()

    def place(self, data: mujoco.MjData, base: np.ndarray) -> None:
        """Put the platform (the arm's base, in world metres) at `base` at once, and its
        servos' targets with it."""
        data.qpos[self.base_q] = base - self.base_origin
        data.qvel[self.base_dof] = 0.0
        data.ctrl[self.base_act] = base - self.base_origin

    def steer(self, data: mujoco.MjData, base: np.ndarray) -> None:
        """Send the platform's servos towards `base` (it gets there by driving)."""
        data.ctrl[self.base_act] = base - self.base_origin

    def base(self, data: mujoco.MjData) -> np.ndarray:
        """Where the arm's base is now (world metres)."""
        return data.qpos[self.base_q] + self.base_origin

    def _fk(self, q: np.ndarray, base: np.ndarray) -> None:
        kin = self._kin
        kin.qpos[self.base_q] = base - self.base_origin
        kin.qpos[self.qadr] = q
        mujoco.mj_kinematics(self.model, kin)
        mujoco.mj_comPos(self.model, kin)

    def ik(
        self, pos: np.ndarray, rot: np.ndarray, seed: np.ndarray, base: np.ndarray
    ) -> np.ndarray | None:
        """Joint angles putting the cup face at (pos, rot), by damped least squares; or None."""
        q = seed.copy()
        jacp, jacr = np.zeros((3, self.model.nv)), np.zeros((3, self.model.nv))
        for _ in range(IK_ITERS):
            self._fk(q, base)
            p, r = self.site_pose(self._kin)
            err_p = pos - p
            err_r = _rotation_error(rot, r)
            if np.linalg.norm(err_p) < IK_TOL_M and np.linalg.norm(err_r) < IK_TOL_RAD:
                return q
            mujoco.mj_jacSite(self.model, self._kin, jacp, jacr, self.site)
            jac = np.vstack([jacp[:, self.dadr], jacr[:, self.dadr]])
            err = np.concatenate([err_p, err_r])
            dq = jac.T @ np.linalg.solve(jac @ jac.T + IK_DAMPING**2 * np.eye(6), err)
            null = np.eye(7) - np.linalg.pinv(jac) @ jac
            dq += null @ (0.05 * (STOW_Q - q))  # keep the redundant elbow near the stowed posture
            dq *= min(1.0, IK_STEP_RAD / max(1e-12, float(np.max(np.abs(dq)))))
            q = np.clip(q + dq, self.range[:, 0], self.range[:, 1])
        return None

    # ----------------------------------------------------------------------------- planning

    def plan_pull(self, scene: Scene, block: Block) -> PullPlan:
        """The whole pull of `block` in `scene` (the pile as it stands now), or a
        SimulationError naming it when the pad cannot grip or hold it or the arm cannot reach
        it."""
        where = f"{scene.where(block)} block"
        grip = placement(self.pad, block)
        if len(grip.cups) == 0:
            raise SimulationError(
                f"{where} '{block.name}' cannot be gripped: no cup of {self.pad.name} "
                f"({self.pad.cup_diameter_m * 1000:.0f} mm) lies wholly on its "
                f"{block.w * 100:.1f} x {block.h * 100:.1f} cm front face wherever within "
                f"{SUCTION_TOLERANCE_M * 1000:.0f} mm of its aim the pad lands"
            )
        nose = nose_for(scene, block)
        need = hold_needed(scene, block, nose)
        why = self.pad.lets_go(grip.cups, need, self.pad.safety)
        if why is not None:
            mass = block.mass_range[1] if block.mass_range else block.mass
            raise SimulationError(
                f"{where} '{block.name}' ({mass:g} kg) cannot be held: pulled across the "
                f"{(y_span(scene, block)[0] - nose.back_y) * 100:.0f} cm between its face and "
                f"the conveyor nose, {why}, with the safety factor {self.pad.safety:g}"
            )
        face = np.array([block.cx + grip.offset[0], y_span(scene, block)[0],
                         block.z + block.h / 2 + grip.offset[1]])  # fmt: skip
        for base in _base_candidates(face):
            plan = self._try_plan(scene, block, face, base)
            if plan is not None:
                return replace(plan, placement=grip, nose=nose)
        raise SimulationError(
            f"{where} '{block.name}' cannot be reached: no platform position "
            f"(lift 0 to {PLATFORM_LIFT_M:.1f} m) "
            f"lets the arm put its pad on the front face at x = {face[0]:.2f} m, "
            f"z = {face[2]:.2f} m "
            f"and pull it {_pull_m(scene, block):.2f} m straight out"
        )

    def _try_plan(
        self, scene: Scene, block: Block, face: np.ndarray, base: np.ndarray
    ) -> PullPlan | None:
        """Straight lines in front of the face plane, so nothing but the pad nears the pile.

        The working pose is the end of the arm's pull ("out", in front of the face at its
        height); the platform brings the arm there already posed. out -> approach -> contact ->
        pull back to out, the carton sliding onto the nose; the platform backs away with it
        for what the arm's reach leaves of the pull; the pad lets go, the conveyor takes the
        carton, and the platform comes back.
        """
        pre = face - np.array([0.0, APPROACH_GAP_M, 0.0])
        contact = face - np.array([0.0, CONTACT_GAP_M, 0.0])
        by_arm = _arm_pull_m(scene, block)
        out = contact - np.array([0.0, by_arm, 0.0])
        q_out = self._solve_from(out, CUP_R, base)
        if q_out is None:
            return None
        paths, q = [], q_out
        for a, b, step in ((out, pre, 0.01), (pre, contact, 0.005), (contact, out, 0.01)):
            path = self._line(
                a, b, CUP_R, q, base, steps=max(2, math.ceil(np.linalg.norm(b - a) / step))
            )
            if path is None:
                return None
            paths.append(path)
            q = path[-1]
        forward, approach, pull = paths
        boxes = _boxes(scene)
        if any(self.clearance(q, base, boxes) < ARM_CLEARANCE_M for q in (*forward, *approach)):
            return None
        # the carton comes towards the arm as it is pulled: a tall one's edge met the forearm
        # (issue 34: the hold broke on 60 % of the 0.5-0.6 m cartons)
        k = scene.names.index(block.name)
        for i, q in enumerate(pull):
            moving = boxes.copy()
            moving[k] = boxes[k] + (out - contact) * i / (len(pull) - 1)
            if self.clearance(q, base, moving) < ARM_CLEARANCE_M:
                return None
        still_in = _pull_m(scene, block) - by_arm  # what the arm leaves to the platform
        wps: list[Waypoint] = [Waypoint(0.0, q_out, "approach", base)]
        t = timed_line(wps, 0.0, forward, line_time(out, pre), "approach")
        t = timed_line(wps, t, approach, APPROACH_GAP_M / 0.05, "contact")
        suction_on = t + 0.3
        wps.append(Waypoint(suction_on, approach[-1], "contact"))
        t = timed_line(wps, suction_on, pull, by_arm / PULL_SPEED_MPS, "pull")
        back = base - np.array([0.0, still_in, 0.0])
        if still_in > 0:  # the platform pulls what the arm left at the pull's speed
            t = platform_move(wps, t, pull[-1], base, back, still_in / PULL_SPEED_MPS, "carry")
        release = t + 0.2
        wps.append(Waypoint(release, pull[-1], "release", back))
        wps.append(Waypoint(release + 0.3, pull[-1], "release", back))  # the conveyor takes it
        if still_in > 0:
            platform_move(wps, release + 0.3, pull[-1], back, base, still_in / 0.5, "home")
        return PullPlan(block.name, base, tuple(wps), suction_on, release)

    def _solve_from(self, pos: np.ndarray, rot: np.ndarray, base: np.ndarray) -> np.ndarray | None:
        for seed in _SEEDS:
            q = self.ik(pos, rot, seed, base)
            if q is not None:
                return q
        return None

    def _line(
        self, start: np.ndarray, end: np.ndarray, rot: np.ndarray, seed: np.ndarray,
        base: np.ndarray, steps: int,
    ) -> list[np.ndarray] | None:  # fmt: skip
        """IK along a straight line, each point seeded with the previous solution."""
        qs, q = [], seed
        for s in np.linspace(0.0, 1.0, steps + 1):
            solved = self.ik(start + s * (end - start), rot, q, base)
            if solved is None:
                return None
            q = solved
            qs.append(q)
        return qs

    def clearance(self, q: np.ndarray, base: np.ndarray, boxes: np.ndarray) -> float:
        """Smallest distance between an arm capsule (not the cup) and a block, at pose q."""
        self._fk(q, base)
        if len(boxes) == 0:
            return np.inf
        kin, m = self._kin, self.model
        g = self._clear_geoms
        axis = kin.geom_xmat[g].reshape(-1, 3, 3)[:, :, 2]
        half = m.geom_size[g, 1][:, None]
        s = np.linspace(-1.0, 1.0, 5)[None, :, None]
        points = kin.geom_xpos[g][:, None, :] + s * half[:, :, None] * axis[:, None, :]  # (G, 5, 3)
        p = points.reshape(-1, 1, 3)
        gap = np.maximum(boxes[None, :, 0] - p, 0.0) + np.maximum(p - boxes[None, :, 1], 0.0)
        dist = np.linalg.norm(gap, axis=2) - np.repeat(m.geom_size[g, 0], 5)[:, None]
        return float(dist.min())

    # ----------------------------------------------------------------------------- suction

    def weld_id(self, block: str) -> int:
        return self.model.equality(SUCTION_PREFIX + block).id

    def cups_on_face(self, data: mujoco.MjData, scene: Scene, block: Block) -> np.ndarray:
        """The pad's cups that seal on the block's front face where the pad is now (pad frame:
        across, up); none when the pad is not on the face, within the suction tolerance."""
        i = self.model.body(block_body(block.name)).id
        local = data.xmat[i].reshape(3, 3).T @ (data.site_xpos[self.site] - data.xpos[i])
        if abs(local[1] + scene.depth_of(block) / 2) > SUCTION_TOLERANCE_M:
            return np.zeros((0, 2))
        return self.pad.cups_on(block.w, block.h, (float(local[0]), float(local[2])))

    def suction_on(self, data: mujoco.MjData, block: str) -> None:
        """Activate the block's weld, freezing the present cup-block pose (no snap)."""
        e = self.weld_id(block)
        b = self.model.body(block_body(block)).id
        c = self.cup_body
        rc = data.xmat[c].reshape(3, 3)
        eq = self.model.eq_data[e]
        eq[0:3] = 0.0  # anchor at the block's origin, in the block's frame
        eq[3:6] = rc.T @ (data.xpos[b] - data.xpos[c])  # the block's origin in the cup's frame
        qc_inv = np.zeros(4)
        mujoco.mju_negQuat(qc_inv, data.xquat[c])
        mujoco.mju_mulQuat(eq[6:10], qc_inv, data.xquat[b])  # relative orientation
        eq[10] = 1.0  # torquescale: rotation held as firmly as translation
        eq[11] = 0.0  # use this pose, not the one at qpos0 (MuJoCo 4's 12th field)
        data.eq_active[e] = 1

    def suction_off(self, data: mujoco.MjData, block: str) -> None:
        data.eq_active[self.weld_id(block)] = 0

    def weld_force(self, data: mujoco.MjData, block: str) -> float:
        """Magnitude of the force the weld transmits now (N)."""
        # equality rows come first in the constraint arrays (data.ne of them); comparing with
        # a plain int, not the enum, keeps numpy from falling back to per-element Python
        ne = data.ne
        rows = (data.efc_type[:ne] == _EQUALITY) & (data.efc_id[:ne] == self.weld_id(block))
        forces = data.efc_force[:ne][rows]
        return float(np.linalg.norm(forces[:3])) if forces.size else 0.0


_EQUALITY = int(mujoco.mjtConstraint.mjCNSTR_EQUALITY)

# IK seeds for the working pose: elbow up with the shoulder below the face, elbow down above it
_SEEDS = tuple(
    np.radians(q)
    for q in (
        [90, 60, 0, -60, 0, -90, 0],
        [90, 100, 0, 40, 0, -50, 0],
        [90, -40, 0, -100, 0, 50, 0],
    )
)


def _rotation_error(target: np.ndarray, current: np.ndarray) -> np.ndarray:
    """World-frame rotation vector taking `current` to `target`."""
    quat = np.zeros(4)
    mujoco.mju_mat2Quat(quat, (target @ current.T).ravel())
    vel = np.zeros(3)
    mujoco.mju_quat2Vel(vel, quat, 1.0)
    return vel


def _pull_m(scene: Scene, block: Block) -> float:
    """How far the arm pulls a block: until its back is out past the pile's front plane."""
    return block.y + scene.depth_of(block) + PULL_MARGIN_M


def _arm_pull_m(scene: Scene, block: Block) -> float:
    """How much of the pull the arm makes: at most ARM_PULL_M; the platform backs away with the
    carton for the rest, the carton sliding along the nose."""
    return min(_pull_m(scene, block), ARM_PULL_M)


def nose_for(scene: Scene, block: Block) -> Nose:
    """Where the nose stands for `block`'s pull: top flush with its bottom, as wide as it,
    reaching in up to its face unless a block stands in that slab (then up to that block's
    face: a back-row carton whose front neighbour below is still there slides over it)."""
    face = y_span(scene, block)[0]
    back = face - NOSE_GAP_M
    bottom = block.z
    for other in scene.blocks:
        if other.name == block.name:
            continue
        y0 = y_span(scene, other)[0]
        across = min(other.right, block.right) > max(other.x, block.x) + 1e-9
        slab = other.top > bottom - NOSE_THICKNESS_M + 1e-9 and other.z < bottom - 1e-9
        if across and slab and y0 < back:
            back = min(back, y0 - NOSE_GAP_M)
    # it stays where it is while the carton is drawn along it by the whole pull
    length = (face - back) + _pull_m(scene, block) + NOSE_BEYOND_M
    return Nose(block.cx, back, bottom - NOSE_DROP_M, block.w, length)


def _boxes(scene: Scene) -> np.ndarray:
    """Each block as its (min corner, max corner) in the world, shape (n, 2, 3)."""
    spans = [y_span(scene, b) for b in scene.blocks]
    return np.array([[[b.x, y0, b.z], [b.right, y1, b.top]]
                     for b, (y0, y1) in zip(scene.blocks, spans, strict=True)])  # fmt: skip


def _base_candidates(face: np.ndarray) -> list[np.ndarray]:
    """Platform positions in front of the face: shoulder below the face centre if the platform
    can go that low, above it otherwise, then the other way round."""
    below = face[2] - SHOULDER_OFFSET_M - SHOULDER_HEIGHT_M
    above = face[2] + SHOULDER_OFFSET_M - SHOULDER_HEIGHT_M
    order = (below, above) if below >= 0.0 else (above,)
    heights = [h for h in order if 0.0 <= h <= PLATFORM_LIFT_M]
    return [
        np.array([face[0], face[1] - out - WRIST_TO_FACE_M - CONTACT_GAP_M, h])
        for h in heights
        for out in REACH_OUT_M
    ]
