"""The arm: placement in front of a block, inverse kinematics, trajectories, the suction weld.

Everything a pull needs is planned before anything moves, on a kinematic copy of the world, so
a block the arm cannot reach is reported before the pile is touched. The plan is a list of
timed joint waypoints that position actuators follow.

Suction is a weld equality between the cup and the block: "on" freezes their relative pose at
that instant (no snap), and only when the cup face is on the block's front face; the weld lets
go when it would have to pull harder than a real 60 mm cup at -80 kPa can (HOLD_FORCE_N).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np

from ..errors import SimulationError
from ..model.scene import Block, Scene
from .mjcf import SUCTION_PREFIX, block_body, y_span
from .timing import Waypoint, free_move, line_time, platform_move, timed_line

JOINTS = tuple(f"arm/joint{i}" for i in range(1, 8))
PLATFORM = tuple(f"arm/platform_{axis}" for axis in "xyz")  # slide joints, 0 where it parks
CUP_SITE = "arm/cup_face"
CUP_RADIUS_M = 0.03
WRIST_TO_FACE_M = 0.166  # joint 6 axis to the cup face along the flange axis
SHOULDER_HEIGHT_M = 0.36  # base to joint 2
PLATFORM_LIFT_M = 1.5  # the platform raises the base at most this high
SHOULDER_OFFSET_M = 0.45  # shoulder this far below (or above) the face centre: room to pull
REACH_OUT_M = (0.47, 0.55, 0.63)  # horizontal shoulder-to-wrist distances tried at contact
APPROACH_GAP_M = 0.08  # the cup pauses this far in front of the face before the approach
CONTACT_GAP_M = 0.001  # the cup stops this close to the face (a seal needs no pressure)
SUCTION_TOLERANCE_M = 0.005  # suction engages only within this distance of the front face
PULL_MARGIN_M = 0.10  # pull out by the depth plus this
# in a pile in depth the arm's straight pull goes this far at most (its reach along a line, as
# for a 2D pile's 0.3 m cartons); the platform backing away with the block (the carry) pulls
# the rest out along the same line
ARM_PULL_M = 0.40
PULL_SPEED_MPS = 0.08  # mean speed of the straight-line pull
MOVE_SPEED_RADPS = 1.0  # mean joint speed of free moves
DROP_SWING_DEG = 75.0  # the carry swings joint 1 by this much, away from the pile's middle
HOLD_FORCE_N = 226.0  # 80 kPa over a 60 mm cup: beyond it the vacuum lets go
IK_TOL_M, IK_TOL_RAD, IK_DAMPING, IK_ITERS = 1e-4, 1e-3, 0.02, 300
# Stowed: nearly upright over the base, clear of the pile; the platform only moves like this.
STOW_Q = np.radians([90.0, -10.0, 0.0, 20.0, 0.0, 80.0, 0.0])

ARM_CLEARANCE_M = 0.005  # no arm part but the cup may come closer than this to any block
CARRY_CLEARANCE_M = 0.02  # the held block keeps this far from the pile while swung aside
CARRY_BACK_M = (0.8, 1.2)  # the platform backs away this far with the block before the swing
CARRY_BACK_S = 2.0  # ... taking this long
IK_STEP_RAD = 0.2  # at most this much joint motion per iteration (large errors, wild steps)

# The cup's orientation for every pull: its axis (site z) along +y. The cup is round, so its
# roll is free; it is fixed at the home pose's (site x down), so no joint has to wind up.
CUP_R = np.array([[0.0, -1.0, 0.0], [0.0, 0.0, 1.0], [-1.0, 0.0, 0.0]])


def cup_room(block: Block) -> tuple[float, float]:
    """How far (x, z) the cup's centre may be from the front face's centre with the whole cup on
    the face. One rule for the planner, which needs the arm's tolerance of room, and for the
    suction check, which needs the cup inside it: a board the planner accepts can be held."""
    return block.w / 2 - CUP_RADIUS_M, block.h / 2 - CUP_RADIUS_M


@dataclass(frozen=True)
class PullPlan:
    block: str
    base: np.ndarray  # where the platform puts the arm's base
    waypoints: tuple[Waypoint, ...]
    suction_on_at: float  # plan time at which suction engages
    release_at: float

    @property
    def duration(self) -> float:
        return self.waypoints[-1].t


class Arm:
    """Indices into the model for the arm, and the kinematic planner."""

    def __init__(self, model: mujoco.MjModel):
        self.model = model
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
        """The whole pull of `block`, or a SimulationError naming it when it is out of reach."""
        if min(cup_room(block)) < SUCTION_TOLERANCE_M:
            raise SimulationError(
                f"{scene.where(block)} block '{block.name}' cannot be gripped: its front face "
                f"({block.w * 100:.1f} x {block.h * 100:.1f} cm) must hold the suction cup "
                f"({2 * CUP_RADIUS_M * 100:.0f} cm) wherever within "
                f"{SUCTION_TOLERANCE_M * 1000:.0f} mm of its centre the cup lands, so at least "
                f"{2 * (CUP_RADIUS_M + SUCTION_TOLERANCE_M) * 100:.0f} cm each way"
            )
        face = np.array([block.cx, y_span(scene, block)[0], block.z + block.h / 2])
        for base in _base_candidates(face):
            plan = self._try_plan(scene, block, face, base)
            if plan is not None:
                return plan
        raise SimulationError(
            f"{scene.where(block)} block '{block.name}' cannot be reached: no platform position "
            f"(lift 0 to {PLATFORM_LIFT_M:.1f} m) "
            f"lets the arm put its cup on the front face at x = {face[0]:.2f} m, "
            f"z = {face[2]:.2f} m "
            f"and pull it {_pull_m(scene, block):.2f} m straight out"
        )

    def _try_plan(
        self, scene: Scene, block: Block, face: np.ndarray, base: np.ndarray
    ) -> PullPlan | None:
        """Straight lines in front of the face plane, so nothing but the cup nears the pile.

        The working pose is the end of the pull ("out", in front of the face at its height); the
        platform brings the arm there already posed. out -> approach -> contact -> pull back to
        out; a swing of joint 1 then carries the block aside and swings back. A swing rotates the
        arm (and the block) rigidly about the base axis away from where they reach furthest
        towards the pile, so a clear start means a clear swing.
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
        if any(
            self.clearance(q, base, boxes) < ARM_CLEARANCE_M for q in (*forward, *approach, *pull)
        ):
            return None
        still_in = _pull_m(scene, block) - by_arm  # what the arm leaves to the platform
        carry = self._plan_carry(scene, block, pull[-1], base, boxes, still_in)
        if carry is None:
            return None
        back, q_drop = carry
        wps: list[Waypoint] = [Waypoint(0.0, q_out, "approach", base)]
        t = timed_line(wps, 0.0, forward, line_time(out, pre), "approach")
        t = timed_line(wps, t, approach, APPROACH_GAP_M / 0.05, "contact")
        suction_on = t + 0.3
        wps.append(Waypoint(suction_on, approach[-1], "contact"))
        t = timed_line(wps, suction_on, pull, by_arm / PULL_SPEED_MPS, "pull")
        # the platform pulls what the arm left at the pull's speed
        t = platform_move(wps, t, pull[-1], base, back, CARRY_BACK_S + still_in / PULL_SPEED_MPS,
                          "carry")  # fmt: skip
        t = free_move(wps, t, pull[-1], q_drop, MOVE_SPEED_RADPS, "carry")
        release = t + 0.2
        wps.append(Waypoint(release, q_drop, "release"))
        wps.append(Waypoint(release + 0.5, q_drop, "release"))
        free_move(wps, release + 0.5, q_drop, pull[-1], MOVE_SPEED_RADPS, "home")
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

    def _plan_carry(
        self, scene: Scene, block: Block, q_out: np.ndarray, base: np.ndarray, boxes: np.ndarray,
        still_in: float = 0.0,
    ) -> tuple[np.ndarray, np.ndarray] | None:  # fmt: skip
        """Where the platform backs away to, and the swing of joint 1 there, keeping the held
        block and the arm clear of the pile: a wide block's rear corner would swing into the
        pile if the arm turned right in front of it. `still_in`: how much of the pull the arm
        left to the platform (a deep block's), which it backs at least that much further."""
        pile = np.array([i for i, b in enumerate(scene.blocks) if b.name != block.name], dtype=int)
        others = boxes[pile]
        corners = _held_block_points(scene, block)
        centre_side = 1.0 if block.cx < np.mean([b.cx for b in scene.blocks]) else -1.0
        for distance in (d + still_in for d in CARRY_BACK_M):
            back = base - np.array([0.0, distance, 0.0])
            for side in (centre_side, -centre_side):
                q_drop = q_out.copy()
                q_drop[0] = q_out[0] + side * math.radians(DROP_SWING_DEG)
                if not self.range[0, 0] <= q_drop[0] <= self.range[0, 1]:
                    continue
                swing = [q_out + s * (q_drop - q_out) for s in np.linspace(0, 1, 16)]
                if all(self._carry_clear(q, back, corners, others) for q in swing):
                    return back, q_drop
        return None

    def _carry_clear(
        self, q: np.ndarray, base: np.ndarray, corners: np.ndarray, others: np.ndarray
    ) -> bool:
        if self.clearance(q, base, others) < ARM_CLEARANCE_M:
            return False
        p, r = self.site_pose(self._kin)  # clearance() left the kinematics at q
        points = p + corners @ r.T
        return _distance_to_boxes(points, others) >= CARRY_CLEARANCE_M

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

    def cup_on_face(self, data: mujoco.MjData, scene: Scene, block: Block) -> bool:
        """Is the cup face on the block's front face, within the suction tolerance?"""
        i = self.model.body(block_body(block.name)).id
        local = data.xmat[i].reshape(3, 3).T @ (data.site_xpos[self.site] - data.xpos[i])
        on_plane = abs(local[1] + scene.depth_of(block) / 2) <= SUCTION_TOLERANCE_M
        room_x, room_z = cup_room(block)
        return bool(on_plane and abs(local[0]) <= room_x and abs(local[2]) <= room_z)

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


def _held_block_points(scene: Scene, block: Block) -> np.ndarray:
    """Points on the edges of the block held by the cup, in the cup-face frame (cup z = +y)."""
    # cup frame (CUP_R): x_cup = -z world, y_cup = -x world, z_cup = +y world (into the block)
    xs = np.linspace(-block.h / 2, block.h / 2, 3)
    ys = np.linspace(-block.w / 2, block.w / 2, 5)
    zs = np.linspace(0.0, scene.depth_of(block), 3)
    grid = np.stack(np.meshgrid(xs, ys, zs, indexing="ij"), axis=-1).reshape(-1, 3)
    return grid[
        (np.abs(grid[:, 0]) == xs[-1]) | (np.abs(grid[:, 1]) == ys[-1]) | (grid[:, 2] == zs[-1])
    ]


def _distance_to_boxes(points: np.ndarray, boxes: np.ndarray) -> float:
    gap = np.maximum(boxes[None, :, 0] - points[:, None], 0.0) + np.maximum(
        points[:, None] - boxes[None, :, 1], 0.0
    )
    return float(np.linalg.norm(gap, axis=2).min()) if len(boxes) else np.inf


def _pull_m(scene: Scene, block: Block) -> float:
    """How far the arm pulls a block: until its back is out past the pile's front plane."""
    return block.y + scene.depth_of(block) + PULL_MARGIN_M


def _arm_pull_m(scene: Scene, block: Block) -> float:
    """How much of the pull the arm makes: all of a 2D pile's, at most ARM_PULL_M in depth."""
    pull = _pull_m(scene, block)
    return min(pull, ARM_PULL_M) if scene.in_depth else pull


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
