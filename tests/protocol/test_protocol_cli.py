"""``dmpbank synthesize`` on a tiny protocol."""

from __future__ import annotations

import argparse
import csv
from pathlib import Path

import pytest

from dmpbank import _cli_synthesize
from dmpbank.errors import InputError


def _run(argv: list[str]) -> int:
    """Parse with the sub-command alone and dispatch as ``dmpbank.cli.main`` does."""
    parser = argparse.ArgumentParser(prog="dmpbank")
    _cli_synthesize.register(parser.add_subparsers(dest="command"))
    args = parser.parse_args(argv)
    try:
        return int(args.handler(args))
    except InputError:
        return 2


def _main_or_skip(argv: list[str]) -> int:
    from dmpbank import cli

    try:
        return cli.main(argv)
    except SystemExit as exc:  # the lead has not registered the sub-command yet
        if exc.code == 2 and "synthesize" not in cli._build_parser().format_help():
            pytest.skip("dmpbank.cli does not register the synthesize sub-command yet")
        raise


def test_synthesize_tiny_protocol(tmp_path: Path) -> None:
    out = tmp_path / "demos"
    assert _run(["synthesize", str(out), "--subjects", "1", "--repetitions", "1", "--quiet"]) == 0
    with (out / "manifest.csv").open() as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == 27
    assert len(list(out.rglob("*.c3d"))) == 27
    assert (out / "truth.json").is_file()


@pytest.mark.parametrize("extra", [["--subjects", "0"], ["--repetitions", "-1"], ["--seed", "-3"]])
def test_bad_arguments_exit_2(tmp_path: Path, extra: list[str]) -> None:
    assert _run(["synthesize", str(tmp_path / "o"), *extra]) == 2


def test_output_is_a_file_exits_2(tmp_path: Path) -> None:
    target = tmp_path / "taken"
    target.write_text("")
    assert _run(["synthesize", str(target), "--subjects", "1", "--repetitions", "1"]) == 2


def test_through_dmpbank_cli_main(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "cli"
    code = _main_or_skip(["synthesize", str(out), "--subjects", "1", "--repetitions", "1"])
    assert code == 0
    assert (out / "manifest.csv").is_file()
    assert _main_or_skip(["synthesize", str(out), "--subjects", "0"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err[-1].startswith("dmpbank: error:") and "subjects" in err[-1]
