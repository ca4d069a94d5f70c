"""GSD trajectories (HOOMD-blue's format, read by OVITO and freud) through the ``gsd``
package (``pip install gsd``; imported only when a GSD file is read or written).

One frame holds, in SI units (GSD itself is unit-free):

- ``configuration/box``: ``[Lx, Ly, Lz, 0, 0, 0]`` [m]; ``configuration/step``;
- particles: ``position`` [m] (HOOMD's box is centred on the origin, so pendular's
  ``x`` in ``[0, L)`` is stored as ``x - L/2``), ``diameter`` ``2 R`` [m], ``velocity``
  [m/s], all of type ``sphere``; ``log/particles/stress`` (N, 9) [Pa] the per-particle
  stress ``(1/V_p) sum f (x) l / 2`` (row-major), ``log/particles/contact_force_norm``
  [N];
- bonds: contacts (type ``contact``, typeid 0) then capillary bridges (type ``bridge``,
  typeid 1), ``bonds/group`` the two particle indices; per-bond data under
  ``log/bonds/``: ``force`` [N] (contacts: the norm of the contact force; bridges: the
  attractive Laplace-Young force), ``volume`` [m^3], ``suction`` [Pa], ``delta1``,
  ``delta2`` [rad] (the filling angles; 0 for a contact), and ``shift`` (M, 3) int32, the
  periodic image of j (``l = x_j + L shift - x_i``);
- ``log/time_s`` [s] and ``log/suction_Pa`` [Pa] per frame.

Floats are single precision (HOOMD's schema, which every reader takes; the box is
single precision in the schema whatever the precision of the other chunks), so a
packing converted through a GSD file keeps its positions and box to about 1e-7
relative, not to the bit; use the pendular, LAMMPS or YADE formats for exact files.

OVITO: *File > Load File* on ``trajectory.gsd``; particles show with their diameters;
the bonds are drawn between touching spheres and across bridges (OVITO takes the
periodic image of each bond by the minimum-image rule, right when the box is more than
twice the longest bond); set *Bonds > Bond width* to about a tenth of a radius (the
default, 0.4, is in the file's units: metres); colour them by ``bond type`` or by a
``log/bonds`` property (*Color coding* on *Bonds*, e.g. ``force`` or ``volume``); the
frames play as an animation.
"""

from __future__ import annotations

import os
import shutil
import tempfile
from collections.abc import Mapping
from pathlib import Path

import numpy as np

from .atomic import fsync_dir, usual_permissions
from .spheres import FormatError, Spheres

__all__ = ["GsdTrajectory", "make_frame", "read_frame", "write_frame", "BOND_TYPES"]

#: Bond type names, in typeid order.
BOND_TYPES = ("contact", "bridge")

_BOND_LOGS = ("force", "volume", "suction", "delta1", "delta2")


def _gsd():
    try:
        import gsd.hoomd
    except ImportError:
        raise ValueError(
            "GSD files need the gsd package: pip install gsd (or pendular[io])"
        ) from None
    return gsd.hoomd


def _pairs(pairs: Mapping | None, kind: str, suction: float):
    if pairs is None or len(np.atleast_1d(pairs.get("i", []))) == 0:
        z = np.zeros(0)
        return np.zeros((0, 2), np.int64), np.zeros((0, 3), np.int32), {k: z for k in _BOND_LOGS}
    i = np.asarray(pairs["i"], dtype=np.int64)
    j = np.asarray(pairs["j"], dtype=np.int64)
    shift = np.rint(np.asarray(pairs["shift"], dtype=float)).astype(np.int32).reshape(-1, 3)
    cd = pairs.get("cell_data", {})
    m = len(i)
    logs = {}
    for k in _BOND_LOGS:
        v = cd.get(k)
        if v is None:
            logs[k] = (
                np.full(m, float(suction)) if (k == "suction" and kind == "bridge") else np.zeros(m)
            )
        else:
            v = np.asarray(v, dtype=float)
            logs[k] = np.linalg.norm(v, axis=1) if v.ndim == 2 else v
    return np.stack([i, j], axis=1), shift, logs


def make_frame(
    step: int,
    time: float,
    centers,
    radii,
    cell,
    *,
    velocity=None,
    stress=None,
    contact_force_norm=None,
    contacts: Mapping | None = None,
    bridges: Mapping | None = None,
    suction: float | None = None,
    **_,
):
    """A ``gsd.hoomd.Frame`` of one state; arguments as ``VtkSeries.frame`` takes them
    (``pendular.experiments.common.vtk_frame``), plus ``step`` and ``suction`` [Pa]
    (None: dry)."""
    hoomd = _gsd()
    cell = np.asarray(cell, dtype=float)
    if cell.shape == (3, 3) and np.count_nonzero(cell - np.diag(np.diag(cell))) == 0:
        cell = np.diag(cell).copy()
    if cell.shape == (3, 3):
        # A tilted cell: HOOMD's box holds an upper-triangular H (columns = edges) as
        # Lx, Ly, Lz and the tilt factors xy, xz, yz (H01 = xy Ly, H02 = xz Lz,
        # H12 = yz Lz), with positions centred on the origin.
        h = cell
        if h[1, 0] != 0.0 or h[2, 0] != 0.0 or h[2, 1] != 0.0:
            raise ValueError(
                f"cell: {h.tolist()} is not upper triangular; a GSD box holds only "
                "Lx, Ly, Lz and the tilts xy, xz, yz"
            )
        s = np.linalg.solve(h, np.asarray(centers, dtype=float).T).T
        x = (np.mod(s, 1.0) - 0.5) @ h.T
        box = [h[0, 0], h[1, 1], h[2, 2], h[0, 1] / h[1, 1], h[0, 2] / h[2, 2], h[1, 2] / h[2, 2]]
    else:
        x = np.mod(np.asarray(centers, dtype=float), cell) - 0.5 * cell
        box = [cell[0], cell[1], cell[2], 0.0, 0.0, 0.0]
    r = np.asarray(radii, dtype=float)
    n = len(r)
    f = hoomd.Frame()
    f.configuration.step = int(step)
    f.configuration.box = box
    f.particles.N = n
    f.particles.types = ["sphere"]
    f.particles.typeid = np.zeros(n, dtype=np.uint32)
    f.particles.position = x
    f.particles.diameter = 2.0 * r
    if velocity is not None:
        f.particles.velocity = np.asarray(velocity, dtype=float)
    if stress is not None:
        f.log["particles/stress"] = np.asarray(stress, dtype=float).reshape(n, 9)
    if contact_force_norm is not None:
        f.log["particles/contact_force_norm"] = np.asarray(contact_force_norm, dtype=float)
    uc = 0.0 if suction is None else float(suction)
    gc, sc, lc = _pairs(contacts, "contact", uc)
    gb, sb, lb = _pairs(bridges, "bridge", uc)
    m = len(gc) + len(gb)
    f.bonds.N = m
    f.bonds.types = list(BOND_TYPES)
    f.bonds.typeid = np.concatenate([np.zeros(len(gc)), np.ones(len(gb))]).astype(np.uint32)
    f.bonds.group = np.concatenate([gc, gb]).astype(np.uint32).reshape(m, 2)
    for k in _BOND_LOGS:
        f.log[f"bonds/{k}"] = np.concatenate([lc[k], lb[k]])
    f.log["bonds/shift"] = np.concatenate([sc, sb]).reshape(m, 3)
    f.log["time_s"] = np.array([float(time)])
    f.log["suction_Pa"] = np.array([uc])
    return f


class GsdTrajectory:
    """A GSD trajectory file written frame by frame, each write atomic: the file is
    copied to a temporary beside it, the frame appended, and the copy renamed over the
    original (a run killed at any instant leaves the previous frames whole).

    Each append costs a copy of the file so far: right for the runner's frames (stage
    ends and every ``vtk_every`` steps, tens to hundreds of frames); a script writing
    thousands of frames of a large packing is better served by ``gsd.hoomd.open(path,
    "a")`` with :func:`make_frame`, without the atomicity.

    path: the ``.gsd`` file. precision: ``"single"`` (HOOMD's schema) or ``"double"``.
    """

    def __init__(self, path: str | os.PathLike, precision: str = "single"):
        if precision not in ("single", "double"):
            raise ValueError(f"precision: is {precision!r}; valid: 'single', 'double'")
        self.path = Path(path)
        self.precision = precision

    def n_frames(self) -> int:
        """Frames in the file (0 if it does not exist)."""
        if not self.path.exists():
            return 0
        with _gsd().open(self.path, "r") as t:
            return len(t)

    def _rewrite(self, frames_kept: int | None, new_frame=None) -> None:
        hoomd = _gsd()
        folder = self.path.parent
        fd, tmp = tempfile.mkstemp(dir=folder, prefix=f".{self.path.name}.", suffix=".tmp")
        os.close(fd)
        try:
            if frames_kept is None and self.path.exists():
                shutil.copyfile(self.path, tmp)
                mode = "a"
            else:
                mode = "w"
            with hoomd.open(tmp, mode, precision=self.precision) as out:
                if frames_kept is not None and frames_kept > 0:
                    with hoomd.open(self.path, "r") as src:
                        for k in range(frames_kept):
                            out.append(src[k])
                if new_frame is not None:
                    out.append(new_frame)
            with open(tmp, "rb") as fh:
                os.fsync(fh.fileno())
            usual_permissions(tmp)
            os.replace(tmp, self.path)
        except BaseException:
            if os.path.exists(tmp):
                os.unlink(tmp)
            raise
        fsync_dir(folder)

    def append(self, step: int, time: float, **frame) -> None:
        """Append one frame (``make_frame`` arguments)."""
        self._rewrite(None, make_frame(step, time, **frame))

    def truncate(self, n_frames: int) -> None:
        """Keep the first ``n_frames`` frames (a resumed run drops what came after its
        checkpoint)."""
        have = self.n_frames()
        if not 0 <= n_frames <= have:
            raise ValueError(f"truncate: n_frames must be in [0, {have}], got {n_frames}")
        if n_frames < have:
            self._rewrite(n_frames)


def read_frame(path, frame: int = -1, **_) -> Spheres:
    """The spheres of one frame of a GSD file (index ``frame``, negative from the end)."""
    hoomd = _gsd()
    path = Path(path)
    try:
        traj = hoomd.open(path, "r")
    except Exception as exc:  # gsd raises RuntimeError/OSError on a corrupt file
        raise FormatError(path, None, f"not a readable GSD file ({exc})") from None
    with traj:
        n = len(traj)
        if not -n <= frame < n:
            raise FormatError(
                path, None, f"frame: is {frame}; the file has {n} frame(s) (valid: {-n} to {n - 1})"
            )
        f = traj[frame]
        box = np.asarray(f.configuration.box, dtype=float)
        if np.any(box[3:] != 0):
            raise FormatError(
                path,
                None,
                f"frame {frame}: tilted box {box[3:].tolist()}; pendular cells are orthogonal",
            )
        cell = box[:3]
        if f.particles.N < 1 or f.particles.position is None:
            raise FormatError(path, None, f"frame {frame}: no particles")
        d = f.particles.diameter
        if d is None or np.any(np.asarray(d) <= 0):
            raise FormatError(path, None, f"frame {frame}: diameters missing or not > 0")
        x = np.asarray(f.particles.position, dtype=float) + 0.5 * cell
        v = f.particles.velocity
        return Spheres(
            np.mod(x, cell),
            0.5 * np.asarray(d, dtype=float),
            cell,
            types=np.asarray(f.particles.typeid, dtype=np.int64) + 1,
            velocity=None if v is None else np.asarray(v, dtype=float),
            timestep=int(f.configuration.step),
        )


def write_frame(path, sph: Spheres, *, precision: str = "single", **_) -> None:
    """Write the spheres as a one-frame GSD file, atomically."""
    path = Path(path)
    cell = sph.require_cell(path)
    frame = make_frame(sph.timestep or 0, 0.0, sph.centers, sph.radii, cell, velocity=sph.velocity)
    GsdTrajectory(path, precision)._rewrite(0, frame)
