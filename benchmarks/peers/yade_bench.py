# Run by YADE, not by plain Python (run_peers.py does this):
#   yade -n -x -j<THREADS> benchmarks/peers/yade_bench.py PACKING.csv dry|wet WARMUP STEPS [TABLE_DIR SUFFIX]
# Loads a pendular packing into a periodic cell with the paper's Table 1 contact law and
# times STEPS steps after WARMUP steps; prints one JSON line starting with {"code": "yade".
#
# Dry: FrictMat young = 20 MPa, poisson = 0.21 -> Ip2_FrictMat_FrictMat_FrictPhys gives
# kn = 2 E R1 R2/(R1+R2) = 10 MPa * 4 R1 R2/(R1+R2) per pair and ks = 0.21 kn; Coulomb
# 20 deg (Law2_ScGeom_FrictPhys_CundallStrack); NewtonIntegrator local damping 0.2; no
# gravity; fixed dt = 7e-7 s; the cell is fixed (no stress control during the timing).
# Wet: Ip2_FrictMat_FrictMat_CapillaryPhys (same kn, ks) + Law2_ScGeom_CapillaryPhys_Capillarity
# at uc = 10 kPa, gamma = 0.073 N/m with its table files M(r=X)SUFFIX read from TABLE_DIR;
# distant bridges: interactions are detected up to the tables' largest rupture distance
# (aabbEnlargeFactor = interactionDetectionFactor = 1 + d_rupt/(R1+R2) for the smallest pair)
# and one step with createDistantMeniscii=True creates a bridge on every pair whose distance
# the tables cover (hydraulic loading, paper Section 4.1); then it is switched off, so
# bridges persist while a solution exists and new ones form at new contacts only.
import json
import math
import os
import sys
import time

# inside yade, __file__ is /usr/bin/yade; sys.argv[0] is this script
HERE = os.path.dirname(os.path.abspath(sys.argv[0]))
sys.path.insert(0, os.path.join(HERE, "..", "packings"))
from packing_io import read_packing  # noqa: E402

PACKING, CASE, WARMUP, STEPS = sys.argv[1], sys.argv[2], int(sys.argv[3]), int(sys.argv[4])
if CASE not in ("dry", "wet"):
    raise SystemExit("case must be 'dry' or 'wet', got %r" % CASE)
TABLE_DIR = sys.argv[5] if len(sys.argv) > 5 else None
SUFFIX = sys.argv[6] if len(sys.argv) > 6 else ""
SUCTION = 10e3  # Pa
GAMMA = 0.073  # N/m
DT = 7e-7  # s
DAMPING = 0.2  # Cundall local damping

pk = read_packing(os.path.abspath(PACKING))
N = len(pk)
O.periodic = True
O.cell.hSize = Matrix3(pk.cell[0], 0, 0, 0, pk.cell[1], 0, 0, 0, pk.cell[2])
mat = O.materials.append(
    FrictMat(young=20e6, poisson=0.21, density=2500.0, frictionAngle=math.radians(20.0))
)
O.bodies.append(
    [sphere(Vector3(*c), r, material=mat) for c, r in zip(pk.centres, pk.radii, strict=False)]
)

detect = 1.0
d_star_max = 0.0
if CASE == "dry":
    O.engines = [
        ForceResetter(),
        InsertionSortCollider([Bo1_Sphere_Aabb()]),
        InteractionLoop(
            [Ig2_Sphere_Sphere_ScGeom()],
            [Ip2_FrictMat_FrictMat_FrictPhys()],
            [Law2_ScGeom_FrictPhys_CundallStrack()],
        ),
        NewtonIntegrator(damping=DAMPING, gravity=(0, 0, 0)),
    ]
else:
    if TABLE_DIR is None:
        raise SystemExit("wet case needs TABLE_DIR (folder holding YADE's M(r=X) capillary files)")
    TABLE_DIR = os.path.abspath(TABLE_DIR)
    # The largest tabulated distance d* = d/R2 over the files the packing uses (r <= 1.25 here),
    # read from the last distance block of each file.
    r_max = max(pk.radii)
    r_min = min(pk.radii)
    for name in ("M(r=1)", "M(r=1.1)", "M(r=1.25)"):
        with open(os.path.join(TABLE_DIR, name + SUFFIX)) as f:
            tok = f.read().split("\n")
        k = 2
        for _ in range(int(tok[1].split()[0])):
            n_rows = int(float(tok[k].split()[0]))
            d_star_max = max(d_star_max, float(tok[k + n_rows].split()[0]))
            k += n_rows + 1
    # Detection reaches d_rupt for the smallest pair: d_rupt <= d*_max R2 <= d*_max r_max.
    detect = 1.0 + d_star_max * r_max / (2.0 * r_min) * 1.05
    os.chdir(TABLE_DIR)  # YADE opens the capillary files relative to the working folder
    O.engines = [
        ForceResetter(),
        InsertionSortCollider([Bo1_Sphere_Aabb(aabbEnlargeFactor=detect)]),
        InteractionLoop(
            [Ig2_Sphere_Sphere_ScGeom(interactionDetectionFactor=detect)],
            [Ip2_FrictMat_FrictMat_CapillaryPhys()],
            [Law2_ScGeom_FrictPhys_CundallStrack(neverErase=True)],
        ),
        Law2_ScGeom_CapillaryPhys_Capillarity(
            label="cap",
            capillaryPressure=SUCTION,
            surfaceTension=GAMMA,
            suffCapFiles=SUFFIX,
            createDistantMeniscii=True,
        ),
        NewtonIntegrator(damping=DAMPING, gravity=(0, 0, 0)),
    ]
O.dt = DT

O.run(1, True)
if CASE == "wet":
    cap.createDistantMeniscii = False
t0 = time.time()
O.run(WARMUP, True)
t1 = time.time()
O.run(STEPS, True)
t2 = time.time()

n_contacts = 0
n_bridges = 0
n_interactions = 0
for i in O.interactions:
    if not i.isReal:
        continue
    n_interactions += 1
    if i.geom.penetrationDepth > 0:
        n_contacts += 1
    if CASE == "wet" and i.phys.meniscus:
        n_bridges += 1
wall = t2 - t1
print(
    json.dumps(
        {
            "code": "yade",
            "version": version,
            "case": CASE,
            "n": N,
            "threads": O.numThreads,
            "warmup_steps": WARMUP,
            "steps": STEPS,
            "wall_s": wall,
            "warmup_wall_s": t1 - t0,
            "particle_steps_per_s": N * STEPS / wall,
            # per sphere = pairs / N (each pair counted once); coordination = 2 pairs / N
            "contacts_per_sphere": n_contacts / N,
            "bridges_per_sphere": n_bridges / N,
            "interactions_per_sphere": n_interactions / N,
            "detection_factor": detect,
            "table_d_star_max": d_star_max,
            "unbalanced": unbalancedForce(),
            "packing": os.path.basename(PACKING),
        }
    )
)
