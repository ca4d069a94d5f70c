"""`pendular campaign FILE [--out DIR] [--workers N] [--threads-per-run T] [--scheduler
ADDRESS] [--resume] [--dry-run]`: a parameter sweep of an experiment config on Dask
(``pendular.campaign``). The exit code is the number of failed runs (at most 125)."""

from __future__ import annotations

import argparse
from pathlib import Path


def add_parser(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> argparse.ArgumentParser:
    p = sub.add_parser(
        "campaign",
        help="run a campaign: a parameter sweep of an experiment config (campaigns/*.toml)",
        description="Expand a campaign file into runs, check every run's config, then run "
        "them on Dask (a LocalCluster, or the scheduler at --scheduler). Exit code: the "
        "number of failed runs.",
    )
    p.add_argument(
        "file", metavar="FILE", help="campaign file (TOML), e.g. campaigns/retention.toml"
    )
    p.add_argument(
        "--out", metavar="DIR", help="campaign folder (default: runs/<campaign file name>)"
    )
    p.add_argument(
        "--workers",
        type=int,
        metavar="N",
        help="worker processes of the local cluster (default: cores // threads-per-run)",
    )
    p.add_argument(
        "--threads-per-run",
        type=int,
        metavar="T",
        default=1,
        help="engine threads of each run (RAYON_NUM_THREADS; default 1); workers x "
        "threads-per-run must not exceed the cores",
    )
    p.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        help="a running Dask scheduler (tcp://host:8786) instead of a local cluster",
    )
    p.add_argument(
        "--resume",
        action="store_true",
        help="skip finished runs, continue interrupted and failed ones from their checkpoints",
    )
    p.add_argument(
        "--dry-run", action="store_true", help="expand and check the runs, print them, stop"
    )
    p.add_argument("--quick", action="store_true", help="apply the base config's [quick]")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    return p


def main(args: argparse.Namespace) -> int:
    import pendular.campaign as pc
    from pendular.campaign.spec import describe_runs

    camp = pc.load_campaign(args.file, quick=True if args.quick else None)
    out = Path(args.out) if args.out else Path("runs") / Path(args.file).stem
    if args.scheduler and args.workers is not None:
        raise ValueError("--workers: sets the local cluster's size; not with --scheduler")
    if args.scheduler is None:
        workers = (
            args.workers if args.workers is not None else pc.default_workers(args.threads_per_run)
        )
        pc.check_budget(workers, args.threads_per_run)
    if args.dry_run:
        print(
            f"{len(camp.runs)} runs of {camp.experiment} ({camp.base}"
            f"{', quick' if camp.quick else ''}) -> {out / 'runs'}/<run>:"
        )
        print(describe_runs(camp))
        return 0
    client = None
    if args.scheduler:
        from distributed import Client

        client = Client(args.scheduler)
    try:
        table = pc.run(
            camp,
            out,
            client,
            resume=args.resume,
            workers=None if args.scheduler else workers,
            threads_per_run=args.threads_per_run,
            quiet=args.quiet,
        )
    finally:
        if client is not None:
            client.close()
    return min(pc.failures(table), 125)
