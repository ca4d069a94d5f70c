#!/usr/bin/env python3
"""Simple shear against triaxial compression at the critical state (issue 17, section 4).

    python scripts/critical_state_shear.py [--seeds 1 2 3] [--gamma 2.0]

The demo sample (1000 spheres, Table 1, e = 0.61 at 10 kPa, ``pendular demo``) sheared
in simple shear (xy, 10 kPa normal stress, inertial number 1e-3) to ``gamma`` and, from
the same state, compressed in the triaxial (10 kPa lateral, 45 %), seed by seed. At the
critical state (the last half of the shear strain; the last 10 % of the axial strain, as
the README's triaxial numbers) it reports, per seed and as mean +- standard deviation
over the seeds (the sampling noise of the sample size):

- simple shear: ``tau / sigma_n`` on the shear plane and its angle, the mobilised
  friction angle of the in-plane principal stresses ``sin(phi) = (s1 - s3) / (s1 + s3)``,
  the dilatancy ``d(volumetric strain)/d(gamma)`` and the void ratio;
- triaxial: ``M = q / p`` and ``sin(phi) = 3 M / (6 + M)`` (Mohr-Coulomb in compression),
  the void ratio.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "python"))


def one(seed: int, gamma: float) -> dict[str, float]:
    import pendular

    mat = pendular.Material(kn_over_d=10e6, kt_over_kn=0.21, friction_angle="20 deg")
    pk = pendular.Packing.random(n=1000, d_min=0.25e-3, d_max=0.30e-3, seed=seed)
    sim = pendular.Simulation(pk, mat)
    rep = sim.compress_isotropic(stress=10e3, void_ratio=0.61)
    tri = sim.copy()
    t0 = time.perf_counter()
    r = sim.simple_shear(gamma, 10e3, plane="xy")
    t_shear = time.perf_counter() - t0
    g = r["shear_strain"]
    late = g >= 0.5 * gamma
    s = r["stress"][late]
    sxx, syy, sxy = s[:, 0, 0], s[:, 1, 1], 0.5 * (s[:, 0, 1] + s[:, 1, 0])
    centre = 0.5 * (sxx + syy)
    radius = np.sqrt((0.5 * (sxx - syy)) ** 2 + sxy**2)
    sin_phi_ss = np.mean(radius / centre)
    ratio = np.mean(r["tau"][late] / r["sigma_n"][late])
    dil = np.polyfit(g[late], r["volumetric_strain"][late], 1)[0]
    t0 = time.perf_counter()
    ts = tri.triaxial(axial_strain=0.45, lateral_stress=10e3)
    t_tri = time.perf_counter() - t0
    st = ts.stress
    p = np.trace(st, axis1=1, axis2=2) / 3.0
    q = st[:, 1, 1] - 0.5 * (st[:, 0, 0] + st[:, 2, 2])
    late_t = ts.axial_strain >= 0.35
    m = float(np.mean(q[late_t] / p[late_t]))
    return {
        "e0": rep.void_ratio,
        "tau_over_sigma_n": float(ratio),
        "phi_plane_deg": math.degrees(math.atan(ratio)),
        "phi_ss_deg": math.degrees(math.asin(sin_phi_ss)),
        "dilatancy": float(-dil),  # -d(1 - V/V0)/d gamma: positive = dilation
        "e_ss": float(np.mean(r["void_ratio"][late])),
        "M_tx": m,
        "phi_tx_deg": math.degrees(math.asin(3 * m / (6 + m))),
        "e_tx": float(np.mean(ts.void_ratio[late_t])),
        "flips": float(r["flips"][-1]),
        "wall_shear_s": t_shear,
        "wall_triaxial_s": t_tri,
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3])
    ap.add_argument("--gamma", type=float, default=2.0)
    args = ap.parse_args()
    rows = []
    for seed in args.seeds:
        row = one(seed, args.gamma)
        rows.append(row)
        print(f"seed {seed}: " + ", ".join(f"{k} {v:.4g}" for k, v in row.items()), flush=True)
    for k in rows[0]:
        v = np.array([r[k] for r in rows])
        sd = float(np.std(v, ddof=1)) if len(v) > 1 else math.nan
        print(f"{k}: {np.mean(v):.4g} +- {sd:.2g} (mean +- sd over {len(v)} seeds)")


if __name__ == "__main__":
    main()
