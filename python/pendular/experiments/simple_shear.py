"""Simple shear of the Table 1 sample, dry and wet (issue 17), at constant normal stress.

Stages (``<tag>`` ``dry`` or ``uc<suction in Pa>Pa``):

1. ``prepare``: the Table 1 packing compressed isotropically to ``[loading]
   normal_stress`` at the target void ratio; snapshot ``isotropic``.
2. per wet case ``wet_<tag>``: the suction imposed (``[capillary] rule``) on the isotropic
   state and equilibrium at the normal stress (total) on every axis; snapshot.
3. per case ``shear_<tag>``: simple shear in ``[loading] plane`` (``"xy"``: ``v_x =
   gamma_dot y``), the total normal stress on the gradient axis held at
   ``normal_stress``, the other normal strains fixed, to the shear strain
   ``shear_strain`` at the rate of the inertial number; a row every ``record_every``
   steps with the shear stress ``tau = -Sigma_xy`` (compression-positive stresses: the
   stress resisting the imposed shear), the normal stress, ``tau / sigma_n``, the
   volumetric strain (dilatancy), and when wet the capillary state (Sr, p_cap, the
   capillary shear stress, the microstructure tensors).

Figures: ``simple_shear.png`` (tau / sigma_n, volumetric strain, Sr, p_cap and the
capillary shear stress against the shear strain) and ``simple_shear_microstructure.png``
(the xy components of the fabric and of the microstructure tensors, each over its trace,
against the shear strain). ``summary.json``: per case the peak and the critical-state
(mean over the last ``steady_fraction`` of the strain) stress ratio, dilatancy, Sr and
capillary stresses.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from typing import TYPE_CHECKING, Any

import numpy as np

from ..io.atomic import write_text
from . import common as W
from .runner import StageContext

if TYPE_CHECKING:
    from ..config import Config
    from ..simulation import Simulation
from .wet_triaxial import stage_tag

__all__ = ["SimpleShear", "EXPERIMENT", "summary"]

AXES = "xyz"


def _plane(plane: str) -> tuple[int, int, str, float]:
    """``"xy"`` -> (0, 1, "xy", +1): displacement axis, gradient axis, the symmetric
    component's name in the cell control and the sign of its spin."""
    a, b = AXES.index(plane[0]), AXES.index(plane[1])
    comp = plane if plane in ("yz", "zx", "xy") else plane[::-1]
    return a, b, comp, 1.0 if plane == comp else -1.0


class SimpleShear(W.DemExperiment):
    """Simple shear at constant normal stress, dry and at each suction."""

    name = "simple_shear"

    def cases(self) -> list[float | None]:
        c = self.config.capillary
        return ([None] if c.dry else []) + list(c.suctions)

    @staticmethod
    def tag(uc: float | None) -> str:
        return "dry" if uc is None else stage_tag(uc)

    def stages(self) -> list[str]:
        wet = [f"wet_{self.tag(uc)}" for uc in self.cases() if uc is not None]
        return ["prepare"] + wet + [f"shear_{self.tag(uc)}" for uc in self.cases()]

    def _case(self, tag: str) -> float | None:
        for uc in self.cases():
            if self.tag(uc) == tag:
                return uc
        raise ValueError(f"stage tag {tag!r} matches no case of the config")

    def run_stage(self, name: str, sim: Simulation, ctx: StageContext) -> Simulation | None:
        cfg = self.config
        sn = cfg.loading.normal_stress
        if name == "prepare":
            W.prepare_isotropic(sim, cfg, ctx, sn)
            ctx.record(W.state_row(sim, extra={"equilibrium": 1}))
            ctx.save_snapshot("isotropic", sim)
            return None
        replaced = None
        if name.startswith("wet_"):
            uc = self._case(name[len("wet_") :])
            assert uc is not None  # a wet stage's case has a suction
            if not ctx.state.get("loaded"):
                sim = replaced = ctx.load_snapshot("isotropic")
                W.set_suction(sim, cfg, uc)
                ctx.state["loaded"] = True
            W.equilibrate(sim, cfg, ctx, {0: sn, 1: sn, 2: sn}, desc=f"wetting at {uc:g} Pa")
            ctx.record(W.state_row(sim, cfg, uc, extra={"equilibrium": 1}))
            ctx.save_snapshot(name, sim)
            return replaced
        tag = name[len("shear_") :]
        uc = self._case(tag)
        if not ctx.state.get("loaded"):
            snap = "isotropic" if uc is None else f"wet_{tag}"
            sim = replaced = ctx.load_snapshot(snap)
            ctx.state["loaded"] = True
        shear(sim, cfg, ctx, uc)
        return replaced

    def finish(self, sim: Simulation, ctx: StageContext) -> None:
        t = ctx.table()
        s = summary(t, self.config, self.cases())
        write_text(ctx.out / "summary.json", json.dumps(s, indent=2) + "\n")
        if self.config.output.figures and s:
            figure(t, self.cases(), ctx.out / "simple_shear.png")
            figure_microstructure(t, self.cases(), ctx.out / "simple_shear_microstructure.png")


def shear(sim: Simulation, cfg: Config, ctx: StageContext, uc: float | None) -> None:
    """The simple shear of one case, resumable (its start lives in ``ctx.state``)."""
    ld = cfg.loading
    a, b, comp, sign = _plane(ld.plane)
    sn = ld.normal_stress
    if "start_step" not in ctx.state:
        ctx.state["start_step"] = int(sim.step_count)
        ctx.state["v0"] = float(abs(np.linalg.det(sim.cell_matrix)))
        ctx.state["rate"] = float(W.quasi_static_rate(cfg, sim, sn))
    g_dot = ctx.state["rate"]
    sim.set_cell_control(
        stress={AXES[b] * 2: sn},
        strain_rate={comp: 0.5 * g_dot},
        spin={comp: sign * 0.5 * g_dot},
        max_strain_rate=g_dot,
    )
    dt = sim.dt
    total = math.ceil(ld.shear_strain / (g_dot * dt))
    start = ctx.state["start_step"]
    every = cfg.output.record_every

    def record() -> None:
        gamma = (sim.step_count - start) * g_dot * dt
        s = sim.stress()
        tau = -0.5 * (s[a, b] + s[b, a])
        extra = {
            "equilibrium": 0,
            "shear_strain": gamma,
            "tau_Pa": tau,
            "sigma_n_Pa": float(s[b, b]),
            "shear_stress_ratio": tau / float(s[b, b]),
            "strain_rate_per_s": g_dot,
            "flips": int(sim.flip_count),
        }
        if uc is not None:
            sc = sim.stress("capillary")
            extra["tau_cap_Pa"] = -0.5 * (sc[a, b] + sc[b, a])
        row = W.state_row(sim, cfg, uc, extra=extra)
        row["volumetric_strain"] = 1.0 - abs(np.linalg.det(sim.cell_matrix)) / ctx.state["v0"]
        ctx.record(row)

    if sim.step_count == start:
        record()
    with ctx.progress(
        100.0 * ld.shear_strain, f"simple shear ({ShearTag.of(uc)})", unit="% shear"
    ) as bar:
        while sim.step_count - start < total:
            n = min(total - (sim.step_count - start), every - (sim.step_count - start) % every)
            sim.run(n)
            bar.set(100.0 * (sim.step_count - start) * g_dot * dt)
            if (sim.step_count - start) % every == 0 or sim.step_count - start >= total:
                record()
            ctx.tick(sim, sim.step_count)
    sim.set_cell_control(stress={AXES[b] * 2: sn})


class ShearTag:
    """The label of a case in progress bars and legends."""

    @staticmethod
    def of(uc: float | None) -> str:
        return "dry" if uc is None else f"{uc / 1e3:g} kPa"


def _rows(table: Mapping[str, Any], stage: str) -> dict[str, Any]:
    st = np.asarray(table["stage"]).astype(str)
    m = st == stage
    return {k: np.asarray(v)[m] for k, v in table.items()}


def summary(table: Mapping[str, Any], cfg: Config, cases: list[float | None]) -> dict[str, Any]:
    """Per case: peak and steady (mean over the last ``steady_fraction`` of the shear)
    stress ratio, dilatancy, and when wet Sr, p_cap and the capillary shear stress."""
    out = {}
    frac = cfg.loading.steady_fraction
    for uc in cases:
        t = _rows(table, f"shear_{SimpleShear.tag(uc)}")
        if "shear_strain" not in t or not len(t["shear_strain"]):
            continue
        g = np.asarray(t["shear_strain"], dtype=float)
        steady = g >= (1.0 - frac) * g[-1]
        ratio = np.asarray(t["shear_stress_ratio"], dtype=float)
        ev = np.asarray(t["volumetric_strain"], dtype=float)
        c = {
            "suction_Pa": None if uc is None else uc,
            "shear_strain_final": float(g[-1]),
            "stress_ratio_peak": float(np.max(ratio)),
            "stress_ratio_steady": float(np.mean(ratio[steady])),
            "stress_ratio_steady_std": float(np.std(ratio[steady])),
            "friction_angle_steady_deg": float(np.degrees(np.arctan(np.mean(ratio[steady])))),
            "volumetric_strain_final": float(ev[-1]),
            "void_ratio_steady": float(np.mean(np.asarray(t["void_ratio"], dtype=float)[steady])),
            "coordination_steady": float(
                np.mean(np.asarray(t["coordination"], dtype=float)[steady])
            ),
            "flips": int(np.asarray(t["flips"])[-1]),
            "rows": int(len(g)),
        }
        if uc is not None:
            for k, col in (
                ("saturation_steady", "saturation"),
                ("p_cap_steady_Pa", "p_cap_Pa"),
                ("tau_cap_steady_Pa", "tau_cap_Pa"),
            ):
                c[k] = float(np.mean(np.asarray(t[col], dtype=float)[steady]))
        out[SimpleShear.tag(uc)] = c
    return out


def figure(table: Mapping[str, Any], cases: list[float | None], path: Any) -> None:
    """tau / sigma_n, volumetric strain, Sr, p_cap and tau_cap against the shear strain."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ..io.atomic import savefig

    panels = [
        ("shear_stress_ratio", r"$\tau / \sigma_n$", 1.0),
        ("volumetric_strain", r"volumetric strain $1 - V/V_0$ [%]", 100.0),
        ("saturation", r"$S_r$ [%] (log)", 100.0),
        ("p_cap_Pa", r"$p^{cap}$ [kPa]", 1e-3),
        ("tau_cap_Pa", r"$\tau^{cap}$ [kPa]", 1e-3),
    ]
    fig, axes = plt.subplots(1, len(panels), figsize=(4.0 * len(panels), 3.6))
    for k, uc in enumerate(cases):
        t = _rows(table, f"shear_{SimpleShear.tag(uc)}")
        if "shear_strain" not in t:
            continue
        g = 100.0 * np.asarray(t["shear_strain"], dtype=float)
        for ax, (col, label, scale) in zip(axes, panels, strict=True):
            if col in t and not np.all(np.isnan(np.asarray(t[col], dtype=float))):
                y = scale * np.asarray(t[col], dtype=float)
                ax.plot(g, y, color=f"C{k}", label=ShearTag.of(uc))
            ax.set_xlabel(r"shear strain $\gamma$ [%]")
            ax.set_ylabel(label)
    axes[2].set_yscale("log")
    axes[0].legend()
    fig.tight_layout()
    savefig(fig, path)
    plt.close(fig)


def figure_microstructure(table: Mapping[str, Any], cases: list[float | None], path: Any) -> None:
    """The xy components of the fabric and of the microstructure tensors, each over its
    trace (the anisotropy each carries in the shear plane), against the shear strain."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ..io.atomic import savefig

    names = [
        ("fabric", "fabric F"),
        ("mu_vw", r"$\mu_{Vw}$"),
        ("mu_ssw", r"$\mu_{Ssw}$"),
        ("mu_snw", r"$\mu_{Snw}$"),
        ("mu_gamma", r"$\mu_\Gamma$"),
    ]
    wet = [uc for uc in cases if uc is not None]
    fig, axes = plt.subplots(1, max(len(wet), 1), figsize=(5.0 * max(len(wet), 1), 3.8))
    axes = np.atleast_1d(axes)
    for ax, uc in zip(axes, wet, strict=False):
        t = _rows(table, f"shear_{SimpleShear.tag(uc)}")
        g = 100.0 * np.asarray(t["shear_strain"], dtype=float)
        for prefix, label in names:
            cols = [c for c in t if c.startswith(prefix + "_")]
            xy = [c for c in cols if c.startswith(prefix + "_xy")]
            diag = [c for c in cols if c[len(prefix) + 1 : len(prefix) + 3] in ("xx", "yy", "zz")]
            if not xy or len(diag) != 3:
                continue
            tr = sum(np.asarray(t[c], dtype=float) for c in diag)
            ax.plot(g, np.asarray(t[xy[0]], dtype=float) / tr, label=label)
        ax.set_title(f"uc = {uc / 1e3:g} kPa")
        ax.set_xlabel(r"shear strain $\gamma$ [%]")
        ax.set_ylabel("xy component / trace")
        ax.legend(fontsize=7)
    fig.tight_layout()
    savefig(fig, path)
    plt.close(fig)


EXPERIMENT = SimpleShear
