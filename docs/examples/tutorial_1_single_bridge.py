"""
A single capillary bridge
=========================

The exact Laplace-Young bridge between two spheres: force, volume and filling angles
at one distance, the force-distance curve up to rupture, and the meniscus profile.
Radii and distances in metres, suction in pascals, angles in radians.
"""

import matplotlib.pyplot as plt
import numpy as np
from pendular import capillary

r1, r2 = 1.25e-4, 1.5e-4  # [m]
gamma, theta = 0.073, np.radians(10)  # [N/m], [rad]
uc = 4000.0  # suction [Pa]

b = capillary.solve(r1, r2, distance=2e-6, suction=uc, surface_tension=gamma, contact_angle=theta)
print(f"force {b.force:.4e} N, volume {b.volume:.4e} m^3")
print(f"filling angles {np.degrees(b.delta1):.2f} and {np.degrees(b.delta2):.2f} deg")

# %%
# Force against distance, up to the rupture distance at this suction. The solver
# broadcasts like numpy: one call solves every distance.
d_rupt = capillary.rupture_distance(r1, r2, uc, gamma, theta)
d = np.linspace(0.0, d_rupt, 60)
curve = capillary.solve(r1, r2, distance=d, suction=uc, surface_tension=gamma, contact_angle=theta)
print(f"rupture at d = {d_rupt:.4e} m; force at contact {curve.force[0]:.4e} N")

fig, ax = plt.subplots(figsize=(5, 3.5))
ax.plot(d * 1e6, curve.force * 1e3)
ax.set_xlabel("distance d [um]")
ax.set_ylabel("capillary force F [mN]")
ax.set_title(f"R1 = {r1 * 1e3} mm, R2 = {r2 * 1e3} mm, uc = {uc / 1e3:g} kPa")
fig.tight_layout()

# %%
# The meniscus between the two spheres (meridian of the axisymmetric liquid surface).
z, y = capillary.profile(r1, r2, 2e-6, uc, gamma, theta)
fig, ax = plt.subplots(figsize=(5, 3.5))
ax.plot(z * 1e6, y * 1e6, label="meniscus")
ax.set_aspect("equal")
ax.set_xlabel("z along the line of centres [um]")
ax.set_ylabel("y [um]")
ax.legend()
fig.tight_layout()
