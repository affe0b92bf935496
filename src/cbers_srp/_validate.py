"""Input checks shared by the computing modules (private).

Every check raises ``ValueError`` at the edge, naming the argument and what is wrong with
it (CONTRIBUTING.md), so that bad input never reaches numpy as a traceback from deep inside
or as a silent NaN.  The wording of each message can be tuned by the caller (``expected``,
``what``, ``unit``) so that a module's messages keep the words its users and tests rely on.

What counts as a number (:func:`real_array`, used by every check here): Python and numpy
integers and floats, and arrays or nested lists of them.  Refused, with the argument's name:
strings and bytes (numpy would read ``"0.1"`` as 0.1), booleans (``True`` is not 1 rad),
datetimes and timedeltas (numpy would give their count of days or seconds), complex
numbers, ``None`` and other objects.

Empty input (CONTRIBUTING.md, "Empty input"): an empty array is valid and gives an empty
result; ``[]`` where vectors go is read as no vectors, shape ``(0, 3)``.
"""

from __future__ import annotations

import math
import numbers
import os
import re

import numpy as np

__all__ = ["real_array", "finite_array", "finite_float", "vectors3", "nonzero_vectors",
           "broadcast_vectors", "shown", "unit_vectors", "nonnegative", "in_unit_interval",
           "scalar_out", "UNIT_TOL", "increasing_times", "epoch_vectors", "rotation_frames",
           "ORTHO_TOL", "decimal_text", "whole_text", "env_seconds", "MAX_EPOCHS",
           "BYTES_PER_EPOCH", "epoch_count", "check_epochs"]

_SHOWN_MAX = 60  # characters of an argument's repr in a message (messages stay one short line)


def shown(x) -> str:
    """``repr(x)`` for a message, with numpy scalars as the Python numbers they hold: numpy 2
    prints ``np.float64(1.2)`` where the user wants ``1.2``.  Cut to 60 characters."""
    text = repr(x.item() if isinstance(x, np.generic) else x)
    if len(text) > _SHOWN_MAX:
        text = text[:_SHOWN_MAX - 3] + "..."
    return text


def _first_bad(arr: np.ndarray) -> float:
    # a Python float: numpy 2's repr would print np.float64(nan)
    return float(arr[~np.isfinite(arr)].ravel()[0])


# dtype kinds numpy would turn into float64 silently, and the words for them.
_NOT_NUMBERS = {"U": "a string", "S": "bytes", "b": "a boolean", "M": "a datetime64",
                "m": "a timedelta64", "c": "a complex number", "V": "a structured value"}


def _what_it_is(x, arr: np.ndarray | None) -> str:
    kind = arr.dtype.kind if arr is not None else ""
    if arr is not None and kind in _NOT_NUMBERS:
        word = _NOT_NUMBERS[kind]
        if arr.ndim:
            word = f"an array of {word.split(' ', 1)[-1]}s" if kind != "S" else "an array of bytes"
        return f"{word} {shown(x)}"
    return shown(x)


def _is_real_object(v) -> bool:
    return isinstance(v, numbers.Real) and not isinstance(v, (bool, np.bool_))


def real_array(x, name: str, expected: str = "real numbers") -> np.ndarray:
    """``x`` as a float64 array, refusing what is not a real number (module docstring):
    ``ValueError`` ``"{name}: expected {expected}, got ..."``.  NaN and infinities pass
    (see :func:`finite_array`)."""
    try:
        arr = np.asarray(x)
    except (TypeError, ValueError) as exc:  # ragged nested lists
        raise ValueError(f"{name}: expected {expected}, got {shown(x)}") from exc
    kind = arr.dtype.kind
    if kind in "fiu":
        return arr.astype(np.float64, copy=False)
    if kind == "O" and all(_is_real_object(v) for v in arr.ravel()):
        try:
            return arr.astype(np.float64)
        except (TypeError, ValueError, OverflowError) as exc:
            raise ValueError(f"{name}: expected {expected}, got {shown(x)}") from exc
    raise ValueError(f"{name}: expected {expected}, got {_what_it_is(x, arr)}")


def finite_array(x, name: str, expected: str = "real numbers", what: str = "value") -> np.ndarray:
    """``x`` as a float64 array whose every element is finite.

    ``ValueError`` ``"{name}: expected {expected}, got {x!r}"`` if it is not numeric (a
    string or a boolean included, see :func:`real_array`), and
    ``"{name}: every {what} must be finite, found {bad!r}"`` for a NaN or an infinity.
    """
    arr = real_array(x, name, expected)
    if not np.isfinite(arr).all():
        raise ValueError(f"{name}: every {what} must be finite, found {_first_bad(arr)!r}")
    return arr


def finite_float(x, name: str) -> float:
    """``x`` as a finite Python float: ``ValueError`` ``"{name}: expected a number, got ..."``
    (also for a string, a boolean or an array of more than one element) or
    ``"{name}: expected a finite number, got ..."``."""
    arr = real_array(x, name, "a number")
    if arr.size != 1:
        raise ValueError(f"{name}: expected a number, got {shown(x)}")
    v = float(arr.ravel()[0])
    if not math.isfinite(v):
        raise ValueError(f"{name}: expected a finite number, got {shown(x)}")
    return v


def vectors3(x, name: str, unit: str | None = None) -> np.ndarray:
    """``x`` as float64 vectors of shape ``(..., 3)``, every component finite.

    ``unit`` (e.g. ``"km"``) is named in the messages.  ``ValueError`` for input that is
    not numeric, for a shape without a trailing axis of 3, and for NaN or infinite values.
    An empty list (shape ``(0,)``) is no vectors: shape ``(0, 3)``.
    """
    in_unit = f" in {unit}" if unit else ""
    arr = real_array(x, name, f"real vectors of shape (..., 3){in_unit}")
    if arr.shape == (0,):
        arr = arr.reshape(0, 3)
    if arr.ndim == 0 or arr.shape[-1] != 3:
        raise ValueError(f"{name}: expected vectors of shape (..., 3){in_unit}, "
                         f"got shape {arr.shape}")
    if not np.isfinite(arr).all():
        raise ValueError(f"{name}: contains NaN or infinite values (every value must be "
                         f"finite, found {_first_bad(arr)!r})")
    return arr


def nonzero_vectors(x, name: str, unit: str | None = None, what: str = "a direction") -> np.ndarray:
    """:func:`vectors3`, and every vector non-zero: where a direction is needed, the zero
    vector has none (``ValueError`` ``"{name}: element i is the zero vector; ... needs
    {what}"``).  Tiny vectors pass (1e-300 has a direction; callers normalise by the
    largest component first where they need to)."""
    arr = vectors3(x, name, unit)
    zero = ~np.any(arr != 0.0, axis=-1)
    if np.any(zero):
        idx = np.unravel_index(int(np.flatnonzero(zero)[0]), zero.shape)
        where = ("" if zero.ndim == 0 else
                 f"element {int(idx[0]) if zero.ndim == 1 else tuple(map(int, idx))} ")
        raise ValueError(f"{name}: {where}is the zero vector, which has no direction; "
                         f"{name} needs {what} (a non-zero vector)")
    return arr


def broadcast_vectors(a: np.ndarray, a_name: str, b: np.ndarray, b_name: str):
    """Two arrays of vectors broadcast against each other (read-only views), or
    ``ValueError`` ``"{a_name} {a.shape} and {b_name} {b.shape} do not broadcast"``."""
    try:
        shape = np.broadcast_shapes(a.shape, b.shape)
    except ValueError as exc:
        raise ValueError(f"{a_name} {a.shape} and {b_name} {b.shape} do not broadcast") from exc
    return np.broadcast_to(a, shape), np.broadcast_to(b, shape)


# Unit vectors are accepted within this much of norm 1 (the brief of issue 3).
UNIT_TOL = 1e-6


def unit_vectors(x, name: str) -> np.ndarray:
    """``x`` as finite float64 vectors ``(..., 3)`` of norm 1 within ``UNIT_TOL``."""
    arr = vectors3(x, name)
    norm = np.sqrt(np.einsum("...i,...i->...", arr, arr))
    bad = np.abs(norm - 1.0) > UNIT_TOL
    if np.any(bad):
        raise ValueError(f"{name}: must be unit vectors (norm within {UNIT_TOL} of 1), "
                         f"found norm {float(norm[bad].ravel()[0])!r}")
    return arr


def nonnegative(x, name: str) -> np.ndarray:
    """``x`` as a finite float64 array of values >= 0."""
    arr = finite_array(x, name)
    if np.any(arr < 0.0):
        raise ValueError(f"{name}: must be >= 0, found {float(arr[arr < 0].ravel()[0]):g}")
    return arr


def in_unit_interval(x, name: str, what: str = "") -> np.ndarray:
    """``x`` as a finite float64 array of values in [0, 1] (``what`` names them)."""
    arr = finite_array(x, name)
    bad = (arr < 0.0) | (arr > 1.0)
    if np.any(bad):
        raise ValueError(f"{name}: {what}must lie in [0, 1], found {float(arr[bad].ravel()[0]):g}")
    return arr


def scalar_out(x: np.ndarray):
    """A 0-d result as a Python float, any other as the array."""
    return float(x) if x.ndim == 0 else x


# A rotation matrix is accepted when A A^T is the identity within this (the nadir frame is
# orthonormal to ~1e-16; a looser tolerance would let a wrong frame through).
ORTHO_TOL = 1e-6


def increasing_times(t_s, name: str = "t_s") -> np.ndarray:
    """``t_s`` as a 1-D float64 array of at least 2 finite times in s, strictly increasing
    (the steps may vary): the time axis of an integral over epochs (cbers_srp.momentum)."""
    t = finite_array(t_s, name, expected="times in s")
    if t.ndim != 1:
        raise ValueError(f"{name}: expected a 1-D array of times in s, got shape {t.shape}")
    if t.size < 2:
        raise ValueError(f"{name}: an integral needs at least 2 epochs, got {t.size}")
    bad = np.flatnonzero(np.diff(t) <= 0.0)
    if bad.size:
        i = int(bad[0])
        raise ValueError(f"{name}: times must increase strictly; t[{i + 1}] = {t[i + 1]!r} "
                         f"follows t[{i}] = {t[i]!r}")
    return t


def epoch_vectors(x, name: str, n: int, unit: str) -> np.ndarray:
    """``x`` as finite float64 vectors of shape ``(n, 3)``: one vector (in ``unit``) per epoch
    of ``t_s``."""
    arr = vectors3(x, name, unit)
    if arr.shape != (n, 3):
        raise ValueError(f"{name}: expected shape ({n}, 3), one vector per epoch of t_s, "
                         f"got {arr.shape}")
    return arr


def rotation_frames(body_frame, n: int, name: str = "body_frame") -> np.ndarray:
    """``body_frame`` as ``n`` rotation matrices ``(n, 3, 3)`` (a single (3, 3) is a fixed
    attitude, broadcast): orthonormal within ``ORTHO_TOL`` and no reflection, at every epoch."""
    a = finite_array(body_frame, name, expected="rotation matrices of shape (N, 3, 3)")
    if a.shape == (3, 3):
        a = np.broadcast_to(a, (n, 3, 3))
    if a.shape != (n, 3, 3):
        raise ValueError(f"{name}: expected shape ({n}, 3, 3), one rotation per epoch of t_s "
                         f"(or (3, 3) for a fixed attitude), got {a.shape}")
    err = np.abs(np.einsum("nij,nkj->nik", a, a) - np.eye(3)).max(axis=(1, 2))
    bad = np.flatnonzero(err > ORTHO_TOL)
    if bad.size:
        i = int(bad[0])
        raise ValueError(f"{name}: not a rotation at epoch {i}: |A A^T - I| = {err[i]:.3g} "
                         f"> {ORTHO_TOL:g}")
    # det = x_b . (y_b x z_b), every epoch (a reflection passes the orthogonality test).
    det = np.einsum("ni,ni->n", a[:, 0], np.cross(a[:, 1], a[:, 2]))
    bad = np.flatnonzero(det < 0.0)
    if bad.size:
        raise ValueError(f"{name}: a reflection (det = -1) at epoch {int(bad[0])}, not a rotation")
    return a


# Numbers written as text (the command line, OMM files, the NORAD number): ASCII decimals,
# as people and files write them.  float() and int() also read '1_0' (10), ' nan ',
# 'Infinity' and the digits of other scripts ('١٠', '１０').
_DECIMAL_RE = re.compile(r"[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?", re.ASCII)
_WHOLE_RE = re.compile(r"[+-]?\d+", re.ASCII)


def decimal_text(text: str) -> float:
    """``text`` (white space around it ignored) as the float of an ASCII decimal number: an
    optional sign, digits with an optional point, an optional exponent (``10``, ``-.5``,
    ``6e2``); ``ValueError`` for anything else.  A number past float64 (``1e999``) comes
    back as an infinity, for the caller's range check to name."""
    s = text.strip()
    if not _DECIMAL_RE.fullmatch(s):
        raise ValueError(f"not an ASCII decimal number: {shown(text)}")
    return float(s)


def whole_text(text: str, most: int) -> int:
    """``text`` (white space around it ignored) as the int of ASCII digits with an optional
    sign; ``ValueError`` for anything else.  Past 18 digits the value is beyond any bound of
    this package (and, past 4300, beyond what ``int()`` reads): it comes back as
    ``most + 1`` (or ``-(most + 1)``), for the caller's range check to refuse."""
    s = text.strip()
    if not _WHOLE_RE.fullmatch(s):
        raise ValueError(f"not an ASCII whole number: {shown(text)}")
    if len(s.lstrip("+-").lstrip("0")) > 18:
        return -(most + 1) if s.startswith("-") else most + 1
    return int(s)


def env_seconds(name: str, default_s: float, most_s: float) -> float:
    """The seconds that environment variable ``name`` gives (``default_s`` when it is unset
    or blank): an ASCII decimal number greater than 0 and at most ``most_s``; anything else
    (``inf``, ``1e300``, ``0``, ``abc``) is a one-line ``ValueError`` naming the variable and
    the range."""
    raw = os.environ.get(name, "")
    if not raw.strip():
        return default_s
    try:
        t = decimal_text(raw)
    except ValueError:
        t = math.nan
    if not 0.0 < t <= most_s:  # NaN fails too
        raise ValueError(f"{name}={shown(raw.strip()[:30])}: expected seconds, a decimal number "
                         f"greater than 0 and at most {most_s:g}; set it so, or unset it for "
                         f"{default_s:g} s")
    return t


MAX_EPOCHS = 10_000_000
"""Most epochs of one time axis (a run of the torque table, a year of the seasons): a year at a
3.2 s step.  The default torque table holds about 27 float64 columns, the seasons keep the
positions, the Sun and the body frames besides (:data:`BYTES_PER_EPOCH`), so a run at the
limit needs about 4 GB; a request beyond it is refused before anything is allocated, naming
the argument, rather than failing in ``MemoryError`` half-way (issue 23 item 6)."""

BYTES_PER_EPOCH = 400
"""Bytes a run needs per epoch, rounded up: the table (27 columns of 8 bytes), the seconds and
UTC times (16) and what the seasons keep (r, v, the Sun, the shadow and the body frames: 19
more columns)."""


def _limit_text(n: float) -> str:
    return (f"{n:,.0f} epochs ({n * BYTES_PER_EPOCH / 2 ** 30:,.1f} GiB), more than the "
            f"{MAX_EPOCHS:,} of cbers_srp._validate.MAX_EPOCHS")


def epoch_count(days, step_s, days_name: str = "days", step_name: str = "step_s") -> int:
    """The epochs of a span of ``days`` days at a ``step_s`` step (both ends in), each
    checked at the edge: a finite positive number (not a string, a boolean or None), the
    count at most :data:`MAX_EPOCHS`; else ``ValueError`` naming the argument and the limit,
    before anything is allocated."""
    d = finite_float(days, days_name)
    if d <= 0:
        raise ValueError(f"{days_name}: expected a positive number of days, got {shown(days)}")
    st = finite_float(step_s, step_name)
    if st <= 0:
        raise ValueError(f"{step_name}: expected a positive number of seconds, "
                         f"got {shown(step_s)}")
    n = math.floor(d * 86400.0 / st) + 1
    if n > MAX_EPOCHS:
        raise ValueError(f"{days_name} = {d:g} at {step_name} = {st:g} s: {_limit_text(n)}; "
                         f"use a larger {step_name} or fewer {days_name}")
    return n


def check_epochs(t, name: str = "t") -> None:
    """``ValueError`` naming ``name`` when the time axis ``t`` (an array or a sequence) holds
    more than :data:`MAX_EPOCHS` epochs; nothing is allocated for a larger one."""
    n = int(t.size) if isinstance(t, np.ndarray) else (len(t) if hasattr(t, "__len__") else 1)
    if n > MAX_EPOCHS:
        raise ValueError(f"{name}: {_limit_text(n)}; split the span into runs of at most "
                         f"{MAX_EPOCHS:,} epochs")
