"""`pendular demo`: generate a random packing and compress it isotropically.

Table 1 of Duriez et al. (2017): diameters uniform in [0.25, 0.30] mm, kn/D = 10 MPa,
kt/kn = 0.21, friction 20 deg. The density (2500 kg/m3) is not in Table 1: it sets the
time scale only, since the runs are quasi-static.
"""
from __future__ import annotations

import sys
import time

import numpy as np


def add_parser(sub):
    p = sub.add_parser(
        "demo",
        help="generate spheres and compress them to 10 kPa toward e = 0.61 (dry)",
        description=__doc__,
    )
    p.add_argument("--n", type=int, default=1000, help="number of spheres (default 1000)")
    p.add_argument("--seed", type=int, default=1, help="packing seed (default 1)")
    p.add_argument("--stress", type=float, default=10e3, help="target stress in Pa (default 10e3)")
    p.add_argument("--void-ratio", type=float, default=0.61, help="target void ratio (default 0.61)")
    p.add_argument("--threads", type=int, default=None, help="worker threads (default: RAYON_NUM_THREADS)")
    p.add_argument("--save", default=None, help="write the final packing to this file (pendular-packing v1)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    return p


def main(args) -> int:
    import pendular

    mat = pendular.Material(kn_over_d=10e6, kt_over_kn=0.21, friction_deg=20.0, density=2500.0)
    t0 = time.perf_counter()
    pk = pendular.Packing.random(n=args.n, d_min=0.25e-3, d_max=0.30e-3, seed=args.seed)
    sim = pendular.Simulation(pk, mat, threads=args.threads)
    print(f"pendular demo: {args.n} spheres, d in [0.25, 0.30] mm, seed {args.seed}; "
          f"compressing to {args.stress:g} Pa toward e = {args.void_ratio:g} "
          f"(dt = {sim.dt:.3g} s)", file=sys.stderr)
    rep = sim.compress_isotropic(stress=args.stress, void_ratio=args.void_ratio,
                                 progress=not args.no_progress)
    wall = time.perf_counter() - t0
    s = rep["stress_Pa"]
    p = np.trace(s) / 3.0
    print(f"void ratio        {rep['void_ratio']:.4f}")
    print(f"coordination      {rep['coordination']:.3f}")
    print(f"mean stress       {p:.1f} Pa  (diagonal {s[0, 0]:.1f}, {s[1, 1]:.1f}, {s[2, 2]:.1f} Pa)")
    print(f"unbalanced force  {rep['unbalanced_force']:.2e}")
    print(f"compaction friction {rep['compaction_friction_deg']:.2f} deg (working 20 deg)")
    print(f"steps             {rep['steps']}  ({'converged' if rep['converged'] else 'NOT converged'})")
    print(f"wall time         {wall:.1f} s  ({rep['steps'] * args.n / wall:.3g} particle-steps/s)")
    if args.save:
        sim.packing().save(args.save)
        print(f"packing written to {args.save}")
    return 0 if rep["converged"] else 1
