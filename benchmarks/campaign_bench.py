"""Campaign overhead: N quick runs on a W-worker LocalCluster against the ideal.

The ideal is the sum of the same runs' wall times done one after the other in this
process (``run_task``, the code a worker runs, without Dask), after a warm-up run in
the same process (imports, fonts, the capillary table cache), divided by W. The
campaign's time is that of ``pendular.campaign.run(..., workers=W)`` (what ``pendular
campaign --workers W`` calls): from the call, which starts its own LocalCluster, to its
return with the tables and figures written and the cluster closed (and again without
the cluster's start). Both sides do the same runs with the same outputs (the runs'
own figures and VTK frames included). Reported per run:

- overhead: ``(W * T_campaign - sum of single-run times) / N``, everything the
  campaign adds, including the slow-down of W runs sharing the machine;
- contention: the same tasks' times inside the workers over their times alone;
- machinery: ``(W * (T_campaign - T_start) - sum of task times in the workers) / N``,
  worker time outside the tasks, without the contention; split into Dask's dispatch
  (idle time before each task), the wait for the slowest worker at the end (the runs'
  lengths differ), and the tables, figures and client close after the last task.

    python benchmarks/campaign_bench.py [--runs 8] [--workers 2] [--repeat 2] [--json]

Prints the load average (1 min) before and after each measurement: on a shared
machine the parallel part competes with other work, the serial part much less.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import tempfile
import time
from pathlib import Path

import pendular.campaign as pc

ROOT = Path(__file__).resolve().parent.parent
BASE = ROOT / "experiments" / "isotropic_hydraulic.toml"


def _spec(n_runs: int) -> dict:
    return {"base": str(BASE), "quick": True, "seeds": list(range(1, n_runs + 1))}


def serial(camp, out: Path) -> tuple[list[float], list[float]]:
    """Each run's wall time and CPU time [s], one after the other, in this process."""
    pc.prepare(camp, out)
    tasks, _ = pc.plan(camp, out, threads_per_run=1)
    times, cpu = [], []
    for t in tasks:
        t0, c0 = time.perf_counter(), time.process_time()
        res = pc.run_task(t)
        times.append(time.perf_counter() - t0)
        cpu.append(time.process_time() - c0)
        assert res.status == "ok", res.error
    return times, cpu


class _TreeCpu:
    """CPU time [s] of this process's descendants (the forkserver, the workers),
    sampled in a thread: their list every ``scan`` s, their CPU every ``every`` s; a
    process's last sample stands for it after it exits (its last ``every`` s are
    missed). Those already running at the start count from their CPU then. ``own`` is
    the sampling thread's own CPU time, to take off this process's."""

    def __init__(self, every: float = 0.25, scan: float = 1.0):
        import threading

        import psutil

        self._me = psutil.Process()
        self._every, self._scan = every, scan
        self._procs: dict[int, psutil.Process] = {}
        self._find()
        self._start = self._sample()
        self._last = dict(self._start)
        self.own = 0.0
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._loop, daemon=True)
        self._thread.start()

    def _find(self) -> None:
        for p in self._me.children(recursive=True):
            self._procs.setdefault(p.pid, p)

    def _sample(self) -> dict[int, float]:
        import psutil

        out = {}
        for pid, p in list(self._procs.items()):
            try:
                t = p.cpu_times()
                out[pid] = t.user + t.system
            except psutil.Error:
                del self._procs[pid]
        return out

    def _loop(self) -> None:
        t0 = time.thread_time()
        last_scan = time.monotonic()
        while not self._stop.wait(self._every):
            if time.monotonic() - last_scan >= self._scan:
                self._find()
                last_scan = time.monotonic()
            self._last.update(self._sample())
        self.own = time.thread_time() - t0

    def total(self) -> float:
        self._stop.set()
        self._thread.join()
        self._last.update(self._sample())
        return sum(v - self._start.get(pid, 0.0) for pid, v in self._last.items())


def campaign(camp, out: Path, workers: int) -> dict:
    """Times of the whole campaign [s], as ``pendular campaign --workers W`` does it
    (``pendular.campaign.run`` with its own LocalCluster, started and closed inside):
    ``total``, ``start`` (until the cluster is up and the client connected: the
    dashboard message), ``tasks`` (sum of the run tasks' times inside the workers),
    ``dispatch``, ``tail`` and ``after_last_task`` (see the module docstring)."""
    marks: dict[str, float] = {}

    def log(msg: str) -> None:
        if "dashboard" in msg:
            marks["up"] = time.perf_counter()
            marks["up_unix"] = time.time()

    tree = _TreeCpu()
    t0, c0 = time.perf_counter(), time.process_time()
    table = pc.run(camp, out, workers=workers, dashboard_address=":0", quiet=True, log=log)
    total = time.perf_counter() - t0
    descendants = tree.total()
    cpu = time.process_time() - c0 - tree.own + descendants
    t_start, t_submit = marks["up"] - t0, marks["up_unix"]
    t_end = time.time()
    assert (table["status"] == "ok").all()
    by_worker: dict[str, list[tuple[float, float]]] = {}
    task_cpu = 0.0
    for f in table["folder"]:
        st = json.loads((out / f / "status.json").read_text())
        task_cpu += st["task_cpu_s"]
        a = st["attempts"][-1]
        by_worker.setdefault(a["worker"], []).append(
            (a["started_unix_s"], a["started_unix_s"] + st["task_s"])
        )
    # Idle worker time before each task (from the submission, or the worker's previous
    # task's end): Dask's dispatch; and after each worker's last task: the wait for the
    # slowest worker (the runs' lengths differ), then the tables and figures.
    dispatch = tail = 0.0
    last_end = max(e for spans in by_worker.values() for _, e in spans)
    for spans in by_worker.values():
        spans.sort()
        prev = t_submit
        for start, end in spans:
            dispatch += max(0.0, start - prev)
            prev = end
        tail += last_end - prev
    tasks = sum(e - s for spans in by_worker.values() for s, e in spans)
    return {
        "total": total,
        "start": t_start,
        "tasks": tasks,
        "dispatch": dispatch,
        "tail": tail,
        "after_last_task": t_end - last_end,
        "workers_used": len(by_worker),
        "cpu": cpu,
        "task_cpu": task_cpu,
        "sampler_cpu": tree.own,
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--runs", type=int, default=8)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--repeat", type=int, default=1)
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    os.environ["RAYON_NUM_THREADS"] = "1"
    camp = pc.parse_campaign(_spec(args.runs))
    work = Path(tempfile.mkdtemp(prefix="campaign-bench-"))
    try:
        # Warm-up: imports and the capillary table cache, outside every measurement.
        warm = pc.parse_campaign({"base": str(BASE), "quick": True, "seeds": [999]})
        serial(warm, work / "warm")
        for rep in range(args.repeat):
            load0 = os.getloadavg()[0]
            t_serial, cpu_serial = serial(camp, work / f"serial{rep}")
            load1 = os.getloadavg()[0]
            c = campaign(camp, work / f"campaign{rep}", args.workers)
            load2 = os.getloadavg()[0]
            ideal = sum(t_serial) / args.workers
            w, n = args.workers, args.runs
            result = {
                "runs": n,
                "workers": w,
                "single_run_s": [round(t, 3) for t in t_serial],
                "ideal_s": round(ideal, 3),
                "campaign_s": round(c["total"], 3),
                "cluster_start_s": round(c["start"], 3),
                "ratio": round(c["total"] / ideal, 3),
                "ratio_without_start": round((c["total"] - c["start"]) / ideal, 3),
                # everything the campaign adds to the single runs, contention included
                "overhead_per_run_s": round((w * c["total"] - sum(t_serial)) / n, 3),
                # the same tasks inside the workers, against the same tasks alone: how much
                # two runs at once slow each other down on this machine (not machinery)
                "tasks_in_workers_s": round(c["tasks"], 3),
                "contention": round(c["tasks"] / sum(t_serial), 3),
                # the worker time outside the tasks (Dask scheduling, transfers) plus the
                # tables and figures at the end, per run: the machinery alone
                "machinery_per_run_s": round((w * (c["total"] - c["start"]) - c["tasks"]) / n, 3),
                # its parts: Dask's dispatch (idle worker time before tasks), the wait for
                # the slowest worker at the end, and what follows the last task (gathering
                # the tables, drawing the figures, closing the client)
                "dispatch_per_run_s": round(c["dispatch"] / n, 3),
                "tail_per_run_s": round(c["tail"] / n, 3),
                "after_last_task_s": round(c["after_last_task"], 3),
                "workers_used": c["workers_used"],
                # CPU time [s], less sensitive to the other work on a shared machine than
                # wall time: the serial runs', the whole campaign's (this process, the
                # forkserver and the workers), the run tasks' inside the workers, and the
                # machinery's per run (the campaign's CPU outside the tasks)
                "cpu_serial_s": round(sum(cpu_serial), 3),
                "cpu_campaign_s": round(c["cpu"], 3),
                "cpu_tasks_s": round(c["task_cpu"], 3),
                "cpu_ratio": round(c["cpu"] / sum(cpu_serial), 3),
                "cpu_machinery_per_run_s": round((c["cpu"] - c["task_cpu"]) / n, 3),
                # the CPU sampler's own (in this process; taken off cpu_campaign_s)
                "cpu_sampler_s": round(c["sampler_cpu"], 3),
                "load_1min": [load0, load1, load2],
            }
            if args.json:
                print(json.dumps(result))
            else:
                r = result
                print(
                    f"[{rep + 1}/{args.repeat}] {n} runs on {w} workers: campaign "
                    f"{r['campaign_s']:.1f} s (cluster start {r['cluster_start_s']:.1f} s), ideal "
                    f"{ideal:.1f} s (single runs {sum(t_serial):.1f} s / {w}): ratio "
                    f"{r['ratio']:.2f} ({r['ratio_without_start']:.2f} without the start); "
                    f"overhead per run {r['overhead_per_run_s']:.2f} s; tasks in the workers "
                    f"{r['tasks_in_workers_s']:.1f} s (contention x{r['contention']:.2f}); "
                    f"machinery per run {r['machinery_per_run_s']:.2f} s = dispatch "
                    f"{r['dispatch_per_run_s']:.3f} + waiting for the slowest worker "
                    f"{r['tail_per_run_s']:.2f} + tables, figures, close "
                    f"{r['after_last_task_s']:.1f} s / {n} x {w} (+ rest); CPU: serial "
                    f"{r['cpu_serial_s']:.1f} s, campaign {r['cpu_campaign_s']:.1f} s (ratio "
                    f"{r['cpu_ratio']:.3f}), machinery {r['cpu_machinery_per_run_s']:.2f} s per "
                    f"run; load {load0:.1f} / {load1:.1f} / {load2:.1f}"
                )
    finally:
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main()
