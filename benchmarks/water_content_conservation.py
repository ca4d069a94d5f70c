"""Liquid balance of the fixed-liquid modes over a long shear: the 1000-sphere Table 1
packing, the liquid of its 4 kPa drained state (contact rule) fixed (``water_content``:
the total, one uniform suction; ``bridge_volume``: every bridge keeps its liquid, films
and migration), triaxial compression (y at 7.3 /s, x and z held at 10 kPa) for 100 000
steps, the balance read every 1000 steps. Prints the largest |bridges + films - total| /
total seen, the films, the final suction and the formation / rupture counts.

    python3 benchmarks/water_content_conservation.py [--mode water_content]
        [--every 10] [--tolerance 1e-12] [--threads N]
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np
import pendular

HERE = Path(__file__).resolve().parent


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--every", type=int, default=10)
    ap.add_argument("--tolerance", type=float, default=1e-12)
    ap.add_argument("--chunks", type=int, default=100)
    ap.add_argument("--mode", default="water_content", choices=("water_content", "bridge_volume"))
    ap.add_argument("--threads", type=int, default=None)
    a = ap.parse_args()
    pk = pendular.Packing.load(HERE / "packings" / "table1_N1000.csv")
    common = dict(surface_tension=0.073, contact_angle=np.radians(10), rule="contact")
    d = pendular.Simulation(pk, pendular.Material(), threads=a.threads)
    d.set_liquid("suction", suction=4e3, **common)
    volume = d.capillary_state(exact=False).liquid_volume
    if a.mode == "water_content":
        s = pendular.Simulation(pk, pendular.Material(), threads=a.threads)
        s.set_liquid(
            "water_content", volume=volume, solve_every=a.every, tolerance=a.tolerance, **common
        )
    else:
        s = d
        s.set_liquid("bridge_volume", surface_tension=0.073, contact_angle=np.radians(10))
    for k in (0, 2):
        s.set_axis_control(k, stress=10e3)
    s.set_axis_control(1, strain_rate=-7.3)
    worst, t = 0.0, time.time()
    for _ in range(a.chunks):
        s.run(1000)
        b = s.liquid_balance()
        worst = max(worst, abs(b.error) / b.total)
    print(
        f"mode {a.mode}, threads {a.threads}, steps {s.step_count}, axial strain {1 - s.cell[1] / pk.cell[1]:.4f}, "
        f"max |error|/total {worst:.3g}, films {b.films:.3g} m^3, suction "
        f"{s.suction():.6g} Pa, {s.bridge_events()}, wall {time.time() - t:.0f} s"
    )


if __name__ == "__main__":
    main()
