#!/usr/bin/env python3
"""pendular, YADE and LIGGGHTS on the same packing, interleaved in one run (issue 6).

    python3 benchmarks/side_by_side.py [--sizes 1000 8000 64000] [--cases dry wet] [--workers 1 2]
        [--codes pendular yade liggghts] [--warmup 100] [--particle-steps 5e6] [--min-steps 200]
        [--yade-max-n 64000] [--tables DIR] [--repeats 1] [--out benchmarks/results/side_by_side.json]

Every code runs the same packing file (``benchmarks/packings/table1_N<N>.csv``; 64000 =
the 8000 packing tiled 2x2x2, made by ``make_packings.py``), the same contact law and
parameters (kn = 1e7 * 4 R1 R2/(R1+R2) N/m, kt/kn = 0.21, 20 deg, 2500 kg/m3), dt = 7e-7 s,
fixed periodic cell, ``--warmup`` untimed steps, then the same timed step count
max(--min-steps, --particle-steps / N). Damping: Cundall 0.2 in pendular and YADE; LIGGGHTS
has none and uses viscous contact damping (see ``peers/liggghts_bench.py``). Wet: pendular
exact Laplace-Young bridges (table) at uc = 10 kPa, theta = 10 deg, distant bridges
(rule ``equilibrium``); YADE the same physics from table files written by pendular's own
solver (``pendular.export.yade_tables``; falls back to YADE's solver script when pendular's
Python package is not importable); LIGGGHTS its closed-form easo model, bridges at contacts.

For each (N, case, workers) the codes run one after the other (order rotated between
repeats), so the machine's load is shared alike; the load average is recorded with each
run. pendular's side is the ``side_bench`` binary of pendular-core (built here with
``cargo bench --no-run``), which also reports CPU time, the stage split and memory. A code
that is not installed is skipped with a message. Output: ``--out`` (JSON, written
atomically) and the same name with ``.md`` (rates and ratios).
"""

import argparse
import json
import os
import shutil
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.abspath(os.path.join(HERE, ".."))
sys.path.insert(0, os.path.join(HERE, "peers"))
sys.path.insert(0, os.path.join(HERE, "packings"))
import run_peers  # noqa: E402

DEFAULT_TABLES = os.path.join(HERE, "peers", "tables_theta10_pendular")


def side_bench_binary():
    """Build pendular-core's side_bench (release) and return its path."""
    if shutil.which("cargo") is None:
        return None
    res = subprocess.run(
        [
            "cargo",
            "bench",
            "-p",
            "pendular-core",
            "--bench",
            "side_bench",
            "--no-run",
            "--message-format=json",
        ],
        cwd=ROOT,
        capture_output=True,
        text=True,
    )
    exe = None
    for line in res.stdout.splitlines():
        try:
            msg = json.loads(line)
        except ValueError:
            continue
        if (
            msg.get("reason") == "compiler-artifact"
            and msg.get("target", {}).get("name") == "side_bench"
            and msg.get("executable")
        ):
            exe = msg["executable"]
    if exe is None:
        sys.stderr.write(res.stderr[-3000:])
    return exe


def run_pendular(exe, packing, case, workers, warmup, steps, cache):
    if exe is None:
        return {"code": "pendular", "skipped": "cargo or the side_bench binary is not available"}
    cmd = [
        exe,
        packing,
        case,
        "--threads",
        str(workers),
        "--warmup",
        str(warmup),
        "--steps",
        str(steps),
        "--cache",
        cache,
    ]
    t0 = time.time()
    res = subprocess.run(cmd, capture_output=True, text=True)
    out = run_peers.json_line(res.stdout, "pendular")
    if res.returncode != 0 or out is None:
        return {
            "code": "pendular",
            "case": case,
            "error": "rc=%d" % res.returncode,
            "command": " ".join(cmd),
            "tail": res.stdout[-1500:] + res.stderr[-1500:],
        }
    out["command"] = " ".join(cmd)
    out["process_wall_s"] = time.time() - t0
    return out


def make_tables(folder):
    """YADE table files at theta = 10 deg over the benchmark's uc* band, from pendular's solver.

    Returns (folder used, maker). When pendular's Python package is not importable, falls
    back to the peers' folder made by YADE's own solver script (``peers/yade_ly_tables.py``),
    and says so in the result file."""
    if os.path.exists(os.path.join(folder, "M(r=10)")):
        return folder, "existing"
    # uc* = uc R2 / gamma is in [17.1, 20.6] for R in [0.125, 0.15] mm at 10 kPa; the band
    # [16, 22] with 7 suctions and 80 distances per file matches the peers' interim tables.
    cmd = [
        sys.executable,
        "-m",
        "pendular.export.yade_tables",
        folder,
        "--theta-deg",
        "10",
        "--uc-star-min",
        "16",
        "--uc-star-max",
        "22",
        "--n-uc",
        "7",
        "--n-distances",
        "80",
    ]
    res = subprocess.run(cmd, capture_output=True, text=True)
    if res.returncode == 0:
        return folder, "pendular.export.yade_tables"
    sys.stderr.write(
        "pendular exporter failed (%s); using YADE's solver script\n" % res.stderr[-500:]
    )
    other = os.path.join(HERE, "peers", "tables_theta10")
    if not os.path.exists(os.path.join(other, "M(r=10)")):
        py = "/usr/bin/python3" if os.path.exists("/usr/bin/python3") else sys.executable
        subprocess.run([py, os.path.join(HERE, "peers", "yade_ly_tables.py"), other], check=True)
    return other, "yade_ly_tables.py (YADE's solver script)"


def rate(results, code, n, case, w):
    for r in results:
        if (
            r.get("code"),
            r.get("n_requested"),
            r.get("case_requested"),
            r.get("workers_requested"),
        ) == (code, n, case, w) and "particle_steps_per_s" in r:
            return r["particle_steps_per_s"]
    return None


def best(results, code, n, case, workers):
    vals = [v for v in (rate(results, code, n, case, w) for w in workers) if v is not None]
    return max(vals) if vals else None


def markdown(results, sizes, cases, workers):
    """Best over repeats per cell (other jobs on a shared machine only ever slow a run down,
    as in ``run_peers.py``), then the ratios pendular / peer at the best worker count."""
    med = {}
    for r in results:
        if "particle_steps_per_s" in r:
            key = (r["code"], r["n_requested"], r["case_requested"], r["workers_requested"])
            med.setdefault(key, []).append(r["particle_steps_per_s"])
    med = {k: max(v) for k, v in med.items()}
    flat = [
        {
            "code": k[0],
            "n_requested": k[1],
            "case_requested": k[2],
            "workers_requested": k[3],
            "particle_steps_per_s": v,
        }
        for k, v in med.items()
    ]
    cols = ["%s, %d w" % (c, w) for c in cases for w in workers]
    lines = ["| code | N | " + " | ".join(cols) + " |", "|---" * (2 + len(cols)) + "|"]
    for code in ("pendular", "yade", "liggghts"):
        for n in sizes:
            cells = []
            for c in cases:
                for w in workers:
                    v = rate(flat, code, n, c, w)
                    cells.append("%.3g" % v if v is not None else "-")
            if any(x != "-" for x in cells):
                lines.append("| %s | %d | %s |" % (code, n, " | ".join(cells)))
    lines += [
        "",
        "Ratios pendular / peer, each code at its best worker count:",
        "",
        "| N | case | pendular / LIGGGHTS | pendular / YADE |",
        "|---|---|---|---|",
    ]
    for n in sizes:
        for c in cases:
            p = best(flat, "pendular", n, c, workers)
            lg = best(flat, "liggghts", n, c, workers)
            yd = best(flat, "yade", n, c, workers)
            f = lambda a, b: "%.2f" % (a / b) if a and b else "-"  # noqa: E731
            lines.append("| %d | %s | %s | %s |" % (n, c, f(p, lg), f(p, yd)))
    return "\n".join(lines) + "\n"


def main(argv=None):
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--sizes", type=int, nargs="+", default=[1000, 8000, 64000])
    ap.add_argument("--cases", nargs="+", default=["dry", "wet"], choices=["dry", "wet"])
    ap.add_argument("--workers", type=int, nargs="+", default=[1, 2])
    ap.add_argument(
        "--codes",
        nargs="+",
        default=["pendular", "yade", "liggghts"],
        choices=["pendular", "yade", "liggghts"],
    )
    ap.add_argument("--warmup", type=int, default=100)
    ap.add_argument(
        "--particle-steps", type=float, default=5e6, help="timed particle-steps per run"
    )
    ap.add_argument("--min-steps", type=int, default=200)
    ap.add_argument("--yade-max-n", type=int, default=64000, help="skip YADE above this N")
    ap.add_argument("--repeats", type=int, default=1)
    ap.add_argument(
        "--tables", default=DEFAULT_TABLES, help="folder of YADE capillary files M(r=X)"
    )
    ap.add_argument(
        "--cache",
        default=os.path.join(ROOT, "target", "bridge_tables"),
        help="pendular's bridge-table cache folder",
    )
    ap.add_argument("--out", default=os.path.join(HERE, "results", "side_by_side.json"))
    a = ap.parse_args(argv)

    import make_packings  # noqa: E402

    exe = side_bench_binary() if "pendular" in a.codes else None
    info = run_peers.machine()
    info["loadavg_start"] = os.getloadavg()
    if "yade" in a.codes and "wet" in a.cases and shutil.which("yade"):
        a.tables, info["yade_tables"] = make_tables(a.tables)
    results = []
    order = list(a.codes)
    for rep in range(a.repeats):
        for n in a.sizes:
            packing = make_packings.make(n, 1, False)
            steps = max(a.min_steps, int(round(a.particle_steps / n)))
            for case in a.cases:
                for w in a.workers:
                    for code in order:
                        load = os.getloadavg()
                        if code == "pendular":
                            r = run_pendular(exe, packing, case, w, a.warmup, steps, a.cache)
                        elif code == "yade":
                            if n > a.yade_max_n:
                                r = {"code": "yade", "skipped": "N > --yade-max-n"}
                            else:
                                r = run_peers.run_yade(packing, case, w, a.warmup, steps, a.tables)
                        else:
                            r = run_peers.run_liggghts(packing, case, w, a.warmup, steps)
                        r.update(
                            {
                                "n_requested": n,
                                "case_requested": case,
                                "workers_requested": w,
                                "repeat": rep,
                                "loadavg_before": load,
                            }
                        )
                        results.append(r)
                        print(
                            json.dumps(
                                {
                                    k: r.get(k)
                                    for k in (
                                        "code",
                                        "n_requested",
                                        "case_requested",
                                        "workers_requested",
                                        "particle_steps_per_s",
                                        "skipped",
                                        "error",
                                        "loadavg_before",
                                    )
                                }
                            ),
                            flush=True,
                        )
        order = order[1:] + order[:1]
    info["loadavg_end"] = os.getloadavg()
    os.makedirs(os.path.dirname(os.path.abspath(a.out)), exist_ok=True)
    run_peers.atomic_write(
        a.out, json.dumps({"machine": info, "args": vars(a), "results": results}, indent=1) + "\n"
    )
    md = markdown(results, a.sizes, a.cases, a.workers)
    run_peers.atomic_write(os.path.splitext(a.out)[0] + ".md", md)
    print(md)


if __name__ == "__main__":
    main()
