"""Reading back a run's MCAP log: channels, message counts, the outcome, the events."""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from mcap.exceptions import McapError
from mcap.reader import make_reader

from .errors import InputError, Problem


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
    outcome: dict[str, Any] | None
    events: tuple[tuple[float, str], ...]


def read_log(path: Path) -> LogSummary:
    """Summarise an MCAP file written by disasm (or any MCAP with JSON messages)."""
    try:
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
            outcome, events = None, []
            for _, channel, message in reader.iter_messages(topics=["/disasm/outcome", "/events"]):
                doc = json.loads(message.data)
                if channel.topic == "/disasm/outcome":
                    outcome = doc
                else:
                    events.append((message.log_time / 1e9, doc["message"]))
    except (OSError, McapError, ValueError, KeyError) as exc:
        raise InputError([Problem(str(path), "", f"cannot read this MCAP file: {exc}")]) from None
    return LogSummary(
        Path(path), channels,
        (stats.message_start_time / 1e9) if stats else 0.0,
        (stats.message_end_time / 1e9) if stats else 0.0,
        manifest, outcome, tuple(events),
    )  # fmt: skip
