"""Command-line interface: parse, call one library function, write.

Each sub-command lives in a small private module that exposes ``register(subparsers)``; the
handler it installs returns an exit code. Bad input (:class:`~dmpbank.errors.InputError`) is
reported on one line with exit code 2 and no traceback.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence

from dmpbank import __version__
from dmpbank.errors import InputError

__all__ = ["main"]


def _build_parser() -> argparse.ArgumentParser:
    from dmpbank import (
        _cli_dataset,
        _cli_evaluate,
        _cli_plan,
        _cli_residuals,
        _cli_synthesize,
    )

    parser = argparse.ArgumentParser(
        prog="dmpbank",
        description="Learning-by-demonstration motion planning with a dataset of DMPs.",
    )
    parser.add_argument("--version", action="version", version=f"dmpbank {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True
    for module in (
        _cli_synthesize,
        _cli_residuals,
        _cli_plan,
        _cli_dataset,
        _cli_evaluate,
    ):
        module.register(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the ``dmpbank`` command line; return the exit code."""
    parser = _build_parser()
    args = parser.parse_args(argv)
    try:
        code = args.handler(args)
    except InputError as exc:
        print(f"dmpbank: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("dmpbank: interrupted", file=sys.stderr)
        return 130
    return int(code or 0)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
