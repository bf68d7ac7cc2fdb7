"""Marker maps: the protocol's roles -> a lab's C3D labels."""

from __future__ import annotations

import json
import os
import tomllib
from collections.abc import Mapping, Sequence
from pathlib import Path

from dmpbank.errors import InputError
from dmpbank.markers import BODY_ROLES, DEFAULT_MARKER_MAP, TOOL_ROLES

__all__ = ["load_marker_map", "resolve_labels"]


def load_marker_map(path: str | os.PathLike[str]) -> dict[str, str]:
    """Read a marker map file (JSON or TOML) mapping roles to a lab's labels.

    The file is a flat table ``role = "label"`` (TOML) or ``{"role": "label"}`` (JSON); a TOML file
    may instead put the table under ``[markers]``. Every body role of
    :data:`dmpbank.markers.BODY_ROLES` must be given; tool roles are optional (without them the
    orientation is the hand's).

    Parameters
    ----------
    path : str or PathLike
        ``.toml`` or ``.json``.

    Returns
    -------
    dict
        role -> label.

    Raises
    ------
    InputError
        If the file cannot be read or parsed, names an unknown role, gives a label that is not a
        non-empty string, or leaves out a body role.
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise InputError(f"{path}: cannot read marker map: {exc.strerror or exc}") from None
    except UnicodeDecodeError:
        raise InputError(f"{path}: marker map is not UTF-8 text") from None
    suffix = path.suffix.lower()
    data: object
    try:
        if suffix == ".json":
            data = json.loads(text)
        elif suffix == ".toml":
            data = tomllib.loads(text)
        else:
            raise InputError(f"{path}: marker map must be a .toml or .json file")
    except (json.JSONDecodeError, tomllib.TOMLDecodeError) as exc:
        raise InputError(f"{path}: cannot parse marker map: {exc}") from None
    if isinstance(data, dict) and set(data) == {"markers"} and isinstance(data["markers"], dict):
        data = data["markers"]
    if not isinstance(data, dict):
        raise InputError(f"{path}: marker map must be a table of role = label")
    known = set(BODY_ROLES) | set(TOOL_ROLES)
    unknown = sorted(set(data) - known)
    if unknown:
        raise InputError(
            f"{path}: unknown role(s) {', '.join(unknown)}; roles: {', '.join(sorted(known))}"
        )
    for role, label in data.items():
        if not isinstance(label, str) or not label.strip():
            raise InputError(f"{path}: role {role!r} must map to a non-empty label string")
    missing = [role for role in BODY_ROLES if role not in data]
    if missing:
        raise InputError(f"{path}: marker map lacks the role(s) {', '.join(missing)}")
    return {str(role): str(label).strip() for role, label in data.items()}


def _match(label: str, labels: Sequence[str]) -> int | None:
    """Index of ``label`` in ``labels``: exact, else a unique ``Subject:label`` match."""
    if label in labels:
        return labels.index(label)
    hits = [i for i, have in enumerate(labels) if have.rsplit(":", 1)[-1] == label]
    return hits[0] if len(hits) == 1 else None


def resolve_labels(
    labels: Sequence[str],
    roles: Sequence[str],
    marker_map: Mapping[str, str] | None = None,
    *,
    source: str | os.PathLike[str] = "recording",
    required: bool = True,
) -> dict[str, int] | None:
    """Find the column of each role's marker in a recording.

    Labels match exactly or, failing that, after a ``Subject:`` prefix (as Vicon Nexus writes).

    Parameters
    ----------
    labels : sequence of str
        The recording's marker labels.
    roles : sequence of str
        Roles to find.
    marker_map : mapping, optional
        role -> label; default :data:`dmpbank.markers.DEFAULT_MARKER_MAP`.
    source : str or PathLike
        Named in error messages (the file).
    required : bool
        If False, return None instead of raising when a role is not found.

    Returns
    -------
    dict or None
        role -> column index.

    Raises
    ------
    InputError
        If ``required`` and a role is missing from the map or the recording; the message lists
        the labels the recording has.
    """
    mapping = DEFAULT_MARKER_MAP if marker_map is None else marker_map
    found: dict[str, int] = {}
    missing: list[str] = []
    for role in roles:
        label = mapping.get(role)
        index = None if label is None else _match(label, labels)
        if index is None:
            missing.append(role if label is None else f"{label!r} (role {role})")
        else:
            found[role] = index
    if missing:
        if not required:
            return None
        raise InputError(
            f"{source}: missing marker(s) {', '.join(missing)}; the file has: "
            f"{', '.join(labels) if labels else 'no markers'}"
        )
    return found
