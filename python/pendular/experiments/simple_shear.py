"""Simple shear of the Table 1 sample, dry and wet (issue 17, section 3): from one
isotropic state, a simple shear (``[loading] plane``, ``v_x = gamma_dot y`` for ``xy``)
under the constant normal stress ``[loading] normal_stress`` (10 kPa) to the shear strain
``[loading] shear_strain`` (200 %), once dry and once at each suction of ``[capillary]
suctions`` (``contact`` rule: bridges formed at contacts, kept until rupture). The cell
flips whenever its tilt passes half an edge (``docs/theory/periodic_cell.md``).

Stages (``<uc>``: the suction tag of ``wet_triaxial``, e.g. ``uc4000Pa``):

1. ``prepare``: compressed isotropically to the normal stress at the target void ratio,
   in equilibrium; saved as the snapshot ``isotropic``.
2. ``shear_dry``: from the snapshot, sheared dry.
3. for each suction: ``wet_<uc>`` (from the snapshot, suction imposed, equilibrium at the
   isotropic normal stress), then ``shear_<uc>``.

Rows every ``record_every`` steps: ``shear_strain``, ``tau_Pa`` (the shear stress
resisting the imposed shear, ``-sigma_xy`` for ``xy``), ``sigma_n_Pa``, ``stress_ratio``,
the volumetric strain from the start of the shear, and the state columns (Sr, p_cap,
q_cap and the microstructure tensors when wet). Figures: ``simple_shear.png`` (stress
ratio and volumetric strain against the shear strain, one curve per case; Sr, p_cap and
q_cap along the wet paths), ``simple_shear_microstructure.png`` (the anisotropy of the
fabric and of the microstructure tensors, as Fig. 12 for the triaxial). ``summary.json``: the stress ratio and dilatancy over the last
half of the shear strain per case.
"""

from __future__ import annotations

import json
import math

import numpy as np

from ..io.atomic import write_text
from . import common as W
from .wet_triaxial import stage_tag

__all__ = ["SimpleShear", "EXPERIMENT", "summary"]

AXES = "xyz"


class SimpleShear(W.DemExperiment):
    """Simple shear from one isotropic state, dry and at each suction (contact rule)."""

    name = "simple_shear"

    def stages(self):
        out = ["prepare", "shear_dry"]
        for uc in self.config.capillary.suctions:
            out += [f"wet_{stage_tag(uc)}", f"shear_{stage_tag(uc)}"]
        return out

    def _suction(self, stage: str) -> float | None:
        tag = stage.split("_", 1)[1]
        if tag == "dry":
            return None
        for uc in self.config.capillary.suctions:
            if stage_tag(uc) == tag:
                return uc
        raise ValueError(f"stage {stage!r} matches no suction of the config")

    def run_stage(self, name, sim, ctx):
        cfg = self.config
        sn = cfg.loading.normal_stress
        if name == "prepare":
            W.prepare_isotropic(sim, cfg, ctx, sn)
            ctx.record(W.state_row(sim, extra={"equilibrium": 1}))
            ctx.save_snapshot("isotropic", sim)
            return None
        uc = self._suction(name)
        replaced = None
        if name.startswith("wet_"):
            assert uc is not None  # a wet stage names a suction
            if not ctx.state.get("loaded"):
                sim = replaced = ctx.load_snapshot("isotropic")
                W.set_suction(sim, cfg, uc, rule=cfg.capillary.rule)
                ctx.state["loaded"] = True
            W.equilibrate(
                sim, cfg, ctx, {0: sn, 1: sn, 2: sn}, desc=f"wetting at uc = {uc / 1e3:g} kPa"
            )
            ctx.record(W.state_row(sim, cfg, uc, extra={"equilibrium": 1}))
            return replaced
        if name == "shear_dry" and not ctx.state.get("loaded"):
            sim = replaced = ctx.load_snapshot("isotropic")
            ctx.state["loaded"] = True
        shear(sim, cfg, ctx, uc)
        return replaced

    def finish(self, sim, ctx):
        t = ctx.table()
        paths = _shear_rows(t)
        if not paths or not self.config.output.figures:
            return
        _figure(paths, ctx.out / "simple_shear.png")
        _microstructure_figure(paths, ctx.out / "simple_shear_microstructure.png")
        write_text(ctx.out / "summary.json", json.dumps(summary(t), indent=2) + "\n")


def shear(sim, cfg, ctx, suction: float | None) -> None:
    """The simple shear of one stage, resumable: the control is set once (a resumed state
    carries it), chunks end on multiples of ``record_every`` of the step counter, and the
    shear strain counts from the stage's first step (``ctx.state``)."""
    ld = cfg.loading
    a, b = AXES.index(ld.plane[0]), AXES.index(ld.plane[1])
    comp = ld.plane if ld.plane in ("xy", "yz", "zx") else ld.plane[::-1]
    sign = 1.0 if comp == ld.plane else -1.0
    if "start" not in ctx.state:
        rate = W.quasi_static_rate(cfg, sim, ld.normal_stress)
        ctx.state["rate"] = rate
        ctx.state["start"] = int(sim.step_count)
        ctx.state["v0"] = abs(float(np.linalg.det(sim.cell_matrix)))
        sim.set_cell_control(
            stress={AXES[b] * 2: ld.normal_stress},
            strain_rate={comp: 0.5 * rate},
            spin={comp: sign * 0.5 * rate},
            max_strain_rate=rate,
        )
    rate, start, v0 = ctx.state["rate"], ctx.state["start"], ctx.state["v0"]
    dt = sim.dt
    total = math.ceil(ld.shear_strain / (rate * dt))
    every = cfg.output.record_every

    def row() -> None:
        s = sim.stress()
        tau = -0.5 * float(s[a, b] + s[b, a])
        sig = float(s[b, b])
        extra = {
            "equilibrium": 0,
            "shear_strain": (sim.step_count - start) * rate * dt,
            "tau_Pa": tau,
            "sigma_n_Pa": sig,
            "stress_ratio": tau / sig if sig else math.nan,
            "strain_rate_per_s": rate,
            "flips": int(sim.flip_count),
        }
        vals = W.state_row(sim, cfg, suction, extra=extra)
        # The volume is det H (state_row's product of the edges holds for an orthorhombic
        # or upper-triangular cell only).
        vals["volume_m3"] = abs(float(np.linalg.det(sim.cell_matrix)))
        vals["volumetric_strain"] = 1.0 - vals["volume_m3"] / v0
        ctx.record(vals)

    if sim.step_count == start:
        row()
    with ctx.progress(total, f"simple shear ({'dry' if suction is None else suction})") as bar:
        while sim.step_count - start < total:
            left = total - (sim.step_count - start)
            n = max(1, min(left, every - sim.step_count % every))
            sim.run(n)
            bar.set(sim.step_count - start)
            if sim.step_count % every == 0 or sim.step_count - start >= total:
                row()
            ctx.tick(sim, sim.step_count)
    sim.set_cell_control(stress={AXES[b] * 2: ld.normal_stress})


def _shear_rows(table) -> dict:
    """``{"dry": sub-table, "uc = 4 kPa": ...}`` of the shear stages' rows."""
    st = np.asarray(table["stage"])
    out = {}
    for s in dict.fromkeys(st.tolist()):
        if not s.startswith("shear_"):
            continue
        m = st == s
        sub = {k: np.asarray(v)[m] for k, v in table.items()}
        label = "dry" if s == "shear_dry" else f"uc = {float(sub['suction_Pa'][0]) / 1e3:g} kPa"
        out[label] = sub
    return out


def _figure(paths: dict, path) -> None:
    from ..io.atomic import savefig
    from ..plots import _plt

    plt = _plt()
    fig, ax = plt.subplots(2, 2, figsize=(10, 7))
    for k, (label, t) in enumerate(paths.items()):
        g, color = t["shear_strain"], f"C{k}"
        ax[0, 0].plot(g, t["stress_ratio"], color=color, label=label)
        ax[0, 1].plot(g, t["volumetric_strain"], color=color, label=label)
        if label == "dry":
            continue
        ax[1, 0].plot(g, 100 * t["saturation"], color=color, label=label)
        ax[1, 1].plot(g, t["p_cap_Pa"] / 1e3, color=color, label=f"p_cap, {label}")
        ax[1, 1].plot(g, t["q_cap_Pa"] / 1e3, "--", color=color, label=f"q_cap, {label}")
    ax[0, 0].set_ylabel("tau / sigma_n")
    ax[0, 1].set_ylabel("volumetric strain 1 - V/V0")
    ax[1, 0].set_ylabel("Sr [%]")
    ax[1, 1].set_ylabel("capillary stress [kPa]")
    for x in ax.flat:
        x.set_xlabel("shear strain gamma")
        x.legend(fontsize=7)
    fig.tight_layout()
    savefig(fig, path)
    plt.close(fig)


def _anisotropy(t: dict, prefix: str, unit: str = "") -> np.ndarray:
    """``sqrt(3/2) |T - m I| / m`` of the symmetric part of the tensor recorded as
    ``<prefix>_<ab><unit>`` columns: a frame-free anisotropy (the triaxial's signed
    ``t/m`` uses the y axis, which a simple shear's rotating principal axes do not
    follow)."""
    ax = "xyz"
    m3 = np.zeros((len(t["step"]), 3, 3))
    for a in range(3):
        for b in range(3):
            m3[:, a, b] = np.asarray(t[f"{prefix}_{ax[a]}{ax[b]}{unit}"], dtype=float)
    sym = 0.5 * (m3 + np.transpose(m3, (0, 2, 1)))
    m = np.trace(sym, axis1=1, axis2=2) / 3.0
    dev = sym - m[:, None, None] * np.eye(3)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.sqrt(1.5 * np.sum(dev**2, axis=(1, 2))) / np.abs(m)


def _microstructure_figure(paths: dict, path) -> None:
    """As Fig. 12 for the triaxial, with a frame-free anisotropy
    ``sqrt(3/2) |dev T| / m``: the fabric (dashed) and mu_Ssw (solid); mu_Snw (solid) and
    mu_Gamma (dotted), against the shear strain, one colour per case (the dry fabric too)."""
    from ..io.atomic import savefig
    from ..plots import _plt

    plt = _plt()
    fig, (a, b) = plt.subplots(1, 2, figsize=(10, 4.2))
    for k, (label, t) in enumerate(paths.items()):
        g, color = t["shear_strain"], f"C{k}"
        a.plot(g, _anisotropy(t, "fabric"), "--", color=color, label=f"fabric, {label}")
        if label == "dry":
            continue
        a.plot(g, _anisotropy(t, "mu_ssw", "_m3"), color=color, label=f"mu_Ssw, {label}")
        b.plot(g, _anisotropy(t, "mu_snw", "_m2"), color=color, label=f"mu_Snw, {label}")
        b.plot(g, _anisotropy(t, "mu_gamma", "_m2"), ":", color=color, label=f"mu_Gamma, {label}")
    a.set_ylabel("sqrt(3/2) |dev| / m")
    b.set_ylabel("sqrt(3/2) |dev| / m")
    for x in (a, b):
        x.set_xlabel("shear strain gamma")
        x.legend(fontsize=7)
    fig.tight_layout()
    savefig(fig, path)
    plt.close(fig)


def summary(table) -> dict:
    """Per case: the stress ratio (mean over the last half of the shear strain), its
    angle, the dilatancy ``-d(volumetric strain)/d gamma`` there, the void ratio, Sr."""
    out = {}
    for label, t in _shear_rows(table).items():
        g = t["shear_strain"]
        late = g >= 0.5 * g[-1]
        if np.count_nonzero(late) < 2:
            continue
        ratio = float(np.mean(t["stress_ratio"][late]))
        out[label] = {
            "shear_strain_final": float(g[-1]),
            "stress_ratio": ratio,
            "friction_angle_deg": math.degrees(math.atan(ratio)),
            "dilatancy": float(-np.polyfit(g[late], t["volumetric_strain"][late], 1)[0]),
            "void_ratio": float(np.mean(t["void_ratio"][late])),
            "sigma_n_mean_Pa": float(np.mean(t["sigma_n_Pa"][late])),
            "flips": int(t["flips"][-1]),
            "saturation": None
            if label == "dry"
            else float(np.mean(np.asarray(t["saturation"], dtype=float)[late])),
        }
    return out


EXPERIMENT = SimpleShear
