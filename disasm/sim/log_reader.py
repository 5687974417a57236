"""Reading back a run's MCAP log: channels, message counts, the outcome, the events."""

from __future__ import annotations

import json
import struct
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from mcap.exceptions import McapError
from mcap.reader import make_reader

from ..errors import InputError, Problem
from ..outputs import in_use
from ..provenance import SCHEMA_VERSION


@dataclass(frozen=True)
class Channel:
    topic: str
    schema: str
    encoding: str
    messages: int


@dataclass(frozen=True)
class LogSummary:
    path: Path
    channels: tuple[Channel, ...]
    start_s: float
    end_s: float
    manifest: dict[str, Any]
    outcome: dict[str, Any] | None  # a run's (`simulate`), or an unload episode's
    events: tuple[tuple[float, str], ...]
    # what could not be decoded: one line each, e.g. "/events: protobuf messages (disasm log
    # reads JSON)"; channels and counts are still listed for any MCAP
    unreadable: tuple[str, ...] = ()

    def to_json(self) -> dict[str, Any]:
        """The object `disasm log --json` prints."""
        return {
            "schema_version": SCHEMA_VERSION, "path": str(self.path),
            "channels": [vars(c) for c in self.channels], "start_s": self.start_s,
            "end_s": self.end_s, "outcome": self.outcome, "unreadable": list(self.unreadable),
        }  # fmt: skip

    @property
    def episode(self) -> bool:
        return self.outcome is not None and "stop" in self.outcome

    @property
    def verdict(self) -> str | None:
        """The outcome in words; None for a log with no outcome."""
        o = self.outcome
        if o is None:
            return None
        if self.episode:
            if o.get("clean"):
                return f"{o['stop']}; clean"
            moved = any(s["moved"] or s["seen"] for s in o["steps"])
            return f"{o['stop']}; {'something' if moved else 'nothing'} moved unexpectedly"
        if o.get("interrupted"):
            return "interrupted before its end"
        if o.get("error"):
            return f"stopped: {o['error']}"
        return "collapsed" if o.get("collapsed") else "nothing else moved"


READ_TOPICS = (
    "/disasm/outcome",
    "/disasm/episode",
    "/events",
)  # the topics whose messages the summary decodes


MAGIC = b"\x89MCAP0\r\n"  # an MCAP file starts and ends with it


def _check_whole(path: Path) -> None:
    """Say what is wrong with a file that is no MCAP or was cut off, in words a user can act
    on (the reader's own errors speak of opcodes and record lengths)."""
    size = path.stat().st_size
    with open(path, "rb") as f:
        head = f.read(len(MAGIC))
        f.seek(max(0, size - len(MAGIC)))
        tail = f.read(len(MAGIC))
    whole = head == MAGIC and tail == MAGIC and size >= 2 * len(MAGIC)
    writer = None if whole else in_use(path.parent)
    if writer:
        raise McapError(f"it is still being written by {writer}; read it once that ends")
    if head != MAGIC:
        raise McapError("not an MCAP file (it does not start with MCAP's magic bytes)")
    if not whole:
        raise McapError(
            f"the file is cut off after {size:,} bytes (no footer): its writer was killed or "
            "the disk filled up"
        )


def read_log(path: Path) -> LogSummary:
    """Summarise an MCAP file: channels and counts of any MCAP; the outcome and the events where
    they are JSON-encoded, as disasm writes them."""
    try:
        _check_whole(Path(path))
        with open(path, "rb") as f:
            reader = make_reader(f)
            summary = reader.get_summary()
            if summary is None:
                raise McapError("no summary section (the file was not finished)")
            counts = summary.statistics.channel_message_counts if summary.statistics else {}
            channels = tuple(
                Channel(
                    c.topic,
                    summary.schemas[c.schema_id].name,
                    c.message_encoding,
                    counts.get(cid, 0),
                )
                for cid, c in sorted(summary.channels.items())
            )
            stats = summary.statistics
            manifest = {}
            for record in reader.iter_metadata():
                if record.name == "manifest":
                    manifest = {k: json.loads(v) for k, v in record.metadata.items()}
            readable = [
                c.topic for c in channels if c.topic in READ_TOPICS and c.encoding == "json"
            ]
            unreadable = tuple(
                f"{c.topic}: {c.encoding or 'unnamed'}-encoded messages (disasm log reads JSON)"
                for c in channels if c.topic in READ_TOPICS and c.encoding != "json"
            )  # fmt: skip
            outcome, events = None, []
            for _, channel, message in reader.iter_messages(topics=readable):
                doc = json.loads(message.data)
                if channel.topic in ("/disasm/outcome", "/disasm/episode"):
                    outcome = doc
                else:
                    events.append((message.log_time / 1e9, doc["message"]))
    except (OSError, McapError, ValueError, KeyError, struct.error) as exc:
        raise InputError([Problem(str(path), "", f"cannot read this MCAP file: {exc}")]) from None
    return LogSummary(
        Path(path), channels,
        (stats.message_start_time / 1e9) if stats else 0.0,
        (stats.message_end_time / 1e9) if stats else 0.0,
        manifest, outcome, tuple(events), unreadable,
    )  # fmt: skip
