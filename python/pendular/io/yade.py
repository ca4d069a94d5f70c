"""YADE text packings: the ``x_y_z_r`` format of ``yade.export.textExt`` and
``yade.ymport.textExt``.

YADE writes ``#format x_y_z_r`` on the first line, an optional ``# <comment>`` line,
then one sphere a line, ``x y z r`` separated by tabs (metres). The periodic cell is not
part of the format: it is read from a header line ``# cell LX LY LZ`` (what
``write_text`` writes; from YADE, ``export.textExt(f, comment="cell %r %r %r" %
tuple(O.cell.size))`` writes the same), else given by the caller (``cell=``, ``pendular
convert --cell``); a file with neither is refused when a cell is needed. Lines starting
with ``#`` are comments, as ``ymport.textExt`` treats them; centres are wrapped into
``[0, L)``.

In YADE, the file written here loads with::

    from yade import ymport
    O.periodic = True
    O.cell.setBox(LX, LY, LZ)          # the '# cell' line
    O.bodies.append(ymport.textExt("packing.txt", format="x_y_z_r"))
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from .atomic import write_text as _write_text
from .spheres import FormatError, PathArg, Spheres

__all__ = ["read_text", "write_text"]


def read_text(path: PathArg, **_: object) -> Spheres:
    """Read a YADE ``x_y_z_r`` text file (cell from a ``# cell`` line, else None)."""
    path = Path(path)
    try:
        lines = path.read_text(encoding="utf-8").splitlines()
    except UnicodeDecodeError as exc:
        raise FormatError(path, None, f"not a text file ({exc.reason})") from None
    cell = None
    rows = []
    for k, raw in enumerate(lines, start=1):
        line = raw.strip()
        if not line:
            continue
        if line.startswith("#"):
            words = line[1:].split()
            if words[:1] == ["format"] and words[1:] != ["x_y_z_r"]:
                raise FormatError(path, k, f"format {' '.join(words[1:])!r}: only x_y_z_r is read")
            if words[:1] == ["cell"]:
                if len(words) != 4:
                    raise FormatError(
                        path, k, "'# cell' line needs three edge lengths LX LY LZ [m]"
                    )
                cell = np.array([_number(path, k, w, "cell edge") for w in words[1:]])
                if np.any(cell <= 0):
                    raise FormatError(path, k, f"cell edges {cell.tolist()} must be > 0")
            continue
        t = line.split()
        if len(t) != 4:
            raise FormatError(path, k, f"{len(t)} columns; x_y_z_r needs 4 (x y z r)")
        v = [_number(path, k, w, "xyzr"[a]) for a, w in enumerate(t)]
        if not v[3] > 0:
            raise FormatError(path, k, f"radius {t[3]} must be > 0")
        rows.append(v)
    if not rows:
        raise FormatError(path, None, "no sphere lines")
    a = np.array(rows)
    centers = a[:, :3] if cell is None else np.mod(a[:, :3], cell)
    return Spheres(centers, a[:, 3], cell)


def _number(path: PathArg, k: int, token: str, what: str) -> float:
    try:
        v = float(token)
    except ValueError:
        raise FormatError(path, k, f"{what}: {token!r} is not a number") from None
    if not math.isfinite(v):
        raise FormatError(path, k, f"{what}: {token!r} is not finite")
    return v


def write_text(path: PathArg, sph: Spheres, **_: object) -> None:
    """Write a YADE ``x_y_z_r`` file with a ``# cell`` line (``%.17g``: exact)."""
    path = Path(path)
    cell = sph.require_cell(path)
    x = np.mod(sph.centers, cell)
    out = ["#format x_y_z_r", f"# cell {cell[0]:.17g} {cell[1]:.17g} {cell[2]:.17g}"]
    out += [
        f"{x[m, 0]:.17g}\t{x[m, 1]:.17g}\t{x[m, 2]:.17g}\t{sph.radii[m]:.17g}"
        for m in range(len(sph))
    ]
    _write_text(path, "\n".join(out) + "\n")
