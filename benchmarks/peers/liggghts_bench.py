#!/usr/bin/env python3
"""Time LIGGGHTS 3.8 on a pendular packing, dry or wet; prints one JSON line.

    python3 benchmarks/peers/liggghts_bench.py PACKING.csv dry|wet --warmup 200 --steps 2000 --np 1
        [--workdir DIR] [--types 8] [--liquid-content 1.5]

Same case as yade_bench.py as far as LIGGGHTS allows:
- contact: ``pair_style gran model hooke/stiffness tangential history``, kn and kt given
  directly. LIGGGHTS takes them per atom-type pair, not per sphere pair: the spheres are
  binned by radius into ``--types`` types (equal-width bins over [Rmin, Rmax]) and each type
  pair gets kn = 1e7 * 4 Ri Rj / (Ri + Rj) N/m with Ri, Rj the bin centres, kt = 0.21 kn.
  With 8 bins over [0.125, 0.15] mm the per-pair kn differs from the exact harmonic mean by
  at most about 0.8 % (half a bin width relative to the radius, halved by the mean).
  Coulomb coefficient tan(20 deg); density 2500 kg/m3; dt = 7e-7 s; no gravity.
- damping: LIGGGHTS has no Cundall local damping; viscous contact damping gamman = gammat =
  1.8e5 1/s (times the effective mass: about 0.2 of critical for kn = 2750 N/m, 0.1375 mm
  spheres) stands in for YADE's local damping 0.2; it costs the same few flops either way.
- wet: ``cohesion easo/capillary/viscous`` (LIGGGHTS' closed-form model: Soulie's force,
  Lian's rupture distance, Nase's viscous force), bridges formed at contact only. Surface
  liquid 1.5 % of the solid volume gives a bridge volume Vb = 0.05 (Vi + Vj) of about
  6.6e-3 R^3, the Laplace-Young volume at contact at uc = 10 kPa (uc* ~ 20, theta = 10 deg;
  YADE table V* = 0.0066); contact angle 10 deg; gamma = 0.073 N/m; viscosity 1e-3 Pa s;
  maxSeparationDistanceRatio 1.1 (the force range cut-off).
- timing: LIGGGHTS' own "Loop time of T on P procs for S steps" of the second ``run``
  (after ``--warmup`` steps); particle-steps/s = N S / T.
"""

import argparse
import json
import math
import os
import re
import shutil
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "packings"))
from packing_io import read_packing  # noqa: E402

KN_PER_D = 1e7  # Pa; kn = KN_PER_D * harmonic-mean diameter
KT_KN = 0.21
FRICTION_DEG = 20.0
DENSITY = 2500.0
DT = 7e-7
GAMMA_DAMP = 1.8e5  # 1/s, see module docstring
SURFACE_TENSION = 0.073
CONTACT_ANGLE_DEG = 10.0
VISCOSITY = 1e-3


def find_liggghts():
    """The LIGGGHTS executable, or None (Debian's package installs /usr/bin/liggghts)."""
    for name in ("liggghts", "lmp_auto", "lmp"):
        p = shutil.which(name)
        if p:
            return p
    return None


def write_data(path, pk, n_types):
    r_lo, r_hi = min(pk.radii), max(pk.radii)
    width = (r_hi - r_lo) / n_types or 1.0
    types = [min(int((r - r_lo) / width), n_types - 1) + 1 for r in pk.radii]
    centres = [r_lo + (k + 0.5) * width for k in range(n_types)]
    tmp = path + ".tmp"
    with open(tmp, "w") as f:
        f.write(
            "LIGGGHTS data file from %s\n\n%d atoms\n%d atom types\n\n"
            % (pk.meta.get("generator", "pendular packing"), len(pk), n_types)
        )
        for axis, L in zip("xyz", pk.cell, strict=False):
            f.write("0 %.17g %slo %shi\n" % (L, axis, axis))
        f.write("\nAtoms\n\n")
        for i, ((x, y, z), r, t) in enumerate(
            zip(pk.centres, pk.radii, types, strict=False), start=1
        ):
            # atom_style granular: id type diameter density x y z
            f.write("%d %d %.17g %.17g %.17g %.17g %.17g\n" % (i, t, 2 * r, DENSITY, x, y, z))
    os.replace(tmp, path)
    return centres


def pair_matrix(name, n, fn):
    vals = " ".join("%.10g" % fn(i, j) for i in range(n) for j in range(n))
    return "fix %s all property/global %s peratomtypepair %d %s" % (name, name, n, vals)


def properties(centres, wet, liquid_content):
    n = len(centres)

    def kn(i, j):
        ri, rj = centres[i], centres[j]
        return KN_PER_D * 4.0 * ri * rj / (ri + rj)

    lines = [
        pair_matrix("kn", n, kn),
        pair_matrix("kt", n, lambda i, j: KT_KN * kn(i, j)),
        pair_matrix("gamman", n, lambda i, j: GAMMA_DAMP),
        pair_matrix("gammat", n, lambda i, j: GAMMA_DAMP),
        pair_matrix("coefficientFriction", n, lambda i, j: math.tan(math.radians(FRICTION_DEG))),
    ]
    if wet:
        lines += [
            "fix minsep all property/global minSeparationDistanceRatio scalar 1.01",
            "fix maxsep all property/global maxSeparationDistanceRatio scalar 1.1",
            "fix liqinit all property/global surfaceLiquidContentInitial scalar %.10g"
            % liquid_content,
            "fix surften all property/global surfaceTension scalar %.10g" % SURFACE_TENSION,
            "fix visc all property/global fluidViscosity scalar %.10g" % VISCOSITY,
            "fix cangle all property/global contactAngle peratomtype %s"
            % " ".join(["%.10g" % math.radians(CONTACT_ANGLE_DEG)] * n),
        ]
    return "\n".join(lines)


LOOP_RE = re.compile(
    r"Loop time of ([0-9.eE+-]+) on (\d+) procs(?: \(\d+ MPI x \d+ OpenMP\))? for (\d+) steps with (\d+) atoms"
)


def main(argv=None):
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("packing")
    ap.add_argument("case", choices=["dry", "wet"])
    ap.add_argument("--warmup", type=int, default=200)
    ap.add_argument("--steps", type=int, default=2000)
    ap.add_argument("--np", type=int, default=1, help="MPI ranks (mpirun -np when > 1)")
    ap.add_argument(
        "--types", type=int, default=8, help="radius bins = atom types carrying kn per type pair"
    )
    ap.add_argument(
        "--liquid-content", type=float, default=1.5, help="surface liquid, %% of solid volume (wet)"
    )
    ap.add_argument(
        "--workdir",
        default=None,
        help="keep input, data and log here (default: a temporary folder)",
    )
    a = ap.parse_args(argv)
    exe = find_liggghts()
    if exe is None:
        print(
            json.dumps(
                {"code": "liggghts", "skipped": "LIGGGHTS not installed (apt-get install liggghts)"}
            )
        )
        return 0
    mpirun = shutil.which("mpirun")
    if a.np > 1 and mpirun is None:
        print(json.dumps({"code": "liggghts", "skipped": "mpirun not found for --np %d" % a.np}))
        return 0
    pk = read_packing(a.packing)
    work = a.workdir or tempfile.mkdtemp(prefix="liggghts_bench_")
    os.makedirs(work, exist_ok=True)
    data = os.path.join(work, "packing.data")
    centres = write_data(data, pk, a.types)
    with open(os.path.join(HERE, "liggghts_template.in")) as f:
        text = f.read()
    r_mean = sum(pk.radii) / len(pk)
    subs = {
        "DATA": data,
        # skin: 0.2 mean radius for dry; wet adds the 0.1 R force range beyond contact
        "SKIN": "%.6g" % (0.2 * r_mean),
        "PROPERTIES": properties(centres, a.case == "wet", a.liquid_content),
        "COHESION": "cohesion easo/capillary/viscous" if a.case == "wet" else "",
        "DT": "%.10g" % DT,
        "THERMO": str(max(a.steps, 1)),
        "WARMUP": str(a.warmup),
        "STEPS": str(a.steps),
    }
    for k, v in subs.items():
        text = text.replace("@%s@" % k, v)
    inp = os.path.join(work, "in.bench")
    with open(inp, "w") as f:
        f.write(text)
    cmd = [exe, "-in", inp, "-log", os.path.join(work, "log.liggghts"), "-echo", "none", "-nocite"]
    if a.np > 1:
        cmd = [mpirun, "--allow-run-as-root", "--oversubscribe", "-np", str(a.np)] + cmd
    res = subprocess.run(cmd, capture_output=True, text=True, cwd=work)
    loops = LOOP_RE.findall(res.stdout)
    if res.returncode != 0 or len(loops) < 2:
        tail = (res.stdout[-2500:] + "\n" + res.stderr[-1500:]).strip()
        print(
            json.dumps(
                {
                    "code": "liggghts",
                    "case": a.case,
                    "n": len(pk),
                    "error": "run failed (rc=%d)" % res.returncode,
                    "command": " ".join(cmd),
                    "tail": tail,
                }
            )
        )
        return 1
    wall, procs, steps, atoms = loops[-1]
    wall, steps, atoms = float(wall), int(steps), int(atoms)
    # coordination from the thermo line printed at the end of the timed run
    cn = None
    thermo = re.findall(r"^\s*(\d+)\s+(\d+)\s+([0-9.eE+-]+)\s+([0-9.eE+-]+)\s*$", res.stdout, re.M)
    if thermo:
        cn = float(thermo[-1][3]) / atoms
    version = re.search(r"LIGGGHTS \(Version ([^,]+)", res.stdout)
    print(
        json.dumps(
            {
                "code": "liggghts",
                "version": version.group(1) if version else "?",
                "case": a.case,
                "n": atoms,
                "threads": int(procs),
                "warmup_steps": a.warmup,
                "steps": steps,
                "wall_s": wall,
                "particle_steps_per_s": atoms * steps / wall,
                "contacts_per_sphere": cn / 2.0 if cn is not None else None,
                "types": a.types,
                "packing": os.path.basename(a.packing),
                "command": " ".join(cmd),
            }
        )
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
