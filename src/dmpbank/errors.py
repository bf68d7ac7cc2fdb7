"""Exceptions shared by every stage of dmpbank."""

from __future__ import annotations

__all__ = ["InputError", "NotFittedError"]


class InputError(ValueError):
    """Bad input: a malformed file, an unknown id, a NaN or a wrong shape.

    The message always names the offending file or value and the problem, so the
    command-line interface can print it on one line and exit with code 2.
    """


class NotFittedError(RuntimeError):
    """An estimator was used before ``fit`` was called."""
