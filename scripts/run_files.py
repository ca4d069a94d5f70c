"""What the report scripts read from a run folder (``pendular run ... --out <run>``)."""

from __future__ import annotations

import json
import shutil
from pathlib import Path
from typing import Any

try:
    import tomllib
except ModuleNotFoundError:  # Python 3.10
    import tomli as tomllib  # type: ignore[no-redef]

ROOT = Path(__file__).resolve().parent.parent


def rel(p: Path) -> str:
    """``p`` relative to the repository when inside it (generated text names no machine)."""
    try:
        return str(p.resolve().relative_to(ROOT))
    except ValueError:
        return str(p)


def read_run(run: Path) -> tuple[Any, dict[str, Any], dict[str, Any]]:
    """``summary.json``, ``config.resolved.toml`` and ``run.json`` (empty if absent) of
    ``run``, whose ``summary.json`` the caller has found."""
    summary = json.loads((run / "summary.json").read_text())
    cfg = tomllib.loads((run / "config.resolved.toml").read_text())
    info = json.loads((run / "run.json").read_text()) if (run / "run.json").exists() else {}
    return summary, cfg, info


def copy_figure(run: Path, name: str, out: Path) -> bool:
    """Copy the run's figure ``name`` beside the report ``out`` (``figures/``); whether
    the run has it."""
    if not (run / name).exists():
        return False
    (out.parent / "figures").mkdir(parents=True, exist_ok=True)
    shutil.copyfile(run / name, out.parent / "figures" / name)
    return True
