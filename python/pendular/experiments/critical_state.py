"""Experiment 2 (Section 4.2, Figs. 6, 7, 9, 10 of Duriez et al. 2017): a dry triaxial
compression to the critical state, then a hydraulic loading at equilibrium.

Stages:

1. ``prepare``: the Table 1 packing compressed isotropically to ``[loading]
   lateral_stress`` (10 kPa) at the target void ratio (e = 0.61), in equilibrium.
2. ``triaxial``: dry, axial (y) strain rate imposed (``[loading] strain_rate`` or the
   inertial-number bound), x and z servoed to the lateral stress, to ``axial_strain``
   (45 %: the critical state). A row every ``record_every`` steps.
3. ``hydraulic``: at each suction of ``[capillary] suctions`` in turn, bridges between
   every pair with a Laplace-Young solution (``equilibrium`` rule), then equilibrium
   with the lateral total stresses held at 10 kPa and the axial strain held fixed
   (an axial stress target would let a sample at failure flow). One ``equilibrium = 1``
   row per suction; ``bridges.csv`` holds each bridge's mu_Snw scalars (Fig. 9(a)).

Figures: fig06 (m, t of each microstructure tensor vs Sr), fig07 (t/m of mu_Ssw vs
t_F/m_F vs suction), fig09 (mu_Snw at bridge and sample scale), fig10 (p_cap, q_cap and
their contributions vs Sr). ``summary.json``: the numbers the report compares.
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from typing import TYPE_CHECKING, Any

import numpy as np

from .. import plots
from ..io.atomic import write_text
from ..io.table import TimeSeries, read_table
from ..quantities import F64
from . import common as W
from .runner import StageContext

if TYPE_CHECKING:
    from ..simulation import Simulation

__all__ = ["CriticalState", "EXPERIMENT", "summary"]


class CriticalState(W.DemExperiment):
    """Dry triaxial to the critical state, then hydraulic loading (equilibrium rule)."""

    name = "critical_state"

    def stages(self) -> list[str]:
        return ["prepare", "triaxial", "hydraulic"]

    def run_stage(self, name: str, sim: Simulation, ctx: StageContext) -> Simulation | None:
        cfg = self.config
        lat = cfg.loading.lateral_stress
        if name == "prepare":
            W.prepare_isotropic(sim, cfg, ctx, lat)
            ctx.record(W.state_row(sim, extra={"equilibrium": 1}))
            return None
        if name == "triaxial":
            rate = ctx.state.setdefault("rate", W.quasi_static_rate(cfg, sim, lat))

            def record(s: Simulation, l0: F64) -> None:
                ctx.record(
                    W.state_row(s, l0=l0, extra={"equilibrium": 0, "strain_rate_per_s": rate})
                )

            W.triaxial(sim, cfg, ctx, record, lat, cfg.loading.axial_strain, rate)
            return None
        # hydraulic: the axial strain held, the lateral stresses servoed
        bridges = _bridge_table(ctx, reset=not ctx.resumed)

        def add_bridges(s: Simulation, uc: float) -> None:
            rows = W.bridge_rows(s, cfg, uc)
            for n in range(len(rows["suction_Pa"])):
                bridges.append({c: v[n] for c, v in rows.items()})
            bridges.flush()

        W.hydraulic_loading(
            sim,
            cfg,
            ctx,
            {0: lat, 2: lat},
            "equilibrium",
            before=lambda s: s.set_axis_control(1, strain_rate=0.0),
            after=add_bridges,
        )
        return None

    def finish(self, sim: Simulation, ctx: StageContext) -> None:
        t = ctx.table()
        wet = W.equilibrium_rows(t, "hydraulic")
        if len(wet.get("step", [])) == 0:
            return
        plots.fig06(wet, ctx.out / "fig06.png")
        plots.fig07(wet, ctx.out / "fig07.png")
        path = ctx.out / "bridges.csv"
        plots.fig09(wet, ctx.out / "fig09.png", read_table(path) if path.exists() else None)
        plots.fig10(wet, ctx.out / "fig10.png")
        write_text(ctx.out / "summary.json", json.dumps(summary(t), indent=2) + "\n")


def _bridge_table(ctx: StageContext, reset: bool) -> TimeSeries:
    """``bridges.csv``: reopened on a resume (rows of the suctions done are kept, the
    suction being redone is dropped), started afresh otherwise."""
    path = ctx.out / "bridges.csv"
    done = ctx.state.get("k", 0)
    if path.exists() and not reset:
        ts = TimeSeries.open(path)
        levels = ctx.config.capillary.suctions[:done]
        keep = sum(1 for r in ts.rows if float(r["suction_Pa"]) in levels)
        ts.truncate(keep)
        return ts
    return TimeSeries(path, {"experiment": "critical_state", "content": "one_row_per_bridge"})


def summary(table: Mapping[str, Any]) -> dict[str, Any]:
    """The numbers of Section 4.2 from a run's table: the critical state reached (q/p,
    e, fabric), and per suction Sr, t/m of mu_Ssw and of the fabric with their relative
    difference (the paper: 11 % at 40 kPa), t/m of mu_Snw (sample sphericity), p_cap,
    q_cap, -uc Sr and the trace-identity residual."""
    tri = {k: np.asarray(v)[np.asarray(table["stage"]) == "triaxial"] for k, v in table.items()}
    out: dict[str, Any] = {}
    if len(tri.get("step", [])):
        last = {k: v[-1] for k, v in tri.items()}
        n_end = max(1, len(tri["step"]) // 10)
        out["critical_state"] = {
            "axial_strain": float(last["axial_strain"]),
            "q_over_p_last10pct_mean": float(np.mean(tri["q_Pa"][-n_end:] / tri["p_Pa"][-n_end:])),
            "q_over_p_peak": float(np.max(tri["q_Pa"] / tri["p_Pa"])),
            "void_ratio": float(last["void_ratio"]),
            "coordination": float(last["coordination"]),
            "t_F_over_m_F": float(last["t_F"] / last["m_F"]),
            "lateral_stress_Pa": float(0.5 * (last["sigma_xx_Pa"] + last["sigma_zz_Pa"])),
            "strain_rate_per_s": float(last["strain_rate_per_s"]),
        }
    wet = W.equilibrium_rows(table, "hydraulic")
    rows = []
    for n in range(len(wet.get("step", []))):
        r = {k: v[n] for k, v in wet.items()}
        ssw = r["t_ssw_m3"] / r["m_ssw_m3"] if r["m_ssw_m3"] else float("nan")
        fab = r["t_F"] / r["m_F"]
        rows.append(
            {
                "suction_Pa": float(r["suction_Pa"]),
                "saturation": float(r["saturation"]),
                "n_bridges": int(r["n_bridges"]),
                "t_over_m_ssw": float(ssw),
                "t_over_m_fabric": float(fab),
                "ssw_vs_fabric_rel_diff": float(abs(ssw - fab) / abs(fab)),
                "t_over_m_snw": float(r["t_snw_m2"] / r["m_snw_m2"]) if r["m_snw_m2"] else None,
                "t_over_m_gamma": float(r["t_gamma_m2"] / r["m_gamma_m2"])
                if r["m_gamma_m2"]
                else None,
                "p_cap_Pa": float(r["p_cap_Pa"]),
                "q_cap_Pa": float(r["q_cap_Pa"]),
                "p_cap_dem_Pa": float(r["p_cap_dem_Pa"]),
                "q_cap_dem_Pa": float(r["q_cap_dem_Pa"]),
                "p_bishop_Pa": float(-r["suction_Pa"] * r["saturation"]),
                "lateral_stress_Pa": float(0.5 * (r["sigma_xx_Pa"] + r["sigma_zz_Pa"])),
                "void_ratio": float(r["void_ratio"]),
            }
        )
    out["hydraulic"] = rows
    return out


EXPERIMENT = CriticalState
