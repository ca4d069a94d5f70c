"""`pendular demo`: generate a random packing, compress it isotropically, then wet it.

The dry stage compresses to 10 kPa toward e = 0.61; the wet stage imposes a suction
(default 10 kPa, theta = 10 deg, gamma = 0.073 N/m, bridges between every pair that has a
Laplace-Young solution) and re-equilibrates at the same total stress, then prints the
saturation and the capillary stress from the microstructure (Eq. 25) and from the
bridge forces (Eq. 32), against Bishop's -uc Sr. `--dry` stops after the dry stage.

Table 1 of Duriez et al. (2017): diameters uniform in [0.25, 0.30] mm, kn/D = 10 MPa,
kt/kn = 0.21, friction 20 deg. The density (2500 kg/m3) is not in Table 1: it sets the
time scale only, since the runs are quasi-static.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from typing import TYPE_CHECKING, NoReturn

import numpy as np

from pendular.commands import check_output_file
from pendular.config import MAX_SUCTION_STAR

from .._args import cli_type

if TYPE_CHECKING:
    from pendular import Simulation


def add_parser(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> argparse.ArgumentParser:
    p = sub.add_parser(
        "demo",
        help="generate spheres, compress them to 10 kPa toward e = 0.61, then impose a suction",
        description=__doc__,
    )
    p.add_argument("--n", type=int, default=1000, help="number of spheres (default 1000)")
    p.add_argument("--seed", type=int, default=1, help="packing seed (default 1)")
    p.add_argument(
        "--stress",
        type=cli_type("pressure"),
        default=10e3,
        help="target stress in Pa or '10 kPa' (default 10e3)",
    )
    p.add_argument(
        "--void-ratio", type=float, default=0.61, help="target void ratio (default 0.61)"
    )
    p.add_argument(
        "--threads", type=int, default=None, help="worker threads (default: RAYON_NUM_THREADS)"
    )
    p.add_argument(
        "--save", default=None, help="write the final packing to this file (pendular-packing v1)"
    )
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument(
        "--suction",
        type=cli_type("pressure"),
        default=10e3,
        help="suction uc of the wet stage in Pa or '10 kPa' (default 10e3)",
    )
    p.add_argument(
        "--theta-deg",
        type=float,
        default=10.0,
        help="contact angle of the wet stage in degrees (default 10)",
    )
    p.add_argument("--dry", action="store_true", help="stop after the dry compression")
    return p


def _check(args: argparse.Namespace) -> None:
    """Every argument checked before any work (a bad wet-stage value would otherwise
    surface only after the dry stage). Raises ValueError naming the option."""
    import math

    def bad(option: str, value: object, valid: str) -> NoReturn:
        raise ValueError(f"{option}: is {value}; valid range {valid}")

    if args.n < 2:
        bad("--n", args.n, ">= 2")
    if args.seed < 0:
        bad("--seed", args.seed, ">= 0")
    if not (math.isfinite(args.stress) and args.stress > 0):
        bad("--stress", args.stress, "> 0 Pa, finite")
    if not (math.isfinite(args.void_ratio) and args.void_ratio > 0):
        bad("--void-ratio", args.void_ratio, "> 0, finite")
    if args.threads is not None and args.threads < 1:
        bad("--threads", args.threads, ">= 1")
    if args.save is not None:
        check_output_file(args.save, "--save")
    if not args.dry:
        from pendular import capillary

        if not (math.isfinite(args.suction) and args.suction > 0):
            bad("--suction", args.suction, "> 0 Pa, finite (pendular regime)")
        if not (math.isfinite(args.theta_deg) and 0 <= args.theta_deg < 90):
            bad("--theta-deg", args.theta_deg, "[0, 90) deg")
        # The bridge solver's own checks (suction, angle, radii of the demo's spheres).
        capillary.rupture_distance(
            0.125e-3,
            0.15e-3,
            suction=args.suction,
            surface_tension=0.073,
            contact_angle=math.radians(args.theta_deg),
        )
        limit = MAX_SUCTION_STAR * 0.073 / (0.15e-3 * 1.01)
        if args.suction > limit:
            bad("--suction", args.suction, f"<= {limit:.4g} Pa (uc R_max / gamma <= 1e6)")


def main(args: argparse.Namespace) -> int:
    import pendular

    _check(args)
    mat = pendular.Material(
        kn_over_d="10 MPa", kt_over_kn=0.21, friction_angle="20 deg", density=2500.0
    )
    t0 = time.perf_counter()
    pk = pendular.Packing.random(n=args.n, d_min=0.25e-3, d_max=0.30e-3, seed=args.seed)
    sim = pendular.Simulation(pk, mat, threads=args.threads)
    print(
        f"pendular demo: {args.n} spheres, d in [0.25, 0.30] mm, seed {args.seed}; "
        f"compressing to {args.stress:g} Pa toward e = {args.void_ratio:g} "
        f"(dt = {sim.dt:.3g} s)",
        file=sys.stderr,
    )
    rep = sim.compress_isotropic(
        stress=args.stress, void_ratio=args.void_ratio, progress=not args.no_progress
    )
    wall = time.perf_counter() - t0
    s = rep.stress
    p = np.trace(s) / 3.0
    print(f"void ratio        {rep.void_ratio:.4f}")
    print(f"coordination      {rep.coordination:.3f}")
    print(
        f"mean stress       {p:.1f} Pa  (diagonal {s[0, 0]:.1f}, {s[1, 1]:.1f}, {s[2, 2]:.1f} Pa)"
    )
    print(f"unbalanced force  {rep.unbalanced_force:.2e}")
    phi = math.degrees(rep.compaction_friction_angle)
    print(f"compaction friction {phi:.2f} deg (working 20 deg)")
    print(f"steps             {rep.steps}  ({'converged' if rep.converged else 'NOT converged'})")
    print(f"wall time         {wall:.1f} s  ({rep.steps * args.n / wall:.3g} particle-steps/s)")
    ok = rep.converged
    if not args.dry:
        ok = _wet_stage(sim, args) and ok
    if args.save:
        sim.packing().save(args.save)
        print(f"packing written to {args.save}")
    return 0 if ok else 1


def _wet_stage(sim: Simulation, args: argparse.Namespace) -> bool:
    """Impose the suction, re-equilibrate at the same total stress, print the decomposition."""
    t0 = time.perf_counter()
    print(
        f"wetting: suction {args.suction:g} Pa, contact angle {args.theta_deg:g} deg, "
        "rule 'equilibrium', overlapping contacts solved at d = 0",
        file=sys.stderr,
    )
    sim.set_suction(
        args.suction,
        surface_tension=0.073,
        contact_angle=f"{args.theta_deg!r} deg",
        rule="equilibrium",
    )
    rep = sim.compress_isotropic(stress=args.stress, progress=not args.no_progress)
    st = sim.capillary_state()
    wall = time.perf_counter() - t0
    total = np.trace(sim.stress()) / 3.0
    contact = np.trace(sim.stress("contact")) / 3.0
    print(
        f"bridges           {st.n_bridges}  ({st.n_contact_bridges} at contacts, "
        f"{st.n_distant_bridges} distant)"
    )
    print(f"saturation Sr     {st.saturation:.4f}  (overlaps: bridges at d = 0)")
    print(f"total mean stress {total:.1f} Pa   contact {contact:.1f} Pa")
    print(
        f"p_cap             {st.p_cap:.1f} Pa (Eq. 25)   {np.trace(st.sigma_cap_dem) / 3:.1f} Pa "
        f"(Eq. 32)   Bishop -uc Sr {st.p_bishop:.1f} Pa"
    )
    print(f"void ratio        {sim.void_ratio():.4f}")
    print(
        f"wet steps         {rep.steps}  ({'converged' if rep.converged else 'NOT converged'}, "
        f"{wall:.1f} s)"
    )
    return rep.converged
