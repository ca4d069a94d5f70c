#!/usr/bin/python3
"""Interim YADE capillary tables for the wet YADE benchmark, from YADE's own Laplace-Young script.

    /usr/bin/python3 benchmarks/peers/yade_ly_tables.py OUT_DIR [--theta-deg 10] [--uc-star-min 16]
        [--uc-star-max 22] [--n-uc 7] [--n-dist 80] [--delta-z 1e-4] [--suffix ""]

(Debian's /usr/bin/python3: it has the numpy and scipy that YADE's solver script needs.)

Debian's yade 2023.02a ships no M(r=X) table files (``dpkg -L yade``), only the solver
scripts of ``examples/capillaryLaplaceYoung``. This script runs that solver
(``solveLiqBridge.py``, Lian's finite-difference profile integration) over a grid of filling
angles for each suction, keeps the stable branch (volume >= volume at rupture, as YADE's
``solveLaplace_uc`` does), interpolates it on YADE's distance grid (linear from 0 to the
largest rupture distance, as ``writesCapFile.m``) and writes the ten files with pendular's
writer (``python/pendular/export/yade_tables.py``, loaded by file path so that the compiled
extension is not needed). The suction range is narrow on purpose: the benchmark runs at
uc = 10 kPa with R2 in [0.125, 0.15] mm, so uc* = uc R2/gamma lies in [17.1, 20.6].
These files are for timing YADE; the project's exporter (pendular's exact solver) replaces
them once the solver is merged. ``--delta-z`` 1e-4 is 50x coarser than YADE's advice (2e-6)
to run in about a minute; the neck check of solveLiqBridge still refines the step where the
profile misses its neck.
"""

import argparse
import importlib.util
import math
import os
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.abspath(os.path.join(HERE, "..", ".."))
YADE_LY = "/usr/share/doc/yade/examples/capillaryLaplaceYoung/solveLiqBridge.py"


def load_exporter():
    path = os.path.join(ROOT, "python", "pendular", "export", "yade_tables.py")
    spec = importlib.util.spec_from_file_location("pendular_yade_tables", path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def load_yade_solver(path=YADE_LY):
    if not os.path.exists(path):
        raise SystemExit("yade_ly_tables: %s not found (Debian package yade not installed?)" % path)
    ns = {"__name__": "solveLiqBridge"}
    # The script expects yade's interactive namespace (math functions and numpy as globals).
    exec("from math import *\nimport numpy\n", ns)
    with open(path) as f:
        exec(compile(f.read(), path, "exec"), ns)
    return ns["solveLiqBridge"]


def stable_bridges(solve, r, theta_deg, u_star, delta_z, d1_step=0.5):
    """Rows [d*, uc*, V*, F*, delta1, delta2, nn11*, nn33*] of the stable branch, by increasing d*."""
    rows = []
    d1 = d1_step / 2.0
    while d1 + theta_deg < 90.0:
        dz = delta_z
        for _ in range(6):
            dist, vol, force, de1, de2, _e, nn11, nn33, ok = solve(
                r, theta_deg, u_star, d1, dz, 0, 0, 0
            )
            if ok:
                break
            dz /= 2.0
        if ok and dist >= 0.0 and vol >= 0.0 and math.isfinite(vol):
            rows.append([dist, u_star, vol, force, de1, de2, nn11, nn33])
        d1 += d1_step
    rows = np.array(rows)
    if rows.shape[0] < 2:
        raise SystemExit("fewer than 2 bridges for r=%g, uc*=%g" % (r, u_star))
    i_rupt = int(np.argmax(rows[:, 0]))
    stable = rows[rows[:, 2] >= rows[i_rupt, 2]]
    return stable[np.argsort(stable[:, 0])]


def interp_at(stable, d):
    """Bridge at distance d* on one suction's stable branch (linear; below the first point extrapolated)."""
    ds = stable[:, 0]
    if d <= ds[0]:
        a, b = stable[0], stable[1]
    else:
        k = min(int(np.searchsorted(ds, d)), len(ds) - 1)
        a, b = stable[k - 1], stable[k]
    t = (d - a[0]) / (b[0] - a[0])
    row = a + t * (b - a)
    row[0], row[1] = d, a[1]
    return row


def main(argv=None):
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("out_dir")
    ap.add_argument("--theta-deg", type=float, default=10.0)
    ap.add_argument("--uc-star-min", type=float, default=16.0)
    ap.add_argument("--uc-star-max", type=float, default=22.0)
    ap.add_argument("--n-uc", type=int, default=7)
    ap.add_argument("--n-dist", type=int, default=80)
    ap.add_argument("--delta-z", type=float, default=1e-4)
    ap.add_argument("--suffix", default="")
    a = ap.parse_args(argv)
    exporter = load_exporter()
    solve = load_yade_solver()
    os.makedirs(a.out_dir, exist_ok=True)
    u_grid = np.geomspace(a.uc_star_min, a.uc_star_max, a.n_uc)
    t0 = time.time()
    for r in exporter.YADE_RADIUS_RATIOS:
        branches = [stable_bridges(solve, r, a.theta_deg, u, a.delta_z) for u in u_grid]
        d_rupt = [b[-1, 0] for b in branches]
        d_grid = np.linspace(0.0, max(d_rupt), a.n_dist)
        blocks = []
        for d in d_grid:
            rows = [interp_at(b, d) for b, dr in zip(branches, d_rupt, strict=False) if d <= dr]
            if len(rows) < 2:
                break  # YADE needs 2 rows to interpolate in suction; beyond: no bridge
            blocks.append(np.array(rows))
        path = os.path.join(a.out_dir, exporter.table_file_name(r, a.suffix))
        exporter.write_yade_table(path, r, blocks)
        print(
            "%s: %d distance blocks, d*_rupt in [%.4g, %.4g], %.1f s"
            % (path, len(blocks), min(d_rupt), max(d_rupt), time.time() - t0),
            flush=True,
        )


if __name__ == "__main__":
    main()
