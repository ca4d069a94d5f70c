#!/usr/bin/env python3
"""pendular's scaling: cost per step against N, 1 -> 2 thread speed-up, memory per sphere, cost split.

    python3 benchmarks/scaling.py [--tiles 1,1,1 2,1,1 ...] [--cases dry wet] [--particle-steps 4e6]
        [--min-steps 40] [--out benchmarks/results/scaling.json]

Every size is the committed 1000-sphere benchmark packing (benchmarks/packings/table1_N1000.csv)
tiled periodically NX x NY x NZ, so the local structure (pairs and bridges per sphere) is the
same at every N and the cost per particle-step shows what the code does with size alone
(memory hierarchy, neighbour search). Case, parameters and timings are those of
``side_bench`` (see ``side_by_side.py``): fixed cell, dt = 7e-7 s, wet = exact bridges at
uc = 10 kPa, theta = 10 deg, distant bridges. For each (N, case) one process times 1 and
then 2 threads from the same state; a second process with 2 threads only gives the peak
resident set (VmHWM) of one simulation. Fits: exponent b of (CPU s per step) = a N^b over
the sizes (least squares in log-log; 1 thread, CPU time, which the machine's other load
disturbs less than wall time), and the same for wall time.
"""

import argparse
import json
import math
import os
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.abspath(os.path.join(HERE, ".."))
sys.path.insert(0, HERE)
sys.path.insert(0, os.path.join(HERE, "peers"))
import run_peers  # noqa: E402
import side_by_side  # noqa: E402

DEFAULT_TILES = ["1,1,1", "2,1,1", "2,2,1", "2,2,2", "4,2,2", "4,4,2", "4,4,4", "5,5,4"]


def fit_exponent(ns, ys):
    xs = [math.log(n) for n in ns]
    ls = [math.log(y) for y in ys]
    mx, my = sum(xs) / len(xs), sum(ls) / len(ls)
    sxx = sum((x - mx) ** 2 for x in xs)
    return (
        sum((x - mx) * (y - my) for x, y in zip(xs, ls, strict=False)) / sxx
        if sxx > 0
        else float("nan")
    )


def run(exe, case, tile, threads, steps, cache, warmup):
    packing = os.path.join(ROOT, "benchmarks", "packings", "table1_N1000.csv")
    cmd = [
        exe,
        packing,
        case,
        "--threads",
        threads,
        "--warmup",
        str(warmup),
        "--steps",
        str(steps),
        "--cache",
        cache,
        "--tile",
    ] + tile.split(",")
    res = subprocess.run(cmd, capture_output=True, text=True)
    if res.returncode != 0:
        raise SystemExit("side_bench failed: %s\n%s" % (" ".join(cmd), res.stderr[-2000:]))
    return [
        json.loads(l) for l in res.stdout.splitlines() if l.startswith('{"code": "pendular"')
    ], " ".join(cmd)


def main(argv=None):
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--tiles", nargs="+", default=DEFAULT_TILES)
    ap.add_argument("--cases", nargs="+", default=["dry", "wet"], choices=["dry", "wet"])
    ap.add_argument("--particle-steps", type=float, default=4e6)
    ap.add_argument("--min-steps", type=int, default=40)
    ap.add_argument("--warmup", type=int, default=20)
    ap.add_argument("--cache", default=os.path.join(ROOT, "target", "bridge_tables"))
    ap.add_argument("--out", default=os.path.join(HERE, "results", "scaling.json"))
    a = ap.parse_args(argv)
    exe = side_by_side.side_bench_binary()
    if exe is None:
        raise SystemExit("cannot build side_bench (cargo missing?)")
    info = run_peers.machine()
    info["loadavg_start"] = os.getloadavg()
    rows = []
    for case in a.cases:
        for tile in a.tiles:
            k = [int(v) for v in tile.split(",")]
            n = 1000 * k[0] * k[1] * k[2]
            steps = max(a.min_steps, int(round(a.particle_steps / n)))
            timed, cmd = run(exe, case, tile, "1,2", steps, a.cache, a.warmup)
            mem, mem_cmd = run(exe, case, tile, "2", a.min_steps // 4 or 1, a.cache, 1)
            one, two = timed[0], timed[1]
            row = {
                "case": case,
                "n": n,
                "tile": tile,
                "steps": steps,
                "command": cmd,
                "memory_command": mem_cmd,
                "cpu_s_per_step_1t": one["cpu_s"] / steps,
                "wall_s_per_step_1t": one["wall_s"] / steps,
                "wall_s_per_step_2t": two["wall_s"] / steps,
                "cpu_s_per_step_2t": two["cpu_s"] / steps,
                "speedup_wall": one["wall_s"] / two["wall_s"],
                "rate_1t": one["particle_steps_per_s"],
                "rate_2t": two["particle_steps_per_s"],
                "rate_cpu_1t": one["particle_steps_per_cpu_s"],
                "stage_s_1t": one["stage_s"],
                "stage_s_2t": two["stage_s"],
                "pairs_per_sphere": one["pairs"] / n,
                "bridges_per_sphere": one["bridges"] / n,
                "heap_bytes_per_sphere": one["memory_bytes_per_particle"],
                "vm_hwm_bytes_per_sphere": mem[0]["vm_hwm_kib"] * 1024.0 / n,
                "vm_hwm_kib": mem[0]["vm_hwm_kib"],
                "checksum_1t": one["checksum"],
                "checksum_2t": two["checksum"],
                "loadavg": one["loadavg"],
            }
            rows.append(row)
            print(
                json.dumps(
                    {
                        k2: row[k2]
                        for k2 in (
                            "case",
                            "n",
                            "rate_cpu_1t",
                            "rate_1t",
                            "rate_2t",
                            "speedup_wall",
                            "vm_hwm_bytes_per_sphere",
                            "heap_bytes_per_sphere",
                            "loadavg",
                        )
                    }
                ),
                flush=True,
            )
            if row["checksum_1t"] != row["checksum_2t"]:
                print("WARNING: 1 and 2 threads differ at N=%d %s" % (n, case), flush=True)
    info["loadavg_end"] = os.getloadavg()
    fits = {}
    for case in a.cases:
        rs = [r for r in rows if r["case"] == case]
        fits[case] = {
            "exponent_cpu_1t": fit_exponent(
                [r["n"] for r in rs], [r["cpu_s_per_step_1t"] for r in rs]
            ),
            "exponent_wall_1t": fit_exponent(
                [r["n"] for r in rs], [r["wall_s_per_step_1t"] for r in rs]
            ),
            "exponent_wall_2t": fit_exponent(
                [r["n"] for r in rs], [r["wall_s_per_step_2t"] for r in rs]
            ),
        }
    os.makedirs(os.path.dirname(os.path.abspath(a.out)), exist_ok=True)
    run_peers.atomic_write(
        a.out,
        json.dumps({"machine": info, "args": vars(a), "rows": rows, "fits": fits}, indent=1) + "\n",
    )
    lines = [
        "| case | N | p-steps/cpu-s (1 t) | p-steps/s 1 t | p-steps/s 2 t | speed-up | pairs/N | bridges/N | heap B/N | VmHWM B/N | integrate / neighbor / pair pass (1 t, % of wall) | load |",
        "|---" * 12 + "|",
    ]
    for r in rows:
        st = r["stage_s_1t"]
        tot = sum(st.values()) or 1.0
        split = " / ".join("%.0f" % (100 * st[k] / tot) for k in ("integrate", "neighbor", "pairs"))
        lines.append(
            "| %s | %d | %.3g | %.3g | %.3g | %.2f | %.2f | %.2f | %.0f | %.0f | %s | %s |"
            % (
                r["case"],
                r["n"],
                r["rate_cpu_1t"],
                r["rate_1t"],
                r["rate_2t"],
                r["speedup_wall"],
                r["pairs_per_sphere"],
                r["bridges_per_sphere"],
                r["heap_bytes_per_sphere"],
                r["vm_hwm_bytes_per_sphere"],
                split,
                r["loadavg"],
            )
        )
    lines.append("")
    for case, f in fits.items():
        lines.append(
            "%s: exponent of cost per step vs N: %.3f (CPU, 1 thread), %.3f (wall, 1 thread), %.3f (wall, 2 threads)"
            % (case, f["exponent_cpu_1t"], f["exponent_wall_1t"], f["exponent_wall_2t"])
        )
    md = "\n".join(lines) + "\n"
    run_peers.atomic_write(os.path.splitext(a.out)[0] + ".md", md)
    print(md)


if __name__ == "__main__":
    main()
