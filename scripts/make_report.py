#!/usr/bin/env python3
"""Generate docs/reproduction.md (and docs/figures/*.png) from the experiments' outputs.

    python scripts/make_report.py [--runs runs] [--out docs/reproduction.md]

Reads each run folder ``<runs>/<experiment>/`` (written by ``pendular run
experiments/<experiment>.toml --out <runs>/<experiment>``): ``config.resolved.toml``,
``run.json`` (or, for a run still going or interrupted, ``state/checkpoint.json``),
``timeseries.csv``, ``summary.json`` and the ``fig*.png``. A run that is missing or
partial is reported as such; nothing is made up. The figures are copied to
``docs/figures/`` so the report renders on its own.
"""

from __future__ import annotations

import argparse
import json
import math
import shutil
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
try:  # the installed package (pip install .); else the source tree of a develop build
    import pendular  # noqa: F401
except ImportError:
    sys.path.insert(0, str(ROOT / "python"))

try:
    import tomllib
except ModuleNotFoundError:  # Python 3.10
    import tomli as tomllib  # type: ignore[no-redef]

from pendular.io.atomic import write_text  # noqa: E402
from pendular.io.table import read_table  # noqa: E402

EXPERIMENTS = ["isotropic_hydraulic", "critical_state", "single_bridge", "wet_triaxial"]
#: Experiments whose driver module has a ``summary(table)`` for partial runs.
SUMMARIES = {"isotropic_hydraulic", "critical_state", "wet_triaxial"}

#: What the paper's figures show (Section 4 of Duriez et al. 2017), in our words.
PAPER_FIGURES = {
    "fig04": (
        "isotropic_hydraulic",
        "Scalars m of the four microstructure tensors (mu_Vw, "
        "mu_Ssw, mu_Snw, mu_Gamma) during the hydraulic loading of the isotropic sample "
        "(10 kPa), against Sr. The tensors are spherical (Eq. 37): t = 0; every m grows "
        "with Sr (more liquid, larger wetted caps, menisci and contact lines).",
    ),
    "fig05": (
        "isotropic_hydraulic",
        "(a) The four contributions to p_cap (Eq. 43) against "
        "Sr: at vanishing Sr the capillary-pressure term on the wetted solid surfaces "
        "dominates; toward the end of the pendular regime the surface-tension terms "
        "(menisci, contact lines) grow. (b) p_cap is little affected by Sr (non-zero "
        "limit as Sr -> 0) and is much larger in magnitude than Bishop's -uc Sr, which "
        "underestimates it.",
    ),
    "fig06": (
        "critical_state",
        "m and t of each microstructure tensor at critical state "
        "(after 45 % dry axial strain) during the hydraulic loading: mu_Ssw and "
        "mu_Gamma show a deviatoric part (t != 0), mu_Vw none (t_Vw = 0), and mu_Snw "
        "is spherical to a very good approximation.",
    ),
    "fig07": (
        "critical_state",
        "t/m of mu_Ssw against t_F/m_F = 3 t_F of the fabric versus "
        "suction: the two come within 11 % at uc = 40 kPa (Sr ~ 0.063 %); at higher "
        "Sr (lower suction) bridges between separated particles make mu_Ssw less "
        "deviatoric while t_F is barely affected by the hydraulic loading.",
    ),
    "fig08": (
        "single_bridge",
        "t/m of mu_Snw for one bridge with R2/R1 = 1.1 against "
        "d* = d/R2 for several dimensionless suctions uc*: a single meniscus is "
        "deviatoric (its shape is oriented), the more so near rupture.",
    ),
    "fig09": (
        "critical_state",
        "Deviatoric nature of mu_Snw at critical state: (a) at the "
        "bridge scale (t/m of each bridge, non-zero), (b) at the sample scale, where "
        "the bridges' deviatoric parts approximately cancel (sample mu_Snw "
        "spherical).",
    ),
    "fig10": (
        "critical_state",
        "Capillary stresses at critical state: (a) q_cap and its "
        "contributions against Sr, from the capillary pressure on the wetted surfaces "
        "at low Sr, with a significant surface-tension part at higher Sr; (b) p_cap, "
        "Bishop's -uc Sr (inadequate: it has no deviatoric part and underestimates "
        "|p_cap|) and q_cap, which is non-zero (negative, Eq. 47).",
    ),
    "fig11": (
        "wet_triaxial",
        "Triaxial compressions at uc = 4 and 40 kPa, 10 kPa "
        "confinement: (a) similar stress paths q vs axial strain at both suctions, "
        "the capillary stresses being a small part of the total; (b) capillary "
        "stresses along the path, with a deviatoric part largest (in magnitude) at the "
        "start of the softening, before the critical state; Sr within about "
        "[2.8 %, 3.6 %] at 4 kPa and [0.06 %, 0.09 %] at 40 kPa.",
    ),
    "fig12": (
        "wet_triaxial",
        "Microstructure along the compressions: (a) the fabric turns "
        "anisotropic and mu_Ssw follows it, more closely at 40 kPa; (b) mu_Snw stays "
        "spherical; mu_Gamma is the most deviatoric (t/m) because of the low contact "
        "angle.",
    ),
}

#: Reference numbers for a 1000-sphere Table 1 packing computed with YADE (given with the
#: task; not in the paper): void ratio and coordination at 10 kPa, and Sr per suction.
YADE_1000 = {
    "void_ratio": 0.6165,
    "coordination": 5.76,
    "saturation": {1e3: 0.208, 2e3: 0.101, 4e3: 0.041, 10e3: 0.0099, 40e3: 0.0009},
    "p_cap_range_Pa": (-1.0e3, -0.94e3),
}


#: Config keys renamed to the API's keywords (pendular.config.RENAMED_KEYS), new -> old.
OLD_KEYS = {"dt_safety": "timestep_safety", "unbalanced_tol": "unbalanced_force"}


def _load(run: Path, name: str) -> dict:
    """What a run folder holds: config, status, wall times, table, summary."""
    info: dict = {"path": run, "exists": run.exists()}
    if not run.exists():
        return info
    cfg = run / "config.resolved.toml"
    info["config"] = tomllib.loads(cfg.read_text()) if cfg.exists() else {}
    if (run / "run.json").exists():
        rj = json.loads((run / "run.json").read_text())
        info.update(status="complete", wall=rj["wall_s"], finished=rj.get("finished_utc"))
    elif (run / "state" / "checkpoint.json").exists():
        m = json.loads((run / "state" / "checkpoint.json").read_text())
        info.update(
            status=f"partial (last checkpoint in stage '{m['stage']}', "
            f"{'complete' if m['stage_complete'] else 'in progress'})",
            wall=m.get("wall_s", {}),
        )
    else:
        info.update(status="started, no checkpoint yet", wall={})
    if (run / "timeseries.csv").exists():
        info["table"] = read_table(run / "timeseries.csv")
    if (run / "version.txt").exists():
        kv = dict(
            line.split(": ", 1)
            for line in (run / "version.txt").read_text().splitlines()
            if ": " in line
        )
        info["git_commit"] = kv.get("git_commit", "not recorded")
    if "table" in info and name in SUMMARIES:
        # The driver's summary of the rows recorded (the same function that wrote
        # summary.json at the run's end; a partial run has no summary.json yet).
        import importlib

        mod = importlib.import_module(f"pendular.experiments.{name}")
        if name == "wet_triaxial":
            info["summary"] = mod.summary(
                info["table"], info["config"].get("loading", {}).get("lateral_stress")
            )
        else:
            info["summary"] = mod.summary(info["table"])
    elif (run / "summary.json").exists():
        info["summary"] = json.loads((run / "summary.json").read_text())
    return info


def _pct(x) -> str:
    return "—" if x is None or (isinstance(x, float) and math.isnan(x)) else f"{100 * x:.3g} %"


def _num(x, fmt="{:.4g}") -> str:
    return "—" if x is None or (isinstance(x, float) and math.isnan(x)) else fmt.format(x)


def _diff(ours, paper, rel=True) -> str:
    if ours is None or paper is None:
        return "—"
    if rel and paper != 0:
        return f"{100 * (ours - paper) / abs(paper):+.3g} %"
    return f"{ours - paper:+.3g}"


def _wall(info) -> str:
    w = info.get("wall") or {}
    if not w:
        return "—"
    total = w.get("total", sum(v for k, v in w.items() if k != "total"))
    parts = ", ".join(f"{k} {v:.0f} s" for k, v in w.items() if k != "total")
    return f"{total:.0f} s ({parts})"


def _run_rows(runs: dict) -> list[str]:
    rows = [
        "| experiment | status | spheres | axial strain rate | time step | inertial number "
        "| wall time | code (git commit) |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for name in EXPERIMENTS:
        info = runs[name]
        if not info["exists"]:
            rows.append(f"| `{name}` | not run | | | | | | |")
            continue
        t = info.get("table", {})
        cfg = info.get("config", {})
        n = int(t["n_particles"][0]) if "n_particles" in t and len(t["n_particles"]) else None
        rate = (
            float(np.nanmax(t["strain_rate_per_s"]))
            if "strain_rate_per_s" in t and np.any(np.isfinite(t["strain_rate_per_s"]))
            else None
        )
        dt = float(t["dt_s"][0]) if "dt_s" in t and len(t["dt_s"]) else None
        inum = cfg.get("loading", {}).get("inertial_number")
        rows.append(
            f"| `{name}` | {info['status']} | {n if n else '—'} | "
            f"{_num(rate, '{:.3g} 1/s')} | {_num(dt, '{:.3g} s')} | "
            f"{_num(inum, '{:g}') if 'strain_rate_per_s' in t else '—'} | {_wall(info)} "
            f"| {info.get('git_commit', '—')[:12]}{'+dirty' if info.get('git_commit', '').endswith('+dirty') else ''} |"
        )
    return rows


def _table1(runs: dict) -> list[str]:
    cfg = next(
        (
            runs[n]["config"]
            for n in ("critical_state", "isotropic_hydraulic", "wet_triaxial")
            if runs[n].get("config")
        ),
        None,
    )
    rows = ["| parameter | paper (Table 1) | used |", "|---|---|---|"]
    paper = [
        ("kn / D_mean", "10 MPa", ("material", "kn_over_d"), 1e-6, "MPa"),
        ("kt / kn", "0.21", ("material", "kt_over_kn"), 1, ""),
        ("friction angle", "20 deg", ("material", "friction_angle"), 180 / math.pi, "deg"),
        ("D_min", "0.25 mm", ("packing", "d_min"), 1e3, "mm"),
        ("D_max", "0.30 mm", ("packing", "d_max"), 1e3, "mm"),
        ("void ratio e (target)", "0.61", ("packing", "void_ratio"), 1, ""),
        ("surface tension", "0.073 N/m", ("capillary", "surface_tension"), 1, "N/m"),
        ("contact angle", "10 deg", ("capillary", "contact_angle"), 180 / math.pi, "deg"),
    ]
    for name, pv, (sec, key), f, unit in paper:
        section = cfg.get(sec, {}) if cfg else {}
        # Runs made before the keys were renamed keep their old names.
        v = section.get(key, section.get(OLD_KEYS.get(key, ""), None))
        rows.append(f"| {name} | {pv} | {_num(None if v is None else v * f, '{:.4g}')} {unit} |")
    extra = [
        ("density", ("material", "density"), 1, "kg/m^3"),
        ("local damping", ("material", "damping"), 1, ""),
        ("time step / critical", ("equilibrium", "dt_safety"), 1, ""),
        ("unbalanced-force tolerance", ("equilibrium", "unbalanced_tol"), 1, ""),
    ]
    for name, (sec, key), _f, unit in extra:
        section = cfg.get(sec, {}) if cfg else {}
        # Runs made before the keys were renamed keep their old names.
        v = section.get(key, section.get(OLD_KEYS.get(key, ""), None))
        rows.append(f"| {name} (not in the paper) | — | {_num(v, '{:.4g}')} {unit} |")
    return rows


def _numbers(runs: dict) -> list[str]:
    rows = [
        "| quantity | paper | reference (YADE, 1000 spheres) | ours | ours − paper "
        "(or − reference) | run |",
        "|---|---|---|---|---|---|",
    ]
    iso = runs["isotropic_hydraulic"].get("summary", {})
    cs = runs["critical_state"].get("summary", {})
    wt = runs["wet_triaxial"].get("summary", {})
    # Isotropic state: from whichever run prepared one.
    e = z = None
    src = None
    for name in ("isotropic_hydraulic", "critical_state", "wet_triaxial"):
        t = runs[name].get("table")
        if t is not None and "stage" in t and np.any(t["stage"] == "prepare"):
            m = t["stage"] == "prepare"
            e, z, src = float(t["void_ratio"][m][-1]), float(t["coordination"][m][-1]), name
            break
    rows.append(
        f"| void ratio e at 10 kPa | 0.61 | {YADE_1000['void_ratio']} | {_num(e)} | "
        f"{_diff(e, 0.61, rel=False)} ({_diff(e, YADE_1000['void_ratio'], rel=False)}) "
        f"| {src or '—'} |"
    )
    rows.append(
        f"| coordination Z at 10 kPa | — | {YADE_1000['coordination']} | {_num(z)} | "
        f"({_diff(z, YADE_1000['coordination'], rel=False)}) | {src or '—'} |"
    )
    hyd = {round(r["suction_Pa"]): r for r in iso.get("hydraulic", [])}
    for uc, sr_ref in YADE_1000["saturation"].items():
        r = hyd.get(round(uc))
        sr = r["saturation"] if r else None
        rows.append(
            f"| Sr at uc = {uc / 1e3:g} kPa (isotropic) | — | "
            f"{_pct(sr_ref)} | {_pct(sr)} | ({_diff(sr, sr_ref)}) | isotropic_hydraulic |"
        )
    lo, hi = YADE_1000["p_cap_range_Pa"]
    for uc, r in sorted(hyd.items()):
        if uc in {round(u) for u in YADE_1000["saturation"]}:
            pc = r["p_cap_Pa"]
            inside = (
                "inside" if lo <= pc <= hi else f"{min(abs(pc - lo), abs(pc - hi)):.3g} Pa outside"
            )
            rows.append(
                f"| p_cap at uc = {uc / 1e3:g} kPa (isotropic) | little affected by Sr "
                f"(Fig. 5(b)) | {lo / 1e3:g} to {hi / 1e3:g} kPa | "
                f"{r['p_cap_Pa'] / 1e3:.4g} kPa (DEM Eq. 32: {r['p_cap_dem_Pa'] / 1e3:.4g}) | "
                f"{inside} the reference range | isotropic_hydraulic |"
            )
    for uc, r in sorted(hyd.items()):
        rows.append(
            f"| p_cap vs Bishop −uc Sr at {uc / 1e3:g} kPa (isotropic) | Bishop "
            f"underestimates | — | p_cap = {r['p_cap_Pa'] / 1e3:.4g} kPa, −uc Sr = "
            f"{r['p_bishop_Pa'] / 1e3:.3g} kPa (ratio {r['p_cap_Pa'] / r['p_bishop_Pa']:.3g}) "
            f"| {'agrees' if abs(r['p_cap_Pa']) > abs(r['p_bishop_Pa']) else 'differs'} "
            f"| isotropic_hydraulic |"
        )
    c = cs.get("critical_state")
    if c:
        rows.append(
            f"| axial strain at critical state | 45 % | — | {_pct(c['axial_strain'])} | "
            f"{_diff(c['axial_strain'], 0.45, rel=False)} | critical_state |"
        )
        rows.append(
            f"| lateral stress at critical state | 10 kPa | — | "
            f"{c['lateral_stress_Pa'] / 1e3:.4g} kPa | "
            f"{_diff(c['lateral_stress_Pa'], 10e3)} | critical_state |"
        )
        rows.append(
            f"| q/p at critical state (mean, last 10 % of the path) | — | — | "
            f"{c['q_over_p_last10pct_mean']:.3g} (peak {c['q_over_p_peak']:.3g}) | — "
            f"| critical_state |"
        )
        rows.append(
            f"| t_F / m_F at critical state | — | — | {c['t_F_over_m_F']:.3g} | — "
            f"| critical_state |"
        )
    hc = {round(r["suction_Pa"]): r for r in cs.get("hydraulic", [])}
    r40 = hc.get(40000)
    if r40:
        rows.append(
            f"| Sr at uc = 40 kPa (critical state) | 0.063 % | — | "
            f"{_pct(r40['saturation'])} | {_diff(r40['saturation'], 0.00063)} | "
            "critical_state |"
        )
        rows.append(
            f"| &#124;t/m(mu_Ssw) − t_F/m_F&#124; / (t_F/m_F) at 40 kPa | 11 % | — | "
            f"{_pct(r40['ssw_vs_fabric_rel_diff'])} | "
            f"{100 * (r40['ssw_vs_fabric_rel_diff'] - 0.11):+.2g} percentage points "
            "| critical_state |"
        )
    for uc, r in sorted(hc.items()):
        rows.append(
            f"| q_cap at {uc / 1e3:g} kPa (critical state) | non-zero, negative (Eq. 47) "
            f"| — | {r['q_cap_Pa']:.4g} Pa (q_cap/p_cap = {r['q_cap_Pa'] / r['p_cap_Pa']:.3g}) "
            f"| {'same sign' if r['q_cap_Pa'] < 0 else 'opposite sign'} | critical_state |"
        )
    for uc, r in sorted(hc.items()):
        if r.get("t_over_m_snw") is not None:
            rows.append(
                f"| t/m of mu_Snw, sample scale, {uc / 1e3:g} kPa | ~0 (spherical) | — | "
                f"{r['t_over_m_snw']:.3g} (mu_Ssw: {r['t_over_m_ssw']:.3g}) | — | "
                "critical_state |"
            )
    for name in ("isotropic_hydraulic", "critical_state", "wet_triaxial"):
        t = runs[name].get("table")
        if t is None or "p_cap_dem_Pa" not in t:
            continue
        ok = np.isfinite(t["p_cap_dem_Pa"]) & (t["p_cap_dem_Pa"] != 0)
        res = np.abs(t["p_cap_Pa"][ok] - t["p_cap_dem_Pa"][ok]) / np.abs(t["p_cap_dem_Pa"][ok])
        ov = t["max_overlap_ratio"][ok] if "max_overlap_ratio" in t else np.full(res.shape, np.nan)
        rows.append(
            f"| tr sigma_cap = tr sigma_cap_DEM (Eq. 33-36), {name} | equal (proved) "
            f"| — | largest relative difference {res.max():.2g} over {res.size} rows "
            f"(bound from the d = 0 overlap convention: {np.nanmax(ov):.2g}) | "
            f"{'within the bound' if np.all(res <= ov + 1e-6) else 'exceeds the bound'} "
            f"| {name} |"
        )
    paper_sr = {4000: (0.028, 0.036), 40000: (0.0006, 0.0009)}
    for _key, r in sorted(wt.items(), key=lambda kv: float(kv[0])):
        uc = round(r["suction_Pa"])
        p = paper_sr.get(uc)
        ptxt = f"[{_pct(p[0])}, {_pct(p[1])}]" if p else "—"
        rows.append(
            f"| Sr range during the triaxial at {uc / 1e3:g} kPa | {ptxt} | — | "
            f"[{_pct(r['saturation_min'])}, {_pct(r['saturation_max'])}] | "
            f"{'min ' + _diff(r['saturation_min'], p[0]) + ', max ' + _diff(r['saturation_max'], p[1]) if p else '—'} "
            "| wet_triaxial |"
        )
        rows.append(
            f"| q_cap extremes during the triaxial at {uc / 1e3:g} kPa | non-zero, largest "
            f"before the critical state | — | [{r['q_cap_min_Pa']:.4g}, {r['q_cap_max_Pa']:.4g}] Pa, "
            f"largest magnitude at axial strain {_pct(r['axial_strain_at_max_abs_q_cap'])} | — "
            "| wet_triaxial |"
        )
        rows.append(
            f"| peak q (axial strain) at {uc / 1e3:g} kPa | similar at both suctions | — | "
            f"{r['q_peak_Pa'] / 1e3:.4g} kPa ({_pct(r['axial_strain_at_q_peak'])}) | — | "
            "wet_triaxial |"
        )
    return rows


def _small_png(src: Path, dst: Path) -> None:
    """Copy a figure as a 256-colour PNG (line plots lose nothing visible; about a third
    of the size), atomically; a plain copy if Pillow is missing."""
    try:
        from PIL import Image
    except ImportError:
        shutil.copyfile(src, dst)
        return
    import io

    from pendular.io.atomic import write_bytes

    buf = io.BytesIO()
    Image.open(src).convert("RGB").quantize(256).save(buf, format="PNG", optimize=True)
    write_bytes(dst, buf.getvalue())


#: Extra runs of a committed experiment with another sample size (config in
#: validation/configs/): folder name -> experiment.
SIZE_CHECKS = {"critical_state_n10000": "critical_state", "wet_triaxial_n10000": "wet_triaxial"}


def _size_table(cols: list[dict], rows) -> list[str]:
    out = [
        "| quantity | paper | "
        + " | ".join(f"{int(c['table']['n_particles'][0])} spheres ({c['status']})" for c in cols)
        + " |",
        "|---|---|" + "---|" * len(cols),
    ]
    for label, paper, f in rows:
        vals = []
        for c in cols:
            try:
                vals.append(f(c))
            except (KeyError, IndexError, TypeError, StopIteration, ValueError):
                vals.append("—")
        out.append(f"| {label} | {paper} | " + " | ".join(vals) + " |")
    return out + [""]


def _e0(c) -> str:
    t = c["table"]
    return _num(float(t["void_ratio"][t["stage"] == "prepare"][-1]))


def _size_checks(runs_dir: Path, runs: dict) -> list[str]:
    """Tables of the numbers at 1000 and 10000 spheres for the experiments re-run with
    10000 (configs in validation/configs/), complete or partial."""
    out = []
    for exp in ("critical_state", "wet_triaxial"):
        extra = [_load(runs_dir / k, e) for k, e in SIZE_CHECKS.items() if e == exp]
        extra = [v for v in extra if v["exists"] and v.get("summary") and "table" in v]
        if not extra or not runs[exp].get("summary"):
            continue
        cols = [runs[exp]] + extra
        if not out:
            out = [
                "## Sample size",
                "",
                "Experiments run again with 10000 spheres, every other value the same "
                "(`pendular run validation/configs/<experiment>_n10000.toml`).",
                "",
            ]
        if exp == "critical_state":

            def at40(c):
                return next(r for r in c["summary"]["hydraulic"] if round(r["suction_Pa"]) == 40000)

            rows = [
                ("void ratio at 10 kPa (isotropic)", "0.61", _e0),
                (
                    "q/p at critical state (last 10 % of the path)",
                    "—",
                    lambda c: f"{c['summary']['critical_state']['q_over_p_last10pct_mean']:.3g}",
                ),
                (
                    "t_F/m_F at critical state",
                    "—",
                    lambda c: f"{c['summary']['critical_state']['t_F_over_m_F']:.3g}",
                ),
                ("Sr at 40 kPa", "0.063 %", lambda c: _pct(at40(c)["saturation"])),
                (
                    "&#124;t/m(mu_Ssw) − t_F/m_F&#124; / (t_F/m_F) at 40 kPa",
                    "11 %",
                    lambda c: _pct(at40(c)["ssw_vs_fabric_rel_diff"]),
                ),
                ("q_cap at 40 kPa", "< 0", lambda c: f"{at40(c)['q_cap_Pa']:.4g} Pa"),
                (
                    "t/m of mu_Snw (sample) at 40 kPa",
                    "~0",
                    lambda c: f"{at40(c)['t_over_m_snw']:.3g}",
                ),
                ("wall time", "—", _wall),
            ]
            out += ["Critical state (Section 4.2):", ""]
        else:

            def by(uc):
                return lambda c: c["summary"][uc]

            rows = [("void ratio at 10 kPa (isotropic)", "0.61", _e0)]
            for uc, band in (("4000", "[2.8 %, 3.6 %]"), ("40000", "[0.06 %, 0.09 %]")):
                k = f"{float(uc) / 1e3:g} kPa"
                rows += [
                    (
                        f"axial strain reached at {k}",
                        "45 %",
                        lambda c, u=uc: _pct(by(u)(c)["axial_strain_final"]),
                    ),
                    (
                        f"Sr range at {k}",
                        band,
                        lambda c, u=uc: (
                            f"[{_pct(by(u)(c)['saturation_min'])}, "
                            f"{_pct(by(u)(c)['saturation_max'])}]"
                        ),
                    ),
                    (
                        f"peak q at {k}",
                        "similar at both",
                        lambda c, u=uc: f"{by(u)(c)['q_peak_Pa'] / 1e3:.4g} kPa",
                    ),
                    (
                        f"largest &#124;q_cap&#124; at {k}",
                        "before the critical state",
                        lambda c, u=uc: (
                            f"{max(abs(by(u)(c)['q_cap_min_Pa']), abs(by(u)(c)['q_cap_max_Pa'])):.4g} Pa "
                            f"at {_pct(by(u)(c)['axial_strain_at_max_abs_q_cap'])}"
                        ),
                    ),
                ]
            rows.append(("wall time", "—", _wall))
            out += ["Wet triaxials (Section 4.3):", ""]
        out += _size_table(cols, rows)
    return out


def _figures(runs: dict, fig_dir: Path, doc_dir: Path) -> list[str]:
    out = []
    fig_dir.mkdir(parents=True, exist_ok=True)
    for fig, (name, text) in PAPER_FIGURES.items():
        src = runs[name]["path"] / f"{fig}.png"
        out.append(f"### {fig.replace('fig0', 'Fig. ').replace('fig1', 'Fig. 1')}")
        out.append("")
        if src.exists():
            dst = fig_dir / f"{fig}.png"
            _small_png(src, dst)
            out.append(f"![{fig}]({dst.relative_to(doc_dir).as_posix()})")
        else:
            out.append(
                f"*Not produced: the `{name}` run is {runs[name].get('status', 'not run')}.*"
            )
        out.append("")
        out.append(f"**The paper's figure:** {text}")
        out.append("")
    return out


def completeness(report_text: str) -> tuple[int, int]:
    """(complete, partial) runs a report's run table lists."""
    rows = [r for r in report_text.splitlines() if r.startswith("| `")]
    complete = sum(1 for r in rows if r.split("|")[2].strip() == "complete")
    partial = sum(1 for r in rows if r.split("|")[2].strip().startswith("partial"))
    return complete, partial


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", default=str(ROOT / "runs"), help="folder of the run folders")
    ap.add_argument("--out", default=str(ROOT / "docs" / "reproduction.md"))
    ap.add_argument(
        "--notes",
        default=str(ROOT / "docs" / "reproduction_notes.md"),
        help="hand-written discussion appended verbatim (if it exists)",
    )
    ap.add_argument(
        "--force",
        action="store_true",
        help="overwrite the report even with one that covers fewer complete runs",
    )
    args = ap.parse_args(argv)
    runs_dir, out = Path(args.runs), Path(args.out)
    runs = {name: _load(runs_dir / name, name) for name in EXPERIMENTS}
    lines = [
        "# Reproduction of Duriez, Eghbalian, Wan & Darve (2017), Section 4",
        "",
        "*Generated by `python scripts/make_report.py` from the run folders in "
        f"`{runs_dir.name}/`; do not edit by hand (the discussion comes from "
        "`docs/reproduction_notes.md`).*",
        "",
        "Each run: `pendular run experiments/<experiment>.toml --out runs/<experiment>` "
        "(config files in `experiments/`, every value documented there).",
        "",
        "## Runs",
        "",
        "Wall times as measured on the development machine (2 cores shared with other "
        "jobs, so they vary by tens of per cent); `finish` is drawing the figures. The "
        "isotropic preparation compacts at the engine's default inertial number 1e-2; the "
        "triaxial rate follows from the config's inertial number.",
        "",
        *_run_rows(runs),
        "",
        "## Parameters (Table 1)",
        "",
        *_table1(runs),
        "",
        "## Every number the paper states, and ours",
        "",
        "Fractions in per cent; stresses compression positive (capillary stresses are "
        "negative). The middle column holds reference values for a 1000-sphere packing "
        "computed with YADE (given with the task, not in the paper). A '—' means the paper "
        "states no value or the run did not produce one.",
        "",
        *_numbers(runs),
        "",
        *_size_checks(runs_dir, runs),
        "## Figures",
        "",
        *_figures(runs, out.parent / "figures", out.parent),
    ]
    notes = Path(args.notes)
    if notes.exists():
        lines += ["## Where and why our numbers differ", "", notes.read_text().strip(), ""]
    text = "\n".join(lines) + "\n"
    if out.exists() and not args.force:
        old, new = completeness(out.read_text()), completeness(text)
        if new < old:
            print(
                f"make_report: error: {out} covers {old[0]} complete and {old[1]} partial "
                f"runs, the new report only {new[0]} and {new[1]} (runs looked for in "
                f"{runs_dir}); not overwritten. Pass --runs with the run folders, or "
                "--force to write it anyway.",
                file=sys.stderr,
            )
            return 1
    out.parent.mkdir(parents=True, exist_ok=True)
    write_text(out, text)
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
