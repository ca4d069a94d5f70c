"""Experiment 1 (Section 4.1, Figs. 4 and 5 of Duriez et al. 2017): hydraulic loading of
an isotropic packing at constant total stress.

Stages:

1. ``prepare``: the Table 1 packing (``[packing]``), compressed isotropically to
   ``[loading] stress`` (10 kPa) at the target void ratio (e = 0.61: friction lowered
   during compaction, then restored), in equilibrium. One ``equilibrium = 1`` row, dry.
2. ``hydraulic``: each suction of ``[capillary] suctions`` in turn: bridges between
   every pair with a Laplace-Young solution (``equilibrium`` rule; rebuilt at each
   suction), then equilibrium with the three total stresses held at 10 kPa (the
   capillary forces pull the packing together; the cell servo keeps
   ``Sigma - un I = sigma_cont + sigma_cap_DEM`` at its target). One ``equilibrium = 1``
   row per suction with every microstructure tensor, Sr, sigma_cap (Eq. 25),
   sigma_cap_DEM (Eq. 32) and the four contributions of Eq. 25; rows every
   ``record_every`` steps while it equilibrates (``equilibrium = 0``).

Figures: fig04 (m and t of mu_Vw, mu_Ssw, mu_Snw, mu_Gamma vs Sr) and fig05 (p_cap and
its four contributions vs Sr, against Bishop's -uc Sr). ``summary.json``: per suction
Sr, p_cap, p_cap_DEM, -uc Sr, the stress held, for the report.

Python API: ``pendular.experiments.isotropic_hydraulic.run(config_path, out, quick=False)``.
"""

from __future__ import annotations

import json
import os
from collections.abc import Mapping
from typing import TYPE_CHECKING, Any

import numpy as np

from .. import plots
from ..io.atomic import write_text
from . import common as W
from .runner import StageContext

if TYPE_CHECKING:
    from ..simulation import Simulation

__all__ = ["IsotropicHydraulic", "EXPERIMENT", "summary", "run"]


class IsotropicHydraulic(W.DemExperiment):
    """Isotropic packing at 10 kPa, suctions imposed in turn (equilibrium rule)."""

    name = "isotropic_hydraulic"

    def stages(self) -> list[str]:
        return ["prepare", "hydraulic"]

    def run_stage(self, name: str, sim: Simulation, ctx: StageContext) -> Simulation | None:
        cfg = self.config
        stress = cfg.loading.stress
        if name == "prepare":
            W.prepare_isotropic(sim, cfg, ctx, stress)
            ctx.record(W.state_row(sim, extra={"equilibrium": 1}))
            return None
        W.hydraulic_loading(
            sim,
            cfg,
            ctx,
            {0: stress, 1: stress, 2: stress},
            cfg.capillary.rule,
            record_transient=True,
        )
        return None

    def finish(self, sim: Simulation, ctx: StageContext) -> None:
        t = ctx.table()
        wet = W.equilibrium_rows(t, "hydraulic")
        if len(wet.get("step", [])) == 0:
            return
        plots.fig04(wet, ctx.out / "fig04.png")
        plots.fig05(wet, ctx.out / "fig05.png")
        write_text(ctx.out / "summary.json", json.dumps(summary(t), indent=2) + "\n")


def summary(table: Mapping[str, Any]) -> dict[str, Any]:
    """The isotropic state (e, Z, stress) and per suction Sr, number of bridges, p_cap
    (Eq. 25), p_cap_DEM (Eq. 32), -uc Sr, t/m of each microstructure tensor, the total
    stress held and the trace-identity residual."""
    dry = W.equilibrium_rows(table, "prepare")
    out: dict[str, Any] = {}
    if len(dry.get("step", [])):
        out["isotropic"] = {
            "void_ratio": float(dry["void_ratio"][-1]),
            "coordination": float(dry["coordination"][-1]),
            "p_Pa": float(dry["p_Pa"][-1]),
            "n_particles": int(dry["n_particles"][-1]),
            "dt_s": float(dry["dt_s"][-1]),
        }
    wet = W.equilibrium_rows(table, "hydraulic")
    rows = []
    for n in range(len(wet.get("step", []))):
        r = {k: v[n] for k, v in wet.items()}
        sig = np.array([r["sigma_xx_Pa"], r["sigma_yy_Pa"], r["sigma_zz_Pa"]])
        row = {
            "suction_Pa": float(r["suction_Pa"]),
            "saturation": float(r["saturation"]),
            "n_bridges": int(r["n_bridges"]),
            "void_ratio": float(r["void_ratio"]),
            "coordination": float(r["coordination"]),
            "p_cap_Pa": float(r["p_cap_Pa"]),
            "p_cap_dem_Pa": float(r["p_cap_dem_Pa"]),
            "q_cap_Pa": float(r["q_cap_Pa"]),
            "p_bishop_Pa": float(-r["suction_Pa"] * r["saturation"]),
            "sigma_diag_Pa": sig.tolist(),
            "p_cont_Pa": float(r["p_cont_Pa"]),
        }
        for k in ("vw", "ssw", "snw", "gamma"):
            row[f"p_cap_{k}_Pa"] = float(r[f"p_cap_{k}_Pa"])
        rows.append(row)
    out["hydraulic"] = rows
    return out


def run(
    config_path: str | os.PathLike[str],
    out: str | os.PathLike[str] | None = None,
    quick: bool = False,
    resume: bool = False,
    quiet: bool = False,
) -> Simulation:
    """Run Experiment 1 from Python: ``run("experiments/isotropic_hydraulic.toml",
    "runs/iso")``; returns the final Simulation (the outputs are in ``out``)."""
    from .. import config as C
    from .runner import Runner

    cfg = C.load_config(config_path, quick=quick)
    sim: Simulation = Runner(IsotropicHydraulic(cfg), out, resume=resume, quiet=quiet).run()
    return sim


EXPERIMENT = IsotropicHydraulic
