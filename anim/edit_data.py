"""Copy-on-write access to scene data (the plain dict a scene file parses to) for the editor.

Edits never mutate their input: a change copies only the path from the root to the changed
key (top dict, objects list, that object, its keys list, that key) and shares everything else,
so an undo history can hold many versions of a large scene cheaply. Treat every scene data
dict handed out here as read-only.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from anim.curves import Curve
from anim.errors import AnimError
from anim.scene import Scene, build_scene
from anim.scene_schema import HANDLE_TYPES, SceneSpec, parse_scene

SceneData = Mapping[str, Any]


__all__ = [
    "HANDLE_TYPES",
    "CheckedData",
    "EditError",
    "SceneData",
    "build",
    "checked",
    "key_count",
    "key_data",
    "object_curve",
    "object_data",
    "object_label",
    "plain",
    "validate",
    "with_key",
    "with_keys",
    "with_object",
]


class EditError(AnimError):
    """An edit that cannot be made; the message says which object/key and why."""


def plain(value: Any) -> Any:
    """Numpy arrays and scalars as plain lists and floats (what a scene file can hold)."""
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, tuple):
        return [plain(v) for v in value]
    return value


def object_data(data: SceneData, obj: int) -> Mapping[str, Any]:
    """The object table at index `obj`, or EditError naming the valid range."""
    objs = data.get("objects")
    if not isinstance(objs, Sequence) or not 0 <= obj < len(objs):
        count = len(objs) if isinstance(objs, Sequence) else 0
        raise EditError(f"no object #{obj}; the scene has {count} objects")
    o = objs[obj]
    if not isinstance(o, Mapping):
        raise EditError(f"object #{obj} is not a table")
    return o


def object_label(data: SceneData, obj: int) -> str:
    """How messages name an object: its name in quotes, else '#index'."""
    name = object_data(data, obj).get("name")
    return f'"{name}"' if isinstance(name, str) else f"#{obj}"


def _keys(data: SceneData, obj: int) -> Sequence[Mapping[str, Any]]:
    o = object_data(data, obj)
    keys = o.get("keys")
    if not isinstance(keys, Sequence) or isinstance(keys, str):
        raise EditError(f"object {object_label(data, obj)} has no keys list (the editor edits "
                        "the keys form of an object)")
    return keys


def key_count(data: SceneData, obj: int) -> int:
    return len(_keys(data, obj))


def key_data(data: SceneData, obj: int, key: int) -> Mapping[str, Any]:
    """Key `key` of object `obj`, or EditError naming the valid range."""
    keys = _keys(data, obj)
    if not 0 <= key < len(keys):
        raise EditError(f"object {object_label(data, obj)} has no key {key} "
                        f"(keys 0..{len(keys) - 1})")
    return keys[key]


def with_object(data: SceneData, obj: int, fields: Mapping[str, Any],
                remove: Sequence[str] = ()) -> dict[str, Any]:
    """New scene data with object `obj`'s fields updated (and `remove`d); input untouched."""
    old = object_data(data, obj)
    new_obj = {k: v for k, v in old.items() if k not in remove}
    new_obj.update({k: plain(v) for k, v in fields.items()})
    objs = list(data["objects"])
    objs[obj] = new_obj
    out = dict(data)
    out["objects"] = objs
    return out


def with_keys(data: SceneData, obj: int, keys: Sequence[Mapping[str, Any]]) -> dict[str, Any]:
    """New scene data with object `obj`'s whole keys list replaced."""
    return with_object(data, obj, {"keys": list(keys)})


def with_key(data: SceneData, obj: int, key: int, fields: Mapping[str, Any],
             remove: Sequence[str] = ()) -> dict[str, Any]:
    """New scene data with one key's fields updated (and `remove`d); input untouched."""
    old = key_data(data, obj, key)
    new_key = {k: v for k, v in old.items() if k not in remove}
    new_key.update({k: plain(v) for k, v in fields.items()})
    keys = list(_keys(data, obj))
    keys[key] = new_key
    return with_keys(data, obj, keys)


class CheckedData(dict[str, Any]):
    """Scene data that passed `validate`, with the spec it parsed to: the rebuild after an
    edit reuses it instead of parsing the same data twice (no cache anywhere else). Edits
    never change data in place, they make new data (`with_object`, `with_key`…), so the top
    level refuses changes and the spec cannot go stale."""

    __slots__ = ("spec",)

    def __init__(self, data: SceneData, spec: SceneSpec) -> None:
        super().__init__(data)
        self.spec = spec

    def _read_only(self, *args: Any, **kwargs: Any) -> Any:
        raise TypeError("checked scene data is read-only: edits make new data "
                        "(anim.edit_data.with_object / with_key)")

    __setitem__ = __delitem__ = update = pop = popitem = clear = setdefault = _read_only
    __ior__ = _read_only

    def __reduce__(self) -> tuple[Any, ...]:  # copies and pickles rebuild through __init__
        return (CheckedData, (dict(self), self.spec))


def validate(data: SceneData, where: str = "<edit>") -> SceneSpec:
    """Check edited data exactly as a file is checked; AnimError -> EditError."""
    if isinstance(data, CheckedData):
        return data.spec  # valid under any name: `where` only shapes error messages
    try:
        return parse_scene(data, where)
    except AnimError as exc:
        raise EditError(str(exc)) from None


def checked(data: SceneData, where: str = "<edit>") -> CheckedData:
    """`data` validated, carrying its spec (what every edit returns)."""
    return data if isinstance(data, CheckedData) else CheckedData(data, validate(data, where))


def build(data: SceneData, where: str = "<edit>") -> Scene:
    """The Scene the data describes (parse + build, the same path as loading a file)."""
    try:
        return build_scene(validate(data, where), where)
    except EditError:
        raise
    except AnimError as exc:
        raise EditError(str(exc)) from None


def object_curve(data: SceneData, obj: int) -> Curve:
    """The curve object `obj` draws now (built from that object alone)."""
    spec = validate(data)
    one = dataclasses.replace(spec, objects=(spec.objects[obj],))
    try:
        return build_scene(one, "<edit>").objects[0].curve
    except AnimError as exc:
        raise EditError(str(exc)) from None
