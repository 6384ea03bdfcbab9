"""Small argument checks shared by the value types (private)."""

from __future__ import annotations

import numpy as np

from .errors import DimensionError, ParameterError


def finite(name: str, a: np.ndarray) -> None:
    """Raise naming ``name`` when ``a`` holds NaN or inf."""
    a = np.asarray(a)
    if a.size and not np.all(np.isfinite(a)):
        bad = int(np.size(a) - np.count_nonzero(np.isfinite(a)))
        raise ParameterError(f"{name}: {bad} value(s) are NaN or inf; expected finite numbers")


def integer_at_least(name: str, x, lo: int) -> None:
    """Raise naming ``name`` unless ``x`` is an integer (not a bool) >= ``lo``."""
    if isinstance(x, bool) or not isinstance(x, (int, np.integer)) or x < lo:
        raise ParameterError(f"{name}: expected an integer >= {lo}, found {x!r}")


def increasing_axis(name: str, a: np.ndarray, *, strict: bool = True) -> np.ndarray:
    """A 1-D finite float axis, strictly increasing."""
    a = np.asarray(a, dtype=float).reshape(-1)
    finite(name, a)
    if a.size > 1:
        d = np.diff(a)
        if (strict and np.any(d <= 0)) or (not strict and np.any(d < 0)):
            i = int(np.argmax(d <= 0 if strict else d < 0))
            raise ParameterError(
                f"{name}: expected a strictly increasing axis; value {i + 1} ({a[i + 1]:g}) "
                f"follows {a[i]:g}"
            )
    return a


def shape(name: str, a: np.ndarray, expected: tuple) -> None:
    """Raise when ``a.shape`` differs from ``expected`` (``None`` entries match anything)."""
    s = np.shape(a)
    if len(s) != len(expected) or any(e is not None and e != x for e, x in zip(expected, s)):
        exp = "(" + ", ".join("n" if e is None else str(e) for e in expected) + ")"
        raise DimensionError(f"{name}: expected shape {exp}, found {s}")


def frozen(a: np.ndarray) -> np.ndarray:
    """A read-only copy (value types never share writable buffers with callers)."""
    a = np.array(a, copy=True)
    a.flags.writeable = False
    return a
