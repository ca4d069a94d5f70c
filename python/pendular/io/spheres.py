"""Sphere packings in other codes' files: the format-neutral :class:`Spheres`, and
:func:`read` / :func:`write` choosing a format from the file name or an override.

Formats (``FORMATS``: name and suffix):

- ``pendular`` (``.csv``): ``pendular-packing v1``, as ``pendular.Packing`` reads it;
- ``lammps-data`` (``.data``): LAMMPS/LIGGGHTS data file, ``atom_style sphere``;
- ``lammps-dump`` (``.dump``, ``.lammpstrj``): LAMMPS/LIGGGHTS ``dump custom`` text;
- ``yade`` (``.txt``): YADE ``textExt``, ``x_y_z_r``;
- ``gsd`` (``.gsd``): HOOMD-blue GSD through the ``gsd`` package;
- ``vtu`` (``.vtu``, written only): ParaView spheres (``pendular.io.vtk``).

Every reader refuses a malformed file with :class:`FormatError`, whose message names the
file and the line (``path:line: what is wrong``). Boxes are orthorhombic and periodic
on all three axes; centres are given in ``[0, L)`` (other codes' boxes starting at
``xlo`` are shifted to start at 0).
"""

from __future__ import annotations

import os
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt

if TYPE_CHECKING:
    from ..packing import Packing
    from ..simulation import Simulation

#: A file path argument.
PathArg = str | os.PathLike[str]
F64 = npt.NDArray[np.float64]

I64 = npt.NDArray[np.int64]


__all__ = [
    "Spheres",
    "FormatError",
    "FORMATS",
    "format_of",
    "read",
    "write",
]


class FormatError(ValueError):
    """A malformed or unsupported file: the message starts with ``path:line:`` (line 1
    based; no line where the fault is the file as a whole)."""

    def __init__(self, path: str | os.PathLike[str], line: int | None, message: str) -> None:
        self.path = str(path)
        self.line = line
        where = f"{self.path}:{line}" if line is not None else self.path
        super().__init__(f"{where}: {message}")


@dataclass(frozen=True)
class Spheres:
    """Spheres in an orthorhombic periodic box, as files of other codes hold them.

    centers: (N, 3) [m], in ``[0, cell)`` when a cell is known. radii: (N,) [m].
    cell: box edge lengths (3,) [m], or None when the file has none (YADE text).
    ids: (N,) int, the other code's atom ids (None: 1..N). types: (N,) int atom types
    (None: all 1). density: (N,) solid density [kg/m^3] (None: unknown).
    velocity: (N, 3) [m/s] (None: unknown). timestep: the frame's step number, if any.
    """

    centers: F64
    radii: F64
    cell: F64 | None = None
    ids: I64 | None = None
    types: I64 | None = None
    density: F64 | None = None
    velocity: F64 | None = None
    timestep: int | None = None

    def __post_init__(self) -> None:
        c = np.asarray(self.centers, dtype=float)
        r = np.asarray(self.radii, dtype=float)
        if c.ndim != 2 or c.shape[1] != 3:
            raise ValueError(f"centers: expected shape (N, 3), got {c.shape}")
        if r.shape != (c.shape[0],):
            raise ValueError(f"radii: expected shape ({c.shape[0]},), got {r.shape}")
        object.__setattr__(self, "centers", c)
        object.__setattr__(self, "radii", r)
        if self.cell is not None:
            cell = np.asarray(self.cell, dtype=float)
            if cell.shape != (3,) or not np.all(np.isfinite(cell)) or np.any(cell <= 0):
                raise ValueError(f"cell: expected 3 positive edge lengths [m], got {self.cell}")
            object.__setattr__(self, "cell", cell)
        n = c.shape[0]
        for name, tail, dtype in (
            ("ids", (), np.int64),
            ("types", (), np.int64),
            ("density", (), float),
            ("velocity", (3,), float),
        ):
            v = getattr(self, name)
            if v is None:
                continue
            a = np.asarray(v, dtype=dtype)
            if a.shape != (n, *tail):
                raise ValueError(f"{name}: expected shape {(n, *tail)}, got {a.shape}")
            object.__setattr__(self, name, a)

    def __len__(self) -> int:
        return len(self.radii)

    @classmethod
    def from_packing(cls, packing: Packing) -> Spheres:
        """The spheres and cell of a ``pendular.Packing``."""
        return cls(np.array(packing.centers), np.array(packing.radii), np.array(packing.cell))

    @classmethod
    def from_simulation(cls, sim: Simulation) -> Spheres:
        """The spheres, cell, velocities and density of a ``pendular.Simulation``."""
        r = np.asarray(sim.radii())
        rho = getattr(getattr(sim, "material", None), "density", None)
        return cls(
            np.asarray(sim.positions()),
            r,
            np.asarray(sim.cell),
            velocity=np.asarray(sim.velocities()),
            density=None if rho is None else np.full(len(r), float(rho)),
            timestep=int(sim.step_count),
        )

    def with_cell(self, cell: Sequence[float] | npt.NDArray[np.floating[Any]]) -> Spheres:
        """The same spheres in the box ``cell`` (3 edge lengths [m]), centres wrapped."""
        c = np.asarray(cell, dtype=float)
        if c.shape != (3,) or not np.all(np.isfinite(c)) or np.any(c <= 0):
            raise ValueError(f"cell: is {cell}; valid range: 3 edge lengths > 0 m")
        return replace(self, centers=np.mod(self.centers, c), cell=c)

    def require_cell(self, path: str | os.PathLike[str]) -> F64:
        """The cell, or a FormatError saying that ``path`` (the file being written)
        cannot be written without one and how to give it."""
        if self.cell is None:
            raise FormatError(
                path,
                None,
                "cannot write without a periodic cell, and the spheres have none (a YADE "
                "text file without a '# cell' line); give it with --cell LX LY LZ or "
                "cell=(Lx, Ly, Lz) [m]",
            )
        return self.cell

    def to_packing(self, overlap_tolerance: float = 0.02) -> Packing:
        """A ``pendular.Packing`` (needs the compiled extension and a cell); centres are
        wrapped into the box, overlaps above ``overlap_tolerance (R1 + R2)`` refused."""
        from ..packing import Packing

        if self.cell is None:
            raise ValueError("to_packing: these spheres have no cell; set one with with_cell")
        return Packing.from_arrays(self.centers, self.radii, self.cell, overlap_tolerance)


def _pendular_read(path: Path, **_: object) -> Spheres:
    from ..packing import Packing

    try:
        pk = Packing.load(path, overlap_tolerance=0.999)
    except OSError as exc:
        raise FormatError(path, None, str(exc)) from None
    return Spheres.from_packing(pk)


def _pendular_write(path: Path, sph: Spheres, **_: object) -> None:
    from ..packing import Packing

    cell = sph.require_cell(path)
    Packing.from_arrays(sph.centers, sph.radii, cell, overlap_tolerance=0.999).save(path)


def _vtu_read(path: Path, **_: object) -> Spheres:
    raise FormatError(path, None, "the vtu format is write-only (ParaView output)")


def _vtu_write(path: Path, sph: Spheres, **_: object) -> None:
    from .vtk import write_spheres_vtu

    cell = sph.require_cell(path)
    write_spheres_vtu(path, sph.centers, sph.radii, cell=cell, velocity=sph.velocity)


#: A format's reader ``(path, *, frame, ...) -> Spheres`` and writer
#: ``(path, spheres, **options) -> None``.
Reader = Callable[..., Spheres]
Writer = Callable[..., None]


def _registry() -> dict[str, tuple[Reader, Writer]]:
    from . import gsdfile, lammps, yade

    return {
        "pendular": (_pendular_read, _pendular_write),
        "lammps-data": (lammps.read_data, lammps.write_data),
        "lammps-dump": (lammps.read_dump, lammps.write_dump),
        "yade": (yade.read_text, yade.write_text),
        "gsd": (gsdfile.read_frame, gsdfile.write_frame),
        "vtu": (_vtu_read, _vtu_write),
    }


#: Format names and their file suffixes.
FORMATS = {
    "pendular": ".csv",
    "lammps-data": ".data",
    "lammps-dump": ".dump",
    "yade": ".txt",
    "gsd": ".gsd",
    "vtu": ".vtu",
}


def format_of(path: str | os.PathLike[str], format: str | None = None) -> str:
    """The format name of ``path``: ``format`` if given (checked), else from the suffix
    (``.lammpstrj`` is read as a dump too)."""
    if format is not None:
        if format not in FORMATS:
            raise ValueError(f"format: is {format!r}; valid: {', '.join(FORMATS)}")
        return format
    suffix = Path(path).suffix.lower()
    if suffix == ".lammpstrj":
        return "lammps-dump"
    for name, s in FORMATS.items():
        if s == suffix:
            return name
    raise ValueError(
        f"{path}: cannot tell the format from the suffix {suffix or '(none)'!r}; known "
        f"suffixes: {', '.join(FORMATS.values())}; or name the format ({', '.join(FORMATS)})"
    )


def read(
    path: str | os.PathLike[str],
    *,
    format: str | None = None,
    cell: Sequence[float] | npt.NDArray[np.floating[Any]] | None = None,
    frame: int = -1,
) -> Spheres:
    """Read spheres from ``path``.

    format: a ``FORMATS`` name (default: from the suffix). cell: box edge lengths (3,)
    [m] for formats without one (YADE text), or to replace the file's. frame: which
    frame of a trajectory (dump, GSD): an index, negative from the end (default: the
    last). Raises FormatError (a ValueError) naming file and line on a malformed file.
    """
    path = Path(path)
    name = format_of(path, format)
    if not path.is_file():
        raise ValueError(f"{path}: no such file")
    reader = _registry()[name][0]
    sph = reader(path, frame=int(frame))
    if cell is not None:
        sph = sph.with_cell(cell)
    return sph


def write(
    path: str | os.PathLike[str],
    spheres: Spheres | Packing | Simulation,
    *,
    format: str | None = None,
    **options: object,
) -> None:
    """Write ``spheres`` (a Spheres, a ``pendular.Packing`` or a ``pendular.Simulation``)
    to ``path`` atomically, in ``format`` (default: from the suffix). Options go to the
    format's writer (``density`` [kg/m^3] for LAMMPS data when the spheres have none)."""
    path = Path(path)
    name = format_of(path, format)
    if not isinstance(spheres, Spheres):
        from ..packing import Packing

        if isinstance(spheres, Packing):
            spheres = Spheres.from_packing(spheres)
        else:
            spheres = Spheres.from_simulation(spheres)

    _registry()[name][1](path, spheres, **options)
