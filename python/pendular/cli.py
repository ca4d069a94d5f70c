"""The ``pendular`` command line. Each subcommand lives in ``pendular.commands.<name>``
and provides ``add_parser(subparsers)`` and ``main(args) -> int``."""

from __future__ import annotations

import argparse
import importlib
import sys

# Subcommands, in the order ``pendular --help`` lists them.
COMMANDS = ["demo", "bridge", "capillary-state", "run", "campaign"]


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="pendular",
        description="DEM for wet granular media in the pendular regime.",
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name in COMMANDS:
        module = importlib.import_module(f"pendular.commands.{name.replace('-', '_')}")
        p = module.add_parser(sub)
        p.set_defaults(_main=module.main)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "command", None):
        parser.print_help()
        return 2
    try:
        return int(args._main(args) or 0)
    except ValueError as exc:  # invalid user input: a message, not a traceback
        print(f"pendular {args.command}: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
