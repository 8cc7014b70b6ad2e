"""Argument checks shared by the public API.

Every public constructor and function validates at the boundary and raises
:class:`ValueError` naming the offending parameter and the allowed range, so
that bad input gives a clear error and never a wrong answer.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["finite", "positive", "nonnegative", "finite_array", "in_range", "time_span"]


def finite(name: str, value) -> float:
    """Return ``value`` as a float, or raise ``ValueError`` if it is not a finite real number."""
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a real number, got {value!r}") from None
    if not math.isfinite(x):
        raise ValueError(f"{name} must be finite, got {value!r}")
    return x


def positive(name: str, value) -> float:
    """Return ``value`` as a float, or raise ``ValueError`` unless it is finite and > 0."""
    x = finite(name, value)
    if x <= 0.0:
        raise ValueError(f"{name} must be positive (> 0), got {value!r}")
    return x


def nonnegative(name: str, value) -> float:
    """Return ``value`` as a float, or raise ``ValueError`` unless it is finite and >= 0."""
    x = finite(name, value)
    if x < 0.0:
        raise ValueError(f"{name} must be non-negative (>= 0), got {value!r}")
    return x


def in_range(name: str, value, low: float, high: float) -> float:
    """Return ``value`` as a float, or raise ``ValueError`` unless ``low <= value <= high``."""
    x = finite(name, value)
    if not (low <= x <= high):
        raise ValueError(f"{name} must lie in [{low:g}, {high:g}], got {value!r}")
    return x


def finite_array(name: str, value, *, shape: tuple | None = None, ndim: int | None = None) -> np.ndarray:
    """Return ``value`` as a float array, or raise ``ValueError`` if it holds NaN/inf or has the wrong shape.

    ``shape`` may contain ``None`` for a free axis; ``ndim`` checks the number of axes only.
    """
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be an array of real numbers, got {value!r}") from None
    if ndim is not None and arr.ndim != ndim:
        raise ValueError(f"{name} must have {ndim} dimension(s), got shape {arr.shape}")
    if shape is not None:
        if arr.ndim != len(shape) or any(s is not None and s != a for s, a in zip(shape, arr.shape)):
            want = "(" + ", ".join("N" if s is None else str(s) for s in shape) + ")"
            raise ValueError(f"{name} must have shape {want}, got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must contain only finite numbers (no NaN or inf)")
    return arr


def time_span(t_span, t_eval=None):
    """``((t0, t1), t_eval)`` checked: a pair of finite, different times, and samples inside it in order."""
    try:
        n_span = len(t_span)
    except TypeError:
        raise ValueError(f"t_span must be a pair (t0, t1), got {t_span!r}") from None
    if n_span != 2:
        raise ValueError(f"t_span must be a pair (t0, t1), got {t_span!r}")
    t0 = finite("t_span[0]", t_span[0])
    t1 = finite("t_span[1]", t_span[1])
    if t1 == t0:
        raise ValueError("t_span must have t1 != t0")
    if t_eval is not None:
        t_eval = finite_array("t_eval", t_eval, ndim=1)
        lo, hi = min(t0, t1), max(t0, t1)
        span = hi - lo
        if t_eval.size == 0:
            raise ValueError("t_eval must not be empty")
        if t_eval.min() < lo - 1e-12 * span or t_eval.max() > hi + 1e-12 * span:
            raise ValueError(f"t_eval must lie within t_span = ({t0:g}, {t1:g})")
        d = np.diff(t_eval) * np.sign(t1 - t0)
        if np.any(d <= 0):
            raise ValueError("t_eval must be strictly monotonic in the direction of t_span")
        t_eval = np.clip(t_eval, lo, hi)
    return (t0, t1), t_eval
