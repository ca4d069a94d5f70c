"""ParaView output without a VTK library: VTK XML ``.vtu``/``.vtp`` files and ``.pvd`` index.

- Spheres: ``write_spheres_vtu`` writes an UnstructuredGrid of N points, one vertex cell
  each, with point data ``radius`` [m] (use ParaView's Glyph filter, sphere glyph, scale
  array ``radius``, scale factor 2 because the glyph sphere has radius 0.5), and when
  given ``velocity`` [m/s], ``contact_force_norm`` [N], ``stress`` [Pa] (the 3x3
  per-particle stress, written as a 9-component tensor) and any extra arrays.
- Pairs (capillary bridges, contacts): ``write_pairs_vtp`` writes a PolyData of line
  cells with cell data (``volume``, ``force``, ``delta1``, ``delta2``, ... whatever the
  caller passes), plus ``pair_index`` and ``half`` (0: whole segment, 1: the half at
  sphere i, 2: the half at sphere j).
- Periodic images: the branch vector of pair (i, j) is ``l = x_j + H s - x_i`` with
  ``s`` the integer image shift and ``H`` the cell (edge lengths, or a 3x3 matrix whose
  columns are the cell vectors). Spheres are drawn wrapped into the box; a pair whose
  wrapped spheres are not ``l`` apart (its segment would cross the box) is drawn as two
  half segments, ``x_i -> x_i + l/2`` and ``x_j -> x_j - l/2``, each attached to one
  real sphere, so no line spans the box.
- ``write_cell_vtp``: the periodic cell's twelve edges, to see the box deform.
- ``PvdIndex``: a ``.pvd`` collection (time series) rewritten atomically on every add;
  ``VtkSeries`` writes one frame of spheres/bridges/contacts/cell and updates the indexes.

Encoding: ``"binary"`` (default; inline base64 of a UInt64 byte count followed by the
little-endian data, as VTK writes uncompressed inline binary with header_type UInt64)
or ``"ascii"`` (``%.17g``: exact, larger, readable). Every file is written atomically.
"""

from __future__ import annotations

import base64
import os
import xml.etree.ElementTree as ET
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from .atomic import write_text
from .spheres import F64, PathArg

__all__ = [
    "write_spheres_vtu",
    "write_pairs_vtp",
    "write_bridges_vtp",
    "write_cell_vtp",
    "pair_segments",
    "PvdIndex",
    "VtkSeries",
]

_VTK_TYPES = {
    np.dtype(np.float64): "Float64",
    np.dtype(np.float32): "Float32",
    np.dtype(np.int64): "Int64",
    np.dtype(np.int32): "Int32",
    np.dtype(np.uint8): "UInt8",
}


def _cell_matrix(cell: npt.ArrayLike) -> F64:
    c = np.asarray(cell, dtype=float)
    if c.shape == (3,):
        H = np.diag(c)
    elif c.shape == (3, 3):
        H = c
    else:
        raise ValueError(f"cell: expected edge lengths (3,) or a 3x3 matrix, got shape {c.shape}")
    if not np.all(np.isfinite(H)) or abs(np.linalg.det(H)) <= 0:
        raise ValueError(f"cell must be finite with a positive volume, got {c.tolist()}")
    return H


def _check(
    name: str,
    a: npt.ArrayLike,
    shape_tail: tuple[int, ...],
    n: int | None,
    dtype: npt.DTypeLike = float,
) -> npt.NDArray[Any]:
    arr = np.asarray(a, dtype=dtype)
    if (
        arr.ndim != 1 + len(shape_tail)
        or arr.shape[1:] != shape_tail
        or (n is not None and arr.shape[0] != n)
    ):
        want = ("n" if n is None else str(n),) + tuple(map(str, shape_tail))
        raise ValueError(f"{name}: expected shape ({', '.join(want)}), got {arr.shape}")
    if arr.dtype.kind == "f" and not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} has non-finite values")
    return arr


def _data_array(
    parent: ET.Element, name: str | None, data: npt.NDArray[Any], encoding: str, ncomp: int = 1
) -> ET.Element:
    data = np.ascontiguousarray(data)
    if data.dtype == np.bool_:
        data = data.astype(np.uint8)
    if data.dtype.kind == "i" and data.dtype != np.int32:
        data = data.astype(np.int64)
    if data.dtype.kind == "f" and data.dtype != np.float32:
        data = data.astype(np.float64)
    vtype = _VTK_TYPES[data.dtype]
    attrs = {"type": vtype}
    if name is not None:
        attrs["Name"] = name
    attrs["NumberOfComponents"] = str(ncomp)
    attrs["format"] = encoding
    el = ET.SubElement(parent, "DataArray", attrs)
    if encoding == "ascii":
        flat = data.ravel()
        if data.dtype.kind == "f":
            el.text = " ".join("%.17g" % x for x in flat)
        else:
            el.text = " ".join(str(int(x)) for x in flat)
    else:
        raw = data.astype(data.dtype.newbyteorder("<"), copy=False).tobytes()
        header = np.array([len(raw)], dtype="<u8").tobytes()
        el.text = base64.b64encode(header + raw).decode("ascii")
    return el


def _vtkfile(kind: str) -> ET.Element:
    return ET.Element(
        "VTKFile",
        {"type": kind, "version": "1.0", "byte_order": "LittleEndian", "header_type": "UInt64"},
    )


def _write_xml(path: PathArg, root: ET.Element) -> None:
    ET.indent(root, space=" ")
    write_text(path, '<?xml version="1.0"?>\n' + ET.tostring(root, encoding="unicode") + "\n")


def _check_encoding(encoding: str) -> None:
    if encoding not in ("binary", "ascii"):
        raise ValueError(f"encoding must be 'binary' or 'ascii', got {encoding!r}")


def _add_arrays(
    parent: ET.Element, arrays: Mapping[str, npt.ArrayLike], n: int, where: str, encoding: str
) -> None:
    for name, a in arrays.items():
        arr = np.asarray(a)
        if arr.shape[:1] != (n,):
            raise ValueError(f"{where} array {name!r}: expected {n} rows, got shape {arr.shape}")
        if arr.dtype.kind == "f" and not np.all(np.isfinite(arr)):
            raise ValueError(f"{where} array {name!r} has non-finite values")
        ncomp = int(np.prod(arr.shape[1:])) if arr.ndim > 1 else 1
        _data_array(parent, name, arr.reshape(n, ncomp) if arr.ndim > 1 else arr, encoding, ncomp)


def _wrap(centers: F64, H: F64) -> tuple[F64, npt.NDArray[np.int64]]:
    """Wrapped centres and the integer image k with centers = wrapped + H k."""
    frac = np.linalg.solve(H, centers.T).T
    k = np.floor(frac)
    return centers - k @ H.T, k.astype(np.int64)


def write_spheres_vtu(
    path: PathArg,
    centers: npt.ArrayLike,
    radii: npt.ArrayLike,
    *,
    cell: npt.ArrayLike | None = None,
    velocity: npt.ArrayLike | None = None,
    contact_force_norm: npt.ArrayLike | None = None,
    stress: npt.ArrayLike | None = None,
    point_data: Mapping[str, npt.ArrayLike] | None = None,
    encoding: str = "binary",
    wrap: bool = True,
) -> None:
    """Write N spheres as a ``.vtu`` (points + vertex cells).

    centers (N, 3) [m]; radii (N,) [m]; cell: box edge lengths (3,) [m] or 3x3 cell
    matrix (columns the cell vectors), needed if ``wrap`` (draw every centre inside the
    box); velocity (N, 3) [m/s]; contact_force_norm (N,) [N]: the sum of the norms of the
    contact forces on each sphere, or whatever per-sphere force norm the caller defines;
    stress (N, 3, 3) [Pa]; point_data: extra ``{name: (N,) or (N, k)}`` arrays.
    """
    _check_encoding(encoding)
    x = _check("centers", centers, (3,), None)
    n = x.shape[0]
    r = _check("radii", radii, (), n)
    if np.any(r <= 0):
        raise ValueError(f"radii must be > 0 m, got min {r.min()}")
    if wrap:
        if cell is None:
            raise ValueError("write_spheres_vtu: wrap=True needs the cell")
        x, _ = _wrap(x, _cell_matrix(cell))
    pd: dict[str, npt.ArrayLike] = {"radius": r}
    if velocity is not None:
        pd["velocity"] = _check("velocity", velocity, (3,), n)
    if contact_force_norm is not None:
        pd["contact_force_norm"] = _check("contact_force_norm", contact_force_norm, (), n)
    if stress is not None:
        pd["stress"] = _check("stress", stress, (3, 3), n).reshape(n, 9)
    for k, v in (point_data or {}).items():
        if k in pd:
            raise ValueError(f"point_data: {k!r} clashes with a standard array")
        pd[k] = v
    root = _vtkfile("UnstructuredGrid")
    piece = ET.SubElement(
        ET.SubElement(root, "UnstructuredGrid"),
        "Piece",
        {"NumberOfPoints": str(n), "NumberOfCells": str(n)},
    )
    attrs = {"Scalars": "radius"}
    if "velocity" in pd:
        attrs["Vectors"] = "velocity"
    if "stress" in pd:
        attrs["Tensors"] = "stress"
    _add_arrays(ET.SubElement(piece, "PointData", attrs), pd, n, "point_data", encoding)
    ET.SubElement(piece, "CellData")
    _data_array(ET.SubElement(piece, "Points"), "Points", x, encoding, 3)
    cells = ET.SubElement(piece, "Cells")
    _data_array(cells, "connectivity", np.arange(n, dtype=np.int64), encoding)
    _data_array(cells, "offsets", np.arange(1, n + 1, dtype=np.int64), encoding)
    _data_array(cells, "types", np.full(n, 1, dtype=np.uint8), encoding)  # VTK_VERTEX
    _write_xml(path, root)


def pair_segments(
    centers: npt.ArrayLike,
    cell: npt.ArrayLike,
    i: npt.ArrayLike,
    j: npt.ArrayLike,
    shift: npt.ArrayLike,
    wrap: bool = True,
) -> tuple[F64, npt.NDArray[np.int64], npt.NDArray[np.int64]]:
    """Line segments drawing pairs (i, j) across periodic images.

    centers (N, 3) [m]; cell (3,) or (3, 3) [m]; i, j (M,) sphere indices; shift (M, 3)
    integer image of j, so the branch vector is ``l = x_j + H shift - x_i``.
    Returns ``(points (P, 3), pair_index (S,), half (S,))``: segment s joins points
    2s and 2s+1; half is 0 for a whole segment, 1 for the half at i, 2 for the half at j.
    """
    x = _check("centers", centers, (3,), None)
    n = x.shape[0]
    H = _cell_matrix(cell)
    i = _check("i", i, (), None, np.int64)
    m = i.shape[0]
    j = _check("j", j, (), m, np.int64)
    s = _check("shift", shift, (3,), m)
    if not np.all(s == np.round(s)):
        raise ValueError("shift must hold integers (image shifts in cell vectors)")
    s = s.astype(np.int64)
    for name, idx in (("i", i), ("j", j)):
        if m and (idx.min() < 0 or idx.max() >= n):
            raise ValueError(
                f"pair index {name} out of range [0, {n}): min {idx.min()}, max {idx.max()}"
            )
    branch = x[j] + s @ H.T - x[i]
    if wrap:
        xw, k = _wrap(x, H)
        eff = s + k[j] - k[i]  # image shift between the wrapped spheres
    else:
        xw, eff = x, s
    whole = np.all(eff == 0, axis=1)
    # Vectorised over pairs: one segment per whole pair, two per split pair, in pair order.
    seg_pair = np.repeat(np.arange(m, dtype=np.int64), np.where(whole, 1, 2))
    first = np.ones(seg_pair.size, dtype=bool)
    first[1:] = seg_pair[1:] != seg_pair[:-1]
    half = np.where(whole[seg_pair], 0, np.where(first, 1, 2)).astype(np.int64)
    start = np.where((half == 2)[:, None], xw[j[seg_pair]], xw[i[seg_pair]])
    frac = np.select([half == 0, half == 1], [1.0, 0.5], -0.5)
    end = start + frac[:, None] * branch[seg_pair]
    points = np.stack([start, end], axis=1).reshape(-1, 3)
    return points, seg_pair, half


def write_pairs_vtp(
    path: PathArg,
    centers: npt.ArrayLike,
    cell: npt.ArrayLike,
    i: npt.ArrayLike,
    j: npt.ArrayLike,
    shift: npt.ArrayLike,
    *,
    cell_data: Mapping[str, npt.ArrayLike] | None = None,
    encoding: str = "binary",
    wrap: bool = True,
) -> None:
    """Write pairs (bridges or contacts) as line cells of a ``.vtp``.

    Geometry as ``pair_segments``; cell_data ``{name: (M,) or (M, k)}`` per pair (e.g.
    ``volume`` [m^3], ``force`` [N], ``delta1``/``delta2`` [rad]) is repeated on both
    halves of a split pair. ``pair_index`` and ``half`` are added.
    """
    _check_encoding(encoding)
    points, pair_idx, half = pair_segments(centers, cell, i, j, shift, wrap)
    m = len(np.atleast_1d(i))
    nseg = len(pair_idx)
    cd = {}
    for k, v in (cell_data or {}).items():
        arr = np.asarray(v)
        if arr.shape[:1] != (m,):
            raise ValueError(f"cell_data {k!r}: expected {m} rows, got shape {arr.shape}")
        cd[k] = arr[pair_idx]
    if "pair_index" in cd or "half" in cd:
        raise ValueError("cell_data may not be named 'pair_index' or 'half'")
    cd["pair_index"] = pair_idx
    cd["half"] = half
    root = _vtkfile("PolyData")
    piece = ET.SubElement(
        ET.SubElement(root, "PolyData"),
        "Piece",
        {
            "NumberOfPoints": str(len(points)),
            "NumberOfVerts": "0",
            "NumberOfLines": str(nseg),
            "NumberOfStrips": "0",
            "NumberOfPolys": "0",
        },
    )
    ET.SubElement(piece, "PointData")
    _add_arrays(ET.SubElement(piece, "CellData"), cd, nseg, "cell_data", encoding)
    _data_array(ET.SubElement(piece, "Points"), "Points", points, encoding, 3)
    lines = ET.SubElement(piece, "Lines")
    _data_array(lines, "connectivity", np.arange(2 * nseg, dtype=np.int64), encoding)
    _data_array(lines, "offsets", 2 * np.arange(1, nseg + 1, dtype=np.int64), encoding)
    _write_xml(path, root)


#: Capillary bridges are pairs; the name says what the file holds at the call site.
write_bridges_vtp = write_pairs_vtp


def write_cell_vtp(path: PathArg, cell: npt.ArrayLike, encoding: str = "ascii") -> None:
    """Write the periodic cell's 12 edges (box from the origin) as a ``.vtp``."""
    _check_encoding(encoding)
    H = _cell_matrix(cell)
    corners = np.array([[a, b, c] for a in (0, 1) for b in (0, 1) for c in (0, 1)], float)
    pts = corners @ H.T
    edges = [
        (p, q)
        for p in range(8)
        for q in range(p + 1, 8)
        if np.sum(np.abs(corners[p] - corners[q])) == 1
    ]
    root = _vtkfile("PolyData")
    piece = ET.SubElement(
        ET.SubElement(root, "PolyData"),
        "Piece",
        {
            "NumberOfPoints": "8",
            "NumberOfVerts": "0",
            "NumberOfLines": str(len(edges)),
            "NumberOfStrips": "0",
            "NumberOfPolys": "0",
        },
    )
    _data_array(ET.SubElement(piece, "Points"), "Points", pts, encoding, 3)
    lines = ET.SubElement(piece, "Lines")
    _data_array(lines, "connectivity", np.array(edges, dtype=np.int64).ravel(), encoding)
    _data_array(lines, "offsets", 2 * np.arange(1, len(edges) + 1, dtype=np.int64), encoding)
    _write_xml(path, root)


class PvdIndex:
    """A ``.pvd`` collection: ``(time [s], file)`` entries, rewritten atomically on add.

    An existing index at ``path`` is read back, so a resumed run extends it; ``truncate``
    drops entries past a checkpoint. File names are stored relative to the index's folder.
    """

    def __init__(self, path: PathArg) -> None:
        self.path = Path(path)
        self.entries: list[tuple[float, str]] = []
        if self.path.exists():
            try:
                root = ET.parse(self.path).getroot()
                for ds in root.iter("DataSet"):
                    t, f = ds.get("timestep"), ds.get("file")
                    if t is None or f is None:
                        raise ValueError("a DataSet without a timestep or a file")
                    self.entries.append((float(t), f))
            except (ET.ParseError, TypeError, ValueError) as exc:
                from ..errors import CorruptFileError

                raise CorruptFileError(
                    f"{self.path}: not a valid ParaView .pvd index ({exc}); remove it to "
                    "start the series afresh"
                ) from None

    def add(self, time: float, file: PathArg) -> None:
        """Add (or replace, for the same file) one entry, then rewrite the index."""
        t = float(time)
        if not np.isfinite(t):
            raise ValueError(f"pvd time must be finite, got {time}")
        rel = os.path.relpath(Path(file), self.path.parent).replace(os.sep, "/")
        self.entries = [e for e in self.entries if e[1] != rel] + [(t, rel)]
        self.write()

    def truncate(self, n: int) -> None:
        """Keep the first ``n`` entries and rewrite the index."""
        del self.entries[n:]
        self.write()

    def write(self) -> None:
        """Rewrite the index file atomically."""
        root = ET.Element(
            "VTKFile", {"type": "Collection", "version": "0.1", "byte_order": "LittleEndian"}
        )
        coll = ET.SubElement(root, "Collection")
        for t, f in self.entries:
            ET.SubElement(
                coll, "DataSet", {"timestep": "%.17g" % t, "group": "", "part": "0", "file": f}
            )
        _write_xml(self.path, root)


class VtkSeries:
    """Frames of spheres, bridges, contacts and cell in ``folder`` with one ``.pvd`` each.

    ``frame(index, time, centers, radii, cell, ...)`` writes ``spheres_<index>.vtu``,
    ``cell_<index>.vtp`` and, when given, ``bridges_<index>.vtp`` / ``contacts_<index>.vtp``,
    and adds them to ``spheres.pvd``, ``cell.pvd``, ``bridges.pvd``, ``contacts.pvd``.
    """

    def __init__(self, folder: PathArg, encoding: str = "binary") -> None:
        _check_encoding(encoding)
        self.folder = Path(folder)
        self.folder.mkdir(parents=True, exist_ok=True)
        self.encoding = encoding
        self.indexes: dict[str, PvdIndex] = {}

    def _index(self, kind: str) -> PvdIndex:
        if kind not in self.indexes:
            self.indexes[kind] = PvdIndex(self.folder / f"{kind}.pvd")
        return self.indexes[kind]

    def n_frames(self) -> int:
        """Number of frames in ``spheres.pvd``."""
        return len(self._index("spheres").entries)

    def truncate(self, n: int) -> None:
        """Keep the first ``n`` frames in every index (resume after a checkpoint)."""
        for kind in ("spheres", "cell", "bridges", "contacts"):
            idx = self._index(kind)
            keep = {f"{kind}_{k:06d}" for k in range(n)}
            idx.entries = [e for e in idx.entries if Path(e[1]).stem in keep]
            if idx.path.exists() or idx.entries:
                idx.write()

    def frame(
        self,
        index: int,
        time: float,
        centers: npt.ArrayLike,
        radii: npt.ArrayLike,
        cell: npt.ArrayLike,
        *,
        velocity: npt.ArrayLike | None = None,
        contact_force_norm: npt.ArrayLike | None = None,
        stress: npt.ArrayLike | None = None,
        point_data: Mapping[str, npt.ArrayLike] | None = None,
        bridges: Mapping[str, Any] | None = None,
        contacts: Mapping[str, Any] | None = None,
    ) -> None:
        """Write frame ``index`` at simulated ``time`` [s].

        bridges / contacts: ``{"i": (M,), "j": (M,), "shift": (M, 3), "cell_data": {...}}``.
        """
        tag = f"{int(index):06d}"
        f = self.folder / f"spheres_{tag}.vtu"
        write_spheres_vtu(
            f,
            centers,
            radii,
            cell=cell,
            velocity=velocity,
            contact_force_norm=contact_force_norm,
            stress=stress,
            point_data=point_data,
            encoding=self.encoding,
        )
        self._index("spheres").add(time, f)
        f = self.folder / f"cell_{tag}.vtp"
        write_cell_vtp(f, cell)
        self._index("cell").add(time, f)
        for kind, pairs in (("bridges", bridges), ("contacts", contacts)):
            if pairs is None:
                continue
            unknown = set(pairs) - {"i", "j", "shift", "cell_data"}
            if unknown:
                raise ValueError(f"{kind}: unknown keys {sorted(unknown)}")
            f = self.folder / f"{kind}_{tag}.vtp"
            write_pairs_vtp(
                f,
                centers,
                cell,
                pairs["i"],
                pairs["j"],
                pairs["shift"],
                cell_data=pairs.get("cell_data"),
                encoding=self.encoding,
            )
            self._index(kind).add(time, f)
