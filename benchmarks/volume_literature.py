"""Constant-volume bridges against the literature's closed forms (a markdown table):

- Lian, Thornton & Adams (1993), J. Colloid Interface Sci. 161, 138: rupture distance
  ``D_rupt = (1 + theta/2) V^(1/3)`` (theta in rad, equal spheres).
- Willett, Adams, Johnson & Seville (2000), Langmuir 16, 9396 (doi:10.1021/la000657y),
  Eq. 11 with the appendix coefficients: force between equal spheres at half-separation
  ``S/2`` for ``V/R^3`` in [1e-5, 0.1] and theta up to 50 deg.

The exact solver (pendular.capillary.solve_volume, rupture_distance_volume) is the
reference; differences are (closed form / exact - 1). Equal spheres R = 1, gamma = 1.

Run: python benchmarks/volume_literature.py
"""

from __future__ import annotations

import math

import numpy as np
from pendular import capillary


def willett_force(v, s, theta):
    """F / (2 pi R gamma) of Willett et al. (2000) Eq. 11; v = V/R^3, s = S/R the full
    separation, theta [rad]."""
    t1, t2, ln = theta, theta * theta, math.log(v)
    f1 = (
        (-0.44507 + 0.050832 * t1 - 1.1466 * t2)
        + (-0.1119 - 0.000411 * t1 - 0.1490 * t2) * ln
        + (-0.012101 - 0.0036456 * t1 - 0.01255 * t2) * ln**2
        + (-0.0005 - 0.0003505 * t1 - 0.00029076 * t2) * ln**3
    )
    f2 = (
        (1.9222 - 0.57473 * t1 - 1.2918 * t2)
        + (-0.0668 - 0.1201 * t1 - 0.22574 * t2) * ln
        + (-0.0013375 - 0.0068988 * t1 - 0.01137 * t2) * ln**2
    )
    f3 = (
        (1.268 - 0.01396 * t1 - 0.23566 * t2)
        + (0.198 + 0.092 * t1 - 0.06418 * t2) * ln
        + (0.02232 + 0.02238 * t1 - 0.009853 * t2) * ln**2
        + (0.0008585 + 0.001318 * t1 - 0.00053 * t2) * ln**3
    )
    f4 = (
        (-0.010703 + 0.073776 * t1 - 0.34742 * t2)
        + (0.03345 + 0.04543 * t1 - 0.09056 * t2) * ln
        + (0.0018574 + 0.004456 * t1 - 0.006257 * t2) * ln**2
    )
    sp = (s / 2.0) / math.sqrt(v)
    lsp = math.log(sp)
    return math.exp(f1 - f2 * math.exp(f3 * lsp + f4 * lsp * lsp))


def main():
    print(
        "| theta [deg] | V/R^3 | D_rupt exact / R | Lian / R | Lian diff | "
        "Willett F diff at d/D_rupt = 0.1, 0.5, 0.9 |"
    )
    print("|---|---|---|---|---|---|")
    for theta_deg in (0.0, 10.0, 30.0, 50.0):
        theta = math.radians(theta_deg)
        for v in (1e-4, 1e-3, 1e-2, 0.1):
            d_r = float(
                capillary.rupture_distance_volume(
                    1.0, 1.0, v, surface_tension=1.0, contact_angle=theta
                )
            )
            lian = (1 + theta / 2) * v ** (1 / 3)
            fr = np.array([0.1, 0.5, 0.9])
            b = capillary.solve_volume(
                1.0, 1.0, fr * d_r, v, surface_tension=1.0, contact_angle=theta
            )
            w = [2 * math.pi * willett_force(v, s, theta) for s in fr * d_r]
            pairs = zip(w, b.force, strict=True)
            diffs = ", ".join(f"{100 * (wi / fi - 1):+.1f} %" for wi, fi in pairs)
            print(
                f"| {theta_deg:g} | {v:g} | {d_r:.5f} | {lian:.5f} | "
                f"{100 * (lian / d_r - 1):+.1f} % | {diffs} |"
            )


if __name__ == "__main__":
    main()
