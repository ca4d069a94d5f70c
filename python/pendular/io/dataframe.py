"""Tables as pandas DataFrames, and Parquet copies (pandas and pyarrow are optional:
``pip install pendular[io]``; imported only here)."""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

from . import table as T
from .atomic import atomic_open

__all__ = ["read_table", "write_parquet"]


def _pandas() -> Any:
    try:
        import pandas
    except ImportError:
        raise ValueError("read_table needs pandas: pip install pandas (or pendular[io])") from None
    return pandas


def read_table(path: str | os.PathLike[str]) -> Any:
    """A time-series or campaign table as a ``pandas.DataFrame``.

    path: a ``pendular-timeseries`` CSV (v2 with its ``.meta.json`` sidecar, or v1),
    read by the strict reader (``pendular.io.table.read_table``: refuses a foreign or
    ragged file), or a Parquet file written by :func:`write_parquet`. Column names carry
    their units (``p_Pa``, ``m_ssw_m3``, ``saturation``: see ``pendular.quantities``);
    float columns are float64 (NaN where a row recorded nothing), int columns int64,
    strings object. ``df.attrs["meta"]`` holds the metadata (software, config hash, ...),
    ``df.attrs["units"]`` each known column's unit.
    """
    pd = _pandas()
    path = Path(path)
    if path.suffix.lower() == ".parquet":
        if not path.is_file():
            raise ValueError(f"{path}: no such file")
        return pd.read_parquet(path)
    t = T.read_table(path)
    df = pd.DataFrame({c: t[c] for c in t})
    from .. import quantities as Q

    df.attrs["meta"] = dict(t.meta)
    df.attrs["units"] = {c: Q.QUANTITIES[c].unit for c in t if c in Q.QUANTITIES}
    return df


def write_parquet(src: str | os.PathLike[str], dst: str | os.PathLike[str] | None = None) -> Path:
    """Write the table ``src`` (CSV) as Parquet to ``dst`` (default: ``src`` with the
    suffix ``.parquet``), atomically, metadata and units kept in ``df.attrs``; needs
    pandas and pyarrow. Returns the Parquet path."""
    df = read_table(src)
    dst = Path(dst) if dst is not None else Path(src).with_suffix(".parquet")
    try:
        import pyarrow  # noqa: F401
    except ImportError:
        raise ValueError("Parquet output needs pyarrow: pip install pyarrow") from None
    with atomic_open(dst, "wb") as f:
        df.to_parquet(f, index=False)
    return dst
