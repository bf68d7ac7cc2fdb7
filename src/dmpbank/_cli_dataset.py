"""``dmpbank info [DATASET] [--json]`` and ``dmpbank verify DATASET``."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

__all__ = ["register"]


def register(subparsers: Any) -> None:
    """Add the ``info`` and ``verify`` sub-commands to an argparse sub-parsers object."""
    info = subparsers.add_parser(
        "info",
        help="summarise a dataset file (sub-tasks, records, meta-parameters, provenance)",
        description=(
            "Summarise a dataset file after verifying it. Without DATASET, the bundled "
            "default dataset. With --json, one JSON document on stdout with the keys path, "
            "schema_version, content_sha256, software_version, subtasks, meta_parameters, "
            "provenance."
        ),
    )
    info.add_argument("dataset", nargs="?", default=None, metavar="DATASET")
    info.add_argument("--json", action="store_true", help="print one JSON document")
    info.set_defaults(handler=_info)
    verify = subparsers.add_parser(
        "verify",
        help="check a dataset file for damage (exit 0 OK, 1 damaged, 2 no such file)",
        description=(
            "Check a dataset file: HDF5 structure, format and schema version, all 13 point "
            "clouds with their columns and DMP variants, shapes, fletcher32 checksums and the "
            "content hash. Exit 0 and print OK with the hash; exit 1 and print each problem."
        ),
    )
    verify.add_argument("dataset", metavar="DATASET")
    verify.set_defaults(handler=_verify)


def _dataset_path(given: str | None) -> Path:
    from dmpbank.dataset import dataset_path

    return dataset_path(given)


def _info(args: argparse.Namespace) -> int:
    from dmpbank.dataset import dataset_info

    info = dataset_info(_dataset_path(args.dataset))
    if args.json:
        sys.stdout.write(json.dumps(info, indent=2, allow_nan=False) + "\n")
        return 0
    print(f"dataset         {info['path']}")
    print(f"schema version  {info['schema_version']}")
    print(f"content sha256  {info['content_sha256']}")
    print(f"written by      dmpbank {info['software_version']}")
    for key, value in sorted(info["provenance"].items()):
        if key != "software_version":
            print(f"  {key}: {_short(value)}")
    print()
    rows = [(s["task"], s["subtask"], s["kind"], str(s["n_records"])) for s in info["subtasks"]]
    header = ("task", "subtask", "kind", "records")
    widths = [max(len(r[i]) for r in [header, *rows]) for i in range(4)]
    for row in [header, *rows]:
        print("  ".join(c.ljust(w) for c, w in zip(row[:3], widths[:3], strict=True)), end="  ")
        print(row[3].rjust(widths[3]))
    total = sum(s["n_records"] for s in info["subtasks"])
    print(f"{'total'.ljust(sum(widths[:3]) + 4)}  {str(total).rjust(widths[3])}")
    return 0


def _short(value: Any, limit: int = 70) -> str:
    text = value if isinstance(value, str) else json.dumps(value)
    return text if len(text) <= limit else text[: limit - 3] + "..."


def _verify(args: argparse.Namespace) -> int:
    from dmpbank.dataset import verify_dataset

    report = verify_dataset(args.dataset)
    if report.ok:
        print(f"OK {report.computed_sha256} {report.path}")
        return 0
    print(f"DAMAGED {report.path}: {len(report.problems)} problem(s)")
    for problem in report.problems:
        print(f"  - {problem}")
    return 1
