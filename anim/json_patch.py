"""Write edited JSON back into its original text, changing only the spans of edited values.

A small span-recording JSON reader finds where each value sits in the text; a changed value's
span is replaced by the new value serialised in the style of the original (inline where the
original was on one line, else indented like the file). Untouched values keep their bytes.
"""

from __future__ import annotations

import json
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

__all__ = ["JsonStyle", "patch_json"]

_WS = re.compile(r"[ \t\n\r]*")
_NUMBER = re.compile(r"-?(?:0|[1-9]\d*)(?:\.\d+)?(?:[eE][+-]?\d+)?")


@dataclass
class _Node:
    """A value's span [start, end) in the text and, for containers, its children's nodes."""

    start: int
    end: int
    items: dict[str, _Node] | list[_Node] = field(default_factory=list)


class _Reader:
    """Recursive-descent JSON reader that records spans (the text is known to be valid JSON)."""

    def __init__(self, text: str) -> None:
        self.text = text

    def skip(self, i: int) -> int:
        m = _WS.match(self.text, i)
        return m.end() if m else i

    def value(self, i: int) -> _Node:
        i = self.skip(i)
        c = self.text[i]
        if c == "{":
            return self._object(i)
        if c == "[":
            return self._array(i)
        if c == '"':
            return _Node(i, self._string_end(i))
        m = _NUMBER.match(self.text, i)
        if m and m.end() > i:
            return _Node(i, m.end())
        for word in ("true", "false", "null"):
            if self.text.startswith(word, i):
                return _Node(i, i + len(word))
        raise ValueError(f"unexpected {c!r} at offset {i}")

    def _string_end(self, i: int) -> int:
        j = i + 1
        while self.text[j] != '"':
            j += 2 if self.text[j] == "\\" else 1
        return j + 1

    def _object(self, i: int) -> _Node:
        items: dict[str, _Node] = {}
        j = self.skip(i + 1)
        while self.text[j] != "}":
            end = self._string_end(j)
            name = json.loads(self.text[j:end])
            j = self.skip(end) + 1  # the colon
            node = self.value(j)
            items[name] = node
            j = self.skip(node.end)
            if self.text[j] == ",":
                j = self.skip(j + 1)
        return _Node(i, j + 1, items)

    def _array(self, i: int) -> _Node:
        items: list[_Node] = []
        j = self.skip(i + 1)
        while self.text[j] != "]":
            node = self.value(j)
            items.append(node)
            j = self.skip(node.end)
            if self.text[j] == ",":
                j = self.skip(j + 1)
        return _Node(i, j + 1, items)


@dataclass(frozen=True)
class JsonStyle:
    """How the file was written: indent unit for multi-line values and the item separators."""

    indent: int | str | None
    separators: tuple[str, str]

    @classmethod
    def detect(cls, text: str) -> JsonStyle:
        m = re.search(r"\n([ \t]+)\S", text)
        indent: int | str | None = None
        if m:
            unit = m.group(1)
            indent = len(unit) if set(unit) == {" "} else unit
        compact = ", " not in text and ": " not in text
        return cls(indent, (",", ":") if compact else (", ", ": "))


def _line_indent(text: str, pos: int) -> str:
    start = text.rfind("\n", 0, pos) + 1
    m = _WS.match(text, start)
    line = text[start:m.end() if m else start]
    return line.replace("\n", "").replace("\r", "")


def _dump(value: Any, text: str, node: _Node, style: JsonStyle) -> str:
    """`value` serialised in the style of the span it replaces (inline or indented)."""
    multiline = "\n" in text[node.start:node.end] and style.indent is not None
    if not multiline:
        return json.dumps(value, ensure_ascii=False, separators=style.separators)
    out = json.dumps(value, ensure_ascii=False, indent=style.indent,
                     separators=(style.separators[0].rstrip(), style.separators[1]))
    return out.replace("\n", "\n" + _line_indent(text, node.start))


def _edits(text: str, node: _Node, old: Any, new: Any, style: JsonStyle,
           out: list[tuple[int, int, str]]) -> None:
    """Collect (start, end, replacement) for every changed value under `node`."""
    if old == new and type(old) is type(new):
        return
    items = node.items
    if (isinstance(old, Mapping) and isinstance(new, Mapping) and isinstance(items, dict)
            and list(old) == list(new)):
        for k in new:
            _edits(text, items[k], old[k], new[k], style, out)
        return
    if (isinstance(old, Sequence) and isinstance(new, Sequence) and isinstance(items, list)
            and not isinstance(old, str) and not isinstance(new, str)
            and len(old) == len(new) and any(isinstance(v, Mapping | list) for v in old)):
        for child, a, b in zip(items, old, new, strict=True):
            _edits(text, child, a, b, style, out)
        return
    out.append((node.start, node.end, _dump(new, text, node, style)))


def patch_json(text: str, old: Any, new: Any) -> str:
    """`text` (which parses to `old`) rewritten to parse to `new`, touching only edited spans."""
    root = _Reader(text).value(0)
    style = JsonStyle.detect(text)
    edits: list[tuple[int, int, str]] = []
    _edits(text, root, old, new, style, edits)
    for start, end, repl in sorted(edits, reverse=True):
        text = text[:start] + repl + text[end:]
    return text
