"""Python-level capillary benchmark: vectorised exact solves and table solves per second
(all cores, rayon), table build time, measured table error.

    python benchmarks/capillary_bench.py

Seeded DEM-like inputs: R = 0.125-0.150 mm, theta = 10 deg, gamma = 0.073 N/m,
uc = 1-40 kPa, d from 0 to 95 % of rupture. Prints a Markdown table.
"""

from __future__ import annotations

import os
import tempfile
import time

import numpy as np
from pendular import capillary


def main() -> None:
    rng = np.random.default_rng(2017)
    n = 20000
    theta = np.radians(10.0)
    r1 = rng.uniform(1.25e-4, 1.5e-4, n)
    r2 = rng.uniform(1.25e-4, 1.5e-4, n)
    uc = np.exp(rng.uniform(np.log(1e3), np.log(4e4), n))
    dr = capillary.rupture_distance(r1, r2, suction=uc, surface_tension=0.073, contact_angle=theta)
    d = 0.95 * dr * rng.uniform(0, 1, n)

    t = time.perf_counter()
    exact = capillary.solve(r1, r2, d, suction=uc, surface_tension=0.073, contact_angle=theta)
    t_exact = time.perf_counter() - t

    with tempfile.TemporaryDirectory() as cache:
        t = time.perf_counter()
        table = capillary.BridgeTable(
            contact_angle=theta, ratio=(1.0, 2.0), suction_star=(0.5, 200.0), cache_dir=cache
        )
        t_build = time.perf_counter() - t
        t = time.perf_counter()
        table2 = capillary.BridgeTable(
            contact_angle=theta, ratio=(1.0, 2.0), suction_star=(0.5, 200.0), cache_dir=cache
        )
        t_load = time.perf_counter() - t
        assert table2.from_cache
    m = 10
    t = time.perf_counter()
    for _ in range(m):
        tab = table.solve(r1, r2, d, suction=uc, surface_tension=0.073)
    t_tab = (time.perf_counter() - t) / m
    ok = exact.exists & tab.exists
    err_f = np.abs(tab.force[ok] / exact.force[ok] - 1).max()
    err_v = np.abs(tab.volume[ok] / exact.volume[ok] - 1).max()
    print("| quantity | value |\n|---|---|")
    print(f"| cores (os.cpu_count) | {os.cpu_count()} |")
    print(
        f"| exact solves, vectorised, {n} DEM-like pairs | {n / t_exact:.3g} /s ({t_exact / n * 1e6:.1f} us each) |"
    )
    print(
        f"| table build, theta 10 deg, ratio 1-2, uc R1/gamma 0.5-200 | {t_build:.2f} s (nodes {table.nodes}) |"
    )
    print(f"| table load from the disk cache | {t_load * 1e3:.1f} ms |")
    print(
        f"| table solves from Python, vectorised | {n / t_tab:.3g} /s ({t_tab / n * 1e9:.0f} ns each, incl. numpy) |"
    )
    print(
        f"| table max relative error (own measure: force, volume) | {table.errors.force:.1e}, {table.errors.volume:.1e} |"
    )
    print(
        f"| table vs exact on these {ok.sum()} pairs (force, volume) | {err_f:.1e}, {err_v:.1e} |"
    )


if __name__ == "__main__":
    main()
