#!/usr/bin/env python3
"""Make the benchmark packings shared by pendular, YADE and LIGGGHTS.

    python3 benchmarks/packings/make_packings.py [--sizes 1000 8000 64000] [--seed 1] [--force]

N = 1000 and 8000: dense periodic packings of the paper's Table 1 spheres, compacted by YADE
(``yade_compact.py``: isotropic 10 kPa, friction 3 deg during compaction, e ~ 0.62).
N = 64000: the 8000 packing tiled 2x2x2 (exact for a periodic packing), and any other
N = 8000 k^3 or 1000 k^3 likewise. Files go to benchmarks/packings/table1_N<N>.csv; an
existing file is kept unless --force (the committed 1000/8000 files are the reference ones,
since YADE's compaction is only reproducible for the same YADE build and thread count).
"""

import argparse
import json
import os
import shutil
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
from packing_io import read_packing, tile, write_packing  # noqa: E402

COMPACTED = (1000, 8000)


def packing_path(n):
    """Path of the benchmark packing with ``n`` spheres."""
    return os.path.join(HERE, "table1_N%d.csv" % n)


def compact_with_yade(n, seed, out):
    yade = shutil.which("yade")
    if yade is None:
        raise SystemExit(
            "make_packings: YADE is not installed (apt-get install yade); "
            "it is needed to compact N=%d" % n
        )
    # -j1: one thread keeps the compaction deterministic for a given YADE build.
    cmd = [yade, "-n", "-x", "-j1", os.path.join(HERE, "yade_compact.py"), str(n), str(seed), out]
    res = subprocess.run(cmd, capture_output=True, text=True)
    if res.returncode != 0:
        raise SystemExit(
            "yade compaction failed (%s):\n%s\n%s"
            % (" ".join(cmd), res.stdout[-3000:], res.stderr[-3000:])
        )
    report = [l for l in res.stdout.splitlines() if l.startswith("{")]
    print(report[-1] if report else res.stdout[-500:])


def make(n, seed, force):
    out = packing_path(n)
    if os.path.exists(out) and not force:
        print("keep %s" % out)
        return out
    if n in COMPACTED:
        compact_with_yade(n, seed, out)
        return out
    for base in (8000, 1000):
        k = round((n / base) ** (1.0 / 3.0))
        if k >= 2 and base * k**3 == n:
            src = make(base, seed, False)
            write_packing(out, tile(read_packing(src), k, k, k))
            print(json.dumps({"n": n, "tiled_from": src, "k": k, "out": out}))
            return out
    raise SystemExit("N=%d is neither compacted (%s) nor 1000 k^3 / 8000 k^3" % (n, COMPACTED))


def main(argv=None):
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--sizes", type=int, nargs="+", default=[1000, 8000, 64000])
    ap.add_argument("--seed", type=int, default=1, help="makeCloud seed for the compacted packings")
    ap.add_argument("--force", action="store_true", help="regenerate existing files")
    a = ap.parse_args(argv)
    for n in a.sizes:
        make(n, a.seed, a.force)


if __name__ == "__main__":
    main()
