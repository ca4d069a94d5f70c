# Run by YADE, not by plain Python:
#   yade -n -x -j1 benchmarks/packings/yade_compact.py N SEED OUT.csv
# Builds a dense periodic packing of the paper's Table 1 spheres (Duriez et al. 2017):
# diameters uniform in number in [0.25, 0.30] mm, isotropic compaction to 10 kPa with a
# low friction angle, then writes it in the pendular packing format (CSV, see
# benchmarks/packings/README.md). YADE's sign convention is tension positive, hence the
# negative goal stresses below.
import json
import math
import os
import sys
import time

from yade import pack  # noqa: E402  (yade's own module, only present inside yade)

N = int(sys.argv[1])
SEED = int(sys.argv[2])
OUT = sys.argv[3]
PRESSURE = 10e3  # Pa, compaction pressure (Table 1 packing)
FRICTION_COMPACTION_DEG = 3.0  # deg, low friction during compaction -> void ratio near 0.6
R_MIN, R_MAX = 0.125e-3, 0.150e-3  # m
YOUNG = 20e6  # Pa; YADE's FrictPhys gives kn = 2 E R1 R2/(R1+R2) = 10 MPa * harmonic-mean D
POISSON = 0.21  # YADE uses it as kt/kn
# Mass scaling for the compaction only: quasi-static end state does not depend on the
# density, and a 100x heavier sphere allows a 10x larger stable time step.
DENSITY_COMPACTION = 2500.0 * 100.0  # kg/m3

r_mean = 0.5 * (R_MIN + R_MAX)
r_fuzz = (R_MAX - R_MIN) / (R_MAX + R_MIN)
# Initial cloud at porosity 0.75 (loose enough for makeCloud to place N spheres).
mean_r3 = (R_MAX**4 - R_MIN**4) / (4.0 * (R_MAX - R_MIN))  # <r^3>, r uniform in number
v_solid = N * 4.0 / 3.0 * math.pi * mean_r3
L0 = (v_solid / (1.0 - 0.75)) ** (1.0 / 3.0)

O.periodic = True
mat = O.materials.append(
    FrictMat(
        young=YOUNG,
        poisson=POISSON,
        density=DENSITY_COMPACTION,
        frictionAngle=math.radians(FRICTION_COMPACTION_DEG),
    )
)
sp = pack.SpherePack()
n_made = sp.makeCloud(
    (0, 0, 0), (L0, L0, L0), rMean=r_mean, rRelFuzz=r_fuzz, num=N, periodic=True, seed=SEED
)
if n_made != N:
    raise RuntimeError("makeCloud placed %d spheres instead of N=%d" % (n_made, N))
sp.toSimulation(material=mat)

done = {"flag": False}


def compaction_done():
    done["flag"] = True
    O.pause()


O.engines = [
    ForceResetter(),
    InsertionSortCollider([Bo1_Sphere_Aabb()]),
    InteractionLoop(
        [Ig2_Sphere_Sphere_ScGeom()],
        [Ip2_FrictMat_FrictMat_FrictPhys()],
        [Law2_ScGeom_FrictPhys_CundallStrack()],
    ),
    PeriTriaxController(
        label="triax",
        goal=(-PRESSURE, -PRESSURE, -PRESSURE),
        stressMask=7,
        dynCell=True,
        maxStrainRate=(2.0, 2.0, 2.0),
        maxUnbalanced=1e-3,
        relStressTol=1e-3,
        doneHook="compaction_done()",
    ),
    NewtonIntegrator(damping=0.5),
]
O.dt = 0.5 * PWaveTimeStep()
t0 = time.time()
max_iter = 400000
while not done["flag"] and O.iter < max_iter:
    O.run(2000, True)
wall = time.time() - t0

cell = O.cell.hSize
Lx, Ly, Lz = cell[0, 0], cell[1, 1], cell[2, 2]
off_diag = max(abs(cell[i, j]) for i in range(3) for j in range(3) if i != j)
if off_diag > 1e-12:
    raise RuntimeError("cell is not orthorhombic after compaction")
v_spheres = sum(4.0 / 3.0 * math.pi * b.shape.radius**3 for b in O.bodies)
v_cell = Lx * Ly * Lz
e = (v_cell - v_spheres) / v_spheres
stress = getStress()  # YADE sign: tension positive
p = -(stress[0, 0] + stress[1, 1] + stress[2, 2]) / 3.0

tmp = OUT + ".tmp%d" % os.getpid()
with open(tmp, "w") as f:
    f.write("# pendular-packing v1\n")
    f.write("# cell %.17g %.17g %.17g\n" % (Lx, Ly, Lz))
    f.write("# generator benchmarks/packings/yade_compact.py (YADE %s)\n" % version)
    f.write("# seed %d\n" % SEED)
    f.write("# yade_threads %d\n" % O.numThreads)
    f.write("# compaction_pressure_Pa %.17g\n" % PRESSURE)
    f.write("# compaction_friction_deg %.17g\n" % FRICTION_COMPACTION_DEG)
    f.write("# void_ratio %.6f\n" % e)
    f.write("# mean_stress_Pa %.6g\n" % p)
    f.write("# unbalanced_force %.3g\n" % unbalancedForce())
    f.write("x_m,y_m,z_m,radius_m\n")
    for b in O.bodies:
        # wrap centres into [0, L): the packing format's box is 0..L on each axis
        x = O.cell.wrap(b.state.pos)
        f.write("%.17g,%.17g,%.17g,%.17g\n" % (x[0], x[1], x[2], b.shape.radius))
os.replace(tmp, OUT)
print(
    json.dumps(
        {
            "n": N,
            "seed": SEED,
            "out": OUT,
            "converged": done["flag"],
            "iter": O.iter,
            "wall_s": wall,
            "void_ratio": e,
            "mean_stress_Pa": p,
            "unbalanced": unbalancedForce(),
            "cell_m": [Lx, Ly, Lz],
        }
    )
)
