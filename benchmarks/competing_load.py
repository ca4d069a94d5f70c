"""Threads under a competing load (issue 13, section 1): pendular's side-bench case at 1, 2
and 3 threads, on an otherwise idle machine and with a busy process pinned to one core.

    python3 benchmarks/competing_load.py [--sizes 4000 8000] [--cases dry wet]
        [--threads 1,2,3] [--repeats 2] [--bench BIN [BIN ...]] [--out FILE.json]

Each repeat runs every binary (default: the side_bench of this checkout, built by cargo;
pass an older build too to compare) idle, then with the busy loop (``taskset -c 0``
on a Python ``while True``, started by this script and stopped by its pid). Reported per
run: wall time of the timed steps for each thread count, the ratios t(2)/t(1) and
t(3)/t(2), and whether the checksums of all thread counts agree (same bits). The issue's
targets under the busy core: t(2)/t(1) <= 1.1 and t(3)/t(2) <= 1.1; idle: no loss.
N = 4000 is the 1000-sphere Table 1 packing tiled 2 x 2 x 1, N = 8000 the 8000 one.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PACKINGS = {
    1000: ("table1_N1000.csv", None),
    4000: ("table1_N1000.csv", (2, 2, 1)),
    8000: ("table1_N8000.csv", None),
    64000: ("table1_N8000.csv", (2, 2, 2)),
}


def build_bench() -> str:
    """Build the side bench and return its executable."""
    out = subprocess.run(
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
        check=True,
        capture_output=True,
        text=True,
    ).stdout
    for line in out.splitlines():
        msg = json.loads(line)
        if msg.get("reason") == "compiler-artifact" and msg.get("executable"):
            if msg["target"]["name"] == "side_bench":
                return msg["executable"]
    raise SystemExit("side_bench executable not found in cargo's output")


def run_bench(binary: str, n: int, case: str, threads: str, cache: Path) -> list[dict]:
    name, tiles = PACKINGS[n]
    steps = max(200, int(5e6 / n))
    cmd = [binary, str(ROOT / "benchmarks" / "packings" / name), case]
    cmd += ["--threads", threads, "--warmup", "100", "--steps", str(steps)]
    cmd += ["--cache", str(cache)]
    if tiles:
        cmd += ["--tile", *map(str, tiles)]
    out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
    return [json.loads(line) for line in out.splitlines() if line.startswith("{")]


def busy_core(cpu: int) -> subprocess.Popen:
    return subprocess.Popen(["taskset", "-c", str(cpu), sys.executable, "-c", "while True: pass"])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", type=int, nargs="+", default=[4000, 8000])
    ap.add_argument("--cases", nargs="+", default=["dry", "wet"])
    ap.add_argument("--threads", default="1,2,3")
    ap.add_argument("--repeats", type=int, default=2)
    ap.add_argument("--bench", nargs="+", help="side_bench executables to compare")
    ap.add_argument("--busy-cpu", type=int, default=0)
    ap.add_argument("--cache", type=Path, default=Path("/tmp/pendular-bench-cache"))
    ap.add_argument("--out", type=Path)
    a = ap.parse_args()
    for n in a.sizes:
        if n not in PACKINGS:
            raise SystemExit(f"--sizes: {n} is not one of {sorted(PACKINGS)}")
    binaries = a.bench or [build_bench()]
    rows = []
    for rep in range(a.repeats):
        for n in a.sizes:
            for case in a.cases:
                for binary in binaries:
                    for load in ("idle", "busy"):
                        busy = busy_core(a.busy_cpu) if load == "busy" else None
                        try:
                            time.sleep(0.2 if busy else 0.0)
                            runs = run_bench(binary, n, case, a.threads, a.cache)
                        finally:
                            if busy:
                                busy.kill()
                                busy.wait()
                        wall = {r["workers"]: r["wall_s"] for r in runs}
                        row = {
                            "repeat": rep,
                            "bench": binary,
                            "n": n,
                            "case": case,
                            "load": load,
                            "wall_s": wall,
                            "cpu_s": {r["workers"]: r["cpu_s"] for r in runs},
                            "same_bits": len({r["checksum"] for r in runs}) == 1,
                            "loadavg": runs[-1]["loadavg"],
                        }
                        if 1 in wall and 2 in wall:
                            row["t2_over_t1"] = wall[2] / wall[1]
                        if 2 in wall and 3 in wall:
                            row["t3_over_t2"] = wall[3] / wall[2]
                        rows.append(row)
                        print(
                            f"rep {rep} {Path(binary).name} N={n} {case} {load}: "
                            + " ".join(f"t{k}={v:.3f}s" for k, v in sorted(wall.items()))
                            + f" t2/t1={row.get('t2_over_t1', float('nan')):.2f}"
                            + f" t3/t2={row.get('t3_over_t2', float('nan')):.2f}"
                            + f" same_bits={row['same_bits']} load {row['loadavg']}",
                            flush=True,
                        )
    if a.out:
        a.out.parent.mkdir(parents=True, exist_ok=True)
        tmp = a.out.with_suffix(a.out.suffix + ".tmp")
        tmp.write_text(json.dumps({"uname": " ".join(os.uname()), "rows": rows}, indent=1))
        tmp.replace(a.out)


if __name__ == "__main__":
    main()
