"""Campaign files: the parameters to vary over an experiment config, expanded into runs.

A campaign file (TOML)::

    base = "../experiments/isotropic_hydraulic.toml"   # relative to this file
    quick = true              # apply the base config's [quick] overrides (default false)
    repeats = 3               # packing.seed = 1, 2, 3 for every point (or seeds = [...])
    [grid]                    # every combination
    capillary.contact_angle = ["0 deg", "10 deg"]
    loading.stress = ["10 kPa", "50 kPa"]
    [zip]                     # lists of one length, taken together (one axis)
    packing.n = [400, 1000]
    output.record_every = [200, 500]
    [[runs]]                  # explicit overrides, one table per point (one axis)
    material.damping = 0.1

The points are the product of the ``[grid]`` axes, the ``[zip]`` axis and the
``[[runs]]`` axis (each absent block counts as one empty point), each repeated for every
seed. A key may be varied by one block only. Every run's configuration is the base config
with its overrides, read and checked by the base experiment's schema
(``pendular.config.load_config``): an unknown key (with the closest valid one), a wrong
unit or an out-of-range value in any run stops the campaign before anything runs, with
the campaign file, the run and the key in the message.
"""

from __future__ import annotations

import difflib
import itertools
import json
import math
import os
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from .. import config as C

try:
    import tomllib
except ModuleNotFoundError:  # Python 3.10
    import tomli as tomllib  # type: ignore[no-redef]

__all__ = ["Campaign", "RunSpec", "load_campaign", "parse_campaign", "column_name"]

#: Keys a campaign file may have at its top level.
TOP_KEYS = ("base", "title", "quick", "repeats", "seeds", "grid", "zip", "runs")
SEED_KEY = "packing.seed"
#: Length of the run folder names: hex digits of the resolved config's SHA-256.
ID_LENGTH = 12

# The unit suffix of a parameter's column, as the time-series quantities write them.
_SUFFIX = {
    "dimensionless": "",
    "length": "_m",
    "pressure": "_Pa",
    "angle": "_rad",
    "surface_tension": "_N_per_m",
    "density": "_kg_per_m3",
    "time": "_s",
    "rate": "_per_s",
    "force": "_N",
}


@dataclass(frozen=True)
class RunSpec:
    """One run of a campaign.

    index: position in the expansion (0-based). run_id: the first 12 hex digits of the
    resolved config's SHA-256 (its folder name). overrides: ``{"section.key": value}`` as
    written in the campaign file (units as strings allowed). parameters: the same keys
    with their values in SI units (angles in rad), as run. config_sha256: the full hash.
    config: the checked ``pendular.config.Config``.
    """

    index: int
    run_id: str
    overrides: dict[str, Any]
    parameters: dict[str, Any]
    config_sha256: str
    config: C.Config = field(repr=False, compare=False)


@dataclass(frozen=True)
class Campaign:
    """An expanded, checked campaign.

    path: the campaign file (None for a spec given as a dict). base: the base experiment
    config file. experiment: its experiment name. quick: whether its ``[quick]``
    overrides apply. varied: the varied keys (``"section.key"``; ``packing.seed`` when
    repeated), in file order. runs: every RunSpec. title: free text.
    """

    path: Path | None
    base: Path
    experiment: str
    quick: bool
    varied: list[str]
    runs: list[RunSpec]
    title: str = ""

    def column(self, key: str) -> str:
        """The table column of varied key ``key`` (its SI unit suffixed)."""
        return column_name(self.experiment, key)

    @property
    def columns(self) -> list[str]:
        """The table columns of the varied keys, in ``varied`` order."""
        return [self.column(k) for k in self.varied]


def column_name(experiment: str, key: str) -> str:
    """``"capillary.contact_angle"`` -> ``"capillary.contact_angle_rad"``: the dotted key
    with the SI unit of its schema entry, as the time-series columns carry theirs."""
    sec, _, k = key.partition(".")
    spec = C.SCHEMAS[experiment].sections[sec][k]
    return key + (_SUFFIX[spec.dim] if spec.kind in ("float", "floats") else "")


def _flatten(table: Mapping[str, Any], prefix: str = "") -> dict[str, Any]:
    """Nested TOML tables (``capillary.contact_angle = ...`` parses as one) as dotted keys."""
    out: dict[str, Any] = {}
    for k, v in table.items():
        key = f"{prefix}{k}"
        if isinstance(v, dict):
            out.update(_flatten(v, key + "."))
        else:
            out[key] = v
    return out


def _where(path: object) -> str:
    return str(path) if path is not None else "campaign"


def load_campaign(path: str | os.PathLike[str], quick: bool | None = None) -> Campaign:
    """Read, expand and check a campaign file. quick: override the file's ``quick``.

    Raises ConfigError naming the file (and the run and key) for any problem.
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise C.ConfigError(f"{path}: cannot read the campaign file: {exc.strerror}") from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise C.ConfigError(f"{path}: not valid TOML: {exc}") from None
    return parse_campaign(data, path.parent, path=path, quick=quick)


def parse_campaign(
    data: Mapping[str, Any],
    root: str | os.PathLike[str] = ".",
    *,
    path: Path | None = None,
    quick: bool | None = None,
) -> Campaign:
    """Expand and check a campaign given as a dict (the parsed TOML). root: the folder
    ``base`` is relative to. path: the file it came from, for messages."""
    where = _where(path)
    data = dict(data)
    for k in data:
        if k not in TOP_KEYS:
            close = difflib.get_close_matches(k, TOP_KEYS, n=1)
            hint = f"; did you mean {close[0]!r}?" if close else ""
            raise C.ConfigError(
                f"{where}: unknown key {k!r}{hint} (valid: {', '.join(TOP_KEYS)}; the "
                "parameters to vary go in [grid], [zip] or [[runs]])"
            )
    if "base" not in data or not isinstance(data["base"], str):
        raise C.ConfigError(
            f"{where}: base: required, the experiment config file as a string "
            '(e.g. base = "../experiments/isotropic_hydraulic.toml")'
        )
    base = Path(data["base"])
    if not base.is_absolute():
        base = Path(root) / base
    base = base.resolve()
    file_quick = data.get("quick", False)
    if not isinstance(file_quick, bool):
        raise C.ConfigError(f"{where}: quick: expected true or false, got {file_quick!r}")
    use_quick = file_quick if quick is None else bool(quick)
    title = data.get("title", "")
    if not isinstance(title, str):
        raise C.ConfigError(f"{where}: title: expected a string, got {title!r}")
    try:
        base_cfg = C.load_config(base, quick=use_quick)
    except C.ConfigError as exc:
        raise C.ConfigError(f"{where}: base: {exc}") from None

    axes: list[list[dict[str, Any]]] = []
    varied: list[str] = []
    owner: dict[str, str] = {}

    def claim(key: str, block: str) -> None:
        if key in owner:
            raise C.ConfigError(
                f"{where}: {block} {key}: already varied in {owner[key]} "
                "(a key may be varied by one block only)"
            )
        owner[key] = block
        varied.append(key)

    grid = data.get("grid", {})
    if not isinstance(grid, dict):
        raise C.ConfigError(f"{where}: grid: expected a table ([grid])")
    for key, values in _flatten(grid).items():
        if not isinstance(values, list) or not values:
            raise C.ConfigError(
                f"{where}: [grid] {key}: expected a non-empty list of values, got {values!r}"
            )
        claim(key, "[grid]")
        axes.append([{key: v} for v in values])

    zipped = data.get("zip", {})
    if not isinstance(zipped, dict):
        raise C.ConfigError(f"{where}: zip: expected a table ([zip])")
    zipped = _flatten(zipped)
    if zipped:
        lengths = {}
        for key, values in zipped.items():
            if not isinstance(values, list) or not values:
                raise C.ConfigError(
                    f"{where}: [zip] {key}: expected a non-empty list of values, got {values!r}"
                )
            claim(key, "[zip]")
            lengths[key] = len(values)
        if len(set(lengths.values())) != 1:
            raise C.ConfigError(
                f"{where}: [zip]: the lists must have one length, got "
                + ", ".join(f"{k}: {n}" for k, n in lengths.items())
            )
        n = next(iter(lengths.values()))
        axes.append([{k: v[i] for k, v in zipped.items()} for i in range(n)])

    runs = data.get("runs", [])
    if not isinstance(runs, list) or not all(isinstance(r, dict) for r in runs):
        raise C.ConfigError(f"{where}: runs: expected an array of tables ([[runs]])")
    if runs:
        explicit = [_flatten(r) for r in runs]
        for key in dict.fromkeys(k for r in explicit for k in r):
            claim(key, "[[runs]]")
        axes.append(explicit)

    seeds = _seeds(data, where, owner)
    if seeds is not None:
        if SEED_KEY.partition(".")[2] not in base_cfg.schema.sections.get("packing", {}):
            raise C.ConfigError(
                f"{where}: repeats: experiment {base_cfg.experiment!r} has no "
                f"{SEED_KEY} to repeat over"
            )
        varied.append(SEED_KEY)
        axes.append([{SEED_KEY: s} for s in seeds])

    points = [
        {k: v for part in combo for k, v in part.items()} for combo in itertools.product(*axes)
    ]
    configs = []
    for i, overrides in enumerate(points):
        label = ", ".join(f"{k} = {v!r}" for k, v in overrides.items()) or "no overrides"
        try:
            configs.append(C.load_config(base, quick=use_quick, overrides=overrides))
        except C.ConfigError as exc:
            raise C.ConfigError(f"{where}: run {i + 1} of {len(points)} ({label}): {exc}") from None
    specs: list[RunSpec] = []
    seen: dict[str, int] = {}
    for i, (overrides, cfg) in enumerate(zip(points, configs, strict=True)):
        sha = cfg.sha256
        if sha in seen:
            raise C.ConfigError(
                f"{where}: runs {seen[sha] + 1} and {i + 1} resolve to the same "
                f"configuration ({overrides}); remove the duplicate"
            )
        seen[sha] = i
        # Every varied key, also where a [[runs]] entry leaves it at the base's value.
        parameters = {}
        for key in varied:
            sec, _, k = key.partition(".")
            parameters[key] = cfg.values[sec][k]
        specs.append(RunSpec(i, sha[:ID_LENGTH], dict(overrides), parameters, sha, cfg))
    ids = [s.run_id for s in specs]
    if len(set(ids)) != len(ids):  # 48 bits: never seen, but a silent merge would be worse
        raise C.ConfigError(f"{where}: two runs share the short hash of their configs")
    return Campaign(path, base, base_cfg.experiment, use_quick, varied, specs, title)


def _seeds(data: Mapping[str, Any], where: str, owner: Mapping[str, str]) -> list[int] | None:
    repeats, seeds = data.get("repeats"), data.get("seeds")
    if repeats is None and seeds is None:
        return None
    if SEED_KEY in owner:
        raise C.ConfigError(
            f"{where}: repeats/seeds: {SEED_KEY} is already varied in {owner[SEED_KEY]}"
        )
    if repeats is not None and (
        isinstance(repeats, bool) or not isinstance(repeats, int) or repeats < 1
    ):
        raise C.ConfigError(f"{where}: repeats: expected an integer >= 1, got {repeats!r}")
    if seeds is not None:
        if (
            not isinstance(seeds, list)
            or not seeds
            or not all(isinstance(s, int) and not isinstance(s, bool) and s >= 0 for s in seeds)
            or len(set(seeds)) != len(seeds)
        ):
            raise C.ConfigError(
                f"{where}: seeds: expected a non-empty list of distinct integers >= 0, "
                f"got {seeds!r}"
            )
        if repeats is not None and repeats != len(seeds):
            raise C.ConfigError(
                f"{where}: repeats = {repeats} but seeds lists {len(seeds)}; give one of them"
            )
        return list(seeds)
    assert repeats is not None  # both None returned above
    return list(range(1, repeats + 1))


def statepoint(campaign: Campaign, spec: RunSpec) -> dict[str, Any]:
    """The run's statepoint (written as ``statepoint.json`` in its folder): experiment,
    base file, quick, and its parameters in SI (angles in rad)."""
    return {
        "experiment": campaign.experiment,
        "base": str(campaign.base),
        "quick": campaign.quick,
        "parameters": {k: _json_value(v) for k, v in spec.parameters.items()},
        "config_sha256": spec.config_sha256,
    }


def _json_value(v: object) -> object:
    if isinstance(v, float) and not math.isfinite(v):
        raise ValueError(f"non-finite parameter {v!r}")
    return list(v) if isinstance(v, tuple) else v


def describe_runs(campaign: Campaign) -> str:
    """One line per run: its folder name and parameters (``pendular campaign --dry-run``)."""
    lines = []
    for s in campaign.runs:
        params = json.dumps(s.overrides, ensure_ascii=False)
        lines.append(f"  {s.run_id}  {params}")
    return "\n".join(lines)
