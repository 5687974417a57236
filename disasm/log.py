"""Writing a run to MCAP with Foxglove's well-known schemas (JSON encoding), viewable in Foxglove.

Topics: `/scene` (foxglove.SceneUpdate: blocks as cubes, arm links as cylinders, all frame-locked),
`/tf` (foxglove.FrameTransforms, every body per tick), `/camera/front` (foxglove.CompressedImage,
JPEG), `/events` (foxglove.Log), `/disasm/outcome` (the run's result). A metadata record
`manifest` holds versions, seed, command and parameters. Sim time is the log time, so playback
is deterministic. Reading is in log_reader.py.
"""

from __future__ import annotations

import base64
import json
from pathlib import Path
from typing import Any

from mcap.writer import CompressionType, Writer

TOPICS = {
    "/scene": "foxglove.SceneUpdate",
    "/tf": "foxglove.FrameTransforms",
    "/camera/front": "foxglove.CompressedImage",
    "/events": "foxglove.Log",
    "/disasm/outcome": "disasm.Outcome",
}
LEVELS = {"debug": 1, "info": 2, "warning": 3, "error": 4, "fatal": 5}

_TIME = {
    "type": "object", "title": "time",
    "properties": {"sec": {"type": "integer", "minimum": 0},
                   "nsec": {"type": "integer", "minimum": 0, "maximum": 999999999}},
}  # fmt: skip
_VEC3 = {"type": "object", "properties": {k: {"type": "number"} for k in "xyz"}}
_QUAT = {"type": "object", "properties": {k: {"type": "number"} for k in "xyzw"}}
_COLOR = {"type": "object", "properties": {k: {"type": "number"} for k in "rgba"}}
_POSE = {"type": "object", "properties": {"position": _VEC3, "orientation": _QUAT}}
_PRIMITIVE = {
    "cube": {"pose": _POSE, "size": _VEC3, "color": _COLOR},
    "cylinder": {"pose": _POSE, "size": _VEC3, "bottom_scale": {"type": "number"},
                 "top_scale": {"type": "number"}, "color": _COLOR},
}  # fmt: skip


def _obj(title: str, props: dict[str, Any]) -> dict[str, Any]:
    return {"type": "object", "title": title, "properties": props}


def _array(item: dict[str, Any]) -> dict[str, Any]:
    return {"type": "array", "items": item}


_TRANSFORM = _obj("foxglove.FrameTransform", {
    "timestamp": _TIME, "parent_frame_id": {"type": "string"}, "child_frame_id": {"type": "string"},
    "translation": _VEC3, "rotation": _QUAT,
})  # fmt: skip
_ENTITY = _obj("foxglove.SceneEntity", {
    "timestamp": _TIME, "frame_id": {"type": "string"}, "id": {"type": "string"},
    "lifetime": _TIME, "frame_locked": {"type": "boolean"},
    "metadata": _array(_obj("foxglove.KeyValuePair",
                            {"key": {"type": "string"}, "value": {"type": "string"}})),
    "arrows": _array({"type": "object"}),
    "cubes": _array(_obj("foxglove.CubePrimitive", _PRIMITIVE["cube"])),
    "spheres": _array({"type": "object"}),
    "cylinders": _array(_obj("foxglove.CylinderPrimitive", _PRIMITIVE["cylinder"])),
    "lines": _array({"type": "object"}), "triangles": _array({"type": "object"}),
    "texts": _array({"type": "object"}), "models": _array({"type": "object"}),
})  # fmt: skip
SCHEMAS: dict[str, dict[str, Any]] = {
    "foxglove.SceneUpdate": _obj("foxglove.SceneUpdate", {
        "deletions": _array(_obj("foxglove.SceneEntityDeletion", {
            "timestamp": _TIME, "type": {"type": "integer"}, "id": {"type": "string"}})),
        "entities": _array(_ENTITY),
    }),
    "foxglove.FrameTransforms": _obj("foxglove.FrameTransforms",
                                     {"transforms": _array(_TRANSFORM)}),
    "foxglove.CompressedImage": _obj("foxglove.CompressedImage", {
        "timestamp": _TIME, "frame_id": {"type": "string"},
        "data": {"type": "string", "contentEncoding": "base64"}, "format": {"type": "string"},
    }),
    "foxglove.Log": _obj("foxglove.Log", {
        "timestamp": _TIME, "level": {"type": "integer"}, "message": {"type": "string"},
        "name": {"type": "string"}, "file": {"type": "string"}, "line": {"type": "integer"},
    }),
    "disasm.Outcome": _obj("disasm.Outcome", {
        "scene": {"type": "string"}, "mode": {"type": "string"}, "collapsed": {"type": "boolean"},
        "interrupted": {"type": "boolean"}, "steps": {"type": "array"}, "moved": {"type": "array"},
    }),
}  # fmt: skip


def stamp(seconds: float) -> dict[str, int]:
    ns = round(seconds * 1e9)
    return {"sec": ns // 1_000_000_000, "nsec": ns % 1_000_000_000}


class McapLog:
    """An open MCAP file for one run; `close()` (or the context manager) finishes it."""

    def __init__(self, path: Path, manifest: dict[str, Any]):
        self.path = Path(path)
        self._file = open(self.path, "wb")  # noqa: SIM115 - closed in close()
        self._writer = Writer(self._file, compression=CompressionType.ZSTD)
        self._writer.start(profile="", library="disasm")
        self._channels: dict[str, int] = {}
        for topic, schema in TOPICS.items():
            sid = self._writer.register_schema(
                name=schema, encoding="jsonschema", data=json.dumps(SCHEMAS[schema]).encode()
            )
            self._channels[topic] = self._writer.register_channel(topic, "json", sid)
        self._writer.add_metadata("manifest", {k: json.dumps(v) for k, v in manifest.items()})
        self.counts = dict.fromkeys(TOPICS, 0)
        self.closed = False

    def write(self, topic: str, time_s: float, message: dict[str, Any]) -> None:
        ns = round(time_s * 1e9)
        self._writer.add_message(
            self._channels[topic], log_time=ns, publish_time=ns, sequence=self.counts[topic],
            data=json.dumps(message, separators=(",", ":")).encode(),
        )  # fmt: skip
        self.counts[topic] += 1

    def event(self, time_s: float, message: str, level: str = "info") -> None:
        self.write("/events", time_s, {
            "timestamp": stamp(time_s), "level": LEVELS[level], "message": message,
            "name": "disasm", "file": "", "line": 0,
        })  # fmt: skip

    def image(self, time_s: float, jpeg: bytes) -> None:
        self.write("/camera/front", time_s, {
            "timestamp": stamp(time_s), "frame_id": "camera/front",
            "data": base64.b64encode(jpeg).decode(), "format": "jpeg",
        })  # fmt: skip

    def close(self) -> None:
        if not self.closed:
            self._writer.finish()
            self._file.close()
            self.closed = True

    def __enter__(self) -> McapLog:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
