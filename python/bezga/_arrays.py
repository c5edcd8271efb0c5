"""Turning user input into the float64 arrays the core takes, with errors that name the argument."""

from __future__ import annotations

import math
import numbers

import numpy as np

INT_MAX = 2**31 - 1
"""The largest value of a C ``int``: the core's integer settings (GAConfig fields, Scenario.points) are ints."""


def as_float_array(
    value, name: str, trailing: tuple[int, ...], *, allow_batch: bool = True, check_finite: bool = True
) -> tuple[np.ndarray, bool]:
    """Return ``(array, batched)``: a C-contiguous float64 array of shape ``(N, *trailing)``.

    ``value`` may have shape ``trailing`` (``batched`` is False, N = 1) or ``(N, *trailing)``.
    Raises ValueError naming ``name`` for a wrong shape, a non-numeric dtype or a NaN/inf entry,
    and TypeError for something that is not array-like at all. ``check_finite=False`` leaves the
    NaN/inf check to a core call that makes it in the pass that reads the values, on the copy
    it uses (Robot.ik, fk, frames): then a float64 C-contiguous input is passed through without
    a copy; otherwise the check and the core read a private copy (owned_float64).
    """
    array = as_real_array(value, name, "numbers")
    shape = tuple(array.shape)
    if shape == trailing:
        batched = False
        array = array.reshape((1, *trailing))
    elif allow_batch and len(shape) == len(trailing) + 1 and shape[1:] == trailing:
        batched = True
    else:
        expected = f"{trailing} or (N, {', '.join(map(str, trailing))})" if allow_batch else f"{trailing}"
        raise ValueError(f"{name} must have shape {expected}, got {shape}")
    if check_finite:
        array = owned_float64(array)
    else:  # the core checks, in the pass that reads, the copy it uses (Robot.ik, fk): no copy here
        with np.errstate(over="ignore"):  # a longdouble beyond float64 becomes inf, reported by the core
            array = np.ascontiguousarray(array, dtype=np.float64)
    if check_finite and not np.all(np.isfinite(array)):
        bad = np.argwhere(~np.isfinite(array))[0]
        raise ValueError(f"{name} must be finite, got {array[tuple(bad)]} at index {tuple(int(i) for i in bad)}")
    return array, batched


def owned_float64(array: np.ndarray) -> np.ndarray:
    """A C-contiguous float64 copy that nobody else holds. The finiteness check and the core then read
    the same values: checking the caller's own buffer let another thread write a NaN between the
    check and the core's read. The copy costs one pass over memory the core reads anyway."""
    with np.errstate(over="ignore"):  # a longdouble beyond float64 becomes inf, reported by the caller
        return np.array(array, dtype=np.float64, order="C", copy=True)


def as_real_array(value, name: str, what: str = "numbers") -> np.ndarray:
    """``np.asarray(value)`` if its dtype is bool, an integer or a float; TypeError or ValueError naming ``name``."""
    if isinstance(value, (str, bytes)) or value is None:
        raise TypeError(f"{name} must be an array of {what}, got {type(value).__name__}")
    try:
        array = np.asarray(value)
    except Exception as exc:  # ragged lists and the like
        raise ValueError(f"{name} must be an array of {what}: {exc}") from None
    # bool, signed and unsigned integers, floats; not complex, object, strings, dates or timedeltas
    if array.dtype.kind not in "biuf":
        raise ValueError(f"{name} must hold {'real numbers' if what == 'numbers' else what}, got dtype {array.dtype}")
    return array


def as_bool_array(value, name: str) -> np.ndarray:
    """Booleans given as bools or numbers (nonzero = True). A NaN is refused: a cast would call it True,
    as it would the string "False"."""
    array = as_real_array(value, name, "booleans")
    if array.dtype.kind == "f" and np.isnan(array).any():
        raise ValueError(f"{name} must hold booleans, got a NaN")
    return array.astype(bool)


def as_vector(value, name: str, length: int, *, check_finite: bool = True) -> tuple[float, ...]:
    """A vector of exactly ``length`` real numbers, as a tuple of floats; finite unless
    ``check_finite=False`` leaves that to the core's own validate()."""
    array, _ = as_float_array(value, name, (length,), allow_batch=False, check_finite=check_finite)
    return tuple(float(x) for x in array[0])


def as_int(value, name: str) -> int:
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise TypeError(f"{name} must be an integer, got {show(value)} ({type(value).__name__})")
    return int(value)


def as_c_int(value, name: str) -> int:
    """An integer the core holds in a C ``int``: a larger one would not even reach its own checks."""
    value = as_int(value, name)
    if not -INT_MAX - 1 <= value <= INT_MAX:
        bound = f"at most {INT_MAX}" if value > 0 else f"at least {-INT_MAX - 1}"
        raise ValueError(f"{name} must be {bound}, got {show(value)}")
    return value


def as_real(value, name: str) -> float:
    """A real number as a float (NaN and inf included: the core's validate() names them)."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise TypeError(f"{name} must be a number, got {show(value)} ({type(value).__name__})")
    try:
        return float(value)
    except OverflowError:  # an int or Fraction beyond the float range
        raise ValueError(f"{name} must be finite, got {show(value)}, beyond the float range") from None


def as_float(value, name: str) -> float:
    """A finite real number as a float."""
    value = as_real(value, name)
    if not np.isfinite(value):
        raise ValueError(f"{name} must be finite, got {value}")
    return value


def show(value, limit: int = 80) -> str:
    """``repr(value)`` for a message, shortened: Python refuses to print ints of more than 4300 digits."""
    if isinstance(value, numbers.Integral) and not isinstance(value, bool):
        digits = int(value).bit_length() * math.log10(2)
        if digits > limit:
            return f"{'a negative' if value < 0 else 'an'} integer of about {digits:.0f} digits"
    try:
        text = repr(value)
    except ValueError:  # e.g. a list holding such an int
        return f"a {type(value).__name__} too large to print"
    return text if len(text) <= limit else text[: limit - 3] + "..."
