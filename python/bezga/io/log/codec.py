"""Values as the JSON of a log, and back: floats bit-exact (JSON has no NaN: a NaN is written as null
and the infinities as "Infinity" / "-Infinity"), arrays with their dtype and shape, PlanResult fields
with their kinds, and ``extra`` as plain JSON values."""

from __future__ import annotations

import json
import math
import numbers
from collections.abc import Iterator
from dataclasses import fields
from typing import Any

import numpy as np

from ...result import PlanResult

_ARRAY_DTYPES = {"b": "bool", "i": "int64", "u": "int64", "f": "float64"}


def result_fields() -> list[tuple[str, str]]:
    """(name, kind) of every PlanResult field a log holds: the one place the codec learns them.
    The kind is the field's annotation as written (``"np.ndarray"``, ``"str"``, ``"tuple[str, ...]"``, ...);
    the scenario is left out (a log holds it in /config)."""
    return [(f.name, str(f.type)) for f in fields(PlanResult) if f.name != "scenario"]


def dumps(obj: Any) -> bytes:
    """Compact JSON; allow_nan=False: a NaN that slipped past the encoders is a bug here, not invalid JSON in a log."""
    return json.dumps(obj, allow_nan=False, separators=(",", ":")).encode()


def real(x) -> float | str | None:
    """A float as JSON: itself (repr round-trips exactly), null for NaN, a string for an infinity."""
    x = float(x)
    if math.isnan(x):
        return None
    if math.isinf(x):
        return "Infinity" if x > 0 else "-Infinity"
    return x


def unreal(value) -> float:
    """The float that ``real`` wrote; ValueError for anything else."""
    if value is None:
        return math.nan
    if value in ("Infinity", "-Infinity"):
        return float(value)
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ValueError(f"expected a number, null or an infinity, got {value!r}")
    return float(value)


def encode_field(value, name: str):
    """One PlanResult field: arrays keep dtype and shape, scalars keep their kind (bool, int, float)."""
    if isinstance(value, np.ndarray):
        return encode_array(value, name)
    if isinstance(value, str):
        return value
    if isinstance(value, tuple) and all(isinstance(v, str) for v in value):  # warnings
        return list(value)
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, numbers.Integral):
        return int(value)
    if isinstance(value, numbers.Real):
        return real(value)
    raise TypeError(
        f"result.{name} cannot be logged: expected an array, string, strings, bool or number, "
        f"got {type(value).__name__}"
    )


def encode_array(array: np.ndarray, name: str) -> dict:
    """``{"dtype", "shape", "values"}``: float64 (NaN and infinities as in ``real``), int64 or bool."""
    dtype = _ARRAY_DTYPES.get(array.dtype.kind)
    if dtype is None:
        raise TypeError(f"result.{name} must be a bool, integer or float array, got dtype {array.dtype}")
    values: np.ndarray
    if dtype == "float64":
        floats = array.astype(np.float64)
        values = floats.astype(object)  # Python floats, so that NaN and inf can be swapped for JSON stand-ins
        values[np.isnan(floats)] = None
        values[floats == np.inf] = "Infinity"
        values[floats == -np.inf] = "-Infinity"
    elif dtype == "int64":
        if array.dtype.kind == "u" and array.size and array.max() > np.iinfo(np.int64).max:
            raise ValueError(f"result.{name} holds integers beyond int64")
        values = array.astype(np.int64)
    else:
        values = array.astype(bool)
    return {"dtype": dtype, "shape": list(array.shape), "values": values.tolist()}


def decode_field(value, name: str, kind: str):
    """The field ``encode_field`` wrote, checked against its ``kind`` (``result_fields``)."""
    if kind == "tuple[str, ...]":
        if not isinstance(value, list) or not all(isinstance(v, str) for v in value):
            raise ValueError(f"{name}: expected a list of strings, got {value!r}")
        return tuple(value)
    if isinstance(value, dict):
        return decode_array(value, name)
    if kind == "str":  # a string field is never an infinity stand-in
        if not isinstance(value, str):
            raise ValueError(f"{name}: expected a string, got {value!r}")
        return value
    if isinstance(value, (bool, int)):
        return value
    return unreal(value)


def decode_array(obj: dict, name: str) -> np.ndarray:
    """The array ``encode_array`` wrote; ValueError when its values do not fit its dtype or shape."""
    dtype, shape = obj["dtype"], tuple(int(n) for n in obj["shape"])
    flat = list(_flatten(obj["values"]))
    if dtype == "float64":
        array = np.array([unreal(v) for v in flat], dtype=np.float64)
    elif dtype == "int64":
        if not all(isinstance(v, int) and not isinstance(v, bool) for v in flat):
            raise ValueError(f"{name}: int64 array holds non-integers")
        array = np.array(flat, dtype=np.int64)
    elif dtype == "bool":
        if not all(isinstance(v, bool) for v in flat):
            raise ValueError(f"{name}: bool array holds non-booleans")
        array = np.array(flat, dtype=bool)
    else:
        raise ValueError(f"{name}: unknown dtype {dtype!r}")
    if array.size != math.prod(shape):
        raise ValueError(f"{name}: {array.size} values do not fill shape {shape}")
    return array.reshape(shape)


def _flatten(values) -> Iterator:
    if isinstance(values, list):
        for v in values:
            yield from _flatten(v)
    else:
        yield values


def plain(value, where: str):
    """``extra`` as plain JSON values: numpy scalars and arrays unwrapped, NaN as null."""
    if isinstance(value, dict):
        out = {}
        for key, item in value.items():
            if not isinstance(key, str):
                raise TypeError(f"{where}: keys must be strings, got {key!r}")
            out[key] = plain(item, f"{where}.{key}")
        return out
    if isinstance(value, (list, tuple)):
        return [plain(item, f"{where}[{i}]") for i, item in enumerate(value)]
    if isinstance(value, np.ndarray):
        return plain(value.tolist(), where)
    if value is None or isinstance(value, str):
        return value
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, numbers.Integral):
        return int(value)
    if isinstance(value, numbers.Real):
        x = float(value)
        return x if math.isfinite(x) else None
    raise TypeError(f"{where} cannot be written as JSON: {type(value).__name__}")
