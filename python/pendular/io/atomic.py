"""Atomic file writes: write a temporary file beside the target, fsync, rename.

``os.replace`` is atomic on POSIX and Windows when source and target are on the same
file system, which is why the temporary file is created in the target's folder. A run
killed at any instant therefore leaves either the complete old file or the complete new
one, never a truncated file; a failed write leaves no temporary behind (a hard kill can
leave one, named ``.<name>.<random>.tmp``, which no reader looks at).
"""

from __future__ import annotations

import contextlib
import json
import os
import tempfile
from collections.abc import Iterator
from pathlib import Path
from typing import IO, TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt

if TYPE_CHECKING:
    from matplotlib.figure import Figure


__all__ = [
    "atomic_open",
    "write_text",
    "write_bytes",
    "write_json",
    "save_npy",
    "save_npz",
    "savefig",
    "fsync_dir",
]


def fsync_dir(folder: str | os.PathLike[str]) -> None:
    """fsync a directory so a rename in it survives a power loss (no-op where unsupported)."""
    try:
        fd = os.open(folder, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


@contextlib.contextmanager
def atomic_open(
    path: str | os.PathLike[str],
    mode: str = "w",
    encoding: str = "utf-8",
    newline: str | None = "\n",
) -> Iterator[IO[Any]]:
    """Open a temporary file that replaces ``path`` on a clean exit of the ``with`` block.

    mode: ``"w"`` (text) or ``"wb"`` (bytes). The parent folder must exist. On an
    exception the temporary file is removed and ``path`` is left as it was.
    """
    if mode not in ("w", "wb"):
        raise ValueError(f"atomic_open: mode must be 'w' or 'wb', got {mode!r}")
    path = Path(path)
    folder = path.parent if str(path.parent) else Path(".")
    fd, tmp = tempfile.mkstemp(dir=folder, prefix=f".{path.name}.", suffix=".tmp")
    try:
        f: IO[Any]
        if mode == "w":
            f = open(fd, "w", encoding=encoding, newline=newline)
        else:
            f = open(fd, "wb")
        with f:
            yield f
            f.flush()
            os.fsync(f.fileno())
        usual_permissions(tmp)
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        raise
    fsync_dir(folder)


def write_text(path: str | os.PathLike[str], text: str) -> None:
    """Write ``text`` (UTF-8, ``\\n`` line ends) to ``path`` atomically."""
    with atomic_open(path, "w") as f:
        f.write(text)


def write_bytes(path: str | os.PathLike[str], data: bytes) -> None:
    """Write ``data`` to ``path`` atomically."""
    with atomic_open(path, "wb") as f:
        f.write(data)


def write_json(path: str | os.PathLike[str], obj: object) -> None:
    """Write ``obj`` as indented JSON to ``path`` atomically (NaN refused: not JSON)."""
    write_text(path, json.dumps(obj, indent=2, sort_keys=True, allow_nan=False) + "\n")


def save_npy(path: str | os.PathLike[str], array: npt.ArrayLike) -> None:
    """``numpy.save`` to ``path`` atomically (no ``.npy`` is appended to the name)."""
    with atomic_open(path, "wb") as f:
        np.save(f, np.asarray(array), allow_pickle=False)


def save_npz(path: str | os.PathLike[str], **arrays: Any) -> None:
    """``numpy.savez`` of ``arrays`` to ``path`` atomically."""
    with atomic_open(path, "wb") as f:
        np.savez(f, **arrays)


def usual_permissions(path: str | os.PathLike[str]) -> None:
    """Give ``path`` the permissions a plain ``open()`` would (``0o666`` less the
    umask): ``mkstemp`` creates its files ``0600``."""
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(path, 0o666 & ~umask)


def savefig(fig: Figure, path: str | os.PathLike[str], **kwargs: Any) -> None:
    """``fig.savefig`` to ``path`` atomically; the format is taken from the suffix
    (``.png`` unless ``format=`` is given), since the temporary name has none."""
    kwargs.setdefault("format", Path(path).suffix.lstrip(".") or "png")
    with atomic_open(path, "wb") as f:
        fig.savefig(f, **kwargs)
