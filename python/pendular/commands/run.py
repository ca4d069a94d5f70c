"""`pendular run` (filled by its issue's work)."""
from __future__ import annotations


def add_parser(sub):
    return sub.add_parser("run", help="(not yet available)")


def main(args) -> int:
    raise ValueError("'pendular run' is not available yet in this build")
