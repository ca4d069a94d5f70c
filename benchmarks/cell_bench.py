"""Cost of a step in a tilted cell against an orthorhombic one, and of a flip against a
neighbour rebuild (issue 17, section 5), on the 8000-sphere Table 1 packing.

    python3 benchmarks/cell_bench.py [--steps 625] [--reps 3] [--threads 2]

The tilted state is the packing sheared (simple shear xy at 10 kPa normal stress,
inertial number 0.01) to a tilt of 0.45 Lx, then held; the orthorhombic state is the same
run sheared on to a tilt of one whole Lx (flipped at 0.5 Lx, so back to a tilt of ~0),
made exactly orthorhombic, then held: the same history and state statistics. The two are timed interleaved, rep
after rep (the machine is shared: ratios, not absolute rates, are what the numbers are
for), with the engine's stage timers. A flip's cost is the neighbour stage of the step
that flips (flip + the rebuild it triggers), against the mean neighbour stage of the
ordinary rebuilds of the shearing run.
"""

from __future__ import annotations

import argparse
import math
import os
import time
from pathlib import Path

import numpy as np
from pendular import Material, Packing, Simulation

HERE = Path(__file__).resolve().parent


def timed(sim: Simulation, steps: int) -> tuple[float, str]:
    """Wall time per step [s] and its split (integrate, neighbour, pairs) and rebuilds."""
    sim.stage_times(reset=True)
    b0 = sim._inner.neighbor_builds
    t0 = time.perf_counter()
    sim.run(steps)
    wall = (time.perf_counter() - t0) / steps
    st = sim.stage_times()
    f = 1e3 / steps
    split = (
        f"integrate {st.integrate * f:.3f}, neighbour {st.neighbor * f:.3f}, "
        f"pairs {st.pairs * f:.3f} ms/step, {sim._inner.neighbor_builds - b0} rebuilds"
    )
    return wall, split


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--steps", type=int, default=625)
    ap.add_argument("--reps", type=int, default=3)
    ap.add_argument("--threads", type=int, default=None)
    ap.add_argument("--inertial-number", type=float, default=0.01)
    ap.add_argument("--cache", default=None, help="folder to keep/reuse the two states")
    args = ap.parse_args()
    pk = Packing.load(HERE / "packings" / "table1_N8000.csv")
    mat = Material()
    cache = Path(args.cache) if args.cache else None
    if cache is not None and (cache / "ortho.state").exists():
        ortho = Simulation.load(cache / "ortho.state", threads=args.threads)
        tilted = Simulation.load(cache / "tilted.state", threads=args.threads)
        measure(ortho, tilted, args)
        return
    base = Simulation(pk, mat, dt=7e-7, threads=args.threads)
    base.set_cell_control(stress={"yy": 10e3}, max_strain_rate=10.0)
    base.run(200)
    lx, ly = base.cell_matrix[0, 0], base.cell_matrix[1, 1]
    # The tilted state: sheared to a tilt of 0.45 Lx. The orthorhombic state: the same
    # run sheared on to a tilt of Lx (flipped back to ~0 at 0.5 Lx), then the residual
    # tilt (one step's worth) removed: the same shear history, 0.55 Lx / Ly more strain.
    t0 = time.perf_counter()
    base.simple_shear(
        0.45 * lx / ly, 10e3, inertial_number=args.inertial_number, record_every=10**9
    )
    tilted = base.copy()
    base.simple_shear(
        0.55 * lx / ly, 10e3, inertial_number=args.inertial_number, record_every=10**9
    )
    shear_wall = time.perf_counter() - t0
    # The normal strain moved Ly, so the tilt is not quite 0: shear on (or back) at the
    # same rate to within one step of it, then remove that (a 1e-5 shear strain).
    rate = base._inner.quasi_static_rate(args.inertial_number, 10e3)
    for _ in range(3):
        h = base.cell_matrix
        need = -h[0, 1] / h[1, 1]  # shear strain that brings the tilt to 0
        n = int(round(abs(need) / (rate * base.dt)))
        if n == 0:
            break
        g = math.copysign(rate, need)
        base.set_cell_control(
            stress={"yy": 10e3},
            strain_rate={"xy": 0.5 * g},
            spin={"xy": 0.5 * g},
            max_strain_rate=rate,
        )
        base.run(n)
    h = base.cell_matrix
    print(
        f"orthorhombic state: residual tilt {h[0, 1] / h[0, 0]:.2e} Lx removed, flips {base.flip_count}"
    )
    base.set_cell_matrix(np.diag(np.diag(h)))
    ortho = base
    for s in (ortho, tilted):
        s.set_cell_control(stress={"yy": 10e3}, max_strain_rate=10.0)
        s.run(500)
    h = tilted.cell_matrix
    print(f"tilted cell: xy tilt {h[0, 1] / h[0, 0]:.3f} Lx ({shear_wall:.1f} s of shearing)")
    print(
        f"contacts per sphere: orthorhombic {ortho.coordination():.3f}, "
        f"tilted {tilted.coordination():.3f}; void ratio {ortho.void_ratio():.4f}, "
        f"{tilted.void_ratio():.4f}; pairs listed {ortho._inner.pair_count}, "
        f"{tilted._inner.pair_count}"
    )
    if cache is not None:
        cache.mkdir(parents=True, exist_ok=True)
        ortho.save(cache / "ortho.state")
        tilted.save(cache / "tilted.state")
    measure(ortho, tilted, args)


def measure(ortho: Simulation, tilted: Simulation, args: argparse.Namespace) -> None:
    """The interleaved timings and the flip against the rebuilds."""
    ratios = []
    for rep in range(args.reps):
        wo, so = timed(ortho, args.steps)
        wt, st = timed(tilted, args.steps)
        ratios.append(wt / wo)
        print(f"rep {rep}: orthorhombic {wo * 1e3:.3f} ms/step ({so})")
        print(f"rep {rep}: tilted       {wt * 1e3:.3f} ms/step ({st}), ratio {wt / wo:.3f}")
    print(f"tilted / orthorhombic step cost: median {np.median(ratios):.3f} over {args.reps} reps")

    # Flip against rebuild: shear through the flip, step by step near it.
    s = tilted.copy()
    rate = s._inner.quasi_static_rate(0.05, 10e3)
    s.set_cell_control(
        stress={"yy": 10e3},
        strain_rate={"xy": 0.5 * rate},
        spin={"xy": 0.5 * rate},
        max_strain_rate=rate,
    )
    rebuilds, flip = [], None
    b0, f0 = s._inner.neighbor_builds, s.flip_count
    for _ in range(4000):
        s.stage_times(reset=True)
        s.run(1)
        b1, f1 = s._inner.neighbor_builds, s.flip_count
        t = s.stage_times().neighbor
        if f1 > f0:
            flip = t
            break
        if b1 > b0:
            rebuilds.append(t)
        b0, f0 = b1, f1
    if flip is None or not rebuilds:
        print("no flip reached (raise the step count)")
        return
    mean = float(np.mean(rebuilds))
    print(
        f"flip step neighbour stage {flip * 1e3:.2f} ms; ordinary rebuilds "
        f"{mean * 1e3:.2f} ms (mean of {len(rebuilds)}, min {min(rebuilds) * 1e3:.2f}, "
        f"max {max(rebuilds) * 1e3:.2f}); ratio {flip / mean:.2f}"
    )
    print(f"load average at the end: {os.getloadavg()}")


if __name__ == "__main__":
    main()
