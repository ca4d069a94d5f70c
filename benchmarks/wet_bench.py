"""Wet benchmark: cost of a wet DEM step relative to a dry one on the same packing, and
the time of ``pendular.capillary_state`` (exact solver and table) on large packings.

Usage (results go to benchmarks/wet_RESULTS.md by hand, with the machine):

    python benchmarks/wet_bench.py steps  PACKING.csv [--steps 300] [--threads 1]
    python benchmarks/wet_bench.py state  PACKING.csv [--tile NX NY NZ] [--threads 2]

PACKING.csv: a pendular-packing v1 file, e.g. benchmarks/packings/table1_N1000.csv and
table1_N8000.csv (YADE-made Table 1 packings at 10 kPa, branch peers). ``--tile`` repeats
the packing periodically (10 000 and 100 000 spheres from the N = 1000 one). For the
step costs, the dry and each wet state are first brought to static equilibrium at 10 kPa
total stress (``compress_isotropic``), then timed under that stress control.
Step costs are CPU times (least of 3 runs); capillary_state times are wall-clock. The first ``set_suction`` of a suction may build a table (reported
separately), later ones read it from the cache.
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np


def tiled(pk, reps):
    import pendular

    nx, ny, nz = reps
    c, r, L = pk.centers, pk.radii, pk.cell
    shifts = np.array([(i, j, k) for i in range(nx) for j in range(ny) for k in range(nz)], float)
    centers = (c[None, :, :] + shifts[:, None, :] * L).reshape(-1, 3)
    return pendular.Packing.from_arrays(centers, np.tile(r, len(shifts)), L * np.array(reps, float))


def _cpu_per_step(sim, steps, repeats=3):
    """Least CPU time per step over ``repeats`` runs [s] (CPU time, all threads: robust
    to other jobs on a shared machine; with threads=1 it is the single-core cost)."""
    best = float("inf")
    for _ in range(repeats):
        t = time.process_time()
        sim.run(steps)
        best = min(best, (time.process_time() - t) / steps)
    return best


def bench_steps(pk, steps, threads, suctions, theta):
    import pendular

    sim = pendular.Simulation(pk, pendular.Material(), threads=threads)
    # Both states in static equilibrium at 10 kPa (total) under the same stress control,
    # so neither pays for rearrangements the other does not make.
    sim.compress_isotropic(stress=10e3, unbalanced_tol=1e-3, stress_tol=1e-3)
    sim.run(20)
    b0 = sim._inner.neighbor_builds
    dry = _cpu_per_step(sim, steps)
    print(
        f"N={len(pk)} threads={threads}: dry {dry * 1e3:.3f} ms CPU/step, {sim._inner.pair_count} listed pairs, "
        f"{sim._inner.neighbor_builds - b0} rebuilds"
    )
    rows = []
    for uc in suctions:
        w = sim.copy()
        t = time.perf_counter()
        w.set_suction(uc, surface_tension=0.073, contact_angle=theta, rule="equilibrium")
        setup = time.perf_counter() - t
        w.compress_isotropic(stress=10e3, unbalanced_tol=1e-3, stress_tol=1e-3)
        w.run(20)
        b0 = w._inner.neighbor_builds
        wet = _cpu_per_step(w, steps)
        builds = w._inner.neighbor_builds - b0
        cs = w.capillary_settings
        rows.append((uc, wet, wet / dry, cs.n_bridges, w._inner.pair_count, setup))
        print(
            f"  uc={uc:8.0f} Pa: wet {wet * 1e3:.3f} ms CPU/step = {wet / dry:.2f} x dry, "
            f"{cs.n_bridges} bridges, {w._inner.pair_count} listed pairs, {builds} rebuilds, "
            f"set_suction {setup:.2f} s"
        )
    return dry, rows


def bench_state(pk, theta, suctions):
    import pendular

    for uc in suctions:
        for exact in (True, False):
            pendular.capillary_state(
                pk, uc, surface_tension=0.073, contact_angle=theta, exact=False
            ) if not exact else None
            t = time.perf_counter()
            s = pendular.capillary_state(
                pk, uc, surface_tension=0.073, contact_angle=theta, exact=exact
            )
            dt = time.perf_counter() - t
            print(
                f"N={len(pk)} uc={uc:.0f} Pa exact={exact}: {dt:.2f} s, {s.n_bridges} bridges, "
                f"Sr={s.saturation:.4g}"
            )


def main():
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("what", choices=["steps", "state"])
    ap.add_argument("packing")
    ap.add_argument("--steps", type=int, default=300)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--tile", type=int, nargs=3, default=(1, 1, 1))
    ap.add_argument("--suctions", type=float, nargs="+", default=[1e3, 4e3, 40e3])
    a = ap.parse_args()
    os.environ.setdefault("RAYON_NUM_THREADS", str(a.threads))
    import pendular

    pk = pendular.Packing.load(a.packing)
    if tuple(a.tile) != (1, 1, 1):
        pk = tiled(pk, a.tile)
    theta = np.radians(10)
    if a.what == "steps":
        bench_steps(pk, a.steps, a.threads, a.suctions, theta)
    else:
        bench_state(pk, theta, a.suctions)


if __name__ == "__main__":
    main()
