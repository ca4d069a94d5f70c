"""Tidy time-series tables: one row per record, one column per quantity, as CSV.

File format (``pendular-timeseries v2``): a plain CSV that ``pandas.read_csv(path)``
reads with no options, and a sidecar JSON beside it (``timeseries.csv`` ->
``timeseries.meta.json``) with what the table's header lines used to hold::

    timeseries.csv                         timeseries.meta.json
    step,time_s,stage,p_Pa,...             {"format": "pendular-timeseries v2",
    0,0,isotropic,10012.5,...               "meta": {"software": "pendular 0.1.0",
                                                     "config_sha256": "3f2a...", ...},
                                            "columns": {"p_Pa": {"unit": "Pa",
                                                        "description": "..."}, ...}}

Column names are ``pendular.quantities`` names (unit suffix included); the sidecar's
``columns`` repeats each one's unit and description so the pair reads on its own.
Floats are written with ``%.17g`` (they read back bit for bit), an empty field is a
value the row did not record (read back as NaN in a float column, "" in a string one).
Non-finite values are refused at ``append``: a NaN in a table is a bug upstream, not data.

The strict reader (``read_table`` here; ``pendular.io.read_table`` for a pandas
DataFrame) refuses a CSV without its sidecar, a sidecar of another format and ragged
rows. It also reads ``pendular-timeseries v1`` files, where the metadata sat in ``#``
lines above the column line (``# pendular-timeseries v1``, ``# <key> <value>``,
``# column <name> [<unit>] <description>``).

Appending rewrites the whole file atomically (``pendular.io.atomic``), the sidecar
first: tables have at most some ten thousand rows, and a rewrite is what keeps an
interrupted run from ever leaving a truncated table.
"""

from __future__ import annotations

import csv
import io
import json
import math
import os
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any, SupportsFloat

import numpy as np
import numpy.typing as npt

from .. import quantities as Q
from .atomic import write_text

__all__ = [
    "TimeSeries",
    "Table",
    "read_table",
    "write_table",
    "sidecar_path",
    "FORMAT",
    "FORMAT_LINE",
]

#: The format name in the sidecar JSON.
FORMAT = "pendular-timeseries v2"
#: The first line of a v1 table (metadata in ``#`` lines), still read.
FORMAT_LINE = "# pendular-timeseries v1"


def sidecar_path(path: str | os.PathLike[str]) -> Path:
    """The metadata JSON of the table ``path`` (``x.csv`` -> ``x.meta.json``)."""
    path = Path(path)
    return path.with_name(path.stem + ".meta.json")


#: A column of a table: float64, int64 or str values.
Column = npt.NDArray[Any]


class Table(dict[str, Column]):
    """Columns of a time-series table: ``{name: numpy array}``, plus ``.meta``
    (the ``# key value`` header lines as a dict of strings)."""

    def __init__(
        self,
        columns: Mapping[str, Column] | Iterable[tuple[str, Column]] = (),
        meta: Mapping[str, str] | None = None,
    ) -> None:
        super().__init__(columns)
        self.meta = dict(meta or {})

    @property
    def n_rows(self) -> int:
        """Number of rows (0 for a table without columns)."""
        return len(next(iter(self.values()))) if self else 0

    def where(self, mask: npt.ArrayLike) -> Table:
        """A new Table with the rows where the boolean ``mask`` is true."""
        mask = np.asarray(mask, dtype=bool)
        return Table({k: v[mask] for k, v in self.items()}, self.meta)


def _format_value(name: str, v: object, row_index: int) -> str:
    if v is None:
        return ""
    if isinstance(v, str):
        if any(ch in v for ch in ',"\n\r'):
            raise ValueError(
                f"column {name!r}, row {row_index}: string {v!r} contains a comma, quote or newline"
            )
        return v
    if isinstance(v, (bool, np.bool_)):
        return "1" if v else "0"
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    try:
        if not isinstance(v, SupportsFloat):
            raise TypeError
        x = float(v)
    except (TypeError, ValueError):
        raise ValueError(
            f"column {name!r}, row {row_index}: value {v!r} is not a number or a string"
        ) from None
    if not math.isfinite(x):
        raise ValueError(
            f"column {name!r}, row {row_index}: non-finite value {x!r} "
            "(an upstream computation failed; refusing to record it)"
        )
    return "%.17g" % x


class TimeSeries:
    """A tidy table being recorded: ``append`` rows, ``flush`` to disk atomically.

    path: the CSV file. meta: header metadata (``software``, ``config_sha256``, ...;
    keys are single words, values one line). strict: refuse column names that are not
    registered in ``pendular.quantities`` (a typo would otherwise start a new column).
    """

    def __init__(
        self,
        path: str | os.PathLike[str],
        meta: Mapping[str, object] | None = None,
        strict: bool = True,
    ) -> None:
        self.path = Path(path)
        self.meta: dict[str, str] = {}
        for k, v in (meta or {}).items():
            self.set_meta(k, v)
        self.strict = strict
        self.columns: list[str] = []
        self.rows: list[dict[str, str]] = []

    def set_meta(self, key: str, value: object) -> None:
        """Set one header line ``# key value``."""
        key = str(key)
        if not key or any(c.isspace() for c in key) or key in ("column", "pendular-timeseries"):
            raise ValueError(f"metadata key {key!r} must be one word, not 'column'")
        text = str(value)
        if "\n" in text or "\r" in text:
            raise ValueError(f"metadata {key!r}: value must be one line, got {text!r}")
        self.meta[key] = text

    def __len__(self) -> int:
        return len(self.rows)

    def append(self, row: Mapping[str, object]) -> None:
        """Add one row (``{column: value}``; a column absent from it is left empty).
        Values are formatted now, so a bad value fails at the call that recorded it."""
        if self.strict:
            Q.check_names(row)
        idx = len(self.rows)
        formatted = {k: _format_value(k, v, idx) for k, v in row.items()}
        for k in row:
            if k not in self.columns:
                self.columns.append(k)
        self.rows.append(formatted)

    def extend(self, rows: Iterable[Mapping[str, object]]) -> None:
        """``append`` each row of ``rows``."""
        for r in rows:
            self.append(r)

    def truncate(self, n_rows: int) -> None:
        """Keep the first ``n_rows`` rows (used on resume: rows recorded after the last
        checkpoint are recorded again by the resumed run). Columns that only the dropped
        rows had are dropped too, so the file is the same as an uninterrupted run's."""
        if not 0 <= n_rows <= len(self.rows):
            raise ValueError(f"truncate: n_rows must be in [0, {len(self.rows)}], got {n_rows}")
        del self.rows[n_rows:]
        used = set().union(*self.rows) if self.rows else set()
        self.columns = [c for c in self.columns if c in used]

    def to_csv(self) -> str:
        """The CSV file's text (column line and rows; no metadata)."""
        buf = io.StringIO()
        w = csv.writer(buf, lineterminator="\n")
        w.writerow(self.columns)
        for r in self.rows:
            w.writerow([r.get(c, "") for c in self.columns])
        return buf.getvalue()

    def sidecar(self) -> dict[str, Any]:
        """The sidecar JSON's content: format, metadata, each column's unit and
        description (None for a column that ``pendular.quantities`` does not know)."""
        cols = {}
        for c in self.columns:
            q = Q.QUANTITIES.get(c)
            cols[c] = (
                {"unit": q.unit, "description": q.description}
                if q is not None
                else {"unit": None, "description": None}
            )
        return {"format": FORMAT, "meta": dict(self.meta), "columns": cols}

    def flush(self) -> None:
        """Rewrite the sidecar, then the CSV, atomically, with every row so far."""
        write_text(sidecar_path(self.path), json.dumps(self.sidecar(), indent=1) + "\n")
        write_text(self.path, self.to_csv())

    def to_table(self) -> Table:
        """The rows as a Table of numpy arrays (as ``read_table`` would give)."""
        return _parse(
            self.columns, [[r.get(c, "") for c in self.columns] for r in self.rows], self.meta
        )

    @classmethod
    def open(cls, path: str | os.PathLike[str], strict: bool = True) -> TimeSeries:
        """Reopen an existing table to append to it (a resumed run)."""
        columns, raw, meta = _read_raw(Path(path))
        ts = cls(path, meta, strict=strict)
        ts.columns = columns
        ts.rows = [{c: v for c, v in zip(columns, r, strict=False) if v != ""} for r in raw]
        return ts


def _read_raw(path: Path) -> tuple[list[str], list[list[str]], dict[str, str]]:
    if not path.is_file():
        raise ValueError(f"{path}: no such file")
    text = path.read_text(encoding="utf-8")
    lines = text.splitlines()
    meta: dict[str, str] = {}
    if lines and lines[0].strip() == FORMAT_LINE:
        body_start = None
        for k, line in enumerate(lines[1:], start=1):
            if line.startswith("#"):
                parts = line[1:].strip().split(None, 1)
                if parts and parts[0] != "column":
                    meta[parts[0]] = parts[1] if len(parts) > 1 else ""
            else:
                body_start = k
                break
        if body_start is None:
            raise ValueError(f"{path}: no column line")
    else:
        side = sidecar_path(path)
        if not side.is_file():
            raise ValueError(
                f"{path}: not a pendular time-series table (no sidecar {side.name}, and the "
                f"first line is not {FORMAT_LINE!r}); pandas.read_csv reads any CSV"
            )
        try:
            info = json.loads(side.read_text(encoding="utf-8"))
        except json.JSONDecodeError as exc:
            raise ValueError(f"{side}:{exc.lineno}: not JSON ({exc.msg})") from None
        if not isinstance(info, dict) or info.get("format") != FORMAT:
            raise ValueError(f"{side}: not a {FORMAT!r} sidecar (its 'format' must be {FORMAT!r})")
        meta = {str(k): str(v) for k, v in dict(info.get("meta", {})).items()}
        if not lines:
            raise ValueError(f"{path}:1: no column line")
        body_start = 0
    rows = list(csv.reader(lines[body_start:]))
    columns, raw = rows[0], rows[1:]
    for n, r in enumerate(raw):
        if len(r) != len(columns):
            raise ValueError(
                f"{path}:{body_start + n + 2}: data row {n} has {len(r)} fields, "
                f"the column line {len(columns)}"
            )
    return columns, raw, meta


def _parse(columns: list[str], raw: list[list[str]], meta: Mapping[str, str]) -> Table:
    out = Table(meta=meta)
    for k, c in enumerate(columns):
        vals = [r[k] for r in raw]
        q = Q.QUANTITIES.get(c)
        dtype = q.dtype if q is not None else None
        if dtype is None:
            try:
                [float(v) for v in vals if v != ""]
                dtype = "float"
            except ValueError:
                dtype = "str"
        if dtype == "str":
            out[c] = np.array(vals, dtype=str)
        elif dtype == "int" and all(v != "" for v in vals):
            out[c] = np.array([int(v) for v in vals], dtype=np.int64)
        else:
            out[c] = np.array([float(v) if v != "" else np.nan for v in vals], dtype=float)
    return out


def read_table(path: str | os.PathLike[str]) -> Table:
    """Read a time-series table: a Table ``{column: array}`` with ``.meta``.

    Float columns give float64 arrays (empty fields NaN), int columns int64 (float64
    if some field is empty), string columns str arrays. Raises ValueError on a file that
    is not a pendular table or has a ragged row.
    """
    columns, raw, meta = _read_raw(Path(path))
    return _parse(columns, raw, meta)


def write_table(
    path: str | os.PathLike[str],
    table: Mapping[str, object],
    meta: Mapping[str, object] | None = None,
    strict: bool = True,
) -> None:
    """Write a whole table at once (``{column: 1-D array}``, equal lengths) atomically."""
    cols = list(table)
    arrays = [np.asarray(table[c]) for c in cols]
    n = {a.shape[0] if a.ndim else 1 for a in arrays}
    if len(n) > 1:
        raise ValueError(f"write_table: columns have different lengths {sorted(n)}")
    ts = TimeSeries(path, meta, strict=strict)
    for i in range(n.pop() if n else 0):
        ts.append(
            {
                c: a[i].item() if hasattr(a[i], "item") else a[i]
                for c, a in zip(cols, arrays, strict=False)
            }
        )
    ts.columns = cols
    ts.flush()
