"""Packings: sphere centres and radii in an orthorhombic periodic box (SI units)."""

from __future__ import annotations

import os

import numpy as np
import numpy.typing as npt

from . import _core
from ._args import Quantity, optional, quantity


def _float_array(
    name: str, value: npt.ArrayLike, shape_tail: tuple[int, ...], ndim: int
) -> np.ndarray:
    try:
        a = np.ascontiguousarray(value, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name}: cannot be read as an array of floats ({exc})") from None
    if a.ndim != ndim or a.shape[ndim - len(shape_tail) :] != shape_tail:
        want = "(N, 3)" if ndim == 2 else ("(3,)" if shape_tail == (3,) else "(N,)")
        raise ValueError(f"{name}: has shape {a.shape}; expected {want}")
    return a


class Packing:
    """Spheres in a periodic box from 0 to ``cell`` on each axis.

    Attributes (numpy arrays, SI units): ``centers`` (N, 3) [m], ``radii`` (N,) [m],
    ``cell`` (3,) [m].

    The file format (``save``/``load``) is ``pendular-packing v1``: a CSV with a
    ``# pendular-packing v1`` first line, a ``# cell Lx Ly Lz`` line (m), the column line
    ``x_m,y_m,z_m,radius_m`` and one sphere a line (``%.17g``).

    >>> pk = Packing.random(n=50, d_min=0.25e-3, d_max=0.30e-3, seed=1)
    >>> pk.centers.shape, pk.radii.shape, pk.cell.shape
    ((50, 3), (50,), (3,))
    """

    __slots__ = ("_inner",)

    def __init__(self, _inner: _core.Packing):
        if not isinstance(_inner, _core.Packing):
            raise TypeError("use Packing.random, Packing.from_arrays or Packing.load")
        self._inner = _inner

    @classmethod
    def random(
        cls,
        n: int,
        d_min: Quantity,
        d_max: Quantity,
        seed: int,
        solid_fraction: float | None = None,
    ) -> Packing:
        """A loose random packing: ``n`` spheres, diameters uniform in number in
        [d_min, d_max] [m] (numbers in m or strings with a unit, ``"0.25 mm"``), placed
        without overlap (random sequential addition, seeded) in a cubic periodic cell of
        solid fraction ``solid_fraction`` in (0, 0.35] (None: the engine's 0.3)."""
        if int(n) != n or n < 1:
            raise ValueError(f"n: is {n}; valid range: integer >= 1")
        if int(seed) != seed or seed < 0:
            raise ValueError(f"seed: is {seed}; valid range: integer >= 0")
        return cls(
            _core.Packing.random(
                int(n),
                quantity("d_min", d_min, "length"),
                quantity("d_max", d_max, "length"),
                int(seed),
                optional("solid_fraction", solid_fraction, "dimensionless"),
            )
        )

    @classmethod
    def from_arrays(
        cls,
        centers: npt.ArrayLike,
        radii: npt.ArrayLike,
        cell: npt.ArrayLike,
        overlap_tolerance: float | None = None,
    ) -> Packing:
        """A packing from centres (N, 3) [m], radii (N,) [m] and box edges (3,) [m].
        Centres are wrapped into the box; overlaps larger than
        ``overlap_tolerance * (R1 + R2)`` are rejected (None: the engine's 0.02)."""
        c = _float_array("centers", centers, (3,), 2)
        r = _float_array("radii", radii, (), 1)
        l = _float_array("cell", cell, (3,), 1)
        tol = optional("overlap_tolerance", overlap_tolerance, "dimensionless")
        return cls(_core.Packing.from_arrays(c, r, l, tol))

    @classmethod
    def load(cls, path: str | os.PathLike[str], overlap_tolerance: float | None = None) -> Packing:
        """Read a ``pendular-packing v1`` file (``overlap_tolerance`` as in
        :meth:`from_arrays`)."""
        tol = optional("overlap_tolerance", overlap_tolerance, "dimensionless")
        return cls(_core.Packing.load(os.fspath(path), tol))

    def save(self, path: str | os.PathLike[str]) -> None:
        """Write a ``pendular-packing v1`` file (atomically)."""
        self._inner.save(os.fspath(path))

    @property
    def centers(self) -> np.ndarray:
        """Centres (N, 3) [m]."""
        return self._inner.centers

    @property
    def radii(self) -> np.ndarray:
        """Radii (N,) [m]."""
        return self._inner.radii

    @property
    def cell(self) -> np.ndarray:
        """Periodic box edges (3,) [m]."""
        return self._inner.cell

    def solid_volume(self) -> float:
        """Total sphere volume [m3]."""
        return self._inner.solid_volume()

    def void_ratio(self) -> float:
        """Void ratio ``V / V_s - 1``."""
        return float(np.prod(self.cell)) / self.solid_volume() - 1.0

    def __len__(self) -> int:
        return len(self._inner)

    def __repr__(self) -> str:
        l = self.cell
        return f"Packing(n={len(self)}, cell=[{l[0]:.4g}, {l[1]:.4g}, {l[2]:.4g}] m, e={self.void_ratio():.4f})"
