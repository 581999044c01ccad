"""Shared checks for the value types of Eq 1-5 (private).

Every check returns a fresh, read-only, native-endian array (never a view of the caller's data),
or raises :class:`MemoryFormatError` with a message ``"<field>: expected <what>, got <what>"``.
"""

from __future__ import annotations

import numbers
from typing import Any, TypeVar

import numpy as np
import numpy.typing as npt

from episodic_air.memory.errors import MemoryFormatError

__all__ = ["INT32_MAX", "behavior_array", "behavior_int", "finite_float", "float_array", "tick_array"]

INT32_MAX = int(np.iinfo(np.int32).max)
"""Largest behavior id: behaviors are stored as int32 (Eq 2's b, by id)."""
INT64_MAX = int(np.iinfo(np.int64).max)

_T = TypeVar("_T", bound=np.generic)
_REAL_KINDS = "biuf"  # bool, signed, unsigned, float: the dtypes a sensor reading may arrive in


def _frozen(a: npt.NDArray[_T]) -> npt.NDArray[_T]:
    """A view of ``a`` whose base is read-only, so the view cannot be made writeable again."""
    a.flags.writeable = False
    return a.view()


def _fail(field: str, expected: str, got: str) -> MemoryFormatError:
    return MemoryFormatError(f"{field}: expected {expected}, got {got}")


def _to_array(value: Any, field: str) -> npt.NDArray[Any]:
    try:
        arr = np.asarray(value)
    except (TypeError, ValueError) as exc:  # ragged nested lists and the like
        raise _fail(field, "an array of real numbers", f"{type(value).__name__} ({exc})") from None
    return arr


def _first_bad(arr: npt.NDArray[Any]) -> str:
    bad = np.argwhere(~np.isfinite(arr))[0]
    where = int(bad[0]) if bad.size == 1 else tuple(int(i) for i in bad)
    return f"{float(arr[tuple(bad)])!r} at index {where}"


def float_array(value: Any, field: str, shape: tuple[int | None, ...]) -> npt.NDArray[np.float64]:
    """A read-only float64 C-contiguous copy of ``value`` with the given shape (None = any length).

    Rejects non-real dtypes, a wrong number of dimensions or a wrong length, and NaN / inf.
    """
    arr = _to_array(value, field)
    if arr.dtype.kind not in _REAL_KINDS:
        raise _fail(field, "real numbers (float64)", f"dtype {arr.dtype}")
    if arr.ndim != len(shape):
        want = "x".join("n" if s is None else str(s) for s in shape) or "a scalar"
        raise _fail(field, f"a {len(shape)}-D array of shape ({want})", f"{arr.ndim}-D array of shape {arr.shape}")
    for axis, (want_len, got_len) in enumerate(zip(shape, arr.shape, strict=True)):
        if want_len is not None and want_len != got_len:
            raise _fail(field, f"length {want_len} along axis {axis}", f"shape {arr.shape}")
    out = np.array(arr, dtype=np.float64, order="C", copy=True)
    if not np.isfinite(out).all():
        raise _fail(field, "finite values", _first_bad(out))
    return _frozen(out)


def behavior_int(value: Any, field: str) -> int:
    """A behavior id b (Eq 2, 4): a Python or numpy integer in [0, 2**31 - 1] (not a bool)."""
    if isinstance(value, bool | np.bool_) or not isinstance(value, numbers.Integral):
        raise _fail(field, "a non-negative int", f"{type(value).__name__} {value!r}")
    b = int(value)
    if not 0 <= b <= INT32_MAX:
        raise _fail(field, f"a non-negative int <= {INT32_MAX}", repr(b))
    return b


def behavior_array(value: Any, field: str, length: int) -> npt.NDArray[np.int32]:
    """A read-only int32 copy of a 1-D array of behavior ids, each in [0, 2**31 - 1]."""
    arr = _to_array(value, field)
    if arr.ndim != 1 or arr.shape[0] != length:
        raise _fail(field, f"a 1-D array of length {length}", f"shape {arr.shape}")
    if arr.dtype.kind not in "iu":
        raise _fail(field, "integer behavior ids", f"dtype {arr.dtype}")
    wide = arr.astype(np.int64)
    bad = np.flatnonzero((wide < 0) | (wide > INT32_MAX))
    if bad.size:
        raise _fail(field, "non-negative int32 ids", f"{int(wide[bad[0]])} at index {int(bad[0])}")
    out = wide.astype(np.int32)
    return _frozen(out)


def tick_array(value: Any, field: str, length: int) -> npt.NDArray[np.int64]:
    """A read-only int64 copy of a 1-D array of event ticks: integers >= 0, non-decreasing (equal allowed).

    A tick is the control tick of an event counted from the start of its episode.
    """
    arr = _to_array(value, field)
    if arr.ndim != 1 or arr.shape[0] != length:
        raise _fail(field, f"a 1-D array of length {length} (one tick per event)", f"shape {arr.shape}")
    if arr.dtype.kind not in "iu":
        raise _fail(field, "integer ticks", f"dtype {arr.dtype}")
    if arr.dtype.kind == "u" and arr.size and int(arr.max()) > INT64_MAX:
        bad = int(np.argmax(arr > INT64_MAX))
        raise _fail(field, f"ticks <= {INT64_MAX}", f"{int(arr[bad])} at index {bad}")
    out = arr.astype(np.int64)
    negative = np.flatnonzero(out < 0)
    if negative.size:
        j = int(negative[0])
        raise _fail(field, "ticks >= 0", f"{int(out[j])} at index {j}")
    back = np.flatnonzero(np.diff(out) < 0)
    if back.size:
        j = int(back[0]) + 1
        raise _fail(field, "non-decreasing ticks", f"{int(out[j])} after {int(out[j - 1])} at index {j}")
    return _frozen(out)


def finite_float(value: Any, field: str) -> float:
    """A finite real number as a Python float (a reward r, Eq 2)."""
    if isinstance(value, bool | np.bool_) or not isinstance(value, numbers.Real):
        raise _fail(field, "a finite real number", f"{type(value).__name__} {value!r}")
    r = float(value)
    if not np.isfinite(r):
        raise _fail(field, "a finite real number", repr(r))
    return r
