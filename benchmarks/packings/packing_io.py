"""Reader, writer and periodic tiling of pendular packing files (shared by the benchmark scripts).

The format (``# pendular-packing v1``): ``#`` header comments, one of them ``# cell Lx Ly Lz``
(periodic box edge lengths [m], box from 0 to L on each axis), then the column line
``x_m,y_m,z_m,radius_m`` and one sphere a line (centres [m], radii [m], ``%.17g``).
Other ``# key value`` comment lines are kept as metadata and otherwise ignored.

Plain Python (no numpy) on purpose: YADE's and LIGGGHTS' drivers import it from their own
interpreters, where the project's virtual environment is absent.
"""

import math
import os

MAGIC = "# pendular-packing v1"
COLUMNS = "x_m,y_m,z_m,radius_m"


class PackingError(ValueError):
    """A packing file that does not follow the pendular-packing v1 format."""


class Packing:
    """Spheres in an orthorhombic periodic cell.

    Attributes: ``cell`` (Lx, Ly, Lz) [m]; ``centres`` list of (x, y, z) [m] inside [0, L);
    ``radii`` list [m]; ``meta`` dict of the extra ``# key value`` header lines (strings).
    """

    def __init__(self, cell, centres, radii, meta=None):
        if len(cell) != 3 or not all(math.isfinite(c) and c > 0 for c in cell):
            raise PackingError("cell must be three finite edge lengths > 0 m, got %r" % (cell,))
        if len(centres) != len(radii):
            raise PackingError(
                "centres (%d) and radii (%d) differ in length" % (len(centres), len(radii))
            )
        for i, r in enumerate(radii):
            if not (math.isfinite(r) and r > 0):
                raise PackingError("radius of sphere %d must be finite and > 0 m, got %r" % (i, r))
        self.cell = tuple(float(c) for c in cell)
        self.centres = [tuple(float(v) for v in c) for c in centres]
        self.radii = [float(r) for r in radii]
        self.meta = dict(meta or {})

    def __len__(self):
        return len(self.radii)

    def volume(self):
        """Cell volume [m^3]."""
        return self.cell[0] * self.cell[1] * self.cell[2]

    def solid_volume(self):
        """Total sphere volume [m^3]."""
        return sum(4.0 / 3.0 * math.pi * r**3 for r in self.radii)

    def void_ratio(self):
        """Void ratio e = V_voids / V_solid [-]."""
        vs = self.solid_volume()
        return (self.volume() - vs) / vs


def read_packing(path):
    """Read a pendular-packing v1 file; raises PackingError naming the line on bad input."""
    cell = None
    meta = {}
    centres, radii = [], []
    seen_columns = False
    with open(path) as f:
        first = f.readline().rstrip("\n")
        if first.strip() != MAGIC:
            raise PackingError("%s: first line must be %r, got %r" % (path, MAGIC, first))
        for lineno, line in enumerate(f, start=2):
            s = line.strip()
            if not s:
                continue
            if s.startswith("#"):
                parts = s[1:].split()
                if parts and parts[0] == "cell":
                    if len(parts) != 4:
                        raise PackingError(
                            "%s:%d: '# cell Lx Ly Lz' needs 3 lengths" % (path, lineno)
                        )
                    cell = tuple(float(v) for v in parts[1:])
                elif parts:
                    meta[parts[0]] = " ".join(parts[1:])
                continue
            if not seen_columns:
                if s != COLUMNS:
                    raise PackingError(
                        "%s:%d: expected column line %r, got %r" % (path, lineno, COLUMNS, s)
                    )
                seen_columns = True
                continue
            vals = s.split(",")
            if len(vals) != 4:
                raise PackingError(
                    "%s:%d: expected 4 comma-separated values, got %d" % (path, lineno, len(vals))
                )
            x, y, z, r = (float(v) for v in vals)
            centres.append((x, y, z))
            radii.append(r)
    if cell is None:
        raise PackingError("%s: no '# cell Lx Ly Lz' line" % path)
    if not seen_columns:
        raise PackingError("%s: no column line %r" % (path, COLUMNS))
    return Packing(cell, centres, radii, meta)


def write_packing(path, packing):
    """Write ``packing`` atomically (temporary file in the same folder, then rename)."""
    tmp = "%s.tmp%d" % (path, os.getpid())
    with open(tmp, "w") as f:
        f.write(MAGIC + "\n")
        f.write("# cell %.17g %.17g %.17g\n" % packing.cell)
        for k, v in packing.meta.items():
            if k == "cell":
                continue
            f.write("# %s %s\n" % (k, v))
        f.write(COLUMNS + "\n")
        for (x, y, z), r in zip(packing.centres, packing.radii, strict=False):
            f.write("%.17g,%.17g,%.17g,%.17g\n" % (x, y, z, r))
    os.replace(tmp, path)


def tile(packing, nx, ny, nz):
    """Periodic images of ``packing`` repeated nx x ny x nz times (exact for a periodic packing).

    Sphere order: image by image (x fastest), the original order inside each image, so
    sphere ``i`` of image ``(a, b, c)`` has index ``((c*ny + b)*nx + a)*N + i``.
    """
    for name, n in (("nx", nx), ("ny", ny), ("nz", nz)):
        if int(n) != n or n < 1:
            raise PackingError("%s must be an integer >= 1, got %r" % (name, n))
    Lx, Ly, Lz = packing.cell
    centres, radii = [], []
    for c in range(nz):
        for b in range(ny):
            for a in range(nx):
                for (x, y, z), r in zip(packing.centres, packing.radii, strict=False):
                    centres.append((x + a * Lx, y + b * Ly, z + c * Lz))
                    radii.append(r)
    meta = dict(packing.meta)
    meta["tiled_from"] = "%d spheres, %dx%dx%d" % (len(packing), nx, ny, nz)
    return Packing((nx * Lx, ny * Ly, nz * Lz), centres, radii, meta)
