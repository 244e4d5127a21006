"""Write edited TOML back into its original document, changing only what was edited.

The original text is parsed with tomlkit (which keeps comments, order and formatting), the
difference between the data it was loaded as and the edited data is applied to that document
item by item, and the document is dumped again. Lists of tables (keys, objects) are aligned by
their identity (a key's `t`, an object's `name`) so an inserted or deleted key does not shift
the comments of its neighbours onto other keys; an entry whose identity changed too (a key
moved and retimed) keeps its place, and its comments, when as many entries stand there
before and after. A field the edit removes goes with its line, trailing comment included (it
described the removed value).
"""

from __future__ import annotations

import difflib
import json
from collections.abc import Mapping, Sequence
from typing import Any

import tomlkit
from tomlkit.items import AoT, Array, InlineTable, Table

__all__ = ["patch_toml"]

IDENTITY_FIELDS = ("t", "name")


def _is_table_list(v: Any) -> bool:
    return (isinstance(v, Sequence) and not isinstance(v, str) and bool(v)
            and all(isinstance(x, Mapping) for x in v))


def _identity(items: Sequence[Any]) -> Any:
    """A function giving each table its identity for alignment (see IDENTITY_FIELDS)."""
    for f in IDENTITY_FIELDS:
        if all(isinstance(x, Mapping) and f in x for x in items):
            return lambda x, f=f: json.dumps(x[f])
    return lambda x: json.dumps(x, sort_keys=True, default=str)


def _value(v: Any) -> Any:
    """A new value for a document: tables inside a key are written inline ({ … })."""
    if isinstance(v, Mapping):
        t = tomlkit.inline_table()
        t.update({k: _value(x) for k, x in v.items()})
        return t
    return v


def _new_table(node: Any, value: Mapping[str, Any]) -> Any:
    """A table for `value` of the kind the list `node` holds (array-of-tables or inline)."""
    if isinstance(node, AoT):
        t = tomlkit.table()
        for k, v in value.items():
            t[k] = _value(v)
        t.add(tomlkit.nl())
        return t
    return _value(value)


def _similar(a: Mapping[str, Any], b: Mapping[str, Any]) -> bool:
    """Two tables are the same entry edited when at least half their fields are unchanged."""
    same = sum(1 for k in a if k in b and a[k] == b[k])
    return 2 * same >= max(len(a), len(b))


def _align_block(i1: int, i2: int, j1: int, j2: int, old: Sequence[Any], new: Sequence[Any]
                 ) -> list[tuple[str, int, int]]:
    """Actions for a changed run: pair an entry with its edited self (similar, or where as
    many entries are left on both sides: edited in place, e.g. a key moved and retimed),
    else delete/insert."""
    out: list[tuple[str, int, int]] = []
    a, b = i1, j1
    while a < i2 or b < j2:
        if a < i2 and b < j2 and (_similar(old[a], new[b]) or i2 - a == j2 - b):
            out.append(("pair", a, b))
            a, b = a + 1, b + 1
        elif b < j2 and (j2 - b >= i2 - a):
            out.append(("insert", a, b))
            b += 1
        else:
            out.append(("delete", a, -1))
            a += 1
    return out


def _merge_list(node: Any, old: Sequence[Any], new: Sequence[Any]) -> None:
    """Apply list-of-tables changes: aligned tables merge, others are inserted or removed."""
    ident = _identity([*old, *new])
    ops = difflib.SequenceMatcher(None, [ident(x) for x in old], [ident(x) for x in new],
                                  autojunk=False).get_opcodes()
    actions: list[tuple[str, int, int]] = []
    for tag, i1, i2, j1, j2 in ops:
        if tag == "equal":
            actions += [("pair", i1 + d, j1 + d) for d in range(i2 - i1)]
        else:
            actions += _align_block(i1, i2, j1, j2, old, new)
    for kind, a, b in reversed(actions):  # from the end, so earlier indices stay valid
        if kind == "pair":
            _merge_table(node[a], old[a], new[b])
        elif kind == "delete":
            del node[a]
        else:
            node.insert(a, _new_table(node, new[b]))


def _merge_table(node: Any, old: Mapping[str, Any], new: Mapping[str, Any]) -> None:
    """Apply the differences between `old` and `new` to the tomlkit table `node` in place."""
    for k in [k for k in old if k not in new]:
        del node[k]
    for k, v in new.items():
        if k in old and old[k] == v:
            continue
        was = old.get(k)
        if isinstance(v, Mapping) and isinstance(was, Mapping) and isinstance(
                node[k], Table | InlineTable):
            _merge_table(node[k], was, v)
        elif (isinstance(was, Sequence) and _is_table_list(v) and _is_table_list(was)
              and isinstance(node[k], AoT | Array)):
            _merge_list(node[k], was, v)
        else:
            node[k] = _value(v)


def patch_toml(text: str, old: Mapping[str, Any], new: Mapping[str, Any]) -> str:
    """`text` (which parses to `old`) rewritten to parse to `new`, keeping comments and layout."""
    doc = tomlkit.parse(text)
    _merge_table(doc, old, new)
    return tomlkit.dumps(doc)
