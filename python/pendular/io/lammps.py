"""LAMMPS and LIGGGHTS files: ``data`` files (``atom_style sphere``) and ``dump custom``.

Data file (``read_data`` / ``write_data``), as LAMMPS' ``read_data`` takes it::

    <title line>

    N atoms
    T atom types
    xlo xhi xlo xhi
    ylo yhi ylo yhi
    zlo zhi zlo zhi
    [0 0 0 xy xz yz]             tilt factors: read, and refused unless all zero

    Atoms # sphere

    id type diameter density x y z [ix iy iz]

    Velocities

    id vx vy vz wx wy wz

Units must be SI (``units si``: metres, kg/m^3, m/s): LIGGGHTS granular inputs use them;
LIGGGHTS' ``atom_style granular`` has the same columns and is accepted.
Other sections (``Masses``, coefficient sections) are skipped; a section whose lines do
not have the sphere style's columns, or an ``Atoms`` section marked with another style,
is refused. Image flags are applied (``x + ix Lx``) before wrapping into the box.

Dump (``read_dump`` / ``write_dump``): ``ITEM: TIMESTEP``, ``ITEM: NUMBER OF ATOMS``,
``ITEM: BOX BOUNDS`` (``pp pp pp``; a triclinic ``xy xz yz`` box is refused unless its
tilts are zero) and ``ITEM: ATOMS`` with columns ``id`` (optional), positions as
``x y z``, ``xu yu zu`` or scaled ``xs ys zs``, ``radius`` or ``diameter``, and optionally
``type``, ``density``, ``vx vy vz``; other columns are ignored. Atoms are sorted by id.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from pathlib import Path

import numpy as np
import numpy.typing as npt

from .atomic import write_text
from .spheres import F64, I64, FormatError, PathArg, Spheres

__all__ = ["read_data", "write_data", "read_dump", "write_dump"]


def _float(path: PathArg, lineno: int, token: str, what: str) -> float:
    try:
        v = float(token)
    except ValueError:
        raise FormatError(path, lineno, f"{what}: {token!r} is not a number") from None
    if not math.isfinite(v):
        raise FormatError(path, lineno, f"{what}: {token!r} is not finite")
    return v


def _int(path: PathArg, lineno: int, token: str, what: str) -> int:
    try:
        return int(token)
    except ValueError:
        raise FormatError(path, lineno, f"{what}: {token!r} is not an integer") from None


def _lines(path: Path) -> list[str]:
    try:
        text = path.read_text(encoding="utf-8")
    except UnicodeDecodeError as exc:
        raise FormatError(path, None, f"not a text file ({exc.reason})") from None
    return text.splitlines()


def _check_positive(path: PathArg, lineno: int | None, name: str, values: Iterable[float]) -> None:
    for k, v in enumerate(values):
        if not v > 0:
            raise FormatError(path, lineno, f"{name} of atom {k + 1} is {v}; must be > 0")


# ----------------------------------------------------------------------------- data
_HEADER_KEYS = (
    ("atom types", 1),
    ("atoms", 1),
    ("xlo xhi", 2),
    ("ylo yhi", 2),
    ("zlo zhi", 2),
    ("xy xz yz", 3),
)


def read_data(path: PathArg, **_: object) -> Spheres:
    """Read a LAMMPS/LIGGGHTS data file with ``atom_style sphere`` (SI units)."""
    path = Path(path)
    lines = _lines(path)
    if not lines:
        raise FormatError(path, None, "empty file")
    header: dict[str, tuple[list[float], int]] = {}
    k = 1  # the first line is the title
    while k < len(lines):
        line = lines[k].split("#", 1)[0].strip()
        if not line:
            k += 1
            continue
        if line[0].isalpha():
            break
        for key, n in _HEADER_KEYS:
            if line.endswith(key):
                toks = line[: -len(key)].split()
                if len(toks) != n:
                    raise FormatError(path, k + 1, f"'{key}' line needs {n} number(s): {line!r}")
                header[key] = ([_float(path, k + 1, t, key) for t in toks], k + 1)
                break
        else:
            words = " ".join(t for t in line.split() if t[0].isalpha())
            known = ("bonds", "angles", "dihedrals", "impropers", "types", "extra", "ellipsoids")
            if not any(w in words for w in known):
                raise FormatError(path, k + 1, f"unknown header line {line!r}")
        k += 1
    for key in ("atoms", "xlo xhi", "ylo yhi", "zlo zhi"):
        if key not in header:
            raise FormatError(path, None, f"header has no '{key}' line")
    n_atoms = header["atoms"][0][0]
    if n_atoms != int(n_atoms) or n_atoms < 1:
        raise FormatError(path, header["atoms"][1], f"atoms: {n_atoms} is not an integer >= 1")
    n_atoms = int(n_atoms)
    lo, cell = np.zeros(3), np.zeros(3)
    for a, key in enumerate(("xlo xhi", "ylo yhi", "zlo zhi")):
        (x0, x1), ln = header[key]
        if not x1 > x0:
            raise FormatError(path, ln, f"{key}: {x1} <= {x0} (empty box)")
        lo[a], cell[a] = x0, x1 - x0
    if "xy xz yz" in header and any(t != 0 for t in header["xy xz yz"][0]):
        raise FormatError(
            path,
            header["xy xz yz"][1],
            f"triclinic box (tilts {header['xy xz yz'][0]}): pendular cells are orthogonal",
        )

    sections: dict[str, tuple[int, list[tuple[int, list[str]]]]] = {}
    name: str | None = None
    for k in range(k, len(lines)):  # noqa: B020 (the body goes on from the header's end)
        raw = lines[k]
        line = raw.split("#", 1)[0].strip()
        if not line:
            continue
        if line[0].isalpha():
            name = line
            if name in sections:
                raise FormatError(path, k + 1, f"section {name!r} appears twice")
            sections[name] = (k + 1, [])
            if name == "Atoms" and "#" in raw:
                style = raw.split("#", 1)[1].strip()
                if style and style not in ("sphere", "granular"):  # LIGGGHTS: granular
                    raise FormatError(
                        path, k + 1, f"Atoms section of style {style!r}; need atom_style sphere"
                    )
            continue
        if name is None:
            raise FormatError(path, k + 1, "data line before any section header")
        sections[name][1].append((k + 1, line.split()))
    if "Atoms" not in sections:
        raise FormatError(path, None, "no Atoms section")
    head_line, rows = sections["Atoms"]
    if len(rows) != n_atoms:
        raise FormatError(
            path, head_line, f"Atoms section has {len(rows)} lines; the header says {n_atoms} atoms"
        )
    ids = np.empty(n_atoms, dtype=np.int64)
    types = np.empty(n_atoms, dtype=np.int64)
    diam, rho = np.empty(n_atoms), np.empty(n_atoms)
    x = np.empty((n_atoms, 3))
    for m, (ln, t) in enumerate(rows):
        if len(t) not in (7, 10):
            raise FormatError(
                path,
                ln,
                f"Atoms line has {len(t)} columns; atom_style sphere has 7 "
                "(id type diameter density x y z) or 10 (with image flags)",
            )
        ids[m] = _int(path, ln, t[0], "atom id")
        types[m] = _int(path, ln, t[1], "atom type")
        diam[m] = _float(path, ln, t[2], "diameter")
        rho[m] = _float(path, ln, t[3], "density")
        if not (diam[m] > 0 and rho[m] > 0):
            raise FormatError(path, ln, f"diameter {t[2]} and density {t[3]} must be > 0")
        x[m] = [_float(path, ln, t[4 + a], "xyz"[a]) for a in range(3)]
        if len(t) == 10:
            x[m] += cell * [_int(path, ln, t[7 + a], "image flag") for a in range(3)]
    _check_unique(path, head_line, ids)
    order = np.argsort(ids, kind="stable")
    vel = None
    if "Velocities" in sections:
        vhead, vrows = sections["Velocities"]
        index = {int(i): m for m, i in enumerate(ids)}
        vel = np.full((n_atoms, 3), np.nan)
        for ln, t in vrows:
            if len(t) != 7:
                raise FormatError(
                    path,
                    ln,
                    f"Velocities line has {len(t)} columns; sphere needs 7 (id vx vy vz wx wy wz)",
                )
            i = _int(path, ln, t[0], "atom id")
            if i not in index:
                raise FormatError(path, ln, f"velocity of atom {i}, which is not in Atoms")
            vel[index[i]] = [_float(path, ln, t[1 + a], "velocity") for a in range(3)]
        if np.isnan(vel).any():
            raise FormatError(path, vhead, "Velocities section misses some atoms")
        vel = vel[order]
    return Spheres(
        np.mod(x - lo, cell)[order],
        0.5 * diam[order],
        cell,
        ids=ids[order],
        types=types[order],
        density=rho[order],
        velocity=vel,
    )


def _check_unique(path: PathArg, line: int | None, ids: npt.ArrayLike) -> None:
    u, counts = np.unique(ids, return_counts=True)
    if np.any(counts > 1):
        raise FormatError(path, line, f"atom id {int(u[counts > 1][0])} appears twice")


def _defaults(sph: Spheres, density: float | None) -> tuple[I64, I64, F64 | None]:
    n = len(sph)
    ids = sph.ids if sph.ids is not None else np.arange(1, n + 1)
    types = sph.types if sph.types is not None else np.ones(n, dtype=np.int64)
    if sph.density is not None:
        rho = sph.density
    elif density is not None:
        if not (float(density) > 0 and math.isfinite(float(density))):
            raise ValueError(f"density: is {density}; valid range: > 0 kg/m^3")
        rho = np.full(n, float(density))
    else:
        rho = None
    return ids, types, rho


def write_data(path: PathArg, sph: Spheres, *, density: float | None = 2500.0, **_: object) -> None:
    """Write a LAMMPS data file (``atom_style sphere``, SI units, box from 0 to L).

    density: solid density [kg/m^3] for spheres that carry none (default 2500, the
    ``pendular.Material`` default). Velocities are written when known (angular
    velocities as 0). Floats as ``%.17g``: LAMMPS reads them back to the bit."""
    path = Path(path)
    cell = sph.require_cell(path)
    ids, types, rho = _defaults(sph, density)
    if rho is None:
        raise ValueError("density: needed for a LAMMPS data file (kg/m^3)")
    x = np.mod(sph.centers, cell)
    out = [
        "LAMMPS data file written by pendular (atom_style sphere, units si)",
        "",
        f"{len(sph)} atoms",
        f"{int(types.max())} atom types",
        "",
    ]
    out += [f"0 {cell[a]:.17g} {'xyz'[a]}lo {'xyz'[a]}hi" for a in range(3)]
    out += ["", "Atoms # sphere", ""]
    for m in range(len(sph)):
        out.append(
            f"{ids[m]} {types[m]} {2 * sph.radii[m]:.17g} {rho[m]:.17g} "
            f"{x[m, 0]:.17g} {x[m, 1]:.17g} {x[m, 2]:.17g}"
        )
    if sph.velocity is not None:
        out += ["", "Velocities", ""]
        v = sph.velocity
        out += [
            f"{ids[m]} {v[m, 0]:.17g} {v[m, 1]:.17g} {v[m, 2]:.17g} 0 0 0" for m in range(len(sph))
        ]
    write_text(path, "\n".join(out) + "\n")


# ----------------------------------------------------------------------------- dump
def _dump_frames(path: Path, lines: list[str]) -> list[int]:
    """(line index of each ``ITEM: TIMESTEP``)."""
    starts = [k for k, line in enumerate(lines) if line.startswith("ITEM: TIMESTEP")]
    if not starts:
        raise FormatError(path, 1, "no 'ITEM: TIMESTEP' line: not a LAMMPS dump file")
    return starts


def _expect(path: PathArg, lines: list[str], k: int, prefix: str) -> str:
    if k >= len(lines) or not lines[k].startswith(prefix):
        got = lines[k] if k < len(lines) else "end of file"
        raise FormatError(path, k + 1, f"expected {prefix!r}, got {got!r}")
    return lines[k]


def read_dump(path: PathArg, frame: int = -1, **_: object) -> Spheres:
    """Read one frame of a LAMMPS/LIGGGHTS ``dump custom`` file (index ``frame``,
    negative from the end: -1 the last)."""
    path = Path(path)
    lines = _lines(path)
    starts = _dump_frames(path, lines)
    n_frames = len(starts)
    if not -n_frames <= frame < n_frames:
        raise FormatError(
            path,
            None,
            f"frame: is {frame}; the file has {n_frames} frame(s) (valid: "
            f"{-n_frames} to {n_frames - 1})",
        )
    k = starts[frame]
    step = _int(
        path, k + 2, (lines[k + 1].split() or [""])[0] if k + 1 < len(lines) else "", "timestep"
    )
    _expect(path, lines, k + 2, "ITEM: NUMBER OF ATOMS")
    n = _int(path, k + 4, lines[k + 3].strip() if k + 3 < len(lines) else "", "number of atoms")
    if n < 1:
        raise FormatError(path, k + 4, f"number of atoms is {n}; must be >= 1")
    box = _expect(path, lines, k + 4, "ITEM: BOX BOUNDS")
    flags = box.split()[3:]
    tilted = len(flags) >= 3 and flags[:3] == ["xy", "xz", "yz"]
    bounds = [f for f in flags if f not in ("xy", "xz", "yz")]
    if bounds and bounds != ["pp", "pp", "pp"]:
        raise FormatError(
            path, k + 5, f"box boundaries {' '.join(bounds)}: need periodic 'pp pp pp'"
        )
    lo, cell = np.zeros(3), np.zeros(3)
    for a in range(3):
        ln = k + 6 + a
        t = lines[ln - 1].split() if ln - 1 < len(lines) else []
        if len(t) != (3 if tilted else 2):
            raise FormatError(path, ln, f"box bounds line needs {3 if tilted else 2} numbers")
        x0, x1 = _float(path, ln, t[0], "box bound"), _float(path, ln, t[1], "box bound")
        if tilted and _float(path, ln, t[2], "tilt factor") != 0:
            raise FormatError(
                path, ln, "triclinic box with a nonzero tilt: pendular cells are orthogonal"
            )
        if not x1 > x0:
            raise FormatError(path, ln, f"box bounds {x0} {x1}: empty box")
        lo[a], cell[a] = x0, x1 - x0
    head = _expect(path, lines, k + 8, "ITEM: ATOMS")
    cols = head.split()[2:]
    col = {c: m for m, c in enumerate(cols)}
    kinds: tuple[tuple[str, str, str], ...] = (
        ("x", "y", "z"),
        ("xu", "yu", "zu"),
        ("xs", "ys", "zs"),
    )
    for kind in kinds:
        if all(c in col for c in kind):
            pos_cols, scaled = kind, kind[0] == "xs"
            break
    else:
        raise FormatError(path, k + 9, f"ATOMS columns {cols} have no x y z, xu yu zu or xs ys zs")
    if "radius" in col:
        size_col, size_factor = col["radius"], 1.0
    elif "diameter" in col:
        size_col, size_factor = col["diameter"], 0.5
    else:
        raise FormatError(path, k + 9, f"ATOMS columns {cols} have no radius or diameter")
    end = k + 9 + n
    if end > len(lines) or (end < len(lines) and not lines[end].startswith("ITEM:")):
        have = sum(1 for line in lines[k + 9 : end] if not line.startswith("ITEM:"))
        if end < len(lines) and lines[end].strip() and not lines[end].startswith("ITEM:"):
            raise FormatError(path, end + 1, f"more atom lines than the {n} announced")
        raise FormatError(path, k + 9, f"frame has {have} atom lines; it announces {n}")
    data = np.empty((n, len(cols)))
    for m in range(n):
        ln = k + 10 + m
        t = lines[ln - 1].split()
        if len(t) != len(cols):
            raise FormatError(path, ln, f"{len(t)} columns; the ATOMS line names {len(cols)}")
        for c in (
            pos_cols
            + (cols[size_col],)
            + tuple(c for c in ("id", "type", "density", "vx", "vy", "vz") if c in col)
        ):
            data[m, col[c]] = _float(path, ln, t[col[c]], c)
    x = data[:, [col[c] for c in pos_cols]]
    x = x * cell + lo if scaled else x
    r = size_factor * data[:, size_col]
    for m in range(n):
        if not r[m] > 0:
            raise FormatError(
                path, k + 10 + m, f"{cols[size_col]} {r[m] / size_factor} must be > 0"
            )
    ids = data[:, col["id"]].astype(np.int64) if "id" in col else np.arange(1, n + 1)
    _check_unique(path, k + 9, ids)
    order = np.argsort(ids, kind="stable")

    def get(c: str) -> F64 | None:
        return data[order, col[c]] if c in col else None

    vel = (
        data[np.ix_(order, np.array([col["vx"], col["vy"], col["vz"]]))]
        if all(c in col for c in ("vx", "vy", "vz"))
        else None
    )
    types = get("type")
    return Spheres(
        np.mod(x - lo, cell)[order],
        r[order],
        cell,
        ids=ids[order],
        types=None if types is None else types.astype(np.int64),
        density=get("density"),
        velocity=vel,
        timestep=step,
    )


def write_dump(path: PathArg, sph: Spheres, **_: object) -> None:
    """Write one frame as a ``dump custom`` text file: ``id type x y z radius`` (+
    ``density``, ``vx vy vz`` when the spheres carry them), periodic box ``pp pp pp``
    from 0 to L."""
    path = Path(path)
    cell = sph.require_cell(path)
    ids, types, rho = _defaults(sph, None)
    x = np.mod(sph.centers, cell)
    cols = ["id", "type", "x", "y", "z", "radius"]
    arrays = [ids, types, x[:, 0], x[:, 1], x[:, 2], sph.radii]
    if rho is not None:
        cols.append("density")
        arrays.append(rho)
    if sph.velocity is not None:
        cols += ["vx", "vy", "vz"]
        arrays += [sph.velocity[:, 0], sph.velocity[:, 1], sph.velocity[:, 2]]
    out = [
        "ITEM: TIMESTEP",
        str(sph.timestep or 0),
        "ITEM: NUMBER OF ATOMS",
        str(len(sph)),
        "ITEM: BOX BOUNDS pp pp pp",
    ]
    out += [f"0 {cell[a]:.17g}" for a in range(3)]
    out.append("ITEM: ATOMS " + " ".join(cols))
    fmt = ["%d", "%d"] + ["%.17g"] * (len(cols) - 2)
    for m in range(len(sph)):
        out.append(" ".join(f % a[m] for f, a in zip(fmt, arrays, strict=True)))
    write_text(path, "\n".join(out) + "\n")
