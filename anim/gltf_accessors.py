"""Decode glTF accessors into float64 numpy arrays (glTF 2.0 §3.6), vectorised.

Handles every component type, `normalized` integers, interleaved views (`byteStride`),
accessors without a buffer view (zeros) and sparse substitution. One strided view of the
buffer and one conversion per accessor: a 50 000-key clip decodes in milliseconds.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from anim.gltf_io import GltfFile

F64 = NDArray[np.float64]

COMPONENT_DTYPES: dict[int, np.dtype[Any]] = {
    5120: np.dtype("<i1"), 5121: np.dtype("<u1"), 5122: np.dtype("<i2"),
    5123: np.dtype("<u2"), 5125: np.dtype("<u4"), 5126: np.dtype("<f4"),
}
# Normalized integers map to [-1, 1] / [0, 1]: c / (2^(bits-1) - 1) clamped, or c / (2^bits - 1).
NORMALIZED_SCALE: dict[int, float] = {5120: 127.0, 5121: 255.0, 5122: 32767.0, 5123: 65535.0}
TYPE_SIZES: dict[str, int] = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4, "MAT2": 4,
                              "MAT3": 9, "MAT4": 16}
INDEX_TYPES = (5121, 5123, 5125)

__all__ = ["AccessorInfo", "accessor_info", "read_accessor", "read_indices"]


class AccessorInfo:
    """An accessor's checked header: count, components, component type, normalized."""

    def __init__(self, gf: GltfFile, index: int, what: str) -> None:
        acc = gf.item("accessors", index, what)
        self.index = index
        self.raw = acc
        self.label = f"accessors[{index}]"
        ctype = acc.get("componentType")
        if ctype not in COMPONENT_DTYPES:
            raise gf.fail(f"{self.label}: componentType {ctype!r} is not one of "
                          f"{sorted(COMPONENT_DTYPES)}")
        self.component_type: int = ctype
        atype = acc.get("type")
        if atype not in TYPE_SIZES:
            raise gf.fail(f"{self.label}: type {atype!r} is not one of {', '.join(TYPE_SIZES)}")
        self.type: str = atype
        self.components = TYPE_SIZES[atype]
        count = acc.get("count")
        if isinstance(count, bool) or not isinstance(count, int) or count < 1:
            raise gf.fail(f"{self.label}: count must be a whole number >= 1, got {count!r}")
        self.count: int = count
        self.normalized = bool(acc.get("normalized", False))
        if self.normalized and ctype not in NORMALIZED_SCALE:
            raise gf.fail(f"{self.label}: normalized is only allowed for byte/short types")

    def quantisation_step(self) -> float:
        """Spacing of representable values: 0 for floats, 1/scale for normalized integers."""
        if self.normalized:
            return 1.0 / NORMALIZED_SCALE[self.component_type]
        return 0.0


def accessor_info(gf: GltfFile, index: Any, what: str) -> AccessorInfo:
    """Checked header of accessors[index]; `what` names the referrer in messages."""
    return AccessorInfo(gf, index, what)


def read_accessor(gf: GltfFile, index: Any, what: str) -> F64:
    """accessors[index] as float64 (count, components), normalization applied."""
    info = accessor_info(gf, index, what)
    raw = _raw(gf, info, what)
    out = raw.astype(np.float64)
    if info.normalized:
        out /= NORMALIZED_SCALE[info.component_type]
        np.maximum(out, -1.0, out=out)
    return out


def read_indices(gf: GltfFile, index: Any, what: str) -> NDArray[np.int64]:
    """An index accessor (unsigned SCALAR) as int64 (count,)."""
    info = accessor_info(gf, index, what)
    if info.type != "SCALAR" or info.component_type not in INDEX_TYPES:
        raise gf.fail(f"{what}: index {info.label} must be an unsigned SCALAR")
    return _raw(gf, info, what).reshape(-1).astype(np.int64)


def _raw(gf: GltfFile, info: AccessorInfo, what: str) -> NDArray[Any]:
    """Stored components (count, components) in their own dtype, sparse values applied."""
    dtype = COMPONENT_DTYPES[info.component_type]
    shape = (info.count, info.components)
    view = info.raw.get("bufferView")
    if view is None:
        data: NDArray[Any] = np.zeros(shape, dtype=dtype)
    else:
        offset = _whole(gf, info.raw.get("byteOffset", 0), f"{info.label}.byteOffset")
        data = _strided(gf, view, offset, shape, dtype, f"{what} ({info.label})").copy()
    sparse = info.raw.get("sparse")
    if sparse is not None:
        _apply_sparse(gf, info, sparse, data, what)
    return data


def _whole(gf: GltfFile, v: Any, name: str) -> int:
    if isinstance(v, bool) or not isinstance(v, int) or v < 0:
        raise gf.fail(f"{name} must be a whole number >= 0, got {v!r}")
    return v


def _strided(gf: GltfFile, view_index: Any, offset: int, shape: tuple[int, int],
             dtype: np.dtype[Any], what: str) -> NDArray[Any]:
    """A read-only strided array over bufferViews[view_index], bounds-checked."""
    bv = gf.item("bufferViews", view_index, what)
    label = f"bufferViews[{view_index}]"
    buf = gf.buffer(bv.get("buffer"), label)
    start = _whole(gf, bv.get("byteOffset", 0), f"{label}.byteOffset")
    length = _whole(gf, bv.get("byteLength"), f"{label}.byteLength")
    if start + length > len(buf):
        raise gf.fail(f"{label} spans bytes {start}..{start + length}, but its buffer has "
                      f"{len(buf)} bytes")
    elem = shape[1] * dtype.itemsize
    stride = bv.get("byteStride") or elem
    stride = _whole(gf, stride, f"{label}.byteStride")
    if stride < elem:
        raise gf.fail(f"{label}.byteStride {stride} is smaller than one element ({elem} bytes)")
    need = offset + stride * (shape[0] - 1) + elem
    if need > length:
        raise gf.fail(f"{what}: needs {need} bytes of {label}, which has {length} "
                      "(truncated buffer or wrong count?)")
    return np.ndarray(shape, dtype=dtype, buffer=buf, offset=start + offset,
                      strides=(stride, dtype.itemsize))


def _apply_sparse(gf: GltfFile, info: AccessorInfo, sparse: Any, data: NDArray[Any],
                  what: str) -> None:
    label = f"{info.label}.sparse"
    if not isinstance(sparse, dict):
        raise gf.fail(f"{label} must be an object")
    count = sparse.get("count")
    if isinstance(count, bool) or not isinstance(count, int) or not 1 <= count <= info.count:
        raise gf.fail(f"{label}.count must be 1..{info.count}, got {count!r}")
    idx_spec, val_spec = sparse.get("indices"), sparse.get("values")
    if not isinstance(idx_spec, dict) or not isinstance(val_spec, dict):
        raise gf.fail(f"{label} needs 'indices' and 'values' objects")
    ictype = idx_spec.get("componentType")
    if ictype not in INDEX_TYPES:
        raise gf.fail(f"{label}.indices.componentType must be one of {INDEX_TYPES}")
    idx = _strided(gf, idx_spec.get("bufferView"),
                   _whole(gf, idx_spec.get("byteOffset", 0), f"{label}.indices.byteOffset"),
                   (count, 1), COMPONENT_DTYPES[ictype], f"{what} ({label}.indices)")
    idx = idx.reshape(-1).astype(np.int64)
    if idx.size and (np.any(np.diff(idx) <= 0) or idx[-1] >= info.count):
        raise gf.fail(f"{label}.indices must increase strictly and stay below {info.count}")
    vals = _strided(gf, val_spec.get("bufferView"),
                    _whole(gf, val_spec.get("byteOffset", 0), f"{label}.values.byteOffset"),
                    (count, info.components), data.dtype, f"{what} ({label}.values)")
    data[idx] = vals
