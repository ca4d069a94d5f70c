"""Undrained triaxial compressions (issue 10, after Section 4.3 of Duriez et al. 2017):
the wet equilibrium states of the paper's wet triaxials (4 and 40 kPa, ``contact`` rule),
sheared with the liquid drained (imposed suction, the paper's case) and at fixed liquid.

Stages (``<uc>`` the suction in Pa, ``<mode>`` a liquid mode of ``[capillary] modes``):

1. ``prepare``: the Table 1 packing compressed isotropically to ``[loading]
   lateral_stress`` at the target void ratio; snapshot ``isotropic``.
2. for each suction, ``wet_uc<uc>Pa``: suction imposed (``contact`` rule) on the
   isotropic state, equilibrium at 10 kPa total stress; snapshot ``wet_uc<uc>Pa``.
3. for each suction and mode, ``triaxial_<mode>_uc<uc>Pa``: from that snapshot, the
   liquid mode set with the liquid the wet state holds (``suction``: unchanged, drained;
   ``water_content``: that total liquid fixed, one uniform suction solved every
   ``solve_every`` steps; ``bridge_volume``: each bridge keeps its liquid, through
   ``Simulation.set_liquid``), then axial (y) compression at constant rate with x and z
   held at 10 kPa total stress, to ``axial_strain``; a row every ``record_every`` steps
   with q, strains, Sr, the capillary stresses, the suction and the liquid balance.

Figure ``undrained_triaxial.png``: suction, Sr, q, p_cap and q_cap against axial strain,
one curve per mode and suction. ``summary.json``: per curve the suction and Sr at start
and end, peak and final q, the capillary stresses at the end and the largest liquid
balance error over the path.
"""

from __future__ import annotations

import json
import os
from collections.abc import Mapping
from typing import TYPE_CHECKING, Any

import numpy as np

from ..io.atomic import write_text
from ..quantities import F64
from . import common as W
from .runner import StageContext

if TYPE_CHECKING:
    from ..config import Config
    from ..simulation import Simulation
from .wet_triaxial import stage_tag

__all__ = ["UndrainedTriaxial", "EXPERIMENT", "summary"]


class UndrainedTriaxial(W.DemExperiment):
    """Triaxial compressions per suction and liquid mode from shared wet states."""

    name = "undrained_triaxial"

    def stages(self) -> list[str]:
        c = self.config.capillary
        out = ["prepare"] + [f"wet_{stage_tag(uc)}" for uc in c.suctions]
        for uc in c.suctions:
            out += [f"triaxial_{mode}_{stage_tag(uc)}" for mode in c.modes]
        return out

    def _suction(self, tag: str) -> float:
        for uc in self.config.capillary.suctions:
            if stage_tag(uc) == tag:
                return float(uc)
        raise ValueError(f"stage tag {tag!r} matches no suction of the config")

    def run_stage(self, name: str, sim: Simulation, ctx: StageContext) -> Simulation | None:
        cfg = self.config
        c = cfg.capillary
        lat = cfg.loading.lateral_stress
        if name == "prepare":
            W.prepare_isotropic(sim, cfg, ctx, lat)
            ctx.record(W.state_row(sim, extra={"equilibrium": 1}))
            ctx.save_snapshot("isotropic", sim)
            return None
        replaced = None
        if name.startswith("wet_"):
            uc = self._suction(name[len("wet_") :])
            if not ctx.state.get("loaded"):
                sim = replaced = ctx.load_snapshot("isotropic")
                W.set_suction(sim, cfg, uc, rule=c.rule)
                ctx.state["loaded"] = True
            W.equilibrate(
                sim, cfg, ctx, {0: lat, 1: lat, 2: lat}, desc=f"wetting at uc = {uc / 1e3:g} kPa"
            )
            ctx.record(W.state_row(sim, cfg, uc, extra={"equilibrium": 1}))
            ctx.save_snapshot(name, sim)
            return replaced
        mode, tag = name[len("triaxial_") :].split("_uc", 1)
        uc = self._suction("uc" + tag)
        if not ctx.state.get("loaded"):
            sim = replaced = ctx.load_snapshot(f"wet_{stage_tag(uc)}")
            set_mode(sim, cfg, mode, uc)
            ctx.state["loaded"] = True
        rate = ctx.state.setdefault("rate", W.quasi_static_rate(cfg, sim, lat))

        def record(s: Simulation, l0: F64) -> None:
            ctx.record(
                W.state_row(s, cfg, uc, l0=l0, extra={"equilibrium": 0, "strain_rate_per_s": rate})
            )

        W.triaxial(sim, cfg, ctx, record, lat, cfg.loading.axial_strain, rate)
        return replaced

    def finish(self, sim: Simulation, ctx: StageContext) -> None:
        t = ctx.table()
        curves = _curves(t)
        if not curves:
            return
        if self.config.output.figures:
            figure(curves, ctx.out / "undrained_triaxial.png")
        write_text(ctx.out / "summary.json", json.dumps(summary(t), indent=2) + "\n")


def set_mode(sim: Simulation, cfg: Config, mode: str, suction: float) -> None:
    """Put the liquid of a drained wet state (at ``suction`` [Pa]) into ``mode``: the
    liquid it holds becomes the fixed total (``water_content``) or the bridges' own
    volumes (``bridge_volume``); ``suction`` leaves it drained."""
    if mode == "suction":
        return
    c = cfg.capillary
    if mode == "water_content":
        volume = sim.capillary_state(exact=False).liquid_volume
        common = dict(surface_tension=c.surface_tension, contact_angle=c.contact_angle, rule=c.rule)
        # The suction may fall as contacts open and rise as new ones form: a range of a
        # decade below to two above the start (the neighbour range is the rupture
        # distance at its lower end).
        sim.set_liquid(
            "water_content",
            volume=volume,
            solve_every=c.solve_every,
            suction_range=(suction / 4.0, suction * 100.0),
            suction_start=suction,
            **common,
        )
    else:
        # Each bridge keeps the liquid it holds in the drained state; films start empty.
        sim.set_liquid(
            mode, surface_tension=c.surface_tension, contact_angle=c.contact_angle, rule=c.rule
        )


def _curves(table: Mapping[str, Any]) -> dict[tuple[str, float], dict[str, Any]]:
    """``{(mode, suction): sub-table}`` of the triaxial stages, in stage order; the
    suction [Pa] is the stage's nominal one (the wet state's)."""
    st = np.asarray(table["stage"]).astype(str)
    out: dict[tuple[str, float], dict[str, Any]] = {}
    for s in dict.fromkeys(st.tolist()):
        if not s.startswith("triaxial_"):
            continue
        m = st == s
        sub = {k: np.asarray(v)[m] for k, v in table.items()}
        mode, tag = s[len("triaxial_") :].split("_uc", 1)
        out[(mode, float(tag.removesuffix("Pa").replace("p", ".")))] = sub
    return out


def summary(table: Mapping[str, Any]) -> dict[str, Any]:
    """Per curve ``"<mode> <suction at start, Pa>"``: suction and Sr at start and end, peak
    and final q, final p_cap and q_cap, the largest |liquid balance error| / total."""
    out = {}
    for (mode, uc), t in _curves(table).items():
        err = np.asarray(t.get("liquid_error_m3", np.zeros(1)), dtype=float)
        tot = np.asarray(t.get("liquid_total_m3", np.ones(1)), dtype=float)
        out[f"{mode} {uc:g}"] = {
            "mode": mode,
            "suction_start_Pa": float(t["suction_Pa"][0]),
            "suction_end_Pa": float(t["suction_Pa"][-1]),
            "saturation_start": float(t["saturation"][0]),
            "saturation_end": float(t["saturation"][-1]),
            "q_peak_Pa": float(np.max(t["q_Pa"])),
            "q_final_Pa": float(t["q_Pa"][-1]),
            "p_cap_final_Pa": float(t["p_cap_Pa"][-1]),
            "q_cap_final_Pa": float(t["q_cap_Pa"][-1]),
            "axial_strain_final": float(t["axial_strain"][-1]),
            "liquid_balance_max_rel_error": float(np.max(np.abs(err / tot))),
            "rows": int(len(t["step"])),
        }
    return out


def figure(
    curves: Mapping[tuple[str, float], Mapping[str, Any]], path: str | os.PathLike[str]
) -> None:
    """Suction, Sr, q, p_cap and q_cap against axial strain, one curve per (mode,
    suction): solid drained, dashed fixed water content, dotted fixed bridge volumes."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ..io.atomic import savefig

    style = {"suction": "-", "water_content": "--", "bridge_volume": ":"}
    panels = [
        ("suction_Pa", r"$u_c$ [kPa] (log)", 1e-3),
        ("saturation", r"$S_r$ [%] (log)", 100.0),
        ("q_Pa", r"$q$ [kPa]", 1e-3),
        ("p_cap_Pa", r"$p^{cap}$ [kPa]", 1e-3),
        ("q_cap_Pa", r"$q^{cap}$ [kPa]", 1e-3),
    ]
    fig, axes = plt.subplots(1, len(panels), figsize=(4.0 * len(panels), 3.6))
    suctions = sorted({uc for _, uc in curves})
    colours = {uc: f"C{k}" for k, uc in enumerate(suctions)}
    for (mode, uc), t in curves.items():
        x = 100.0 * np.asarray(t["axial_strain"], dtype=float)
        for ax, (col, label, scale) in zip(axes, panels, strict=True):
            ax.plot(
                x,
                scale * np.asarray(t[col], dtype=float),
                style.get(mode, "-."),
                color=colours[uc],
                label=f"{mode}, {uc / 1e3:g} kPa",
            )
            ax.set_xlabel(r"axial strain $\varepsilon_a$ [%]")
            ax.set_ylabel(label)
            if "(log)" in label:
                ax.set_yscale("log")
    axes[0].legend(fontsize=7)
    fig.tight_layout()
    savefig(fig, path, dpi=120)
    plt.close(fig)


EXPERIMENT = UndrainedTriaxial
