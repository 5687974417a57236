"""What of a running world goes into the MCAP log, and how often.

Transforms of every block and arm body at TF_HZ, a front-camera frame at IMAGE_HZ, and every
event as it happens. Blocks and arm links are sent once as frame-locked primitives, so the
transforms alone animate them in Foxglove.
"""

from __future__ import annotations

import json
import os
from typing import Any

import mujoco
import numpy as np

from ..errors import EnvironmentProblem
from .log import McapLog, stamp
from .mjcf import BLOCK_PREFIX, FRONT_CAMERA, VISUAL_PREFIX
from .world import World

TF_HZ = 25.0
IMAGE_HZ = 5.0
IMAGE_SIZE_PX = (640, 480)  # the log's frames; perception renders its own, larger ones
JPEG_QUALITY = 85


def open_renderer(model: mujoco.MjModel, width: int, height: int) -> mujoco.Renderer:
    """An offscreen renderer, or a clear error naming MUJOCO_GL when no GL context can be made."""
    try:
        return mujoco.Renderer(model, height, width)
    except Exception as exc:  # MuJoCo raises several types, depending on the backend
        backend = os.environ.get("MUJOCO_GL", "(unset)")
        raise EnvironmentProblem(
            f"cannot render offscreen with MUJOCO_GL={backend}: {exc}. On a machine without a "
            "screen use MUJOCO_GL=egl (Mesa's EGL works on the CPU), or run without images "
            "(--no-images)"
        ) from None


def _xyzw(wxyz: np.ndarray) -> dict[str, float]:
    return {"x": float(wxyz[1]), "y": float(wxyz[2]), "z": float(wxyz[3]), "w": float(wxyz[0])}


def _xyz(v: np.ndarray) -> dict[str, float]:
    return {"x": float(v[0]), "y": float(v[1]), "z": float(v[2])}


def _primitive(
    kind: mujoco.mjtGeom, size: np.ndarray, pos: np.ndarray, quat: np.ndarray, rgba: np.ndarray
) -> tuple[str, dict[str, Any]] | None:
    """A geom as a Foxglove primitive ("cubes" or "cylinders"), or None for other shapes."""
    pose = {"position": _xyz(pos), "orientation": _xyzw(quat)}
    color = {"r": float(rgba[0]), "g": float(rgba[1]), "b": float(rgba[2]), "a": float(rgba[3])}
    if kind == mujoco.mjtGeom.mjGEOM_BOX:
        return "cubes", {"pose": pose, "size": _xyz(2 * size), "color": color}
    if kind in (mujoco.mjtGeom.mjGEOM_CAPSULE, mujoco.mjtGeom.mjGEOM_CYLINDER):
        # a capsule is drawn as the cylinder that holds it, caps included
        caps = 2 * size[0] if kind == mujoco.mjtGeom.mjGEOM_CAPSULE else 0.0
        cylinder = {
            "pose": pose, "size": _xyz(np.array([2 * size[0], 2 * size[0], 2 * size[1] + caps])),
            "bottom_scale": 1.0, "top_scale": 1.0, "color": color,
        }  # fmt: skip
        return "cylinders", cylinder
    return None


def tf_json(t: float, names: list[str], pos: list[list[float]], quat: list[list[float]]) -> bytes:
    """The /tf message, byte for byte what `json.dumps` makes of its dict (floats by repr, keys
    in the same order), written out directly: json.dumps of it was a tenth of a vanish run."""
    s = stamp(t)
    ts = f'{{"sec":{s["sec"]},"nsec":{s["nsec"]}}}'
    items = [
        f'{{"timestamp":{ts},"parent_frame_id":"world","child_frame_id":{json.dumps(n)},'
        f'"translation":{{"x":{p[0]!r},"y":{p[1]!r},"z":{p[2]!r}}},'
        f'"rotation":{{"x":{q[1]!r},"y":{q[2]!r},"z":{q[3]!r},"w":{q[0]!r}}}}}'
        for n, p, q in zip(names, pos, quat, strict=True)
    ]
    return ('{"transforms":[' + ",".join(items) + "]}").encode()


RecorderState = tuple[int, int, frozenset[str]]  # steps seen, events logged, removals logged


class Recorder:
    """Hooked into World.on_step; writes the log as the world runs."""

    def __init__(
        self, world: World, log: McapLog, images: bool = True, resume: RecorderState | None = None
    ):
        """A recorder for `world` from now on; with `resume`, the one of a run this one goes on
        from (its log already holds the beginning: nothing is sent again)."""
        self.world, self.log = world, log
        m = world.model
        self.bodies = [
            b for b in range(1, m.nbody) if m.body(b).name.startswith((BLOCK_PREFIX, "arm/"))
        ]
        # looked up once, not 25 times a second
        self.body_names = [m.body(b).name for b in self.bodies]
        dt = m.opt.timestep
        self.tf_every = max(1, round(1.0 / (TF_HZ * dt)))
        self.image_every = max(1, round(1.0 / (IMAGE_HZ * dt)))
        self.steps = 0
        self.events_seen = 0
        self.renderer = open_renderer(m, *IMAGE_SIZE_PX) if images else None
        if self.renderer is not None:
            # rendered on the CPU, shadows make a frame 6x dearer (10 -> 60 ms at 640x480);
            # the log's frames are for watching, perception renders its own with shadows
            self.renderer.scene.flags[mujoco.mjtRndFlag.mjRND_SHADOW] = False
        self.removed: set[str] = set()
        if resume is not None:
            self.steps, self.events_seen, removed = resume
            self.removed = set(removed)
            return
        self._send_scene()
        self.record()

    def state(self) -> RecorderState:
        return self.steps, self.events_seen, frozenset(self.removed)

    def __call__(self, world: World) -> None:
        self.steps += 1
        if self.steps % self.tf_every == 0:
            self._transforms()
        if self.renderer is not None and self.steps % self.image_every == 0:
            self._image()
        self._events()

    def record(self) -> None:
        """Write the present state at once (start, end, after a removal)."""
        self._transforms()
        if self.renderer is not None:
            self._image()
        self._events()

    def close(self) -> None:
        self._events()
        if self.renderer is not None:
            self.renderer.close()
            self.renderer = None

    # ------------------------------------------------------------------------- messages

    def _send_scene(self) -> None:
        m, t = self.world.model, self.world.time
        entities = []
        for b in self.bodies:
            prims: dict[str, list[dict[str, Any]]] = {"cubes": [], "cylinders": []}
            for g in range(m.body_geomadr[b], m.body_geomadr[b] + m.body_geomnum[b]):
                if m.geom(g).name.startswith(VISUAL_PREFIX):
                    continue  # Foxglove shows the true box, not the camera's inset one
                # by value: under MuJoCo 4 a NumPy integer is never `in` a tuple of enums
                kind = mujoco.mjtGeom(int(m.geom_type[g]))
                prim = _primitive(kind, m.geom_size[g], m.geom_pos[g], m.geom_quat[g],
                                  m.geom_rgba[g])  # fmt: skip
                if prim is not None:
                    prims[prim[0]].append(prim[1])
            name = m.body(b).name
            entities.append({
                "timestamp": stamp(t), "frame_id": name, "id": name, "lifetime": stamp(0.0),
                "frame_locked": True, "metadata": [{"key": "body", "value": name}],
                "arrows": [], "spheres": [], "lines": [], "triangles": [], "texts": [],
                "models": [],
                **prims,
            })  # fmt: skip
        self.log.write("/scene", t, {"deletions": [], "entities": entities})

    def _transforms(self) -> None:
        d, t = self.world.data, self.world.time
        pos, quat = d.xpos[self.bodies], d.xquat[self.bodies]
        if np.isfinite(pos).all() and np.isfinite(quat).all():
            self.log.write("/tf", t, tf_json(t, self.body_names, pos.tolist(), quat.tolist()))
        else:  # json's own spelling of NaN
            self.log.write("/tf", t, {"transforms": [
                {"timestamp": stamp(t), "parent_frame_id": "world", "child_frame_id": name,
                 "translation": _xyz(p), "rotation": _xyzw(q)}
                for name, p, q in zip(self.body_names, pos, quat, strict=True)
            ]})  # fmt: skip
        gone = set(self.world.removed) - self.removed
        if gone:
            self.removed |= gone
            self.log.write("/scene", t, {"entities": [], "deletions": [
                {"timestamp": stamp(t), "type": 0, "id": BLOCK_PREFIX + n} for n in sorted(gone)
            ]})  # fmt: skip

    def _image(self) -> None:
        import cv2

        assert self.renderer is not None  # images were asked for
        self.renderer.update_scene(self.world.data, camera=FRONT_CAMERA)
        rgb = self.renderer.render()
        ok, jpeg = cv2.imencode(".jpg", rgb[:, :, ::-1], [cv2.IMWRITE_JPEG_QUALITY, JPEG_QUALITY])
        if ok:
            self.log.image(self.world.time, jpeg.tobytes())

    def _events(self) -> None:
        events = self.world.events
        if len(events) == self.events_seen:  # the common case, every step: nothing new
            return
        for e in events[self.events_seen :]:
            self.log.event(e.time, e.message, e.level)
        self.events_seen = len(events)
