"""The ``pendular`` command line. Each subcommand lives in ``pendular.commands.<name>``
and provides ``add_parser(subparsers)`` and ``main(args) -> int``.

Exit codes: 0 success, 1 a run that did not converge or failed (``SimulationError``, a
file that cannot be written), 2 bad input (a message naming it, never a traceback),
130 interrupted (Ctrl-C).
"""

from __future__ import annotations

import argparse
import importlib
import os
import re
import sys
from typing import Any

# Subcommands, in the order ``pendular --help`` lists them.
COMMANDS = ["demo", "bridge", "capillary-state", "run", "convert", "campaign"]

# A negative number, exponent and inf/nan included: an option's value, never an option
# (argparse's own test accepts only -1 and -1.5, so `--distance -1e-6` failed).
_NEGATIVE_NUMBER = re.compile(r"^-(\d+\.?\d*([eE][-+]?\d+)?|\.\d+([eE][-+]?\d+)?|inf|nan)$", re.I)


class _Parser(argparse.ArgumentParser):
    """An ArgumentParser (and, through ``add_subparsers``, subparsers) that reads
    ``-1e-6`` as a value."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)

        self._negative_number_matcher = _NEGATIVE_NUMBER


def build_parser() -> argparse.ArgumentParser:
    from . import __version__

    parser = _Parser(
        prog="pendular",
        description="DEM for wet granular media in the pendular regime.",
    )
    parser.add_argument("--version", action="version", version=f"pendular {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name in COMMANDS:
        module = importlib.import_module(f"pendular.commands.{name.replace('-', '_')}")
        p = module.add_parser(sub)
        p.set_defaults(_main=module.main)
    return parser


def _os_message(exc: OSError) -> str:
    """``<file>: <reason>`` without Python's errno prefix."""
    reason = exc.strerror or str(exc)
    name = exc.filename if exc.filename is not None else ""
    return f"{name}: {reason}" if name else reason


def main(argv: list[str] | None = None) -> int:
    from .errors import SimulationError

    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "command", None):
        parser.print_help()
        return 2
    prefix = f"pendular {args.command}: error:"
    try:
        return int(args._main(args) or 0)
    except ValueError as exc:  # invalid user input or a corrupt file: a message
        print(f"{prefix} {exc}", file=sys.stderr)
        return 2
    except SimulationError as exc:
        print(f"{prefix} {exc}", file=sys.stderr)
        return 1
    except BrokenPipeError:
        # The reader of our output went away (`| head`): quietly stop writing.
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return 1
    except OSError as exc:  # unwritable output, a folder given as a file, ...
        print(f"{prefix} {_os_message(exc)}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print(f"pendular {args.command}: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
