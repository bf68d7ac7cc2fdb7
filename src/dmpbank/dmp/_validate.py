"""Input checks shared by the DMP classes: every failure is an InputError naming the value."""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from dmpbank.errors import InputError, NotFittedError

FloatArray = NDArray[np.float64]

#: Fewest samples a demonstration may have (second differences need several).
MIN_SAMPLES = 5


def as_time(t: Any, name: str = "t") -> FloatArray:
    """A finite, strictly increasing 1-D time vector with at least MIN_SAMPLES samples."""
    arr = np.asarray(t, dtype=float)
    if arr.ndim != 1:
        raise InputError(f"{name} must be 1-D (n_steps,), got shape {arr.shape}")
    if arr.size < MIN_SAMPLES:
        raise InputError(f"{name} has {arr.size} samples; at least {MIN_SAMPLES} are needed")
    if not np.all(np.isfinite(arr)):
        raise InputError(f"{name} contains NaN or infinite values")
    if not np.all(np.diff(arr) > 0):
        raise InputError(f"{name} must be strictly increasing")
    return arr


def uniform_grid(t0: Any, span: Any, n_steps: Any, name: str = "t") -> FloatArray:
    """``linspace(t0, t0 + span, n_steps)``, checked through its three numbers.

    A finite ``t0``, a finite positive ``span`` and an integer ``n_steps >= MIN_SAMPLES`` make
    a valid time vector (finite, strictly increasing), so the samples need no check of their
    own; an InputError names the value otherwise.
    """
    start, width = float(t0), float(span)
    if not (np.isfinite(start) and np.isfinite(width) and width > 0):
        raise InputError(f"{name}: start {t0!r} and span {span!r} must be finite, span > 0")
    n = int(n_steps)
    if n != n_steps or n < MIN_SAMPLES:
        raise InputError(f"{name} has {n_steps!r} samples; at least {MIN_SAMPLES} are needed")
    return np.linspace(start, start + width, n)


def as_demos(y: Any, n_steps: int, name: str = "y") -> FloatArray:
    """Demonstrations as (n_demos, n_steps, n_dims), finite."""
    arr = np.asarray(y, dtype=float)
    if arr.ndim == 1:
        arr = arr[:, None]
    if arr.ndim == 2:
        arr = arr[None]
    if arr.ndim != 3:
        raise InputError(
            f"{name} must be (n_steps, n_dims) or (n_demos, n_steps, n_dims), got {arr.shape}"
        )
    if arr.shape[1] != n_steps:
        raise InputError(f"{name} has {arr.shape[1]} samples but t has {n_steps}")
    if arr.shape[2] == 0:
        raise InputError(f"{name} has no dimensions")
    if not np.all(np.isfinite(arr)):
        bad = np.argwhere(~np.isfinite(arr))[0]
        raise InputError(f"{name} contains NaN or infinite values (first at index {tuple(bad)})")
    return arr


def as_points(v: Any, n_dims: int, name: str) -> tuple[FloatArray, bool]:
    """Points as (n, n_dims) and whether the input was a single point."""
    arr = np.asarray(v, dtype=float)
    single = arr.ndim == 1
    arr2 = arr[None] if single else arr
    if arr2.ndim != 2 or arr2.shape[1] != n_dims:
        raise InputError(f"{name} must have shape ({n_dims},) or (n, {n_dims}), got {arr.shape}")
    if not np.isfinite(arr2).all():
        raise InputError(f"{name} contains NaN or infinite values")
    return arr2, single


def as_transform(value: Any, n_dims: int) -> tuple[FloatArray, FloatArray] | None:
    """An affine output map ``(R, p)``: R of shape (n_dims, n_dims), p of shape (n_dims,)."""
    if value is None:
        return None
    try:
        rot, shift = value
    except (TypeError, ValueError):
        raise InputError("transform must be a pair (R, p)") from None
    r = np.asarray(rot, dtype=float)
    t = np.asarray(shift, dtype=float)
    if r.shape != (n_dims, n_dims) or t.shape != (n_dims,):
        raise InputError(
            f"transform needs R of shape ({n_dims}, {n_dims}) and p of shape ({n_dims},), "
            f"got {r.shape} and {t.shape}"
        )
    if not (np.isfinite(r).all() and np.isfinite(t).all()):
        raise InputError("transform contains NaN or infinite values")
    return r, t


def check_fitted(obj: object, attr: str = "weights_") -> None:
    """Raise NotFittedError if ``obj`` has not been fitted."""
    if getattr(obj, attr, None) is None:
        raise NotFittedError(
            f"this {type(obj).__name__} is not fitted yet; call fit(t, y) or from_arrays() first"
        )


def check_choice(value: str, name: str, choices: tuple[str, ...]) -> str:
    """Raise InputError unless ``value`` is one of ``choices``."""
    if value not in choices:
        raise InputError(f"{name}={value!r} is not one of {', '.join(map(repr, choices))}")
    return value


def check_positive(value: float, name: str) -> float:
    """Raise InputError unless ``value`` is a finite positive number."""
    v = float(value)
    if not (np.isfinite(v) and v > 0):
        raise InputError(f"{name} must be a finite positive number, got {value!r}")
    return v
