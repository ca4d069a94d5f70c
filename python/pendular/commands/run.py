"""`pendular run <config> [--out DIR] [--quick] [--resume]`: run a documented experiment
config (``experiments/*.toml``) through the staged runner."""

from __future__ import annotations


def add_parser(sub):
    from pendular.experiments.runner import add_run_arguments

    return add_run_arguments(
        sub.add_parser(
            "run",
            help="run an experiment config (experiments/*.toml)",
            description="Run an experiment config file; see experiments/*.toml for the keys.",
        )
    )


def main(args) -> int:
    from pendular.experiments.runner import run_command

    return run_command(args)
