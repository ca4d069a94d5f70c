"""
A triaxial test
===============

A dry packing compressed isotropically to 10 kPa, then sheared along y at a constant
strain rate with the lateral stresses held at 10 kPa; then the same with a suction of
10 kPa (capillary bridges forming at contacts, the ``contact`` rule), compared.
"""

import os

import matplotlib.pyplot as plt
import numpy as np
import pendular

QUICK = os.environ.get("PENDULAR_DOCS_QUICK") == "1"
strain = 0.05 if QUICK else 0.15

pk = pendular.Packing.random(n=300, d_min=0.25e-3, d_max=0.30e-3, seed=2)
results = {}
for uc in (0.0, 10e3):
    sim = pendular.Simulation(pk, pendular.Material())
    sim.compress_isotropic(stress=10e3)
    if uc:
        sim.set_suction(uc, surface_tension=0.073, contact_angle=np.radians(10), rule="contact")
        sim.compress_isotropic(stress=10e3)  # re-equilibrate at 10 kPa total stress
    ts = sim.triaxial(axial_strain=strain, lateral_stress=10e3)
    s = np.asarray(ts["stress_Pa"])
    p = np.trace(s, axis1=1, axis2=2) / 3
    q = s[:, 1, 1] - 0.5 * (s[:, 0, 0] + s[:, 2, 2])
    results[uc] = (np.asarray(ts["axial_strain"]), q / p, np.asarray(ts["volumetric_strain"]))
    print(f"uc = {uc:7.0f} Pa: peak q/p = {np.max(q / p):.3f}, final e = {sim.void_ratio():.3f}")

# %%
# Stress ratio and volumetric strain against axial strain (compression positive).
fig, (a1, a2) = plt.subplots(2, 1, figsize=(5, 5.5), sharex=True)
for uc, (ea, ratio, ev) in results.items():
    a1.plot(ea * 100, ratio, label=f"uc = {uc / 1e3:g} kPa")
    a2.plot(ea * 100, ev * 100)
a1.set_ylabel("q / p (total stress)")
a1.legend()
a2.set_xlabel("axial strain [%]")
a2.set_ylabel("volumetric strain [%]")
fig.tight_layout()
