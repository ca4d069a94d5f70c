"""A campaign's results gathered into two tidy tables, and their figures.

``DIR/summary.parquet``: one row per run: ``run`` (its folder name), the varied
parameters (``capillary.contact_angle_rad``, ``packing.seed``: SI unit in the name),
``status`` (``ok``/``failed``), ``error`` and ``traceback`` ("" when ok), ``attempts``,
``wall_s`` [s], ``folder`` (relative to DIR), then the numbers of the run's
``summary.json`` flattened into dotted columns (``isotropic.void_ratio``,
``hydraulic.0.suction_Pa``, ``hydraulic.0.saturation``: lists by index; the
experiment's own names already carry their units).

``DIR/timeseries.parquet``: every run's ``timeseries.csv`` rows (``pendular.quantities``
columns, units in the names) with ``run`` and the varied parameters as columns: long
format, one row per record and run.

Both are written atomically, so a reader never sees a half-written table.
"""

from __future__ import annotations

import json
import math
import os
from collections.abc import Iterable, Iterator, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ..io.atomic import atomic_open, savefig

__all__ = [
    "CampaignTables",
    "load",
    "flatten_summary",
    "read_run",
    "write_tables",
    "warm_up",
    "draw_figures",
]

SUMMARY = "summary.parquet"
TIMESERIES = "timeseries.parquet"
MANIFEST = "campaign.json"
#: Columns of the summary that describe how a run went, not what it computed.
MACHINERY = ("wall_s", "attempts")
#: The per-point numbers plotted against the suction, where a summary has them.
CURVE_FIELDS = ("saturation", "p_cap_Pa", "q_cap_Pa", "q_peak_Pa", "q_final_Pa")
#: Scalar key numbers of each experiment's summary, plotted against each parameter.
KEY_NUMBERS = {
    "isotropic_hydraulic": ("isotropic.void_ratio", "isotropic.coordination"),
    "critical_state": (
        "critical_state.q_over_p_last10pct_mean",
        "critical_state.q_over_p_peak",
        "critical_state.void_ratio",
        "critical_state.coordination",
    ),
}


@dataclass(frozen=True)
class CampaignTables:
    """A campaign folder's tables (``pendular.campaign.load(DIR)``).

    summary: one row per run (pandas DataFrame; columns in the module docstring).
    timeseries: every run's time series, long format (pandas DataFrame). parameters:
    the varied parameters' column names. experiment: the experiment name. folder: DIR.
    """

    summary: Any
    timeseries: Any
    parameters: list[str]
    experiment: str
    folder: Path


def flatten_summary(
    obj: Mapping[str, Any] | list[Any] | tuple[Any, ...], prefix: str = ""
) -> dict[str, float]:
    """``summary.json`` as ``{dotted name: number}``: nested dicts join their keys with
    ``.``, lists use the item's index; None becomes NaN; strings are left out."""
    out: dict[str, float] = {}
    items: Iterable[tuple[object, Any]] = (
        obj.items() if isinstance(obj, Mapping) else enumerate(obj)
    )
    for k, v in items:
        name = f"{prefix}{k}"
        if isinstance(v, (Mapping, list, tuple)):
            out.update(flatten_summary(v, name + "."))
        elif v is None:
            out[name] = math.nan
        elif isinstance(v, bool):
            out[name] = float(v)
        elif isinstance(v, (int, float)):
            out[name] = v
    return out


def _write_parquet(df: Any, path: Path) -> None:
    with atomic_open(path, "wb") as f:
        df.to_parquet(f, index=False)


def read_run(
    folder: Path, run: Mapping[str, Any], parameters: Mapping[str, str]
) -> tuple[dict[str, Any], Any]:
    """One run's summary row and time-series frame (None unless it finished ok), read
    from its folder: ``run`` is its entry in ``campaign.json``'s ``runs``,
    ``parameters`` the manifest's ``{key: column}``."""
    import pandas as pd

    from ..io.table import read_table

    rf = Path(folder) / run["folder"]
    status = _read_json(rf / "status.json") or {}
    state = status.get("status", "new")
    tb = (rf / "error.txt").read_text() if state == "failed" and (rf / "error.txt").exists() else ""
    row = {"run": run["run_id"]}
    pvals = {col: run["parameters"][key] for key, col in parameters.items()}
    row.update(pvals)
    row.update(
        status=state if state in ("ok", "failed") else "not finished",
        error=status.get("error", ""),
        traceback=tb,
        attempts=len(status.get("attempts", [])),
        wall_s=float(status.get("wall_s", math.nan)),
        folder=run["folder"],
    )
    summary = _read_json(rf / "summary.json") if state == "ok" else None
    if summary is not None:
        row.update(flatten_summary(summary))
    df = None
    if state == "ok" and (rf / "timeseries.csv").exists():
        t = read_table(rf / "timeseries.csv")
        df = pd.DataFrame({k: v for k, v in t.items()})
        for col, v in reversed(list(pvals.items())):
            df.insert(0, col, [v] * len(df))
        df.insert(0, "run", run["run_id"])
    return row, df


def write_tables(
    folder: Path,
    manifest: Mapping[str, Any],
    read: Mapping[str, tuple[dict[str, Any], Any]] | None = None,
) -> CampaignTables:
    """Gather every run of ``manifest`` (``DIR/campaign.json``) from its folder into
    ``summary.parquet`` and ``timeseries.parquet``; returns them. read: runs already
    read by ``read_run`` (``{run_id: (row, frame)}``, taken as they are: a finished
    run's files do not change), the others are read now."""
    import pandas as pd

    folder = Path(folder)
    params = manifest["parameters"]
    read = read or {}
    rows, series = [], []
    for run in manifest["runs"]:
        row, df = read.get(run["run_id"]) or read_run(folder, run, params)
        rows.append(row)
        if df is not None:
            series.append(df)
    summary_df = pd.DataFrame(rows)
    ts_df = pd.concat(series, ignore_index=True) if series else pd.DataFrame({"run": []})
    _write_parquet(summary_df, folder / SUMMARY)
    _write_parquet(ts_df, folder / TIMESERIES)
    return CampaignTables(summary_df, ts_df, list(params.values()), manifest["experiment"], folder)


def warm_up(figures: bool = True) -> None:
    """Import the table writer (pandas, pyarrow) and, with ``figures``, matplotlib with
    its fonts loaded, so that gathering the tables and drawing the figures after the
    last run does not pay for them (``pendular.campaign.run`` calls it while the last
    runs are going, on a core that has no run left)."""
    import pandas  # noqa: F401
    import pyarrow.parquet  # noqa: F401

    if figures:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, ax = plt.subplots(figsize=(1, 1))
        ax.errorbar([1.0, 2.0], [1.0, 2.0], yerr=[0.1, 0.1], label="warm-up")
        ax.set_xscale("log")
        ax.legend()
        fig.canvas.draw()
        plt.close(fig)


def load(folder: str | os.PathLike[str]) -> CampaignTables:
    """The tables of the campaign in ``folder`` (as written by ``pendular campaign``)."""
    import pandas as pd

    folder = Path(folder)
    manifest = _read_json(folder / MANIFEST)
    if manifest is None or not (folder / SUMMARY).exists():
        raise ValueError(
            f"{folder}: not a campaign folder (no {MANIFEST} and {SUMMARY}; "
            "run `pendular campaign FILE --out DIR` first)"
        )
    return CampaignTables(
        pd.read_parquet(folder / SUMMARY),
        pd.read_parquet(folder / TIMESERIES),
        list(manifest["parameters"].values()),
        manifest["experiment"],
        folder,
    )


def _read_json(path: Path) -> Any:
    try:
        return json.loads(Path(path).read_text())
    except (OSError, ValueError):
        return None


# --------------------------------------------------------------------------- figures
def _label(col: str) -> tuple[str, float]:
    """Axis label and scale of a parameter or number column (angles shown in deg)."""
    if col.endswith("_rad"):
        return col[: -len("_rad")] + " [deg]", 180 / math.pi
    for suffix, unit in (("_Pa", "Pa"), ("_m", "m"), ("_s", "s"), ("_N", "N")):
        if col.endswith(suffix):
            return col[: -len(suffix)] + f" [{unit}]", 1.0
    return col, 1.0


def _groups(df: Any, keys: list[str]) -> Iterator[tuple[str, Any]]:
    """(label, sub-frame) for each combination of ``keys``' values (one group if none)."""
    if not keys:
        yield "", df
        return
    for vals, sub in df.groupby(keys, sort=True):
        vals = vals if isinstance(vals, tuple) else (vals,)
        parts = []
        for k, v in zip(keys, vals, strict=True):
            name, scale = _label(k)
            base, _, unit = name.partition(" [")
            parts.append(f"{base} = {v * scale:g} {unit.rstrip(']')}".rstrip())
        yield ", ".join(parts), sub


def _curve_groups(columns: Iterable[str]) -> dict[str, list[str]]:
    """``{group: [index, ...]}`` for summary records that carry a suction
    (``<group>.<index>.suction_Pa``), e.g. the hydraulic loading's points."""
    out: dict[str, list[str]] = {}
    for c in columns:
        if c.endswith(".suction_Pa"):
            head = c[: -len(".suction_Pa")]
            group, _, index = head.rpartition(".")
            out.setdefault(group, []).append(index)
    return out


def _record_column(group: str, index: str, name: str) -> str:
    """The summary column of field ``name`` of record ``index`` in ``group`` (records at
    the top level of summary.json, as the wet triaxial's per-suction ones, have none)."""
    return f"{group}.{index}.{name}" if group else f"{index}.{name}"


def draw_figures(tables: CampaignTables) -> list[Path]:
    """The campaign's figures in ``DIR/figures``: each key number against each varied
    parameter, and each per-suction number against the suction, as the mean over the
    repeats (``packing.seed``) with their standard deviation as error bars. Returns the
    files written."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import matplotlib.ticker

    df = tables.summary[tables.summary["status"] == "ok"]
    out_dir = tables.folder / "figures"
    written: list[Path] = []
    if df.empty:
        return written
    out_dir.mkdir(exist_ok=True)
    import pandas as pd

    scalar = [
        p for p in tables.parameters if p != "packing.seed" and pd.api.types.is_numeric_dtype(df[p])
    ]
    n_rep = int(df.groupby(scalar).size().max()) if scalar else len(df)
    note = f"mean and standard deviation over {n_rep} repeats" if n_rep > 1 else "one run each"

    keys = [k for k in KEY_NUMBERS.get(tables.experiment, ()) if k in df]
    for p in scalar:
        if not keys or df[p].nunique() < 2:
            continue
        others = [q for q in scalar if q != p]
        fig, axes = plt.subplots(1, len(keys), figsize=(4.2 * len(keys), 3.4), squeeze=False)
        xl, xs = _label(p)
        for ax, y in zip(axes[0], keys, strict=True):
            for lbl, sub in _groups(df, others):
                g = sub.groupby(p)[y]
                m, s = g.mean(), g.std(ddof=1).fillna(0.0)
                ax.errorbar(m.index * xs, m.values, yerr=s.values, marker="o", capsize=3, label=lbl)
            ax.set_xlabel(xl)
            ax.set_ylabel(_label(y)[0])
            if others:
                ax.legend(fontsize=7)
        fig.suptitle(f"{tables.experiment}: {note}", fontsize=9)
        fig.tight_layout()
        path = out_dir / f"{p}.png"
        savefig(fig, path, dpi=120)
        plt.close(fig)
        written.append(path)

    for group, indices in _curve_groups(df.columns).items():
        fields = [f for f in CURVE_FIELDS if _record_column(group, indices[0], f) in df]
        if not fields:
            continue
        long = []
        for i in indices:
            part = df[scalar + ["packing.seed"] if "packing.seed" in df else scalar].copy()
            part["suction_Pa"] = df[_record_column(group, i, "suction_Pa")].values
            for f in fields:
                part[f] = df[_record_column(group, i, f)].values
            long.append(part)
        long_df = pd.concat(long, ignore_index=True)
        fig, axes = plt.subplots(1, len(fields), figsize=(4.2 * len(fields), 3.4), squeeze=False)
        for ax, f in zip(axes[0], fields, strict=True):
            for lbl, sub in _groups(long_df, scalar):
                g = sub.groupby("suction_Pa")[f]
                m, s = g.mean(), g.std(ddof=1).fillna(0.0)
                ax.errorbar(m.index, m.values, yerr=s.values, marker="o", capsize=3, label=lbl)
            ax.set_xscale("log")
            ax.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
            ax.set_xlabel("suction [Pa]")
            ax.set_ylabel(_label(f)[0])
            if scalar:
                ax.legend(fontsize=7)
        fig.suptitle(f"{tables.experiment} ({group or 'per suction'}): {note}", fontsize=9)
        fig.tight_layout()
        path = out_dir / f"{group or 'summary'}_vs_suction.png"
        savefig(fig, path, dpi=120)
        plt.close(fig)
        written.append(path)
    return written
