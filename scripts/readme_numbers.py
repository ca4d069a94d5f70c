#!/usr/bin/env python3
"""Compute every result number README.md quotes, and check or rewrite them there.

    python scripts/readme_numbers.py --check [--only demo triaxial capillary]
    python scripts/readme_numbers.py --write [--only ...]

Each group of numbers is computed by the code (no number is typed by hand) and found in
the README by a pattern around it. ``--check`` compares each number as the README
rounds it (the tolerance is half a unit of the last digit shown; wall times, which
depend on the machine, are not compared) and exits 1 on a difference; ``--write``
rewrites the numbers in place (atomically). Groups and their cost on 2 shared cores:
``capillary`` (Sr and p_cap of the YADE Table 1 packing, exact bridges: seconds),
``demo`` (three 1000-sphere isotropic compressions: about 20 s), ``triaxial`` (the demo
packing sheared to 45 %: about a minute). The test suite checks ``capillary``; the
validation tier (``pytest validation --run-validation``) checks the others.
"""

from __future__ import annotations

import argparse
import math
import re
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "python"))

README = ROOT / "README.md"
TABLE1_N1000 = ROOT / "benchmarks" / "packings" / "table1_N1000.csv"
SUCTIONS_KPA = (1, 2, 4, 10, 40)


@dataclass
class Group:
    """Numbers computed together: ``pattern`` finds them in the README (one named group
    per number); ``compute`` returns the README text of each; ``timings`` are the groups
    that are wall times (rewritten, never compared)."""

    name: str
    pattern: str
    compute: Callable[[], dict[str, str]]
    timings: tuple[str, ...] = ()


def _material():
    import pendular

    return pendular.Material(
        kn_over_d=10e6, kt_over_kn=0.21, friction_angle="20 deg", density=2500.0
    )


def _demo_sim(seed: int):
    """The dry stage of ``pendular demo --seed S`` (same packing, material, target)."""
    import pendular

    pk = pendular.Packing.random(n=1000, d_min=0.25e-3, d_max=0.30e-3, seed=seed)
    sim = pendular.Simulation(pk, _material())
    rep = sim.compress_isotropic(stress=10e3, void_ratio=0.61)
    if not rep.converged:
        raise RuntimeError(f"demo seed {seed}: {rep.stop_reason}")
    return sim, rep


def demo() -> dict[str, str]:
    reps = [_demo_sim(seed)[1] for seed in (1, 2, 3)]
    z = [r.coordination for r in reps]
    return {
        "e1": f"{reps[0].void_ratio:.4f}",
        "e2": f"{reps[1].void_ratio:.4f}",
        "e3": f"{reps[2].void_ratio:.4f}",
        "phi": f"{np.mean([math.degrees(r.compaction_friction_angle) for r in reps]):.1f}",
        "zlo": f"{min(z):.1f}",
        "zhi": f"{max(z):.1f}",
    }


def triaxial() -> dict[str, str]:
    sim, rep = _demo_sim(1)
    t0 = time.perf_counter()
    ts = sim.triaxial(axial_strain=0.45, lateral_stress=10e3)
    wall = time.perf_counter() - t0
    s = ts.stress
    sx, sy, sz = s[:, 0, 0], s[:, 1, 1], s[:, 2, 2]
    p = (sx + sy + sz) / 3
    q = sy - 0.5 * (sx + sz)
    eta = q / p
    strain = ts.axial_strain
    k = int(np.argmax(eta))
    late = strain >= 0.35  # the critical state: the last 10 % of strain
    held = strain > 0.01  # once the servo has caught the shear
    lateral = np.concatenate([sx[held], sz[held]])
    return {
        "e0": f"{rep.void_ratio:.3f}",
        "peak": f"{eta[k]:.2f}",
        "peak_at": f"{100 * strain[k]:.0f}",
        "eta_cs": f"{np.mean(eta[late]):.2f}",
        "e_cs": f"{np.mean(ts.void_ratio[late]):.2f}",
        "z_cs": f"{np.mean(ts.coordination[late]):.1f}",
        "lateral": f"{100 * np.max(np.abs(lateral / 10e3 - 1)):.1f}",
        "steps": f"{int(round(int(ts.step[-1] - ts.step[0]), -3)):,}".replace(",", " "),
        "wall": f"{wall:.0f}",
    }


def capillary() -> dict[str, str]:
    import pendular

    pk = pendular.Packing.load(TABLE1_N1000)
    sr, pcap = [], []
    for uc in SUCTIONS_KPA:
        st = pendular.capillary_state(
            pk,
            suction=uc * 1e3,
            surface_tension=0.073,
            contact_angle=np.radians(10),
            rule="equilibrium",
            overlap="zero",
        )
        sr.append(st.saturation)
        pcap.append(st.p_cap)
    out = {f"sr{k}": f"{v:.4f}" for k, v in enumerate(sr)}
    out["pcap_lo"] = f"{min(pcap):.0f}"
    out["pcap_hi"] = f"{max(pcap):.0f}"
    return out


_N = r"-?[\d.]+"
GROUPS = {
    g.name: g
    for g in [
        Group(
            "demo",
            rf"seeds 1-3\) reaches e = (?P<e1>{_N}), (?P<e2>{_N}), (?P<e3>{_N}) at 10 kPa\s+"
            rf"\(compaction friction about (?P<phi>{_N}) deg\), Z = (?P<zlo>{_N})-(?P<zhi>{_N})\.",
            demo,
        ),
        Group(
            "triaxial",
            rf"On the demo packing \(1000 spheres, e = (?P<e0>{_N})\) to 45 %: peak q/p = "
            rf"(?P<peak>{_N}) near (?P<peak_at>{_N}) %,\s+then a critical state with q/p = "
            rf"(?P<eta_cs>{_N}), e = (?P<e_cs>{_N}), Z = (?P<z_cs>{_N}), lateral stresses held\s+"
            rf"within about (?P<lateral>{_N}) % of 10 kPa \((?P<steps>[\d ]+) steps, "
            rf"(?P<wall>{_N}) s on 2 shared cores\)",
            triaxial,
            timings=("wall",),
        ),
        Group(
            "capillary",
            rf"this\s+analysis gives Sr = (?P<sr0>{_N}), (?P<sr1>{_N}), (?P<sr2>{_N}), "
            rf"(?P<sr3>{_N}), (?P<sr4>{_N}) at uc = 1, 2, 4, 10, 40 kPa and\s+"
            rf"p_cap from (?P<pcap_lo>{_N}) to (?P<pcap_hi>{_N}) Pa",
            capillary,
        ),
    ]
}


def find(text: str, group: Group) -> re.Match:
    m = re.search(group.pattern, text)
    if m is None:
        raise SystemExit(f"readme_numbers: the {group.name!r} sentence is not in {README}")
    return m


def differences(text: str, group: Group, values: dict[str, str]) -> list[str]:
    """The numbers of ``group`` whose README text differs from ``values``."""
    m = find(text, group)
    return [
        f"{group.name}.{k}: README {m.group(k)!r}, code {v!r}"
        for k, v in values.items()
        if k not in group.timings and m.group(k) != v
    ]


def rewrite(text: str, group: Group, values: dict[str, str]) -> str:
    m = find(text, group)
    out, at = [], 0
    for k in sorted(values, key=m.start):
        out.append(text[at : m.start(k)])
        out.append(values[k])
        at = m.end(k)
    out.append(text[at:])
    return "".join(out)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    mode = ap.add_mutually_exclusive_group(required=True)
    mode.add_argument("--check", action="store_true", help="compare; exit 1 on a difference")
    mode.add_argument("--write", action="store_true", help="rewrite the numbers in README.md")
    ap.add_argument("--only", nargs="+", choices=list(GROUPS), default=list(GROUPS))
    args = ap.parse_args(argv)
    text = README.read_text()
    problems = []
    for name in args.only:
        group = GROUPS[name]
        values = group.compute()
        print(f"{name}: {values}")
        if args.write:
            text = rewrite(text, group, values)
        else:
            problems += differences(text, group, values)
    if args.write:
        from pendular.io.atomic import write_text

        write_text(README, text)
        print(f"wrote {README}")
        return 0
    for p in problems:
        print(p, file=sys.stderr)
    return 1 if problems else 0


if __name__ == "__main__":
    raise SystemExit(main())
