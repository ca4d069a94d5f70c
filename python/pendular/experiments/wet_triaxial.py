"""Experiment 4 (Section 4.3, Figs. 11 and 12 of Duriez et al. 2017): drained triaxial
compressions at constant suction, bridges formed at contacts only.

Stages (``<uc>`` is the suction in Pa, e.g. ``triaxial_uc4000Pa``):

1. ``prepare``: the Table 1 packing compressed isotropically to ``[loading]
   lateral_stress`` (10 kPa) at the target void ratio, in equilibrium; saved as the
   snapshot ``isotropic`` that every compression starts from.
2. for each suction of ``[capillary] suctions``:

   - ``wet_uc<uc>Pa``: from the isotropic snapshot, suction imposed with the ``contact``
     rule (bridges at contacts only; each persists while the spheres separate, until its
     Laplace-Young solution ceases to exist), then equilibrium at 10 kPa isotropic total
     stress (one ``equilibrium = 1`` row);
   - ``triaxial_uc<uc>Pa``: axial (y) strain rate imposed, x and z total stresses held
     at 10 kPa, to ``axial_strain``; suction constant (drained); a row every
     ``record_every`` steps with q, strains, Sr, the capillary stresses and the
     microstructure tensors. Strains are measured from the start of the compression.

Figures: fig11 (q, volumetric strain, p_cap and q_cap, Sr vs axial strain, one curve per
suction) and fig12 (t/m of the fabric, mu_Ssw, mu_Snw, mu_Gamma vs axial strain).
``summary.json``: Sr range, peak and final q, q_cap extremes per suction.
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from typing import TYPE_CHECKING, Any

import numpy as np

from .. import plots
from ..io.atomic import write_text
from ..quantities import F64
from . import common as W
from .runner import StageContext

if TYPE_CHECKING:
    from ..simulation import Simulation

__all__ = ["WetTriaxial", "EXPERIMENT", "stage_tag", "summary"]


def stage_tag(suction: float) -> str:
    """``uc<suction in Pa>Pa`` (an identifier: ``uc4000Pa``)."""
    return f"uc{suction:.6g}Pa".replace(".", "p").replace("+", "")


class WetTriaxial(W.DemExperiment):
    """Triaxial compressions at each suction from one isotropic packing (contact rule)."""

    name = "wet_triaxial"

    def stages(self) -> list[str]:
        out = ["prepare"]
        for uc in self.config.capillary.suctions:
            out += [f"wet_{stage_tag(uc)}", f"triaxial_{stage_tag(uc)}"]
        return out

    def _suction(self, stage: str) -> float:
        tag = stage.split("_", 1)[1]
        for uc in self.config.capillary.suctions:
            if stage_tag(uc) == tag:
                return float(uc)
        raise ValueError(f"stage {stage!r} matches no suction of the config")

    def run_stage(self, name: str, sim: Simulation, ctx: StageContext) -> Simulation | None:
        cfg = self.config
        lat = cfg.loading.lateral_stress
        if name == "prepare":
            W.prepare_isotropic(sim, cfg, ctx, lat)
            ctx.record(W.state_row(sim, extra={"equilibrium": 1}))
            ctx.save_snapshot("isotropic", sim)
            return None
        uc = self._suction(name)
        replaced = None
        if name.startswith("wet_"):
            if not ctx.state.get("loaded"):
                sim = replaced = ctx.load_snapshot("isotropic")
                W.set_suction(sim, cfg, uc, rule=cfg.capillary.rule)
                ctx.state["loaded"] = True
            W.equilibrate(
                sim, cfg, ctx, {0: lat, 1: lat, 2: lat}, desc=f"wetting at uc = {uc / 1e3:g} kPa"
            )
            ctx.record(W.state_row(sim, cfg, uc, extra={"equilibrium": 1}))
            return replaced
        rate = ctx.state.setdefault("rate", W.quasi_static_rate(cfg, sim, lat))

        def record(s: Simulation, l0: F64) -> None:
            ctx.record(
                W.state_row(s, cfg, uc, l0=l0, extra={"equilibrium": 0, "strain_rate_per_s": rate})
            )

        W.triaxial(sim, cfg, ctx, record, lat, cfg.loading.axial_strain, rate)
        return None

    def finish(self, sim: Simulation, ctx: StageContext) -> None:
        t = ctx.table()
        paths = _triaxial_rows(t)
        if not paths:
            return
        plots.fig11(paths, ctx.out / "fig11.png")
        plots.fig12(paths, ctx.out / "fig12.png")
        write_text(
            ctx.out / "summary.json",
            json.dumps(summary(t, self.config.loading.lateral_stress), indent=2) + "\n",
        )


def _triaxial_rows(table: Mapping[str, Any]) -> dict[str, dict[str, Any]]:
    """``{"uc = 4 kPa": sub-table}`` of the triaxial stages' rows, in config order."""
    st = np.asarray(table["stage"])
    out: dict[str, dict[str, Any]] = {}
    for s in dict.fromkeys(st.tolist()):
        if not s.startswith("triaxial_"):
            continue
        m = st == s
        sub = {k: np.asarray(v)[m] for k, v in table.items()}
        out[f"$u_c$ = {float(sub['suction_Pa'][0]) / 1e3:g} kPa"] = sub
    return out


def summary(table: Mapping[str, Any], lateral_stress: float | None = None) -> dict[str, Any]:
    """Per suction: Sr range along the path (the paper: [2.8 %, 3.6 %] at 4 kPa, [0.06 %,
    0.09 %] at 40 kPa), peak and final q, q_cap extremes, p_cap range, the final t/m of
    the fabric and of each microstructure tensor, and the lateral stress error."""
    out: dict[str, Any] = {}
    for t in _triaxial_rows(table).values():

        def r(a: str, b: str, t: dict[str, Any] = t) -> float | None:
            return float(t[a][-1] / t[b][-1]) if t[b][-1] else None

        qcap = t["q_cap_Pa"]
        out[f"{float(t['suction_Pa'][0]):g}"] = {
            "suction_Pa": float(t["suction_Pa"][0]),
            "saturation_min": float(np.min(t["saturation"])),
            "saturation_max": float(np.max(t["saturation"])),
            "saturation_start": float(t["saturation"][0]),
            "q_peak_Pa": float(np.max(t["q_Pa"])),
            "axial_strain_at_q_peak": float(t["axial_strain"][int(np.argmax(t["q_Pa"]))]),
            "q_final_Pa": float(t["q_Pa"][-1]),
            "p_final_Pa": float(t["p_Pa"][-1]),
            "axial_strain_final": float(t["axial_strain"][-1]),
            "volumetric_strain_final": float(t["volumetric_strain"][-1]),
            "q_cap_min_Pa": float(np.min(qcap)),
            "q_cap_max_Pa": float(np.max(qcap)),
            "axial_strain_at_max_abs_q_cap": float(t["axial_strain"][int(np.argmax(np.abs(qcap)))]),
            "p_cap_min_Pa": float(np.min(t["p_cap_Pa"])),
            "p_cap_max_Pa": float(np.max(t["p_cap_Pa"])),
            "t_over_m_final": {
                "fabric": r("t_F", "m_F"),
                "ssw": r("t_ssw_m3", "m_ssw_m3"),
                "snw": r("t_snw_m2", "m_snw_m2"),
                "gamma": r("t_gamma_m2", "m_gamma_m2"),
            },
            "lateral_stress_max_rel_error": _lateral_error(t, lateral_stress, 0.0),
            # Past the servo's start-up transient (the axial rate jumps from 0 at the start).
            "lateral_stress_max_rel_error_after_1pct": _lateral_error(t, lateral_stress, 0.01),
            "rows": int(len(t["step"])),
        }
    return out


def _lateral_error(t: Mapping[str, Any], target: float | None, from_strain: float) -> float | None:
    if not target:
        return None
    m = t["axial_strain"] >= from_strain
    lat = 0.5 * (t["sigma_xx_Pa"][m] + t["sigma_zz_Pa"][m])
    return float(np.max(np.abs(lat / target - 1.0))) if lat.size else None


EXPERIMENT = WetTriaxial
