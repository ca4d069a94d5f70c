"""Short hydraulic-loading check of the wet engine (not the Experiment 1 driver): the
YADE-made 1000-sphere Table 1 packing re-equilibrated dry at 10 kPa, then at each suction
(rule 'equilibrium', theta = 10 deg) re-equilibrated at 10 kPa total stress; prints the
total, contact and capillary mean stresses, the exact analysis of the engine's bridges
(p_cap Eq. 25, p_cap_dem Eq. 32), Sr and the wall time.

    python benchmarks/wet_hydraulic_check.py [benchmarks/packings/table1_N1000.csv]
"""

import sys
import time

import numpy as np
import pendular

pk = pendular.Packing.load(
    sys.argv[1] if len(sys.argv) > 1 else "benchmarks/packings/table1_N1000.csv"
)
sim = pendular.Simulation(pk, pendular.Material())
t0 = time.time()
r = sim.compress_isotropic(stress=10e3, unbalanced_tol=1e-3, stress_tol=1e-3)
print(
    "dry",
    r.steps,
    r.converged,
    sim.void_ratio(),
    np.diag(sim.stress()),
    f"{time.time() - t0:.1f}s",
)
for uc in [1e3, 4e3, 40e3]:
    t0 = time.time()
    sim.set_suction(uc, surface_tension=0.073, contact_angle="10 deg", rule="equilibrium")
    r = sim.compress_isotropic(stress=10e3, unbalanced_tol=1e-3, stress_tol=1e-3)
    st = sim.capillary_state()
    print(
        f"uc {uc:g}: steps {r.steps} conv {r.converged} e {sim.void_ratio():.4f} total {np.trace(sim.stress()) / 3:.1f} "
        f"contact {np.trace(sim.stress('contact')) / 3:.1f} cap(engine) {np.trace(sim.stress('capillary')) / 3:.2f} "
        f"p_cap {st.p_cap:.2f} p_cap_dem {np.trace(st.sigma_cap_dem) / 3:.2f} Sr {st.saturation:.4f} n {st.n_bridges} "
        f"ovl {st.max_overlap_ratio:.1e} {time.time() - t0:.1f}s"
    )
