"""Campaign overhead: N quick runs on a W-worker LocalCluster against the ideal.

The ideal is the sum of the same runs' wall times done one after the other in this
process (``run_task``, the code a worker runs, without Dask), divided by W. The
campaign's time counts from ``pendular.campaign.run`` being called to the tables and
figures being written, cluster start included, and again without the start. The
overhead per run is ``(W * T_campaign - sum of single-run times) / N``; the machinery's
own share, ``(W * T_campaign - sum of the runs' wall times inside the workers) / N``,
leaves out the slow-down of runs sharing the cores with each other and other work.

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


def serial(camp, out: Path) -> list[float]:
    """Each run's wall time, one after the other, in this process."""
    pc.prepare(camp, out)
    tasks, _ = pc.plan(camp, out, threads_per_run=1)
    times = []
    for t in tasks:
        t0 = time.perf_counter()
        res = pc.run_task(t)
        times.append(time.perf_counter() - t0)
        assert res.status == "ok", res.error
    return times


def campaign(camp, out: Path, workers: int) -> tuple[float, float, float]:
    """(wall time with cluster start, cluster start alone, sum of the runs' own wall
    times inside the workers) of the whole campaign."""
    from distributed import Client

    t0 = time.perf_counter()
    with pc.local_cluster(workers, 1, dashboard_address=":0") as lc, Client(lc) as client:
        t_start = time.perf_counter() - t0
        table = pc.run(camp, out, client, quiet=True, log=lambda m: None)
    total = time.perf_counter() - t0
    assert (table["status"] == "ok").all()
    return total, t_start, float(table["wall_s"].sum())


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
            t_serial = serial(camp, work / f"serial{rep}")
            load1 = os.getloadavg()[0]
            t_camp, t_start, in_runs = campaign(camp, work / f"campaign{rep}", args.workers)
            load2 = os.getloadavg()[0]
            ideal = sum(t_serial) / args.workers
            result = {
                "runs": args.runs,
                "workers": args.workers,
                "single_run_s": [round(t, 3) for t in t_serial],
                "ideal_s": round(ideal, 3),
                "campaign_s": round(t_camp, 3),
                "cluster_start_s": round(t_start, 3),
                "ratio": round(t_camp / ideal, 3),
                "ratio_without_start": round((t_camp - t_start) / ideal, 3),
                "overhead_per_run_s": round((args.workers * t_camp - sum(t_serial)) / args.runs, 3),
                "overhead_per_run_without_start_s": round(
                    (args.workers * (t_camp - t_start) - sum(t_serial)) / args.runs, 3
                ),
                # Time the workers spent outside the experiment runs themselves (Dask,
                # config checks, the tables and figures), per run: the machinery alone,
                # without the slow-down of two runs sharing a loaded machine.
                "runs_inside_workers_s": round(in_runs, 3),
                "machinery_per_run_s": round(
                    (args.workers * (t_camp - t_start) - in_runs) / args.runs, 3
                ),
                "load_1min": [load0, load1, load2],
            }
            if args.json:
                print(json.dumps(result))
            else:
                print(
                    f"[{rep + 1}/{args.repeat}] {args.runs} runs on {args.workers} workers: "
                    f"campaign {t_camp:.1f} s (cluster start {t_start:.1f} s), ideal "
                    f"{ideal:.1f} s (single runs {sum(t_serial):.1f} s / {args.workers}): "
                    f"ratio {result['ratio']:.2f} ({result['ratio_without_start']:.2f} "
                    f"without the start); overhead per run {result['overhead_per_run_s']:.2f}"
                    f" s ({result['overhead_per_run_without_start_s']:.2f} s without the "
                    f"start); outside the runs {result['machinery_per_run_s']:.2f} s per run "
                    f"(runs inside the workers {in_runs:.1f} s); load "
                    f"{load0:.1f} / {load1:.1f} / {load2:.1f}"
                )
    finally:
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main()
