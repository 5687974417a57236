"""Located YAML: a file read whole within a bound, composed with its lines, and walked by a
`YamlReader` that converts values and collects every problem as `FILE:LINE field: message`.
Scene files (`scene_file`) and camera files (`perception.camera`) are both read through it.
"""

from __future__ import annotations

import math
import re
from pathlib import Path
from typing import Any

import yaml

from ..errors import Problem, SceneError, did_you_mean
from .scene import RANGES

# YAML 1.1 reads `1e-3` (no dot) as text; a number is what the user meant
_NUMBER_TEXT = re.compile(r"[-+]?(\d+(\.\d*)?|\.\d+)([eE][-+]?\d+)?")
_COMPOSER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)  # libyaml when present: 3x faster


def read_text(path: Path, label: str, limit: int, what: str,
              refuse: tuple[bytes, ...] = (), refused: str = "") -> str:  # fmt: skip
    """The file's text, read with a bound whatever its size says (/dev/zero's says 0, and a
    pipe's nothing): at most `limit` bytes of UTF-8, else one SceneError naming `label`. A file
    that starts with one of `refuse` is refused with `refused` (a picture given as a scene)."""
    try:
        with open(path, "rb") as f:
            data = f.read(limit + 1)
    except OSError as exc:
        why = f"cannot read the {what}: {exc.strerror or exc}"
        raise SceneError([Problem(label, "", why)]) from None
    if len(data) > limit:
        why = f"the file has more than {limit:,} bytes; a {what} may have {limit:,}"
        raise SceneError([Problem(label, "", why)])
    if refuse and data.startswith(refuse):
        raise SceneError([Problem(label, "", refused)])
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        why = f"is not a text file (byte {exc.start} is not UTF-8); a {what} is YAML text"
        raise SceneError([Problem(label, "", why)]) from None


class YamlReader:
    """Walks a composed YAML node tree, converting values and collecting problems."""

    def __init__(self, source: str):
        self.source = source
        self.problems: list[Problem] = []
        self._constructor = yaml.SafeLoader("")

    def add(self, node: yaml.Node | None, path: str, message: str, line: int = 0) -> None:
        line = line or (node.start_mark.line + 1 if node is not None else 1)
        self.problems.append(Problem(f"{self.source}:{line}", path, message))

    def scalar(self, node: yaml.Node) -> Any:
        """The node's value, or UNREADABLE when YAML cannot construct it (a tag such as
        `!!float abc`, `!foo`, `!!timestamp 2001-99-99`, `!!python/name:`, a merge key)."""
        try:
            return self._constructor.construct_object(node, deep=True)
        except Exception:  # the constructor raises many types, per tag
            return UNREADABLE

    def mapping(
        self, node: yaml.Node, path: str, keys: dict[str, bool], what: str
    ) -> dict[str, yaml.Node] | None:
        if not isinstance(node, yaml.MappingNode):
            self.add(node, path, f"expected a mapping ({what}), got {describe(node)}")
            return None
        out: dict[str, yaml.Node] = {}
        for key_node, value_node in node.value:
            key = self.scalar(key_node) if isinstance(key_node, yaml.ScalarNode) else None
            sub = f"{path}.{key}" if path else str(key)
            if not isinstance(key, str):
                self.add(key_node, path, f"keys must be names, got {describe(key_node)}")
            elif key in out:
                self.add(key_node, sub, "given twice; keep one")
            elif key not in keys:
                hint = did_you_mean(key, keys)
                allowed = ", ".join(keys)
                self.add(key_node, sub, f"unknown key{hint}; {what} keys are: {allowed}")
            else:
                out[key] = value_node
        for key, required in keys.items():
            if required and key not in out:
                sub = f"{path}.{key}" if path else key
                self.add(node, sub, f"missing; {what} needs '{key}'")
        return out

    def number(
        self, node: yaml.Node, path: str, limits: str | tuple[float, float, str]
    ) -> float | None:
        """A finite number within RANGES[limits] (or the (low, high, unit) given); the message
        gives the range."""
        low, high, unit = RANGES[limits] if isinstance(limits, str) else limits
        value = self.scalar(node) if isinstance(node, yaml.ScalarNode) else None
        if isinstance(value, str) and _NUMBER_TEXT.fullmatch(value.strip()):
            value = float(value)
        expected = f"a number from {low:g} to {high:g} ({unit})"
        if isinstance(value, bool) or not isinstance(value, int | float):
            self.add(node, path, f"expected {expected}, got {describe(node)}")
            return None
        try:
            value = float(value)  # an integer of 310 digits does not fit
        except OverflowError:
            value = math.inf
        if not (low <= value <= high):  # NaN fails this too
            self.add(node, path, f"expected {expected}, got {_shorten(node.value)}")
            return None
        return value

    def pair(self, node: yaml.Node, path: str, limits: str | tuple[float, float, str]
             ) -> tuple[float, float] | None:  # fmt: skip
        """[low, high]: two numbers, each as `number` checks it (their order is the scene's
        check: it names both ends)."""
        if not isinstance(node, yaml.SequenceNode) or len(node.value) != 2:
            what = f"a list of {len(node.value)}" if isinstance(node, yaml.SequenceNode) else (
                describe(node))  # fmt: skip
            self.add(node, path, f"expected [low, high], two numbers, got {what}")
            return None
        lo, hi = (self.number(n, f"{path}[{i}]", limits) for i, n in enumerate(node.value))
        return None if lo is None or hi is None else (lo, hi)

    def integer(
        self, node: yaml.Node, path: str, minimum: int, maximum: int, unit: str
    ) -> int | None:
        value = self.scalar(node) if isinstance(node, yaml.ScalarNode) else None
        if isinstance(value, bool) or not isinstance(value, int) or not minimum <= value <= maximum:
            expected = f"a whole number from {minimum} to {maximum} ({unit})"
            self.add(node, path, f"expected {expected}, got {describe(node)}")
            return None
        return value

    def text(
        self, node: yaml.Node, path: str, pattern: re.Pattern[str] | None, what: str
    ) -> str | None:
        value = self.scalar(node) if isinstance(node, yaml.ScalarNode) else None
        if not isinstance(value, str) or (pattern is not None and not pattern.match(value)):
            self.add(node, path, f"expected {what}, got {describe(node)}")
            return None
        return value


UNREADABLE = object()  # a scalar YAML could not construct


def compose_yaml(text: str, source: str, needs: str) -> yaml.Node:
    """The YAML node tree of `text` (lines kept for messages), or a SceneError naming the line;
    `needs` says what an empty file lacks."""
    try:
        root = yaml.compose(text, Loader=_COMPOSER)
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        line = mark.line + 1 if mark is not None else 1
        why = f"YAML syntax error: {exc.problem or exc}; fix the YAML"
        raise SceneError([Problem(f"{source}:{line}", "", why)]) from None
    except yaml.YAMLError as exc:
        raise SceneError([Problem(source, "", f"YAML error: {exc}")]) from None
    if root is None:
        raise SceneError([Problem(f"{source}:1", "", f"the file is empty; {needs}")])
    return root


def _shorten(text: str, limit: int = 40) -> str:
    return text if len(text) <= limit else f"{text[:limit]}… ({len(text)} characters)"


def describe(node: yaml.Node) -> str:
    if isinstance(node, yaml.MappingNode):
        return "a mapping"
    if isinstance(node, yaml.SequenceNode):
        return "a list"
    if node.tag.endswith(":null"):
        return "nothing"
    shown = _shorten(node.value)
    # a local tag (`!foo 0`) is named: the value alone would look fine
    return f"{shown!r} tagged {node.tag}" if node.tag.startswith("!") else repr(shown)
