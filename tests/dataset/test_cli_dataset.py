"""``dmpbank info`` and ``dmpbank verify``: output and exit codes."""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Sequence
from pathlib import Path

import pytest

from dmpbank import _cli_dataset
from dmpbank.dataset import default_dataset_path, load_dataset
from dmpbank.errors import InputError


def _registered_in_cli() -> bool:
    from dmpbank import cli

    for action in cli._build_parser()._actions:
        if isinstance(action, argparse._SubParsersAction):
            return "verify" in action.choices
    return False


def main(argv: Sequence[str]) -> int:
    """``dmpbank.cli.main`` once it registers these commands; until then the same contract."""
    if _registered_in_cli():
        from dmpbank import cli

        return cli.main(list(argv))
    parser = argparse.ArgumentParser(prog="dmpbank")
    sub = parser.add_subparsers(dest="command", required=True)
    _cli_dataset.register(sub)
    args = parser.parse_args(list(argv))
    try:
        return int(args.handler(args))
    except InputError as exc:
        print(f"dmpbank: error: {exc}", file=sys.stderr)
        return 2


def test_verify_ok(good_file: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["verify", str(good_file)]) == 0
    out = capsys.readouterr().out
    assert out.startswith("OK ") and load_dataset(good_file).content_sha256 in out


def test_verify_damaged_exits_1(
    tmp_path: Path, good_file: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path = tmp_path / "short.h5"
    path.write_bytes(good_file.read_bytes()[: good_file.stat().st_size // 2])
    assert main(["verify", str(path)]) == 1
    out = capsys.readouterr().out
    assert out.startswith(f"DAMAGED {path}") and "not a readable HDF5 file" in out


def test_verify_missing_file_exits_2(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["verify", str(tmp_path / "none.h5")]) == 2
    err = capsys.readouterr().err
    assert "no dataset at" in err and "Traceback" not in err and err.count("\n") == 1
    assert main(["verify", str(tmp_path)]) == 2
    assert "is not a file" in capsys.readouterr().err


def test_info_json_is_one_document(good_file: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["info", str(good_file), "--json"]) == 0
    captured = capsys.readouterr()
    info = json.loads(captured.out)  # the whole of stdout is one JSON document
    assert {"path", "schema_version", "subtasks", "meta_parameters", "provenance"} <= set(info)
    assert len(info["subtasks"]) == 13
    assert set(info["subtasks"][0]) == {"task", "subtask", "kind", "n_records"}
    assert info["provenance"]["protocol_seed"] == 0


def test_info_table(good_file: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["info", str(good_file)]) == 0
    out = capsys.readouterr().out
    assert "schema version  1" in out
    assert any(
        line.split()[:3] == ["hammering", "hammering", "rhythmic"] for line in out.splitlines()
    )
    assert out.splitlines()[-1].split() == ["total", "25"]  # 1+2+3+1+2+3+... records


def test_info_without_a_dataset(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    import dmpbank.dataset._hdf5

    assert default_dataset_path().parts[-2:] == ("data", "default.h5")
    monkeypatch.setattr(
        dmpbank.dataset._hdf5, "default_dataset_path", lambda: tmp_path / "default.h5"
    )
    assert main(["info"]) == 2
    err = capsys.readouterr().err
    assert f"no dataset at {tmp_path / 'default.h5'}" in err
    assert "`dmpbank build` or `make dataset`" in err


def test_info_on_a_damaged_file_exits_2(
    tmp_path: Path, good_file: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path = tmp_path / "bad.h5"
    path.write_text("not hdf5")
    assert main(["info", str(path), "--json"]) == 2
    captured = capsys.readouterr()
    assert captured.out == "" and "damaged or invalid dataset" in captured.err


def test_the_bundled_dataset_verifies_and_describes_itself(
    capsys: pytest.CaptureFixture[str],
) -> None:
    assert main(["verify", str(default_dataset_path())]) == 0
    capsys.readouterr()
    assert main(["info", "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    assert info["provenance"]["protocol_seed"] == 0
    assert len(info["subtasks"]) == 13
    assert all(s["n_records"] >= 100 for s in info["subtasks"])
