"""``dmpbank synthesize OUT_DIR``: record the paper's protocol with simulated subjects."""

from __future__ import annotations

import argparse
import sys
from typing import Any

from dmpbank.errors import InputError

__all__ = ["register"]


def _run(args: argparse.Namespace) -> int:
    from dmpbank.protocol import synthesize

    for name in ("subjects", "repetitions"):
        if getattr(args, name) < 1:
            raise InputError(f"--{name} must be at least 1, got {getattr(args, name)}")
    if args.seed < 0:
        raise InputError(f"--seed must be non-negative, got {args.seed}")
    result = synthesize(
        args.out_dir,
        n_subjects=args.subjects,
        n_repetitions=args.repetitions,
        seed=args.seed,
        progress=not args.quiet,
    )
    if not args.quiet:
        print(
            f"wrote {result.n_files} C3D files ({result.n_integer} in integer storage, "
            f"{result.n_without_rests} without rests, {result.n_expected_rejects} with a long "
            f"gap) and {result.manifest_path} in {result.seconds:.1f} s",
            file=sys.stderr,
        )
    return 0


def register(subparsers: Any) -> None:
    """Add the ``synthesize`` sub-command to ``subparsers``."""
    parser = subparsers.add_parser(
        "synthesize",
        help="write the paper's protocol as synthetic C3D trials with a manifest",
        description=(
            "Simulate the paper's recording protocol (subjects x 3 tasks x 9 targets x "
            "repetitions) and write one C3D file per trial, manifest.csv and truth.json."
        ),
    )
    parser.add_argument("out_dir", metavar="OUT_DIR", help="output folder (created if missing)")
    parser.add_argument("--subjects", type=int, default=8, help="number of subjects [8]")
    parser.add_argument("--repetitions", type=int, default=2, help="repetitions per target [2]")
    parser.add_argument("--seed", type=int, default=0, help="random seed [0]")
    parser.add_argument("--quiet", action="store_true", help="no progress bar or summary")
    parser.set_defaults(handler=_run)
