"""Writing a run to MCAP with Foxglove's well-known schemas (JSON encoding), viewable in Foxglove.

Topics: `/scene` (foxglove.SceneUpdate: blocks as cubes, arm links as cylinders, all frame-locked),
`/tf` (foxglove.FrameTransforms, every body per tick), `/camera/front` (foxglove.CompressedImage,
JPEG), `/events` (foxglove.Log), `/disasm/outcome` (the run's result). An unload episode's log
adds `/camera/decision` (the frame each decision used), `/camera/decision/segments`
(foxglove.ImageAnnotations: what was perceived on it), `/disasm/step` and `/disasm/episode`.
The schema records are Foxglove's official JSON schemas (vendored in sim/foxglove/). The
header's library field and a metadata record `manifest` name the versions that made the log;
the manifest also holds seed, command and parameters. Sim time is the log time, so playback is
deterministic. Reading is in log_reader.py.
"""

from __future__ import annotations

import base64
import contextlib
import json
from collections.abc import Sequence
from importlib import resources
from pathlib import Path
from typing import Any

from mcap.writer import CompressionType, Writer

from ..outputs import created
from ..provenance import version_text

TOPICS = {
    "/scene": "foxglove.SceneUpdate",
    "/tf": "foxglove.FrameTransforms",
    "/camera/front": "foxglove.CompressedImage",
    "/events": "foxglove.Log",
    "/disasm/outcome": "disasm.Outcome",
}
# an unload episode's log has these too (`disasm unload`): the frame each decision used, the
# segments perceived on it, each step, and the episode's result
EPISODE_TOPICS = {
    "/camera/decision": "foxglove.CompressedImage",
    "/camera/decision/segments": "foxglove.ImageAnnotations",
    "/disasm/step": "disasm.Step",
    "/disasm/episode": "disasm.Episode",
}
LEVELS = {"debug": 1, "info": 2, "warning": 3, "error": 4, "fatal": 5}

FOXGLOVE_SCHEMAS = "sim/foxglove"  # Foxglove's official JSON schemas, vendored (SOURCE.md there)

# disasm's own channel: the run's outcome.json, so that a log alone tells what happened
_OUTCOME = {
    "type": "object", "title": "disasm.Outcome",
    "description": "A run's result, as in its outcome.json",
    "required": ["schema_version", "scene", "mode", "steps", "moved", "collapsed", "interrupted",
                 "completed"],
    "properties": {
        "schema_version": {"type": "integer"}, "scene": {"type": "string"},
        "mode": {"enum": ["arm", "vanish"]}, "steps": {"type": "array"},
        "moved": {"type": "array", "items": {"type": "string"}},
        "collapsed": {"type": "boolean"}, "interrupted": {"type": "boolean"},
        "completed": {"type": "boolean"},
    },
}  # fmt: skip


_STEP = {
    "type": "object", "title": "disasm.Step",
    "description": "One pull of an unload episode, as in episode.json's steps",
    "required": ["block", "predicted", "moved", "seen", "replanned"],
    "properties": {
        "block": {"type": "string"}, "predicted": {"type": "array", "items": {"type": "string"}},
        "moved": {"type": "array", "items": {"type": "string"}},
        "seen": {"type": "array", "items": {"type": "string"}}, "replanned": {"type": "boolean"},
    },
}  # fmt: skip
_EPISODE = {
    "type": "object", "title": "disasm.Episode",
    "description": "An unload episode's result, as in its episode.json",
    "required": ["schema_version", "scene", "target", "analyzer", "steps", "pulled",
                 "remaining", "stop"],
    "properties": {
        "schema_version": {"type": "integer"}, "scene": {"type": "string"},
        "target": {"type": ["string", "null"]}, "analyzer": {"type": "string"},
        "steps": {"type": "array"}, "pulled": {"type": "array", "items": {"type": "string"}},
        "remaining": {"type": "array", "items": {"type": "string"}},
        "stop": {"enum": ["done", "no safe block", "max pulls", "target gone", "pull failed"]},
    },
}  # fmt: skip


def _foxglove_schema(name: str) -> dict[str, Any]:
    path = resources.files("disasm").joinpath(FOXGLOVE_SCHEMAS, f"{name}.json")
    return json.loads(path.read_text(encoding="utf-8"))


SCHEMAS: dict[str, dict[str, Any]] = {
    **{name: _foxglove_schema(name) for name in {*TOPICS.values(), *EPISODE_TOPICS.values()}
       if name.startswith("foxglove.")},
    "disasm.Outcome": _OUTCOME, "disasm.Step": _STEP, "disasm.Episode": _EPISODE,
}  # fmt: skip


def stamp(seconds: float) -> dict[str, int]:
    ns = round(seconds * 1e9)
    return {"sec": ns // 1_000_000_000, "nsec": ns % 1_000_000_000}


class McapLog:
    """An open MCAP file for one run; `close()` (or the context manager) finishes it."""

    def __init__(self, path: Path, manifest: dict[str, Any], episode: bool = False):
        self.path = Path(path)
        self._created = created(self.path)
        self._file = self._created.__enter__()
        self._writer = Writer(self._file, compression=CompressionType.ZSTD)
        self._writer.start(profile="", library=version_text())
        self._channels: dict[str, int] = {}
        topics = {**TOPICS, **EPISODE_TOPICS} if episode else TOPICS
        schema_ids: dict[str, int] = {}
        for topic, schema in topics.items():
            if schema not in schema_ids:
                schema_ids[schema] = self._writer.register_schema(
                    name=schema, encoding="jsonschema", data=json.dumps(SCHEMAS[schema]).encode()
                )
            self._channels[topic] = self._writer.register_channel(topic, "json", schema_ids[schema])
        self._writer.add_metadata("manifest", {k: json.dumps(v) for k, v in manifest.items()})
        self.counts = dict.fromkeys(topics, 0)
        self.closed = False
        # every message written, in order, when kept (a checkpoint's log so far; see replay)
        self.tape: list[tuple[str, float, dict[str, Any] | bytes]] | None = None

    def replay(self, tape: Sequence[tuple[str, float, dict[str, Any] | bytes]]) -> None:
        """Write another log's messages (a run that goes on from a checkpoint gets the log of
        its beginning, sequence numbers and all)."""
        for topic, time_s, message in tape:
            self.write(topic, time_s, message)

    def write(self, topic: str, time_s: float, message: dict[str, Any] | bytes) -> None:
        """One message: a dict, or its compact JSON already encoded."""
        if self.tape is not None:
            self.tape.append((topic, time_s, message))
        ns = round(time_s * 1e9)
        data = (
            message
            if isinstance(message, bytes)
            else json.dumps(message, separators=(",", ":")).encode()
        )
        self._writer.add_message(
            self._channels[topic], log_time=ns, publish_time=ns, sequence=self.counts[topic],
            data=data,
        )  # fmt: skip
        self.counts[topic] += 1

    def event(self, time_s: float, message: str, level: str = "info") -> None:
        self.write("/events", time_s, {
            "timestamp": stamp(time_s), "level": LEVELS[level], "message": message,
            "name": "disasm", "file": "", "line": 0,
        })  # fmt: skip

    def image(self, time_s: float, jpeg: bytes, topic: str = "/camera/front") -> None:
        self.write(topic, time_s, {
            "timestamp": stamp(time_s), "frame_id": "camera/front",
            "data": base64.b64encode(jpeg).decode(), "format": "jpeg",
        })  # fmt: skip

    def close(self) -> None:
        if not self.closed:
            self._writer.finish()
            self.closed = True
            self._created.__exit__(None, None, None)

    def abandon(self) -> None:
        """Close the file without finishing it (it could not be written): it stays cut off,
        which `disasm log` reports, rather than passing for a whole log."""
        if not self.closed:
            self.closed = True
            with contextlib.suppress(OSError):
                self._created.__exit__(None, None, None)

    def __enter__(self) -> McapLog:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
