"""Running a campaign's runs on Dask (or any ``concurrent.futures.Executor``).

Each run is an ordinary experiment run (``pendular.experiments.runner.Runner``) in its
own folder ``DIR/runs/<run_id>``, always started with ``resume=True``: a fresh folder
starts from the beginning, a folder with a checkpoint continues from it. That one rule
is what makes a task that Dask reschedules after its worker died, a campaign resumed
after a kill, and an uninterrupted campaign give the same results.

Files the campaign adds to a run folder: ``statepoint.json`` (the run's parameters,
before it starts), ``run.log`` (what the experiment printed), ``status.json``
(``running``/``ok``/``failed``, the attempts with the worker and the checkpoint step
each resumed from, the run's wall time, the last attempt's time in the worker),
``error.txt`` (the traceback of a failed run).
"""

from __future__ import annotations

import concurrent.futures as cf
import contextlib
import os
import socket
import sys
import threading
import time
import traceback
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, TextIO, TypeAlias, TypeGuard

from .. import config as C
from ..io.atomic import write_json, write_text
from ..progress import Progress

if TYPE_CHECKING:
    from distributed import Client

#: Where a campaign's runs go: a ``dask.distributed.Client`` or any
#: ``concurrent.futures.Executor``.
ExecutorLike: TypeAlias = "Client | cf.Executor"

__all__ = ["RunTask", "RunResult", "run_task", "run_state", "default_workers", "available_cores"]

RUN_DIR = "runs"


@dataclass(frozen=True)
class RunTask:
    """What a worker needs to do one run (picklable; no Config object: the worker reads
    and checks the config itself, and refuses a different resolved config).

    base: the base config file [path]. quick: apply its ``[quick]``. overrides:
    ``{"section.key": value}``. folder: the run folder [path]. run_id, config_sha256:
    the expected identity. threads: RAYON_NUM_THREADS for the run (None: leave it).
    """

    base: str
    quick: bool
    overrides: dict[str, Any]
    folder: str
    run_id: str
    config_sha256: str
    threads: int | None = None


@dataclass(frozen=True)
class RunResult:
    """The outcome of one run.

    run_id: its folder name. status: ``"ok"`` or ``"failed"``. wall_s: the run's wall
    time [s] (its ``run.json`` total when finished: time before a resume included).
    error: ``"<Exception>: <message>"`` ("" when ok). traceback: the formatted traceback
    ("" when ok). attempts: how many times a worker started it. skipped: finished
    before this campaign call (not run again).
    """

    run_id: str
    status: str
    wall_s: float
    error: str = ""
    traceback: str = ""
    attempts: int = 0
    skipped: bool = False


def available_cores() -> int:
    """The cores this process may run on (its CPU affinity), at least 1."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except (AttributeError, OSError):
        return max(1, os.cpu_count() or 1)


def default_workers(threads_per_run: int) -> int:
    """Worker processes for a local cluster: as many runs as fit in the cores."""
    return max(1, available_cores() // threads_per_run)


def _read_json(path: Path) -> Any:
    import json

    try:
        return json.loads(path.read_text())
    except (OSError, ValueError):
        return None


def run_state(folder: Path) -> str:
    """``"new"`` (nothing there), ``"ok"`` (finished), ``"failed"`` (recorded as failed),
    or ``"interrupted"`` (started, not finished)."""
    folder = Path(folder)
    status = _read_json(folder / "status.json")
    if status is not None and status.get("status") in ("ok", "failed"):
        return str(status["status"])
    started = (
        (folder / "state" / "checkpoint.json").exists()
        or (folder / "timeseries.csv").exists()
        or status is not None
    )
    return "interrupted" if started else "new"


class _ThreadRouted:
    """A stand-in for sys.stdout/stderr that writes to this thread's target, else to
    the stream it replaced: runs in the threads of one process (a thread pool executor,
    a Dask worker with several threads) each keep their own log."""

    def __init__(self, fallback: TextIO) -> None:
        self._fallback = fallback
        self._local = threading.local()

    def _target(self) -> TextIO:
        target: TextIO | None = getattr(self._local, "target", None)
        return target or self._fallback

    def write(self, text: str) -> int:
        return self._target().write(text)

    def flush(self) -> None:
        self._target().flush()

    def isatty(self) -> bool:
        return False

    def __getattr__(self, name: str) -> Any:
        return getattr(self._target(), name)


_ROUTE_LOCK = threading.Lock()


@contextlib.contextmanager
def _output_to(stream: TextIO) -> Iterator[None]:
    """Send this thread's sys.stdout and sys.stderr writes to ``stream``."""
    routers: list[_ThreadRouted] = []
    with _ROUTE_LOCK:
        for name in ("stdout", "stderr"):
            current = getattr(sys, name)
            if not isinstance(current, _ThreadRouted):
                current = _ThreadRouted(current)
                setattr(sys, name, current)
            routers.append(current)
    for r in routers:
        r._local.target = stream
    try:
        yield
    finally:
        for r in routers:
            r._local.target = None


def run_task(task: RunTask) -> RunResult:
    """Do (or resume) one run in its folder; never raises for a failed run: the
    exception and its traceback are recorded in ``status.json`` and ``error.txt`` and
    returned, so that the other runs go on."""
    folder = Path(task.folder)
    folder.mkdir(parents=True, exist_ok=True)
    status = _read_json(folder / "status.json") or {}
    attempts = list(status.get("attempts", []))
    marker = _read_json(folder / "state" / "checkpoint.json")
    attempts.append(
        {
            "worker": f"{socket.gethostname()}:{os.getpid()}",
            "started_utc": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
            "started_unix_s": time.time(),
            "resumed_from_step": None if marker is None else int(marker["step"]),
        }
    )
    write_json(folder / "status.json", {"status": "running", "attempts": attempts})
    if (folder / "error.txt").exists():
        (folder / "error.txt").unlink()
    t0, cpu0 = time.monotonic(), time.process_time()
    try:
        if task.threads is not None:
            # Read by the engine's thread pool when the process first builds one; a
            # worker started by `pendular campaign` has it in its environment already.
            os.environ["RAYON_NUM_THREADS"] = str(task.threads)
        from ..experiments.runner import Runner, get_experiment

        cfg = C.load_config(task.base, quick=task.quick, overrides=task.overrides)
        if cfg.sha256 != task.config_sha256:
            raise C.ConfigError(
                f"{task.base}: this worker resolves run {task.run_id} to another "
                "configuration than the client did (a different pendular version or "
                "base file on the worker?)"
            )
        # The drivers' progress lines go to the run's own log, not the worker's output.
        # The folder is the campaign's own (named by the config's hash, holding the
        # statepoint and the log before the run starts): force past the runner's refusal
        # of non-empty folders that are not yet run folders.
        with open(folder / "run.log", "a", encoding="utf-8") as logf, _output_to(logf):
            Runner(
                get_experiment(cfg.experiment)(cfg), folder, resume=True, quiet=True, force=True
            ).run()
    except Exception as exc:
        wall = time.monotonic() - t0
        tb = traceback.format_exc()
        error = f"{type(exc).__name__}: {exc}"
        write_text(folder / "error.txt", tb)
        write_json(
            folder / "status.json",
            {"status": "failed", "attempts": attempts, "wall_s": wall, "error": error},
        )
        return RunResult(task.run_id, "failed", wall, error, tb, len(attempts))
    run = _read_json(folder / "run.json") or {}
    wall = float(run.get("wall_s", {}).get("total", time.monotonic() - t0))
    # task_s, task_cpu_s: this attempt's whole time in the worker (config check, imports,
    # run), wall and CPU (the worker process's), for telling the campaign machinery's
    # overhead from the runs' own time.
    write_json(
        folder / "status.json",
        {
            "status": "ok",
            "attempts": attempts,
            "wall_s": wall,
            "task_s": time.monotonic() - t0,
            "task_cpu_s": time.process_time() - cpu0,
        },
    )

    return RunResult(task.run_id, "ok", wall, attempts=len(attempts))


def recorded_result(folder: Path, run_id: str) -> RunResult:
    """The RunResult a finished or failed run left in its folder."""
    status = _read_json(Path(folder) / "status.json") or {}
    tb = ""
    if status.get("status") == "failed" and (Path(folder) / "error.txt").exists():
        tb = (Path(folder) / "error.txt").read_text()
    return RunResult(
        run_id,
        status.get("status", "failed"),
        float(status.get("wall_s", float("nan"))),
        status.get("error", ""),
        tb,
        len(status.get("attempts", [])),
        skipped=True,
    )


def _lost(task: RunTask, exc: BaseException) -> RunResult:
    """A run whose task never returned (its workers kept dying: Dask's KilledWorker, a
    broken process pool): recorded like a failed run."""
    folder = Path(task.folder)
    status = _read_json(folder / "status.json") or {}
    error = f"{type(exc).__name__}: {exc}"
    tb = "".join(traceback.format_exception(type(exc), exc, exc.__traceback__))
    folder.mkdir(parents=True, exist_ok=True)
    write_text(folder / "error.txt", tb)
    attempts = status.get("attempts", [])
    write_json(folder / "status.json", {"status": "failed", "attempts": attempts, "error": error})
    return RunResult(task.run_id, "failed", float("nan"), error, tb, len(attempts))


def _slots(executor: ExecutorLike) -> int:
    """How many tasks ``executor`` runs at once (1 when it does not say)."""
    if _is_dask_client(executor):
        try:
            return max(1, int(sum(executor.nthreads().values())))
        except Exception:  # a scheduler that does not answer: the campaign says so later
            return 1
    return max(1, int(getattr(executor, "_max_workers", 1)))


def submit_all(
    executor: ExecutorLike,
    tasks: list[RunTask],
    quiet: bool = False,
    on_result: Callable[[RunTask, RunResult], None] | None = None,
    on_idle: Callable[[], None] | None = None,
) -> dict[str, RunResult]:
    """Run ``tasks`` on ``executor`` (a ``dask.distributed.Client`` or a
    ``concurrent.futures.Executor``); a progress bar counts finished runs.

    on_result: called in this process with each finished task and its result, as it
    comes (the campaign reads the run's tables then, while the others still run).
    on_idle: called once, as soon as fewer runs are left than the executor runs at
    once (a core is free from then on: the campaign warms up its table and figure
    libraries there rather than after the last run)."""
    results: dict[str, RunResult] = {}
    if not tasks:
        return results
    bar = Progress(len(tasks), "campaign", unit="run", quiet=quiet)
    completed: Iterable[Any]
    # Dask's or concurrent.futures' Futures (both have the .result() used below).
    futures: dict[Any, RunTask]
    slots = _slots(executor) if on_idle is not None else 0

    idle_called = False

    def maybe_idle() -> None:
        nonlocal idle_called
        if on_idle is not None and not idle_called and len(tasks) - len(results) < slots:
            idle_called = True
            on_idle()

    try:
        if _is_dask_client(executor):
            from distributed import as_completed

            futures = {
                executor.submit(run_task, t, key=f"pendular-run-{t.run_id}", pure=False): t
                for t in tasks
            }
            completed = as_completed(futures)
        else:
            futures = {executor.submit(run_task, t): t for t in tasks}
            completed = cf.as_completed(futures)
        maybe_idle()
        for fut in completed:
            task = futures[fut]
            try:
                res = fut.result()
            except Exception as exc:  # the task itself never raises: its worker died
                res = _lost(task, exc)
            results[task.run_id] = res
            bar.update(1)
            bar.set_postfix(failed=sum(r.status != "ok" for r in results.values()))
            if res.status != "ok":
                bar.write(f"run {task.run_id} failed: {res.error}")
            if on_result is not None:
                on_result(task, res)
            maybe_idle()
    except BaseException:
        bar.close(interrupted=True)
        raise
    bar.close()
    return results


def _is_dask_client(executor: object) -> TypeGuard[Client]:
    try:
        from distributed import Client
    except ImportError:
        return False
    return isinstance(executor, Client)
