"""
Stress decomposition of a wet packing
=====================================

The capillary stress of a packing at imposed suctions, split into the four terms of
Duriez et al. (2017, Eq. 25): the liquid volume, the solid-liquid and liquid-gas
interfaces and the contact lines. The analysis needs no dynamics: here it runs on a
packing compressed to 10 kPa by a short DEM run.
"""

import matplotlib.pyplot as plt
import numpy as np
import pendular

pk = pendular.Packing.random(n=400, d_min=0.25e-3, d_max=0.30e-3, seed=1)
sim = pendular.Simulation(pk, pendular.Material())
sim.compress_isotropic(stress=10e3)
packing = sim.packing()
print(packing)

# %%
# One suction: bridges, saturation and the capillary stress tensors [Pa].
st = pendular.capillary_state(
    packing, suction=4e3, surface_tension=0.073, contact_angle=np.radians(10), rule="equilibrium"
)
print(f"{st.n_bridges} bridges ({st.n_distant_bridges} between spheres not touching)")
print(
    f"saturation {st.saturation:.4f}, p_cap {st.p_cap:.1f} Pa, Bishop -uc Sr {st.p_bishop:.1f} Pa"
)
print("sigma_cap [Pa] =\n", np.array2string(st.sigma_cap, precision=2))
for name, tensor in st.contributions.items():
    print(f"  {name:6s} trace/3 = {np.trace(tensor) / 3:9.2f} Pa")

# %%
# A hydraulic path: the mean capillary stress and its four contributions against the
# suction (as the paper's Fig. 5).
suctions = np.array([1e3, 2e3, 4e3, 10e3, 40e3])
rows = [
    pendular.capillary_state(
        packing, suction=u, surface_tension=0.073, contact_angle=np.radians(10)
    )
    for u in suctions
]
fig, ax = plt.subplots(figsize=(5.5, 3.8))
ax.semilogx(suctions, [s.p_cap for s in rows], "k-o", label="p_cap")
for name in ("vw", "ssw", "snw", "gamma"):
    ax.semilogx(suctions, [np.trace(s.contributions[name]) / 3 for s in rows], "--", label=name)
ax.semilogx(suctions, [s.p_bishop for s in rows], ":", label="-uc Sr")
ax.set_xlabel("suction uc [Pa]")
ax.set_ylabel("mean stress [Pa]")
ax.legend(fontsize=8)
fig.tight_layout()
