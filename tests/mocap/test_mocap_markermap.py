"""Marker map files (TOML, JSON) and their errors."""

from __future__ import annotations

import json

import pytest

from dmpbank.errors import InputError
from dmpbank.markers import BODY_ROLES, DEFAULT_MARKER_MAP
from dmpbank.mocap import load_marker_map, resolve_labels

LAB = {role: f"L_{label}" for role, label in DEFAULT_MARKER_MAP.items()}


def test_toml_and_json_round_trip(tmp_path):
    toml = "\n".join(f'{role} = "{label}"' for role, label in LAB.items())
    (tmp_path / "lab.toml").write_text(toml, encoding="utf-8")
    assert load_marker_map(tmp_path / "lab.toml") == LAB
    (tmp_path / "nested.toml").write_text("[markers]\n" + toml, encoding="utf-8")
    assert load_marker_map(tmp_path / "nested.toml") == LAB
    (tmp_path / "lab.json").write_text(json.dumps(LAB), encoding="utf-8")
    assert load_marker_map(tmp_path / "lab.json") == LAB


def test_tool_roles_are_optional(tmp_path):
    body = {role: LAB[role] for role in BODY_ROLES}
    (tmp_path / "body.json").write_text(json.dumps(body), encoding="utf-8")
    assert load_marker_map(tmp_path / "body.json") == body


@pytest.mark.parametrize(
    ("content", "suffix", "match"),
    [
        ("{not json", ".json", "cannot parse"),
        ('c7 = "C7"', ".toml", "lacks the role"),
        (json.dumps({**LAB, "elbow": "X"}), ".json", "unknown role"),
        (json.dumps({**LAB, "c7": ""}), ".json", "non-empty"),
        (json.dumps({**LAB, "c7": 3}), ".json", "non-empty"),
        (json.dumps([1, 2]), ".json", "table of role"),
        ("c7: C7", ".yaml", ".toml or .json"),
    ],
)
def test_bad_marker_maps(tmp_path, content, suffix, match):
    path = tmp_path / f"bad{suffix}"
    path.write_text(content, encoding="utf-8")
    with pytest.raises(InputError, match=match) as info:
        load_marker_map(path)
    assert str(path) in str(info.value)


def test_missing_file(tmp_path):
    with pytest.raises(InputError, match="cannot read"):
        load_marker_map(tmp_path / "missing.toml")


def test_resolve_lists_the_labels_the_file_has():
    labels = ["C7", "IJ", "RSHO"]
    with pytest.raises(InputError, match=r"trial.c3d: missing marker\(s\) 'LSHO'.*C7, IJ, RSHO"):
        resolve_labels(labels, ["c7", "acromion_l"], source="trial.c3d")
    assert resolve_labels(labels, ["acromion_l"], required=False) is None
    assert resolve_labels(labels, ["c7", "acromion_r"]) == {"c7": 0, "acromion_r": 2}
    # A map without the role at all.
    with pytest.raises(InputError, match="hand_r"):
        resolve_labels(labels, ["hand_r"], {"c7": "C7"})
