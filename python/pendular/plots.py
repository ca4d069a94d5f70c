"""The paper's figures (Duriez et al. 2017, Figs. 4-12) drawn from tidy tables.

Every function takes ``table`` (a mapping ``{quantities name: 1-D array}``, such as
``pendular.io.table.read_table`` returns) and ``path`` (the PNG to write, atomically),
and returns the path. Figures comparing several runs (fig11, fig12) also take a mapping
``{label: table}``; a single table holding several suctions is split by ``suction_Pa``.
A missing column raises ValueError naming the figure and the column.

What each shows (Section 4 of the paper):

- fig04: isotropic hydraulic loading, m and t of mu_Vw, mu_Ssw, mu_Snw, mu_Gamma vs Sr.
- fig05: isotropic, (a) the four contributions to p_cap vs Sr; (b) p_cap vs Sr with
  Bishop's -uc Sr (and the DEM p_cap of Eq. 32 when recorded, for the trace identity).
- fig06: critical state, m and t of each microstructure tensor vs Sr.
- fig07: critical state, t/m of mu_Ssw and t_F/m_F of the fabric vs suction, and their
  relative difference (the paper: 11 % at uc = 40 kPa).
- fig08: one bridge, R2/R1 = 1.1: t/m of mu_Snw vs d* = d/R2, one curve per uc*.
- fig09: deviatoric nature of mu_Snw, (a) per bridge (when per-bridge data is given),
  (b) at the sample scale, vs suction.
- fig10: critical state, (a) q_cap and its contributions vs Sr; (b) p_cap, -uc Sr, q_cap.
- fig11: wet triaxials, q, volumetric strain, p_cap and q_cap, Sr vs axial strain.
- fig12: wet triaxials, t/m of F and mu_Ssw (a), of mu_Snw and mu_Gamma (b) vs axial strain.

Units on the axes: stresses in kPa, Sr and strains in per cent, volumes in mm^3, areas in
mm^2, suctions in kPa.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping
from pathlib import Path
from types import ModuleType
from typing import TYPE_CHECKING, Any, TypeGuard

import numpy as np

from . import quantities as Q
from .io.atomic import savefig
from .io.spheres import PathArg
from .quantities import F64

if TYPE_CHECKING:
    from matplotlib.figure import Figure

#: A table: ``{column: values}`` (a ``pendular.io.table.Table``, a dict of arrays).
Table = Mapping[str, Any]
#: One table (split by suction where it has several), ``{label: table}``, or
#: ``[(label, table), ...]``.
Tables = Table | Mapping[str, Table] | Iterable[tuple[str, Table]]

__all__ = [
    "fig04",
    "fig05",
    "fig06",
    "fig07",
    "fig08",
    "fig09",
    "fig10",
    "fig11",
    "fig12",
    "split_by",
    "FIGURES",
]

_MICRO = [
    ("vw", r"$\mu_{Vw}$", "mm$^3$", 1e9, "_m3"),
    ("ssw", r"$\mu_{Ssw}$", "mm$^3$", 1e9, "_m3"),
    ("snw", r"$\mu_{Snw}$", "mm$^2$", 1e6, "_m2"),
    ("gamma", r"$\mu_{\Gamma}$", "mm$^2$", 1e6, "_m2"),
]
_TERM_LABEL = {
    "vw": r"$u_c\,\mu_{Vw}$",
    "ssw": r"$u_c\,\mu_{Ssw}$",
    "snw": r"$\gamma\,\mu_{Snw}$",
    "gamma": r"$\gamma\,\mu_{\Gamma}$",
}


def _plt() -> ModuleType:
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    return plt


def _col(table: Table, name: str, fig: str) -> F64:
    if name not in table:
        raise ValueError(
            f"{fig}: column {name!r} missing from the table "
            f"(has: {', '.join(sorted(table)) or 'nothing'})"
        )
    return np.asarray(table[name], dtype=float)


def _is_table(obj: object) -> TypeGuard[Table]:
    return isinstance(obj, Mapping) and not all(isinstance(v, Mapping) for v in obj.values())


def split_by(
    table: Table,
    column: str = "suction_Pa",
    fmt: Callable[[Any], str] = lambda v: f"$u_c$ = {v / 1e3:g} kPa",
) -> dict[str, Table]:
    """``{label: sub-table}`` with the rows of each distinct value of ``column``, in order
    of first appearance."""
    key = np.asarray(table[column])
    out: dict[str, Table] = {}
    for v in dict.fromkeys(key.tolist()):
        mask = key == v
        out[fmt(v)] = {k: np.asarray(a)[mask] for k, a in table.items()}
    return out


def _series(data: Tables, fig: str, split: str | None = None) -> list[tuple[str, Table]]:
    if _is_table(data):
        if split and split in data and len(np.unique(np.asarray(data[split]))) > 1:
            return list(split_by(data, split).items())
        return [("", data)]
    if isinstance(data, Mapping):
        return list(data.items())
    try:
        return [(str(lbl), t) for lbl, t in data]
    except (TypeError, ValueError):
        raise ValueError(
            f"{fig}: expected a table or {{label: table}}, got {type(data).__name__}"
        ) from None


def _ratio(t: F64, m: F64) -> F64:
    """t/m where m != 0, NaN (not drawn) where there is no microstructure (dry rows)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(m != 0, t / m, np.nan)


def _finish(fig: Figure, path: PathArg, title: str) -> Path:
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    savefig(fig, path, dpi=130)
    _plt().close(fig)
    return Path(path)


def _micro_grid(table: Table, path: PathArg, fig_name: str, title: str, x: str) -> Path:
    plt = _plt()
    fig, axes = plt.subplots(2, 2, figsize=(9, 7))
    xs = _col(table, x, fig_name)
    xscale, xlabel = _x_axis(x)
    order = np.argsort(xs)
    for ax, (k, sym, unit, scale, suf) in zip(axes.ravel(), _MICRO, strict=False):
        m = _col(table, f"m_{k}{suf}", fig_name)
        t = _col(table, f"t_{k}{suf}", fig_name)
        ax.plot(xs[order] * xscale, m[order] * scale, "o-", label=f"m ({sym})")
        ax.plot(xs[order] * xscale, t[order] * scale, "s--", label=f"t ({sym})")
        ax.axhline(0, color="0.6", lw=0.6)
        ax.set_xlabel(xlabel)
        ax.set_ylabel(f"{sym} scalars [{unit}]")
        if x == "suction_Pa":
            ax.set_xscale("log")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    return _finish(fig, path, title)


def _x_axis(x: str) -> tuple[float, str]:
    if x == "saturation":
        return 100.0, r"$S_r$ [%]"
    if x == "suction_Pa":
        return 1e-3, r"$u_c$ [kPa]"
    if x == "axial_strain":
        return 100.0, r"$\varepsilon_{yy}$ [%]"
    return 1.0, Q.label(x)


def fig04(table: Table, path: PathArg) -> Path:
    """Fig. 4: m and t of mu_Vw, mu_Ssw, mu_Snw, mu_Gamma vs Sr, isotropic sample
    (t stays near 0: the isotropic microstructure is spherical, Eq. 37)."""
    return _micro_grid(
        table,
        path,
        "fig04",
        "Fig. 4: microstructure tensors, isotropic hydraulic loading",
        "saturation",
    )


def _with_terms(table: Table, fig: str) -> dict[str, Any]:
    t = dict(table)
    if not all(f"p_cap_{k}_Pa" in t for k, *_ in _MICRO):
        if "surface_tension_N_per_m" not in t:
            raise ValueError(
                f"{fig}: needs columns p_cap_<term>_Pa or surface_tension_N_per_m to compute them"
            )
        Q.add_capillary_contributions(t, float(np.asarray(t["surface_tension_N_per_m"])[0]))
    if "p_bishop_Pa" not in t:
        t["p_bishop_Pa"] = -_col(t, "suction_Pa", fig) * _col(t, "saturation", fig)
    return t


def _cap_panels(table: Table, path: PathArg, fig_name: str, title: str, deviatoric: bool) -> Path:
    plt = _plt()
    t = _with_terms(table, fig_name)
    sr = _col(t, "saturation", fig_name) * 100
    o = np.argsort(sr)
    fig, (a, b) = plt.subplots(1, 2, figsize=(10, 4.2))
    s = "q" if deviatoric else "p"
    for k, *_ in _MICRO:
        a.plot(
            sr[o],
            _col(t, f"{s}_cap_{k}_Pa", fig_name)[o] / 1e3,
            "o-",
            label=f"from {_TERM_LABEL[k]}",
        )
    a.plot(sr[o], _col(t, f"{s}_cap_Pa", fig_name)[o] / 1e3, "k*-", label=f"${s}_{{cap}}$ (sum)")
    a.set_ylabel(f"contributions to ${s}_{{cap}}$ [kPa]")
    b.plot(sr[o], _col(t, "p_cap_Pa", fig_name)[o] / 1e3, "ko-", label=r"$p_{cap}$ (Eq. 25)")
    if "p_cap_dem_Pa" in t:
        b.plot(
            sr[o],
            _col(t, "p_cap_dem_Pa", fig_name)[o] / 1e3,
            "c+--",
            label=r"$p_{cap}^{DEM}$ (Eq. 32)",
        )
    b.plot(sr[o], _col(t, "p_bishop_Pa", fig_name)[o] / 1e3, "r^--", label=r"$-u_c S_r$ (Bishop)")
    if deviatoric:
        b.plot(sr[o], _col(t, "q_cap_Pa", fig_name)[o] / 1e3, "bs-", label=r"$q_{cap}$")
    b.set_ylabel("capillary stress [kPa]")
    for ax in (a, b):
        ax.set_xlabel(r"$S_r$ [%]")
        ax.axhline(0, color="0.6", lw=0.6)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    return _finish(fig, path, title)


def fig05(table: Table, path: PathArg) -> Path:
    """Fig. 5: (a) the four contributions -(1/V) tr/3 of uc mu_Vw, uc mu_Ssw, gamma mu_Snw,
    gamma mu_Gamma to p_cap vs Sr; (b) p_cap vs Sr against Bishop's -uc Sr."""
    return _cap_panels(
        table,
        path,
        "fig05",
        "Fig. 5: capillary stresses, isotropic hydraulic loading",
        deviatoric=False,
    )


def fig06(table: Table, path: PathArg, x: str = "saturation") -> Path:
    """Fig. 6: m and t of each microstructure tensor at critical state, vs Sr (or
    ``x="suction_Pa"``)."""
    return _micro_grid(
        table,
        path,
        "fig06",
        "Fig. 6: microstructure tensors at critical state, hydraulic loading",
        x,
    )


def fig07(table: Table, path: PathArg) -> Path:
    """Fig. 7: t/m of mu_Ssw and t_F/m_F (= 3 t_F) of the fabric vs suction, and the
    relative difference of the two (the paper: within 11 % at uc = 40 kPa)."""
    plt = _plt()
    uc = _col(table, "suction_Pa", "fig07")
    o = np.argsort(uc)
    r_ssw = _ratio(_col(table, "t_ssw_m3", "fig07"), _col(table, "m_ssw_m3", "fig07"))[o]
    r_f = _ratio(_col(table, "t_F", "fig07"), _col(table, "m_F", "fig07"))[o]
    fig, (a, b) = plt.subplots(1, 2, figsize=(10, 4.2))
    a.plot(uc[o] / 1e3, r_ssw, "o-", label=r"$t_{Ssw}/m_{Ssw}$")
    a.plot(uc[o] / 1e3, r_f, "s--", label=r"$t_F/m_F = 3\,t_F$")
    a.set_ylabel("deviatoric ratio t/m [-]")
    with np.errstate(divide="ignore", invalid="ignore"):
        rel = np.where(r_f != 0, np.abs(r_ssw - r_f) / np.abs(r_f) * 100, np.nan)
    b.plot(uc[o] / 1e3, rel, "ko-", label="this run")
    b.plot([40], [11], "r*", ms=12, label="paper: 11 % at 40 kPa")
    b.set_ylim(bottom=0)
    b.set_ylabel(r"$|t_{Ssw}/m_{Ssw} - t_F/m_F| \,/\, |t_F/m_F|$ [%]")
    for ax in (a, b):
        ax.set_xscale("log")
        ax.set_xlabel(r"$u_c$ [kPa]")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    return _finish(
        fig, path, "Fig. 7: deviatoric natures of the fabric and of the wetted solid surfaces"
    )


def fig08(table: Table, path: PathArg) -> Path:
    """Fig. 8: t/m of mu_Snw of one bridge vs d* = d/R2, one curve per uc* (columns
    ``uc_star``, ``d_star``, ``m_snw_m2``, ``t_snw_m2``; t along the bridge axis, here y)."""
    plt = _plt()
    uc = _col(table, "uc_star", "fig08")
    d = _col(table, "d_star", "fig08")
    r = _ratio(_col(table, "t_snw_m2", "fig08"), _col(table, "m_snw_m2", "fig08"))
    fig, ax = plt.subplots(figsize=(6, 4.5))
    for v in dict.fromkeys(uc.tolist()):
        mask = uc == v
        o = np.argsort(d[mask])
        ax.plot(d[mask][o], r[mask][o], "o-", ms=3, label=rf"$u_c^*$ = {v:g}")
    ax.axhline(0, color="0.6", lw=0.6)
    ax.set_xlabel(r"$d^* = d/R_2$ [-]")
    ax.set_ylabel(r"$t_{Snw}/m_{Snw}$ of one bridge [-]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    rr = table.get("radius_ratio") if hasattr(table, "get") else None
    ratio = f"{float(np.asarray(rr)[0]):g}" if rr is not None and len(np.atleast_1d(rr)) else "1.1"
    ax.text(
        0.98,
        0.02,
        r"$u_c^* = u_c R_2/\gamma$, $d^* = d/R_2$, $R_2 > R_1$; bridge axis $y$",
        ha="right",
        transform=ax.transAxes,
        fontsize=8,
        color="0.3",
    )
    return _finish(
        fig,
        path,
        rf"Fig. 8: deviatoric nature of $\mu_{{Snw}}$ for one bridge, "
        rf"$R_2/R_1$ = {ratio}",
    )


def fig09(table: Table, path: PathArg, bridges: Table | None = None) -> Path:
    """Fig. 9: t/m of mu_Snw, (a) per bridge (``bridges``: one row per bridge and suction,
    columns ``suction_Pa``, ``m_snw_m2``, ``t_snw_m2`` in the sample frame), (b) for the
    whole sample (``table``) vs suction: the paper finds it nearly spherical at this scale."""
    plt = _plt()
    panels = 2 if bridges is not None else 1
    fig, axes = plt.subplots(1, panels, figsize=(5 * panels, 4.2), squeeze=False)
    axes = axes.ravel()
    if bridges is not None:
        a = axes[0]
        buc = _col(bridges, "suction_Pa", "fig09")
        br = _ratio(_col(bridges, "t_snw_m2", "fig09"), _col(bridges, "m_snw_m2", "fig09"))
        a.plot(buc / 1e3, br, ".", alpha=0.3, ms=3, label="each bridge")
        levels = sorted(set(buc.tolist()))
        a.plot(
            np.array(levels) / 1e3,
            [np.nanmean(br[buc == v]) for v in levels],
            "ko-",
            label="mean over bridges",
        )
        a.set_title("(a) bridge scale", fontsize=9)
        a.set_ylabel(r"$t_{Snw}/m_{Snw}$ [-]")
    b = axes[-1]
    uc = _col(table, "suction_Pa", "fig09")
    o = np.argsort(uc)
    b.plot(
        uc[o] / 1e3,
        _ratio(_col(table, "t_snw_m2", "fig09"), _col(table, "m_snw_m2", "fig09"))[o],
        "bs-",
        label="sample",
    )
    b.set_title("(b) sample scale", fontsize=9)
    b.set_ylabel(r"$t_{Snw}/m_{Snw}$ [-]")
    for ax in axes:
        ax.set_xscale("log")
        ax.set_xlabel(r"$u_c$ [kPa]")
        ax.axhline(0, color="0.6", lw=0.6)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    return _finish(fig, path, r"Fig. 9: deviatoric nature of $\mu_{Snw}$ at critical state")


def fig10(table: Table, path: PathArg) -> Path:
    """Fig. 10: critical state, (a) q_cap and its four contributions vs Sr; (b) p_cap,
    Bishop's -uc Sr and q_cap vs Sr."""
    return _cap_panels(
        table,
        path,
        "fig10",
        "Fig. 10: capillary stresses at critical state, hydraulic loading",
        deviatoric=True,
    )


#: Sr ranges the paper reports along its wet triaxials (Section 4.3), by suction [Pa].
PAPER_SR_BANDS = {4000: (0.028, 0.036), 40000: (0.0006, 0.0009)}


def fig11(tables: Tables, path: PathArg) -> Path:
    """Fig. 11: wet triaxial compressions, one curve per run: (a) q, (b) volumetric
    strain, (c) p_cap (solid) and q_cap (dashed), (d) Sr (with the paper's ranges at 4
    and 40 kPa shaded), all vs axial strain."""
    plt = _plt()
    fig, axes = plt.subplots(2, 2, figsize=(10, 7.5))
    a, b, c, d = axes.ravel()
    for k, (lbl, t) in enumerate(_series(tables, "fig11", split="suction_Pa")):
        color = f"C{k}"
        ea = _col(t, "axial_strain", "fig11") * 100
        a.plot(ea, _col(t, "q_Pa", "fig11") / 1e3, color=color, label=lbl)
        b.plot(ea, _col(t, "volumetric_strain", "fig11") * 100, color=color, label=lbl)
        c.plot(ea, _col(t, "p_cap_Pa", "fig11") / 1e3, color=color, label=rf"$p_{{cap}}$ {lbl}")
        c.plot(
            ea, _col(t, "q_cap_Pa", "fig11") / 1e3, "--", color=color, label=rf"$q_{{cap}}$ {lbl}"
        )
        d.plot(ea, _col(t, "saturation", "fig11") * 100, color=color, label=lbl)
        if "suction_Pa" in t and len(t["suction_Pa"]):
            band = PAPER_SR_BANDS.get(round(float(np.asarray(t["suction_Pa"])[0])))
            if band is not None:
                d.axhspan(
                    100 * band[0],
                    100 * band[1],
                    color=color,
                    alpha=0.15,
                    lw=0,
                    label=f"paper's range, {lbl}",
                )
    a.set_ylabel(r"$q = \Sigma_{yy} - \Sigma_{xx}$ [kPa]")
    b.set_ylabel(r"$\varepsilon_v$ (contraction > 0) [%]")
    c.set_ylabel("capillary stresses [kPa]")
    d.set_ylabel(r"$S_r$ [%]")
    lines = [ln.get_ydata() for ln in d.get_lines()]
    lo = min((np.nanmin(y) for y in lines if np.any(np.asarray(y) > 0)), default=0)
    hi = max((np.nanmax(y) for y in lines), default=0)
    if lo > 0 and hi / lo > 10:  # 4 and 40 kPa differ by 40x: both visible on a log axis
        d.set_yscale("log")
    for ax in axes.ravel():
        ax.set_xlabel(r"$\varepsilon_{yy}$ [%]")
        ax.grid(alpha=0.3)
        if ax.get_legend_handles_labels()[1] and any(ax.get_legend_handles_labels()[1]):
            ax.legend(fontsize=8)
    return _finish(fig, path, "Fig. 11: triaxial compressions in triphasic conditions")


def fig12(tables: Tables, path: PathArg) -> Path:
    """Fig. 12: wet triaxials, t/m vs axial strain: (a) fabric (t_F/m_F, dashed) and
    mu_Ssw (solid); (b) mu_Snw (solid) and mu_Gamma (dotted)."""
    plt = _plt()
    fig, (a, b) = plt.subplots(1, 2, figsize=(10, 4.2))
    for k, (lbl, t) in enumerate(_series(tables, "fig12", split="suction_Pa")):
        color = f"C{k}"
        ea = _col(t, "axial_strain", "fig12") * 100
        a.plot(
            ea,
            _ratio(_col(t, "t_F", "fig12"), _col(t, "m_F", "fig12")),
            "--",
            color=color,
            label=rf"$t_F/m_F$ {lbl}",
        )
        a.plot(
            ea,
            _ratio(_col(t, "t_ssw_m3", "fig12"), _col(t, "m_ssw_m3", "fig12")),
            color=color,
            label=rf"$t_{{Ssw}}/m_{{Ssw}}$ {lbl}",
        )
        b.plot(
            ea,
            _ratio(_col(t, "t_snw_m2", "fig12"), _col(t, "m_snw_m2", "fig12")),
            color=color,
            label=rf"$t_{{Snw}}/m_{{Snw}}$ {lbl}",
        )
        b.plot(
            ea,
            _ratio(_col(t, "t_gamma_m2", "fig12"), _col(t, "m_gamma_m2", "fig12")),
            ":",
            color=color,
            label=rf"$t_\Gamma/m_\Gamma$ {lbl}",
        )
    for ax in (a, b):
        ax.set_xlabel(r"$\varepsilon_{yy}$ [%]")
        ax.set_ylabel("deviatoric ratio t/m [-]")
        ax.axhline(0, color="0.6", lw=0.6)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    return _finish(fig, path, "Fig. 12: microstructure evolutions during the triaxial compressions")


#: Figure functions by name, for drivers and the report script.
FIGURES = {f.__name__: f for f in (fig04, fig05, fig06, fig07, fig08, fig09, fig10, fig11, fig12)}
