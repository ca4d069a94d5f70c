"""`pendular run <config> [--out DIR] [--quick] [--resume]`: run a documented experiment
config (``experiments/*.toml``) through the staged runner."""

from __future__ import annotations

import argparse


def add_parser(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> argparse.ArgumentParser:
    from pendular.experiments.runner import add_run_arguments

    return add_run_arguments(
        sub.add_parser(
            "run",
            help="run an experiment config (experiments/*.toml)",
            description="Run an experiment config file; see experiments/*.toml for the keys.",
        )
    )


def main(args: argparse.Namespace) -> int:
    from pendular.experiments.runner import run_command

    return run_command(args)
