"""Experiment 3 (Fig. 8 of Duriez et al. 2017): the deviatoric nature of mu_Snw for one
capillary bridge.

One bridge between spheres of radii R1 <= R2 (R2/R1 = 1.1 in the paper), its axis along
y, solved exactly (``pendular.capillary.solve``) from contact (d = 0) to rupture at each
dimensionless suction. For each bridge the fluid-fluid interface tensor (the integral of
I - n (x) n over the meniscus) is

    mu_Snw = Sm I - [nn33 e(x)e + nn11 (I - e(x)e)]          [m^2]

so with e = y: ``m = 2 Sm / 3`` and ``t = mu_yy - mu_xx = nn11 - nn33``; the figure draws
``t/m = 3 (nn11 - nn33) / (2 Sm)`` against ``d* = d / R2``.

Dimensionless variables (defined once here, used in the table, the figure and the report):
``d* = d / R2`` and ``uc* = uc R2 / gamma``, both with R2 the larger radius, as Fig. 8's
caption defines d*. (``pendular.capillary.BridgeTable``'s ``suction_star`` is
``uc R1 / gamma`` with the smaller radius: ``uc*_fig8 = (R2/R1) suction_star``.)

No DEM: the "simulation" the runner checkpoints is the list of curves done so far.
"""

from __future__ import annotations

import json
import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from .. import capillary, plots
from .. import quantities as Q
from ..io.atomic import write_text
from .runner import Experiment, StageContext

__all__ = ["SingleBridge", "EXPERIMENT", "distances", "bridge_curve"]

#: Closest approach to rupture on each curve, as a fraction 1 - d/d_rupt: the solver is
#: exact there, but delta1 is ill-conditioned in d (square-root singularity), and the
#: curve is already at its end value to the plot's resolution.
RUPTURE_MARGIN = 1e-4


def distances(d_rupt: float, n: int) -> np.ndarray:
    """``n`` distances [m] from 0 to ``(1 - RUPTURE_MARGIN) d_rupt``, denser toward
    rupture (quadratic in 1 - d/d_rupt), where the bridge changes fastest."""
    u = np.linspace(0.0, 1.0, n)
    return d_rupt * (1.0 - RUPTURE_MARGIN) * (1.0 - (1.0 - u) ** 2)


def bridge_curve(
    r1: float, r2: float, uc_star: float, surface_tension: float, contact_angle: float, n: int
) -> dict[str, np.ndarray]:
    """Table columns of one Fig. 8 curve: ``n`` stable bridges from contact to rupture at
    ``uc = uc_star gamma / R2`` (R2 = max(r1, r2)) [Pa]; radii [m], gamma [N/m], theta
    [rad]. Raises ValueError if a bridge on the curve has no solution (it must exist
    below the rupture distance; a failure means a solver problem, not data)."""
    r_small, r_big = min(r1, r2), max(r1, r2)
    uc = uc_star * surface_tension / r_big
    d_rupt = float(
        capillary.rupture_distance(
            r_small, r_big, suction=uc, surface_tension=surface_tension, contact_angle=contact_angle
        )
    )
    if not np.isfinite(d_rupt) or d_rupt <= 0:
        raise ValueError(f"uc_star = {uc_star:g}: no rupture distance (got {d_rupt})")
    d = distances(d_rupt, n)
    b = capillary.solve(
        r_small, r_big, d, suction=uc, surface_tension=surface_tension, contact_angle=contact_angle
    )
    if not np.all(b.exists):
        bad = d[~np.asarray(b.exists)]
        raise ValueError(
            f"uc_star = {uc_star:g}: no bridge at d = {bad[0]:.6g} m below "
            f"the rupture distance {d_rupt:.6g} m"
        )
    axis = np.tile([0.0, 1.0, 0.0], (n, 1))
    mu = Q.bridge_mu_snw(b.area, b.nn11, b.nn33, axis)
    cols: dict[str, Any] = {
        "uc_star": np.full(n, uc_star),
        "radius_ratio": np.full(n, r_big / r_small),
        "suction_Pa": np.full(n, uc),
        "surface_tension_N_per_m": np.full(n, surface_tension),
        "distance_m": d,
        "d_star": d / r_big,
        "bridge_volume_m3": np.asarray(b.volume),
        "bridge_force_N": np.asarray(b.force),
        "delta1_rad": np.asarray(b.delta1),
        "delta2_rad": np.asarray(b.delta2),
    }
    cols.update(Q.flatten_tensor("mu_snw", mu))
    cols["m_snw_m2"] = Q.mean_scalar(mu)
    cols["t_snw_m2"] = Q.deviatoric_scalar(mu)
    return cols


class _Curves:
    """The runner's "simulation": which curves are done (their rows are in the table)."""

    def __init__(self, done: int = 0) -> None:
        self.step_count = done

    def save(self, path: str | os.PathLike[str]) -> None:
        Path(path).write_text(json.dumps({"curves_done": self.step_count}) + "\n")

    @classmethod
    def load(cls, path: str | os.PathLike[str]) -> _Curves:
        return cls(int(json.loads(Path(path).read_text())["curves_done"]))


class SingleBridge(Experiment):
    """Fig. 8: t/m of mu_Snw of one bridge vs d* for each uc* of ``[bridge] uc_star``."""

    name = "single_bridge"

    def stages(self) -> list[str]:
        return ["curves"]

    def create(self, ctx: StageContext) -> _Curves:
        return _Curves()

    def load(self, path: Path) -> _Curves:
        return _Curves.load(path)

    def run_stage(self, name: str, sim: _Curves, ctx: StageContext) -> None:
        b = self.config.bridge
        r1, r2 = b.r1, b.r1 * b.radius_ratio
        levels = list(b.uc_star)
        with ctx.progress(len(levels), "bridges", unit="curve", initial=sim.step_count) as bar:
            while sim.step_count < len(levels):
                ucs = levels[sim.step_count]
                cols = bridge_curve(r1, r2, ucs, b.surface_tension, b.contact_angle, b.n_distances)
                n = len(cols["d_star"])
                for k in range(n):
                    ctx.record({"step": sim.step_count, **{c: v[k] for c, v in cols.items()}})
                sim.step_count += 1
                bar.update(1)
                bar.set_postfix(uc_star=f"{ucs:g}")
                ctx.tick(sim, sim.step_count)
        return None

    def finish(self, sim: _Curves, ctx: StageContext) -> None:
        t = ctx.table()
        plots.fig08(t, ctx.out / "fig08.png")
        write_text(ctx.out / "summary.json", json.dumps(summary(t), indent=2) + "\n")


def summary(table: Mapping[str, Any]) -> dict[str, Any]:
    """Per curve: uc*, rupture d*, t/m at contact and at rupture (the numbers Fig. 8
    shows), for the report."""
    uc = np.asarray(table["uc_star"])
    out = []
    for v in dict.fromkeys(uc.tolist()):
        m = uc == v
        d = np.asarray(table["d_star"])[m]
        r = np.asarray(table["t_snw_m2"])[m] / np.asarray(table["m_snw_m2"])[m]
        o = np.argsort(d)
        out.append(
            {
                "uc_star": v,
                "d_star_rupture": float(d[o][-1] / (1 - RUPTURE_MARGIN)),
                "t_over_m_contact": float(r[o][0]),
                "t_over_m_rupture": float(r[o][-1]),
                "t_over_m_min": float(r.min()),
                "t_over_m_max": float(r.max()),
            }
        )
    return {
        "radius_ratio": float(np.asarray(table["radius_ratio"])[0]),
        "curves": out,
        "definitions": "d* = d/R2, uc* = uc R2/gamma, R2 the larger radius",
    }


EXPERIMENT = SingleBridge
