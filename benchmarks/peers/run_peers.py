#!/usr/bin/env python3
"""Run the peer codes (YADE, LIGGGHTS) on the shared benchmark packings; JSON + markdown out.

    python3 benchmarks/peers/run_peers.py [--sizes 1000 8000] [--cases dry wet] [--workers 1 2]
        [--warmup 100] [--particle-steps 5e6] [--min-steps 200] [--codes yade liggghts]
        [--repeat 3] [--tables DIR] [--out benchmarks/peers/results/peers.json]

Every code runs the same packing (benchmarks/packings/table1_N<N>.csv, made by
make_packings.py when missing), the same contact parameters and dt, ``--warmup`` steps, then
the same number of timed steps: max(--min-steps, --particle-steps / N). Each point runs
``--repeat`` times and the fastest is reported (all are kept in the JSON): on a shared
machine other jobs only ever slow a run down. A code that is not
installed is skipped with a message (YADE: Debian package ``yade``, binary ``yade``;
LIGGGHTS: Debian package ``liggghts``, binary ``liggghts``, ``mpirun`` for 2 workers).
Workers: YADE threads (``yade -jW``, OpenMP); LIGGGHTS MPI ranks (``mpirun -np W``).
YADE's wet case needs capillary tables: ``--tables DIR`` (files M(r=X)), by default
benchmarks/peers/tables_theta10, made by yade_ly_tables.py when missing (theta = 10 deg).
Results go to ``--out`` (JSON, written atomically) and the same name with .md (a table of
particle-steps per second).
"""

import argparse
import json
import os
import platform
import shutil
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.abspath(os.path.join(HERE, "..", ".."))
PACKINGS = os.path.join(ROOT, "benchmarks", "packings")
DEFAULT_TABLES = os.path.join(HERE, "tables_theta10")


def json_line(text, code):
    for line in reversed(text.splitlines()):
        if line.startswith('{"code": "%s"' % code):
            return json.loads(line)
    return None


def run_yade(packing, case, workers, warmup, steps, tables):
    exe = shutil.which("yade")
    if exe is None:
        return {"code": "yade", "skipped": "YADE not installed (apt-get install yade)"}
    cmd = [
        exe,
        "-n",
        "-x",
        "-j%d" % workers,
        os.path.join(HERE, "yade_bench.py"),
        packing,
        case,
        str(warmup),
        str(steps),
    ]
    if case == "wet":
        cmd += [tables, ""]
    t0 = time.time()
    res = subprocess.run(cmd, capture_output=True, text=True)
    out = json_line(res.stdout, "yade")
    if res.returncode != 0 or out is None:
        return {
            "code": "yade",
            "case": case,
            "error": "rc=%d" % res.returncode,
            "command": " ".join(cmd),
            "tail": (res.stdout[-1500:] + res.stderr[-1500:]),
        }
    out["command"] = " ".join(cmd)
    out["process_wall_s"] = time.time() - t0
    return out


def run_liggghts(packing, case, workers, warmup, steps):
    cmd = [
        sys.executable,
        os.path.join(HERE, "liggghts_bench.py"),
        packing,
        case,
        "--warmup",
        str(warmup),
        "--steps",
        str(steps),
        "--np",
        str(workers),
    ]
    t0 = time.time()
    res = subprocess.run(cmd, capture_output=True, text=True)
    out = json_line(res.stdout, "liggghts")
    if out is None:
        return {
            "code": "liggghts",
            "case": case,
            "error": "rc=%d" % res.returncode,
            "command": " ".join(cmd),
            "tail": (res.stdout[-1500:] + res.stderr[-1500:]),
        }
    out["driver_command"] = " ".join(cmd)
    out["process_wall_s"] = time.time() - t0
    return out


def machine():
    info = {
        "platform": platform.platform(),
        "python": platform.python_version(),
        "nproc": os.cpu_count(),
    }
    try:
        lscpu = subprocess.run(["lscpu"], capture_output=True, text=True).stdout
        for line in lscpu.splitlines():
            if line.startswith("Model name:"):
                info["cpu"] = line.split(":", 1)[1].strip()
    except OSError:
        pass
    for pkg in ("yade", "liggghts"):
        try:
            v = subprocess.run(
                ["dpkg-query", "-W", "-f=${Version}", pkg], capture_output=True, text=True
            )
            info["%s_package" % pkg] = v.stdout.strip() if v.returncode == 0 else None
        except OSError:
            info["%s_package" % pkg] = None
    return info


def markdown(results, sizes, workers):
    cols = [
        "%s, %d worker%s" % (c, w, "s" if w > 1 else "") for c in ("dry", "wet") for w in workers
    ]
    lines = ["| code | N | steps | " + " | ".join(cols) + " |", "|---" * (3 + len(cols)) + "|"]
    codes = sorted({r["code"] for r in results})
    for code in codes:
        for n in sizes:
            cells, steps = [], ""
            for case in ("dry", "wet"):
                for w in workers:
                    hit = [
                        r
                        for r in results
                        if r["code"] == code
                        and r.get("n_requested") == n
                        and r.get("case_requested") == case
                        and r.get("workers_requested") == w
                    ]
                    if not hit:
                        cells.append("-")
                    elif "particle_steps_per_s" in hit[0]:
                        cells.append("%.3g" % hit[0]["particle_steps_per_s"])
                        steps = str(hit[0].get("steps", ""))
                    else:
                        cells.append("skipped" if "skipped" in hit[0] else "error")
            lines.append("| %s | %d | %s | %s |" % (code, n, steps, " | ".join(cells)))
    return "\n".join(lines) + "\n"


def atomic_write(path, text):
    tmp = "%s.tmp%d" % (path, os.getpid())
    with open(tmp, "w") as f:
        f.write(text)
    os.replace(tmp, path)


def main(argv=None):
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--sizes", type=int, nargs="+", default=[1000, 8000])
    ap.add_argument("--cases", nargs="+", default=["dry", "wet"], choices=["dry", "wet"])
    ap.add_argument("--workers", type=int, nargs="+", default=[1, 2])
    ap.add_argument(
        "--codes", nargs="+", default=["yade", "liggghts"], choices=["yade", "liggghts"]
    )
    ap.add_argument("--warmup", type=int, default=100)
    ap.add_argument(
        "--particle-steps",
        type=float,
        default=5e6,
        help="timed particle-steps per run (sets the steps)",
    )
    ap.add_argument("--min-steps", type=int, default=200)
    ap.add_argument(
        "--repeat",
        type=int,
        default=3,
        help="runs per point; the fastest is reported, all are kept",
    )
    ap.add_argument(
        "--tables", default=DEFAULT_TABLES, help="folder of YADE capillary files M(r=X) (wet YADE)"
    )
    ap.add_argument("--out", default=os.path.join(HERE, "results", "peers.json"))
    a = ap.parse_args(argv)

    sys.path.insert(0, PACKINGS)
    import make_packings  # noqa: E402

    if (
        "yade" in a.codes
        and "wet" in a.cases
        and shutil.which("yade")
        and not os.path.exists(os.path.join(a.tables, "M(r=10)"))
    ):
        print("making YADE capillary tables in %s" % a.tables, flush=True)
        # Debian's python3 (the one yade runs on) has the numpy and scipy that YADE's solver script needs
        py = "/usr/bin/python3" if os.path.exists("/usr/bin/python3") else sys.executable
        subprocess.run([py, os.path.join(HERE, "yade_ly_tables.py"), a.tables], check=True)

    info = machine()
    info["loadavg_start"] = os.getloadavg()
    results = []
    for n in a.sizes:
        packing = make_packings.make(n, 1, False)
        steps = max(a.min_steps, int(round(a.particle_steps / n)))
        for case in a.cases:
            for w in a.workers:
                for code in a.codes:
                    tries = []
                    for _ in range(a.repeat):
                        if code == "yade":
                            tries.append(run_yade(packing, case, w, a.warmup, steps, a.tables))
                        else:
                            tries.append(run_liggghts(packing, case, w, a.warmup, steps))
                        if "particle_steps_per_s" not in tries[-1]:
                            break  # skipped or failed: repeating will not help
                    # best of the repeats: other jobs on a shared machine only ever slow a run down
                    ok = [t for t in tries if "particle_steps_per_s" in t]
                    r = dict(max(ok, key=lambda t: t["particle_steps_per_s"])) if ok else tries[-1]
                    if ok:
                        r["all_particle_steps_per_s"] = [t["particle_steps_per_s"] for t in ok]
                    r.update({"n_requested": n, "case_requested": case, "workers_requested": w})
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
                                )
                            }
                        ),
                        flush=True,
                    )
    info["loadavg_end"] = os.getloadavg()
    os.makedirs(os.path.dirname(os.path.abspath(a.out)), exist_ok=True)
    atomic_write(a.out, json.dumps({"machine": info, "results": results}, indent=1) + "\n")
    md = markdown(results, a.sizes, a.workers)
    atomic_write(os.path.splitext(a.out)[0] + ".md", md)
    print(md)


if __name__ == "__main__":
    main()
