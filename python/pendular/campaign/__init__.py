"""Campaigns: parameter sweeps of an experiment config on Dask, resumable, with one tidy
table of results.

A campaign file (format: ``pendular.campaign.spec``) varies dotted config keys over a
base experiment config; every run is an ordinary experiment run
(``pendular.experiments.runner``) in ``DIR/runs/<run_id>``, ``run_id`` being a short
hash of its resolved config. ``run`` expands and checks every run before any starts,
then runs those not finished through ``dask.distributed`` (a ``LocalCluster`` by
default, or the ``Client`` / ``concurrent.futures.Executor`` given), and gathers
``DIR/summary.parquet``, ``DIR/timeseries.parquet`` and ``DIR/figures/``::

    import pendular.campaign as pc

    table = pc.run("campaigns/retention.toml", "runs/retention")   # pandas DataFrame
    res = pc.load("runs/retention")        # CampaignTables: .summary, .timeseries

    from dask.distributed import Client
    table = pc.run("campaigns/retention.toml", "runs/retention", client=Client(addr))

A failed run is recorded (status, exception, traceback) and the others go on; a run
whose worker died is rescheduled by Dask and resumes from its own checkpoint.
"""

from __future__ import annotations

import os
import sys
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any, TypeGuard

from .. import config as C
from ..io.atomic import write_json
from .execute import (
    RUN_DIR,
    ExecutorLike,
    RunResult,
    RunTask,
    available_cores,
    default_workers,
    recorded_result,
    run_state,
    run_task,
    submit_all,
)
from .results import (
    MANIFEST,
    CampaignTables,
    draw_figures,
    load,
    read_run,
    warm_up,
    write_tables,
)
from .spec import Campaign, RunSpec, load_campaign, parse_campaign, statepoint

if TYPE_CHECKING:
    from dask_jobqueue.slurm import SLURMCluster
    from distributed import Client, LocalCluster

#: What ``run`` takes as a campaign: a file, its parsed TOML (a mapping) or a Campaign.
CampaignSource = str | os.PathLike[str] | Mapping[str, Any] | Campaign

__all__ = [
    "Campaign",
    "RunSpec",
    "RunTask",
    "RunResult",
    "CampaignTables",
    "load_campaign",
    "parse_campaign",
    "run",
    "load",
    "local_cluster",
    "WORKER_PRELOAD",
    "slurm_cluster",
    "check_budget",
    "available_cores",
    "default_workers",
    "failures",
    "prepare",
    "plan",
    "finish",
    "run_state",
    "run_task",
]


def _campaign(file_or_spec: CampaignSource, quick: bool | None) -> Campaign:
    if isinstance(file_or_spec, Campaign):
        return file_or_spec
    if isinstance(file_or_spec, Mapping):
        return parse_campaign(file_or_spec, ".", quick=quick)
    return load_campaign(file_or_spec, quick=quick)


def check_budget(workers: int, threads_per_run: int, cores: int | None = None) -> None:
    """Refuse a local cluster whose runs would oversubscribe the cores: ``workers x
    threads_per_run`` at most the available cores. Raises ValueError naming both."""
    cores = available_cores() if cores is None else cores
    if (
        isinstance(threads_per_run, bool)
        or int(threads_per_run) != threads_per_run
        or threads_per_run < 1
    ):
        raise ValueError(f"--threads-per-run: is {threads_per_run!r}; valid range: integer >= 1")
    if isinstance(workers, bool) or int(workers) != workers or workers < 1:
        raise ValueError(f"--workers: is {workers!r}; valid range: integer >= 1")
    if workers * threads_per_run > cores:
        raise ValueError(
            f"--workers {workers} x --threads-per-run {threads_per_run} = "
            f"{workers * threads_per_run} threads exceeds the {cores} cores available; "
            f"valid: workers x threads-per-run <= {cores}"
        )


#: What every campaign worker imports before its first run: preloaded once in the
#: forkserver the local cluster's workers are forked from (see ``local_cluster``).
WORKER_PRELOAD = (
    "distributed",
    "pendular.campaign.execute",
    "pendular.experiments.runner",
    "pendular.plots",
    "matplotlib.pyplot",
)


#: Dask settings of the campaign's own LocalCluster. Its scheduler, nannies and workers
#: otherwise wake up many times a second for work a campaign does not need (each
#: server's event-loop tick every 20 ms, the workers' statistical profiler every 10 ms,
#: memory monitors every 100 ms, work stealing every 100 ms: a run per worker, queued
#: on the scheduler, leaves nothing to steal): about 9 % of a core while the runs go,
#: taken from them; with these, about 1 % (``benchmarks/RESULTS.md``, Campaigns). The
#: dashboard still serves the task stream and the workers' load (no profile page).
CLUSTER_CONFIG: dict[str, object] = {
    "distributed.admin.tick.interval": "500ms",
    "distributed.admin.system-monitor.interval": "2s",
    "distributed.scheduler.work-stealing": False,
    "distributed.worker.profile.enabled": False,
    "distributed.worker.memory.monitor-interval": "1s",
}


def _forkserver(preload: tuple[str, ...]) -> None:
    """Make ``preload`` the modules of this process's forkserver (no effect once it runs).

    Dask picks its own preload list the first time it asks for the forkserver context;
    asking first and replacing the list keeps its choice from overriding ours."""
    import multiprocessing

    import dask
    from distributed.utils import get_mp_context

    with dask.config.set({"distributed.worker.multiprocessing-method": "forkserver"}):
        get_mp_context()
    multiprocessing.get_context("forkserver").set_forkserver_preload(list(preload))


def local_cluster(
    workers: int | None = None,
    threads_per_run: int = 1,
    dashboard_address: str = ":8787",
    preload: tuple[str, ...] = (),
) -> LocalCluster:
    """A ``dask.distributed.LocalCluster`` for campaigns: ``workers`` processes (default:
    as many as fit the cores at ``threads_per_run`` each) of one Dask thread each (one
    run at a time), with ``RAYON_NUM_THREADS = threads_per_run`` in their environment.
    dashboard_address: where the dashboard listens (``":0"``: any free port; if the
    port asked for is taken, Dask picks another and says so). preload: modules the
    workers import before their first run, besides ``WORKER_PRELOAD`` (e.g. the
    experiment's driver, ``pendular.experiments.<name>``).

    The workers are forked from a forkserver that imported ``WORKER_PRELOAD`` and
    ``preload`` once (Dask's default starts each by ``spawn``, a fresh interpreter that
    imports them again, and closes it through the interpreter's teardown): a 2-worker
    cluster's start, first-task imports and close took 3.3-4.0 s with spawn and 2.0 s
    this way (load 2-5; ``benchmarks/RESULTS.md``, Campaigns). A worker that its nanny
    restarts later (after a crash) is started by Dask's configured method (spawn by
    default); the runs' results do not depend on how their worker was started. The
    scheduler, nannies and workers run with ``CLUSTER_CONFIG`` (fewer wake-ups while
    the runs go)."""
    import dask
    from distributed import LocalCluster

    workers = default_workers(threads_per_run) if workers is None else workers
    check_budget(workers, threads_per_run)
    _forkserver(WORKER_PRELOAD + tuple(preload))
    with dask.config.set(
        {**CLUSTER_CONFIG, "distributed.worker.multiprocessing-method": "forkserver"}
    ):
        return LocalCluster(
            n_workers=workers,
            threads_per_worker=1,
            processes=True,
            dashboard_address=dashboard_address,
            env={"RAYON_NUM_THREADS": str(threads_per_run)},
        )


def slurm_cluster(
    threads_per_run: int = 1,
    *,
    runs_per_job: int = 1,
    memory: str = "4GB",
    walltime: str = "04:00:00",
    queue: str | None = None,
    account: str | None = None,
    **kwargs: Any,
) -> SLURMCluster:
    """A ``dask_jobqueue.SLURMCluster`` whose jobs each hold ``runs_per_job`` worker
    processes of one run at a time, ``threads_per_run`` cores per run, and
    ``RAYON_NUM_THREADS`` set in the job script. Scale it (``cluster.scale(jobs=J)``
    or ``cluster.adapt(maximum_jobs=J)``) and pass ``Client(cluster)`` to ``run``.
    memory: per job (SLURM's ``--mem``). walltime: per job (``HH:MM:SS``); a run cut
    by its job's end is rescheduled and resumes from its checkpoint. Other keywords go
    to ``SLURMCluster`` (needs ``pip install 'pendular[cluster]'``)."""
    from dask_jobqueue.slurm import SLURMCluster

    if int(runs_per_job) != runs_per_job or runs_per_job < 1:
        raise ValueError(f"runs_per_job: is {runs_per_job!r}; valid range: integer >= 1")
    check_budget(1, threads_per_run, cores=threads_per_run)
    prologue = list(kwargs.pop("job_script_prologue", []))
    prologue.append(f"export RAYON_NUM_THREADS={int(threads_per_run)}")
    # One Dask thread per worker process (one run at a time: Dask gives each worker
    # cores // processes threads), while SLURM reserves every run's engine threads.
    return SLURMCluster(
        cores=int(runs_per_job),
        processes=int(runs_per_job),
        job_cpu=int(runs_per_job) * int(threads_per_run),
        memory=memory,
        walltime=walltime,
        queue=queue,
        account=account,
        job_script_prologue=prologue,
        **kwargs,
    )


def run(
    file_or_spec: CampaignSource,
    out: str | os.PathLike[str],
    client: ExecutorLike | None = None,
    *,
    resume: bool = False,
    quick: bool | None = None,
    workers: int | None = None,
    threads_per_run: int = 1,
    figures: bool = True,
    quiet: bool = False,
    log: Callable[[str], None] | None = None,
    dashboard_address: str = ":8787",
) -> Any:
    """Run a campaign; returns its summary table (a pandas DataFrame, one row per run).

    file_or_spec: a campaign file, its parsed dict (``base`` relative to the working
    directory) or a Campaign. out: the campaign folder DIR. client: a
    ``dask.distributed.Client`` or any ``concurrent.futures.Executor`` (None: a
    LocalCluster of ``workers`` processes, closed at the end). resume: skip finished
    runs and continue interrupted (or failed) ones from their checkpoints; without it a
    DIR that already holds runs of this campaign is refused. quick: override the file's
    ``quick``. threads_per_run: engine threads of each run (RAYON_NUM_THREADS).
    figures: draw ``DIR/figures``. quiet: no progress bar. log: where messages go
    (default stderr). dashboard_address: the own LocalCluster's dashboard
    (``local_cluster``).
    """
    log = log or (lambda msg: print(msg, file=sys.stderr, flush=True))
    check_budget(1, threads_per_run, cores=threads_per_run)  # an integer >= 1
    camp = _campaign(file_or_spec, quick)
    folder = prepare(camp, out, resume=resume)
    tasks, done = plan(camp, folder, threads_per_run)
    log(
        f"campaign: {len(camp.runs)} runs of {camp.experiment} in {folder / RUN_DIR}"
        f" ({len(done)} already finished, {len(tasks)} to run)"
    )
    own = own_client = None
    if client is None and tasks:
        from distributed import Client

        own = local_cluster(
            workers,
            threads_per_run,
            dashboard_address=dashboard_address,
            preload=(f"pendular.experiments.{camp.experiment}",),
        )
        client = own_client = Client(own)
    manifest = _manifest(camp)
    entries = {r["run_id"]: r for r in manifest["runs"]}
    read: dict[str, tuple[dict[str, Any], Any]] = {}

    def collect(task: RunTask, res: RunResult) -> None:
        # Each run's rows as it finishes, while the others still run.
        read[task.run_id] = read_run(folder, entries[task.run_id], manifest["parameters"])

    try:
        if _is_client(client):
            log(f"campaign: Dask dashboard {_dashboard(client)}")
        results: dict[str, RunResult] = {}
        if tasks and client is not None:  # (client is None only when nothing is to run)
            results = submit_all(
                client,
                tasks,
                quiet=quiet,
                on_result=collect,
                on_idle=lambda: warm_up(figures),
            )
    finally:
        if own is not None and own_client is not None:
            own_client.close()
            own.close()
    tables = finish(camp, folder, figures=figures, read=read)
    failed = [r for r in {**done, **results}.values() if r.status != "ok"]
    log(
        f"campaign: {len(camp.runs) - len(failed)} of {len(camp.runs)} runs ok"
        + (f", {len(failed)} failed (status and traceback in summary.parquet)" if failed else "")
        + f"; tables in {folder}"
    )
    return tables.summary


def _is_client(obj: object) -> TypeGuard[Client]:
    return hasattr(obj, "dashboard_link") and hasattr(obj, "scheduler_info")


def _dashboard(client: Client) -> str:
    """``at <address>``, or why there is none (a scheduler started without one, or
    without bokeh installed)."""
    try:
        if "dashboard" not in client.scheduler_info().get("services", {}):
            return "not served by this scheduler (no dashboard address, or bokeh missing)"
    except Exception as exc:  # an old or unusual scheduler: the link is still worth a try
        return f"at {client.dashboard_link} (unverified: {exc})"
    return f"at {client.dashboard_link}"


def _manifest(camp: Campaign) -> dict[str, Any]:
    return {
        "experiment": camp.experiment,
        "base": str(camp.base),
        "quick": camp.quick,
        "title": camp.title,
        "campaign_file": None if camp.path is None else str(Path(camp.path).resolve()),
        "parameters": {k: camp.column(k) for k in camp.varied},
        "runs": [
            {
                "run_id": s.run_id,
                "folder": f"{RUN_DIR}/{s.run_id}",
                "overrides": s.overrides,
                "parameters": statepoint(camp, s)["parameters"],
            }
            for s in camp.runs
        ],
    }


def prepare(camp: Campaign, out: str | os.PathLike[str] | None, resume: bool = False) -> Path:
    """Create DIR (checked writable), refuse it if it holds runs of this campaign and
    ``resume`` is false, write ``campaign.json`` and each run's ``statepoint.json``."""
    if out is None:
        raise ValueError("out: the campaign folder is required (e.g. runs/retention)")
    folder = C.prepare_output_dir(camp.runs[0].config, out)
    if not resume:
        started = [s for s in camp.runs if run_state(folder / RUN_DIR / s.run_id) != "new"]
        if started:
            raise C.ConfigError(
                f"{camp.path or 'campaign'}: --out {str(folder)!r} already holds "
                f"{len(started)} of this campaign's {len(camp.runs)} runs; pass --resume to "
                "skip the finished ones and continue the others, or choose another --out"
            )
    write_json(folder / MANIFEST, _manifest(camp))
    for s in camp.runs:
        rf = folder / RUN_DIR / s.run_id
        rf.mkdir(parents=True, exist_ok=True)
        write_json(rf / "statepoint.json", statepoint(camp, s))
    return folder


def plan(
    camp: Campaign, folder: Path, threads_per_run: int | None
) -> tuple[list[RunTask], dict[str, RunResult]]:
    """(tasks to run, {run_id: RunResult} of the runs already finished)."""
    tasks: list[RunTask] = []
    done: dict[str, RunResult] = {}
    for s in camp.runs:
        rf = folder / RUN_DIR / s.run_id
        if run_state(rf) == "ok":
            done[s.run_id] = recorded_result(rf, s.run_id)
            continue
        tasks.append(
            RunTask(
                str(camp.base),
                camp.quick,
                dict(s.overrides),
                str(rf.resolve()),
                s.run_id,
                s.config_sha256,
                threads_per_run,
            )
        )
    return tasks, done


def finish(
    camp: Campaign,
    folder: Path,
    figures: bool = True,
    read: Mapping[str, tuple[dict[str, Any], Any]] | None = None,
) -> CampaignTables:
    """Gather the tables (and draw the figures) of the campaign in ``folder``. read:
    runs already read (``results.read_run``), the others are read from their folders."""
    tables = write_tables(folder, _manifest(camp), read)
    if figures:
        draw_figures(tables)
    return tables


def failures(table: Any) -> int:
    """How many runs of a summary table did not finish ok."""
    return int((table["status"] != "ok").sum())
